// The SPIDAR-G servo (src/spidar/README.md, "Servo loop"): a 1 kHz thread,
// SCHED_FIFO when allowed, made of named parts:
//   TickSchedule  absolute deadlines, period error, overruns (tick_schedule.h)
//   TargetShaper  ramp to each new target over smoothing_ms; the watchdog
//                 ramps to zero when targets stop (shaping.h)
//   StopRamp      tensions to minimum over stop_ramp_ms on stop() (shaping.h)
//   ServoTick     QP -> OUT -> exchange -> DA echo check -> encoders -> pose ->
//                 velocity (servo_tick.h)
// Each tick: read the latest target (bounded seqlock read) -> shape it ->
// ServoTick -> publish the grip and the stats. This is the cycle
// "exchange -> pose -> QP -> next OUT" rotated, so the pose used is as fresh
// as in that order but a new target reaches the wire in the tick that first
// sees it. The streaming thread hands targets in and reads the grip out
// without ever blocking the loop; no lock is held across exchange() and the
// loop makes no heap allocation (tested).
#pragma once

#include "spidar/kinematics.h"
#include "spidar/seqlock.h"
#include "spidar/servo_config.h"
#include "spidar/servo_tick.h"
#include "spidar/shaping.h"
#include "spidar/tension_distribution.h"
#include "spidar/tick_schedule.h"
#include "spidar/transport.h"

#include <opencv2/core.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace haptic::spidar {

struct GripState {
  cv::Vec3d position_m{0, 0, 0};  // grip centre, device frame
  cv::Matx33d orientation = cv::Matx33d::eye();
  cv::Vec3d velocity_m_s{0, 0, 0};
  cv::Vec3d angular_velocity_rad_s{0, 0, 0};
  int64_t stamp_ns = 0;  // CLOCK_MONOTONIC time of the encoder read
  bool valid = false;    // false before start()
};

struct ServoStats {
  bool running = false;
  bool realtime = false;   // SCHED_FIFO granted
  int realtime_errno = 0;  // why not, when not (EPERM: no CAP_SYS_NICE / rtprio limit)
  uint64_t ticks = 0;
  double rate_hz = 0;               // achieved, over the whole run
  int64_t period_error_p50_ns = 0;  // |actual period − nominal|
  int64_t period_error_p99_ns = 0;
  int64_t period_error_max_ns = 0;
  uint64_t overruns = 0;  // ticks whose work ran past the next deadline
  uint64_t accepted_targets = 0;
  uint64_t rejected_targets = 0;     // NaN/inf, never sent
  uint64_t clamped_targets = 0;      // scaled down to fmax/taumax
  uint64_t transport_errors = 0;     // failed exchanges (timeouts, ...)
  double qp_force_residual_n = 0;    // last tick |F − Σ t u|
  double qp_torque_residual_nm = 0;  // last tick |τ − Σ t m|
  double qp_force_residual_max_n = 0;
  int saturated_strings = 0;     // last tick, strings at tension_max
  uint64_t saturated_ticks = 0;  // ticks with any string at tension_max
  uint64_t qp_failures = 0;
  int64_t latency_last_ns = 0;  // set_target() to the start of the exchange carrying it
  int64_t latency_p50_ns = 0;
  int64_t latency_max_ns = 0;
  bool watchdog_active = false;
  uint64_t watchdog_trips = 0;
  double pose_residual_m = 0;         // RMS string length residual of the last pose solve
  cv::Vec3d target_force_n{0, 0, 0};  // shaped target of the last tick
  cv::Vec3d target_torque_nm{0, 0, 0};
  cv::Vec3d applied_force_n{0, 0, 0};  // Σ t u at the estimated pose
  cv::Vec3d applied_torque_nm{0, 0, 0};
  Tensions tension_n{};
};

class Servo {
 public:
  Servo(std::unique_ptr<Transport> transport, const ServoConfig &cfg);
  ~Servo();  // stops if running
  Servo(const Servo &) = delete;
  Servo &operator=(const Servo &) = delete;

  // Checks the config, reads the encoders once and calibrates (the grip is
  // assumed at the centre, README, "Kinematics"), then spawns the servo
  // thread. False with a sentence in *error when the config is invalid or the
  // device does not answer.
  bool start(std::string *error);
  // Hands a new target to the loop; never blocks on it. NaN/inf targets are
  // rejected and counted; larger than fmax/taumax are scaled down, direction
  // kept. stamp_ns: the caller's time of the target (kept for the record).
  void set_target(const cv::Vec3d &force_n, const cv::Vec3d &torque_nm, int64_t stamp_ns) noexcept;
  // Zero force and torque (pause, flush, EOS); the loop ramps there.
  void set_zero() noexcept;
  // Latest grip pose and velocity; lock-free.
  GripState grip() const noexcept;
  ServoStats stats() const;
  // Set when the transport failed (unplug, repeated timeouts): a sentence a
  // user can act on. The thread then leaves minimum tension and exits.
  std::optional<std::string> failure() const;
  // Ramps to minimum tension, sends it, joins. Idempotent.
  void stop();

  bool running() const noexcept { return running_.load(std::memory_order_acquire); }
  const ServoConfig &config() const noexcept { return cfg_; }
  // For tests and logs: what the transport says it is.
  std::string transport_description() const { return transport_->description(); }

  static int64_t now_ns() noexcept;  // CLOCK_MONOTONIC

 private:
  struct Target {
    double force_n[3];
    double torque_nm[3];
    int64_t stamp_ns;
    int64_t handed_ns;  // CLOCK_MONOTONIC at set_target()
    uint64_t seq;
  };
  struct GripPod {
    double position_m[3];
    double orientation[9];
    double velocity_m_s[3];
    double angular_velocity_rad_s[3];
    int64_t stamp_ns;
    bool valid;
  };
  struct StatsPod {
    uint64_t ticks, overruns, transport_errors, saturated_ticks, qp_failures, watchdog_trips;
    int64_t first_wake_ns, last_wake_ns, period_error_max_ns, latency_last_ns, latency_max_ns;
    double qp_force_residual_n, qp_torque_residual_nm, qp_force_residual_max_n, pose_residual_m;
    int saturated_strings;
    bool watchdog_active;
    double target_force_n[3], target_torque_nm[3], applied_force_n[3], applied_torque_nm[3];
    double tension_n[kStrings];
  };
  struct Histograms;

  void run() noexcept;
  void request_realtime() noexcept;
  // Reads a fresh target into the shaper, if one was handed in since the last.
  void take_fresh_target(TargetShaper &shaper, int64_t wake_ns) noexcept;
  // What a tick did, into the stats.
  void record(const TickResult &r, const TargetShaper &shaper) noexcept;
  void publish_grip() noexcept;
  void publish_target(const Target &t) noexcept;
  void fail(std::string message);

  std::unique_ptr<Transport> transport_;
  ServoConfig cfg_;
  ServoTick tick_;
  // Loop state, touched by the servo thread only (and by start() before it).
  StatsPod st_{};
  uint64_t last_seq_ = 0;
  int64_t pending_handed_ns_ = 0;  // set_target() time of a target not yet on the wire

  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> realtime_{false};
  std::atomic<int> realtime_errno_{0};

  std::atomic_flag target_writer_ = ATOMIC_FLAG_INIT;
  uint64_t target_seq_ = 0;  // guarded by target_writer_
  SeqLock<Target> target_;
  SeqLock<GripPod> grip_;
  SeqLock<StatsPod> stats_;
  std::unique_ptr<Histograms> hist_;
  std::atomic<uint64_t> accepted_{0}, rejected_{0}, clamped_{0};

  mutable std::mutex failure_mutex_;
  std::optional<std::string> failure_;
};

}  // namespace haptic::spidar
