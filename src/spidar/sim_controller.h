// A simulated SPIDAR-G SH4 controller on the real wire protocol: it parses the
// OUT bytes (opcode 0x01/0x0E, eight int16 LE DA values), turns DA into volts
// into string tension, moves a rigid grip (mass, inertia) pulled by the eight
// strings and held by a simulated hand, and answers with the real IN layout,
// including 16-bit wrapping encoder counts. Lets the servo, the sink and the
// USB transport be tested without hardware.
#pragma once

#include "spidar/kinematics.h"
#include "spidar/tension_distribution.h"
#include "spidar/transport.h"

#include <opencv2/core.hpp>

#include <mutex>
#include <string>
#include <vector>

namespace haptic::spidar {

// One point of a scripted hand path (CSV rows `t_s,x_m,y_m,z_m`).
struct HandPathPoint {
  double t_s = 0;
  cv::Vec3d position_m{0, 0, 0};
};

// Reads a hand path CSV: one `t_s,x_m,y_m,z_m` row per line, times
// increasing; a header line and `#` comments are skipped. False with a
// sentence in *error when the file cannot be read or a row is malformed.
bool load_hand_path_csv(const std::string &path, std::vector<HandPathPoint> *points,
                        std::string *error);

struct SimConfig {
  FramePreset frame = g6x3_frame();
  double grip_mass_kg = 0.05;         // grip plus the part of the hand that moves with it
  double grip_inertia_kg_m2 = 2e-5;   // about any axis (a 5 cm ball of 50 g: 1.25e-5)
  double hand_stiffness_n_m = 300.0;  // spring from grip to the hand's position
  double hand_damping_n_s_m = 5.0;    // damper on grip velocity relative to the hand
  double hand_rot_stiffness_nm_rad = 0.3;
  double hand_rot_damping_nm_s_rad = 0.003;
  Pose hand_rest;                        // where the hand holds the grip when no path is given
  std::vector<HandPathPoint> hand_path;  // scripted hand position over sim time (overrides rest)
  double tick_s = 1e-3;                  // sim time advanced by one exchange
  int substeps = 10;                     // integration steps per exchange
  // Raw encoder counts at power-on (the grip starts at the hand's pose);
  // near the 16-bit wrap by default so every test crosses it.
  EncoderCounts16 encoder_at_start = {0xFFF0, 0x0008, 0x7FF0, 0x8008,
                                      0xFFFF, 0x0000, 0x1234, 0xFF00};
};

// What the simulation did during the latest exchange, for tests.
struct SimSnapshot {
  double time_s = 0;
  uint64_t exchanges = 0;
  uint64_t bad_packets = 0;  // OUT packets with other opcodes (ignored)
  Pose grip;                 // true grip pose
  cv::Vec3d velocity_m_s{0, 0, 0};
  cv::Vec3d angular_velocity_rad_s{0, 0, 0};
  cv::Vec3d string_force_n{0, 0, 0};    // force the strings applied on the grip, mean over the tick
  cv::Vec3d string_torque_nm{0, 0, 0};  // torque about the grip centre, mean over the tick
  Tensions tension_n{};                 // string tensions from the last OUT packet
  DaValues da{};                        // its DA values
  cv::Vec3d hand_position_m{0, 0, 0};   // where the hand is
};

class SimController final : public Transport {
 public:
  explicit SimController(SimConfig cfg = {});

  TransportStatus exchange(const Packet &out, Packet *in) noexcept override;
  void reset() noexcept override {}
  std::string error_message() const override;
  std::string description() const override;

  // Thread-safe view of the simulation (the servo thread runs exchange()).
  SimSnapshot snapshot() const;

  // Test hooks, thread-safe. Unplugged: every exchange answers kNoDevice.
  void set_unplugged(bool unplugged);
  // The next `n` exchanges fail with `status` without reaching the grip.
  void fail_next_exchanges(int n, TransportStatus status = TransportStatus::kTimeout);
  void set_hand_rest(const Pose &pose);
  void set_hand_stiffness(double k_n_m, double c_n_s_m);
  // Applies DA values for `dt_s` of sim time without a packet (integrator tests).
  void advance(const DaValues &da, double dt_s);

 private:
  void step_locked(double h);
  void hand_target_locked(double t_s, cv::Vec3d *p, cv::Vec3d *v) const;
  void apply_da_locked(const DaValues &da);
  void run_locked(double dt_s);

  SimConfig cfg_;
  Kinematics kin_;
  EncoderCounts counts_at_centre_{};
  mutable std::mutex mutex_;
  SimSnapshot state_;
  cv::Vec3d force_sum_n_{0, 0, 0};
  cv::Vec3d torque_sum_nm_{0, 0, 0};
  bool unplugged_ = false;
  int fail_count_ = 0;
  TransportStatus fail_status_ = TransportStatus::kTimeout;
  TransportStatus last_status_ = TransportStatus::kOk;
};

}  // namespace haptic::spidar
