// The device side of one servo tick (src/spidar/README.md, "Servo loop"):
// tension QP for the shaped target at the latest grip pose → DA into the OUT
// packet → exchange() → DA echo check → extend the encoder counts → pose by
// Gauss-Newton → velocity. The servo thread calls it once a tick; nothing
// here sleeps, locks or allocates, so it is tested tick by tick against the
// simulated controller.
#pragma once

#include "spidar/kinematics.h"
#include "spidar/protocol.h"
#include "spidar/servo_config.h"
#include "spidar/shaping.h"
#include "spidar/tension_distribution.h"
#include "spidar/transport.h"

#include <cstdint>
#include <string>

namespace haptic::spidar {

struct TickResult {
  TensionResult qp;  // the tensions sent and what they do at the estimated pose
  // kOk, or why the answer was not used: a garbage answer (see DaEchoCheck)
  // counts as kIoError.
  TransportStatus status = TransportStatus::kOk;
  bool garbage = false;           // the answer echoed neither packet sent
  bool give_up = false;           // unplugged, or max_consecutive_errors failures in a row
  int64_t exchange_start_ns = 0;  // CLOCK_MONOTONIC just before exchange()
  int64_t read_ns = 0;            // CLOCK_MONOTONIC of the encoder read (status kOk)
  double pose_residual_m = 0;     // RMS string length residual of the pose solve (status kOk)
};

class ServoTick {
 public:
  // `transport` must outlive the tick.
  ServoTick(Transport &transport, const ServoConfig &cfg);

  // Sends minimum tension (up to 5 tries, resetting the transport between
  // them), reads where the encoders stand and calibrates with the grip held
  // at the centre (README, "Kinematics"). False with a sentence in *error when
  // the device does not answer or its answer makes no sense.
  bool calibrate(std::string *error);
  // One tick for the shaped target. Failed exchanges leave the pose as it was;
  // every third failure in a row resets the transport.
  const TickResult &run(const Wrench &target) noexcept;
  // Sends `tensions` as they are, without QP or pose (the stop ramp, and
  // minimum tension when giving up). True when the exchange went through.
  bool send(const Tensions &tensions) noexcept;

  const Pose &pose() const noexcept { return pose_; }
  const GripVelocity &velocity() const noexcept { return velocity_; }
  int64_t pose_stamp_ns() const noexcept { return pose_stamp_ns_; }
  const Tensions &tensions() const noexcept { return tensions_; }
  int consecutive_errors() const noexcept { return consecutive_errors_; }
  // After run() said give_up: a sentence a user can act on. Allocates.
  std::string failure_message() const;

 private:
  // DA of `tensions` into OUT, exchange, and (check_echo) the DA echo check
  // on the answer; *start_ns gets the time just before exchange().
  TransportStatus exchange(const Tensions &tensions, bool check_echo, int64_t *start_ns) noexcept;

  Transport &transport_;
  double volts_per_newton_;
  double tension_min_n_;
  int pose_iterations_;
  int max_consecutive_errors_;
  Kinematics kin_;
  TensionDistribution qp_;
  GripVelocity velocity_;
  EncoderExtender encoders_;
  DaEchoCheck echo_;
  Pose pose_;
  StringGeometry geometry_;
  int64_t pose_stamp_ns_ = 0;
  Tensions tensions_{};
  Packet out_{};
  Packet in_{};
  InReport report_;
  TickResult result_;
  int consecutive_errors_ = 0;
  bool garbage_ = false;  // the last answer failed the echo check
};

}  // namespace haptic::spidar
