// Euler angles of the thesis (3.3.1, eq. (16)-(31)). The rotation vector and
// nearest rotation come from src/geometry/rotation.h.
//
// The thesis writes its elementary rotations as frame (passive) rotations,
// eq. (16)-(18):
//   Rx(θ) = [1 0 0; 0 c s; 0 −s c],  Ry(θ) = [c 0 −s; 0 1 0; s 0 c],
//   Rz(θ) = [c s 0; −s c 0; 0 0 1],
// so Rx(θ) turns a vector by −θ about x in the right-handed sense. The pose
// is R = Rz(θz)·Ry(θy)·Rx(θx), eq. (19), whose entries eq. (22) gives. (The
// middle row printed there has two signs swapped: it is
// (−cf, ae − bdf, be + adf). The entries the angles are read from, r00, r10,
// r20, r21 and r22, are right.) We keep the thesis's convention so that the
// angles in GstHapticPoseMeta are the thesis's angles.
#pragma once

#include <opencv2/core.hpp>

#include "geometry/rotation.h"

namespace haptic::pose {

struct EulerAngles {
  cv::Vec3d theta_rad;       // θx, θy, θz of eq. (25), (28), (31)
  bool gimbal_lock = false;  // cos θy ≈ 0: only θx ± θz is defined (see below)
};

// R = Rz(θz)·Ry(θy)·Rx(θx) with the thesis's eq. (16)-(18), eq. (19)/(22).
cv::Matx33d rotation_from_euler(const cv::Vec3d &theta_rad);

// The thesis's angles, eq. (25)/(28)/(31), with atan2 so that every quadrant
// comes out right and r22 = 0 or r00 = 0 is not a division by zero:
//   θx = atan2(−r21, r22), θy = atan2(r20, √(r00² + r10²)), θz = atan2(−r10, r00),
// which is eq. (28) with cos θy = √(r00² + r10²) ≥ 0. Precondition: r is a
// rotation (orthonormal, det +1); the result is always finite.
//
// Without `previous_rad` the result has θy in [−π/2, π/2] and θx, θz in
// (−π, π]. With it, of the two angle triples that give the same R,
// (θx, θy, θz) and (θx + π, π − θy, θz + π), the one nearer the previous
// angles is returned, each angle shifted by multiples of 2π to lie within π
// of its previous value: angles then change continuously through θy = ±90°
// and θz = ±180°, as eq. (34)/(35) need.
//
// At gimbal lock (cos θy < kGimbalLockCos) R fixes only θx + θz (θy = +90°)
// or θz − θx (θy = −90°): θz is kept at its previous value (0 without one)
// and θx takes the rest.
EulerAngles euler_from_rotation(const cv::Matx33d &r, const cv::Vec3d *previous_rad = nullptr);

constexpr double kGimbalLockCos = 1e-9;

// a − b wrapped into (−π, π].
double wrap_angle_difference_rad(double a, double b);

// The log map of SO(3) and the nearest rotation, written once in
// src/geometry/rotation.h for the pose stage and the SPIDAR-G alike.
using haptic::nearest_rotation;
using haptic::rotation_log;

}  // namespace haptic::pose
