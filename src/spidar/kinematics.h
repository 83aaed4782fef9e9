// SPIDAR-G string kinematics: string geometry at a grip pose, calibration at
// the frame centre, pose from the eight string lengths by damped Gauss-Newton,
// and grip velocity (src/spidar/README.md, "Kinematics").
#pragma once

#include "geometry/rotation.h"
#include "spidar/frame_preset.h"
#include "spidar/protocol.h"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>

namespace haptic::spidar {

// Grip pose in the device frame: position of the grip centre (m) and the
// rotation taking grip-frame vectors to the device frame.
struct Pose {
  cv::Vec3d position_m{0, 0, 0};
  cv::Matx33d orientation = cv::Matx33d::eye();
};

using StringLengths = std::array<double, kStrings>;  // m

// The 8x6 structure matrix A = [u_i | m_i]: row i holds the unit direction
// u_i of string i (from its grip attachment toward its motor, the way its
// tension pulls) and its moment arm m_i = (R·a_i) x u_i (m). The wrench the
// strings apply on the grip is Aᵀ·t (N, N·m) for tensions t (N).
using StructureMatrix = cv::Matx<double, kStrings, 6>;

struct StringGeometry {
  StructureMatrix a;
  StringLengths length_m{};
};

// Outcome of one pose solve.
struct PoseSolveResult {
  double rms_residual_m = 0;  // RMS of (model − measured) string length after the solve
  bool ok = false;            // false when the normal equations failed (pose left as it was)
};

class Kinematics {
 public:
  // Damping σ = 0.001 and rotation step clamp π/2 of the Gauss-Newton
  // (README, "Kinematics").
  static constexpr double kDamping = 0.001;
  static constexpr double kMaxRotationStepRad = M_PI / 2;

  explicit Kinematics(FramePreset frame);

  const FramePreset &frame() const noexcept { return frame_; }

  // String lengths |motor_i − (p + R·a_i)| and the structure matrix at `pose`.
  void geometry(const Pose &pose, StringGeometry *g) const noexcept;
  StringLengths string_lengths(const Pose &pose) const noexcept;

  // Calibration (README, "Kinematics"): the grip is at the centre with
  // identity orientation, so string i is |motor_i − a_i| long when the
  // encoders read `counts`.
  void calibrate(const EncoderCounts &counts) noexcept;
  bool calibrated() const noexcept { return calibrated_; }
  // String lengths for extended encoder counts (needs calibrate()).
  void lengths_from_counts(const EncoderCounts &counts, StringLengths *lengths) const noexcept;
  // Encoder counts (before 16-bit wrapping) the strings would show at
  // `lengths`, given `counts_at_centre`: the inverse of the above, for the
  // simulated controller.
  EncoderCounts counts_from_lengths(const StringLengths &lengths,
                                    const EncoderCounts &counts_at_centre) const noexcept;

  // Pose by damped Gauss-Newton (README, "Kinematics"). Starting from *pose,
  // runs `iterations` steps of (AᵀA + σI)·Δx = Aᵀ·r with r = model − measured
  // lengths, then p += Δx[0:3], R = exp(Δx[3:6])·R (dL/dp = −u_i,
  // dL/dθ = −m_i, so A·Δx = r brings the model onto the measurement), with
  // the rotation step clamped to π/2.
  // The orientation is kept orthonormal. No allocation.
  // When `at_solution` is given it receives the geometry at the final pose.
  PoseSolveResult solve_pose(const StringLengths &measured, Pose *pose, int iterations = 2,
                             StringGeometry *at_solution = nullptr) const noexcept;

 private:
  FramePreset frame_;
  StringLengths length_at_centre_m_{};
  EncoderCounts counts_at_calibration_{};
  bool calibrated_ = false;
};

// Grip velocity by differencing successive poses over their time stamps and a
// first-order low-pass (cutoff in Hz) against encoder quantisation noise.
class GripVelocity {
 public:
  explicit GripVelocity(double cutoff_hz = 50.0) : cutoff_hz_(cutoff_hz) {}
  void reset() noexcept { primed_ = false; }
  void update(const Pose &pose, int64_t stamp_ns) noexcept;
  const cv::Vec3d &linear_m_s() const noexcept { return linear_; }
  const cv::Vec3d &angular_rad_s() const noexcept { return angular_; }

 private:
  double cutoff_hz_;
  bool primed_ = false;
  Pose last_;
  int64_t last_ns_ = 0;
  cv::Vec3d linear_{0, 0, 0};
  cv::Vec3d angular_{0, 0, 0};
};

}  // namespace haptic::spidar
