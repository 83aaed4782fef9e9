// What the servo does to a wrench in time before the tension QP sees it
// (src/spidar/README.md, "Servo loop"): the target shaper ramps to each new
// target and, when targets stop coming, to zero; the stop ramp brings every
// string to minimum tension when the servo stops. Both take time as numbers
// (CLOCK_MONOTONIC ns) and neither sleeps, so they are tested without a clock.
#pragma once

#include "spidar/tension_distribution.h"

#include <opencv2/core.hpp>

#include <cstdint>

namespace haptic::spidar {

// Force (N) and torque (N·m) on the grip, device frame.
struct Wrench {
  cv::Vec3d force_n{0, 0, 0};
  cv::Vec3d torque_nm{0, 0, 0};
};

// Target shaping. Video hands targets in at 25-60 Hz; a step every frame
// would be felt as a buzz, so each new target is reached by a linear ramp
// over smoothing_ms from wherever the shaped wrench stands. When no fresh
// target arrives for watchdog_ms (the stream stalled, the element is gone)
// the shaper ramps to zero over max(smoothing_ms, 50 ms) and stays there
// until the next target.
class TargetShaper {
 public:
  static constexpr int64_t kWatchdogRampMinNs = 50'000'000;

  TargetShaper(double smoothing_ms, double watchdog_ms) noexcept;

  // Zero wrench, no ramp, a fresh target just seen at now_ns.
  void reset(int64_t now_ns) noexcept;
  // A fresh target at now_ns: ramp from the current shaped wrench to it.
  void take(const Wrench &goal, int64_t now_ns) noexcept;
  // The shaped wrench at now_ns (not before the last take()); trips the
  // watchdog when the last fresh target is older than watchdog_ms. Calls
  // may come at any cadence: a ramp always starts where the last one stands.
  const Wrench &at(int64_t now_ns) noexcept;

  const Wrench &shaped() const noexcept { return shaped_; }
  bool watchdog_active() const noexcept { return watchdog_; }
  // Times the watchdog took a non-zero target away.
  uint64_t watchdog_trips() const noexcept { return trips_; }

 private:
  Wrench ramp_value(int64_t now_ns) const noexcept;  // the current ramp at now_ns
  void ramp_to(const Wrench &goal, int64_t now_ns, int64_t ramp_ns) noexcept;

  int64_t smoothing_ns_;
  int64_t watchdog_ns_;
  Wrench start_, goal_, shaped_;
  int64_t ramp_start_ns_ = 0;
  int64_t ramp_ns_ = 0;
  int64_t last_fresh_ns_ = 0;
  bool watchdog_ = false;
  uint64_t trips_ = 0;
};

// The stop ramp: on stop() every string goes linearly from the tension it
// had to minimum tension over stop_ramp_ms, so stopping never lets go of the
// hand with a jolt, and minimum tension is what is left on the wire.
class StopRamp {
 public:
  StopRamp(double stop_ramp_ms, double tension_min_n) noexcept;

  // Starts the ramp at now_ns from `from`.
  void begin(const Tensions &from, int64_t now_ns) noexcept;
  bool active() const noexcept { return active_; }
  // Tensions at now_ns (not before begin()); *done is set once they are at
  // minimum.
  Tensions at(int64_t now_ns, bool *done) const noexcept;

 private:
  int64_t ramp_ns_;
  double tension_min_n_;
  Tensions from_{};
  int64_t start_ns_ = 0;
  bool active_ = false;
};

}  // namespace haptic::spidar
