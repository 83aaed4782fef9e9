// Rotations of 3-space, written once for the pose stage and the SPIDAR-G
// kinematics: the exponential and log maps of SO(3) between a rotation
// matrix and its rotation vector (axis · angle, rad), and the nearest
// rotation to a matrix that drifted from orthonormal.
#pragma once

#include <opencv2/core.hpp>

namespace haptic {

// Rotation matrix of the rotation vector w (axis · angle in rad): Rodrigues,
// R = I + (sin θ/θ)·[w]x + ((1 − cos θ)/θ²)·[w]x², with the series of both
// factors below 1e-4 rad so that small steps (the pose solver's, the
// simulator's) stay orthonormal to rounding. A non-finite w gives a
// non-finite matrix.
cv::Matx33d rotation_exp(const cv::Vec3d &w) noexcept;

// Rotation vector (axis · angle, angle in [0, π]) of a rotation matrix: the
// log map of SO(3). The angle is atan2(sin, cos), accurate at 0 and at π
// alike; from π/2 on the axis is read from the symmetric part, which keeps
// it where the skew part vanishes (near π). Precondition: r is a rotation,
// for which the result is finite; a non-finite r gives NaN, never a silent
// zero.
cv::Vec3d rotation_log(const cv::Matx33d &r) noexcept;

// Nearest rotation (Frobenius norm, det +1) to m: the polar factor, by
// Newton's iteration when det m > 0 (no allocation), else through the SVD.
// Returns false, and leaves *out alone, when m is not finite or has rank
// below 2.
bool nearest_rotation(const cv::Matx33d &m, cv::Matx33d *out) noexcept;

}  // namespace haptic
