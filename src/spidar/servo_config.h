// The servo's settings and the one place their defaults live: spidarsink's
// properties and the tests start from ServoConfig{} (src/spidar/README.md,
// "Servo loop").
#pragma once

#include "spidar/frame_preset.h"
#include "spidar/tension_distribution.h"

namespace haptic::spidar {

struct ServoConfig {
  FramePreset frame = g6x3_frame();
  double tension_min_n = 0.3;  // within the frame's limits (G6X3: 0.3-20 N)
  double tension_max_n = 20.0;
  double fmax_n = 10.0;        // N: force targets are scaled down to this norm
  double taumax_nm = 0.3;      // N·m: torque targets are scaled down to this norm
  double smoothing_ms = 33.0;  // ms: linear ramp to each new target, about a frame at 30 fps
  double watchdog_ms = 250.0;  // ms without a fresh target: ramp to zero force
  double rate_hz = 1000;       // Hz, the SPIDAR-G servo rate
  // The QP weights: accurate() reproduces every feasible wrench; spec() (the
  // Springhead weights) trades force for low tension (README, "Tension QP").
  TensionWeights weights = TensionWeights::accurate();
  int pose_iterations = 2;          // Gauss-Newton iterations a tick (README, "Kinematics")
  int max_consecutive_errors = 50;  // failed exchanges in a row before giving up
  double stop_ramp_ms = 30.0;       // ms: stop() ramps the tensions to minimum over this
  bool try_realtime = true;         // ask for SCHED_FIFO
  int realtime_priority = 70;
  double velocity_cutoff_hz = 50.0;  // Hz, low-pass of the grip velocity

  // A config with the frame's tension limits.
  static ServoConfig for_frame(const FramePreset &frame);
};

}  // namespace haptic::spidar
