#include "spidar/kinematics.h"

#include "geometry/small_linalg.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace haptic::spidar {

Kinematics::Kinematics(FramePreset frame) : frame_(std::move(frame)) {
  length_at_centre_m_ = string_lengths(Pose{});
}

void Kinematics::geometry(const Pose &pose, StringGeometry *g) const noexcept {
  for (int i = 0; i < kStrings; ++i) {
    const cv::Vec3d ra = pose.orientation * frame_.attach_m[i];
    const cv::Vec3d d = frame_.motor_m[i] - (pose.position_m + ra);
    const double len = cv::norm(d);
    const cv::Vec3d u = len > 0 ? cv::Vec3d(d / len) : cv::Vec3d(0, 0, 0);
    const cv::Vec3d m = ra.cross(u);
    g->length_m[i] = len;
    for (int k = 0; k < 3; ++k) {
      g->a(i, k) = u[k];
      g->a(i, 3 + k) = m[k];
    }
  }
}

StringLengths Kinematics::string_lengths(const Pose &pose) const noexcept {
  StringGeometry g;
  geometry(pose, &g);
  return g.length_m;
}

void Kinematics::calibrate(const EncoderCounts &counts) noexcept {
  counts_at_calibration_ = counts;
  calibrated_ = true;
}

void Kinematics::lengths_from_counts(const EncoderCounts &counts,
                                     StringLengths *lengths) const noexcept {
  for (int i = 0; i < kStrings; ++i) {
    const double pulses = static_cast<double>(counts[i]) - counts_at_calibration_[i];
    (*lengths)[i] = length_at_centre_m_[i] + pulses * frame_.metres_per_pulse[i];
  }
}

EncoderCounts Kinematics::counts_from_lengths(
    const StringLengths &lengths, const EncoderCounts &counts_at_centre) const noexcept {
  EncoderCounts c{};
  for (int i = 0; i < kStrings; ++i) {
    const double pulses = (lengths[i] - length_at_centre_m_[i]) / frame_.metres_per_pulse[i];
    c[i] = counts_at_centre[i] + static_cast<int32_t>(std::lround(pulses));
  }
  return c;
}

PoseSolveResult Kinematics::solve_pose(const StringLengths &measured, Pose *pose, int iterations,
                                       StringGeometry *at_solution) const noexcept {
  PoseSolveResult result;
  result.ok = true;
  StringGeometry g;
  for (int it = 0; it < iterations; ++it) {
    geometry(*pose, &g);
    cv::Vec<double, kStrings> r;
    for (int i = 0; i < kStrings; ++i) r[i] = g.length_m[i] - measured[i];
    // (AᵀA + σI)·Δx = Aᵀ·residual, σ = 0.001 (README, "Kinematics").
    cv::Matx<double, 6, 6> n = g.a.t() * g.a;
    for (int k = 0; k < 6; ++k) n(k, k) += kDamping;
    const cv::Vec<double, 6> rhs = g.a.t() * r;
    cv::Vec<double, 6> dx;
    if (!cholesky_solve<6>(n, rhs, &dx)) {
      result.ok = false;
      break;
    }
    pose->position_m += cv::Vec3d(dx[0], dx[1], dx[2]);
    cv::Vec3d dtheta(dx[3], dx[4], dx[5]);
    const double angle = cv::norm(dtheta);
    // Rotation step clamped to π/2 (README, "Kinematics").
    if (angle > kMaxRotationStepRad) dtheta *= kMaxRotationStepRad / angle;
    // Kept a rotation against rounding; a non-finite step fails the solve.
    if (!nearest_rotation(rotation_exp(dtheta) * pose->orientation, &pose->orientation)) {
      result.ok = false;
      break;
    }
  }
  geometry(*pose, &g);
  double sum = 0;
  for (int i = 0; i < kStrings; ++i) {
    const double e = g.length_m[i] - measured[i];
    sum += e * e;
  }
  result.rms_residual_m = std::sqrt(sum / kStrings);
  if (!std::isfinite(result.rms_residual_m)) result.ok = false;
  if (at_solution) *at_solution = g;
  return result;
}

void GripVelocity::update(const Pose &pose, int64_t stamp_ns) noexcept {
  if (!primed_ || stamp_ns <= last_ns_) {
    if (!primed_) {
      linear_ = cv::Vec3d(0, 0, 0);
      angular_ = cv::Vec3d(0, 0, 0);
    }
    last_ = pose;
    last_ns_ = stamp_ns;
    primed_ = true;
    return;
  }
  const double dt = static_cast<double>(stamp_ns - last_ns_) * 1e-9;
  const cv::Vec3d v = (pose.position_m - last_.position_m) / dt;
  // World-frame angular velocity: R_now·R_lastᵀ = Rot(ω·dt).
  const cv::Vec3d w = rotation_log(pose.orientation * last_.orientation.t()) / dt;
  // First-order low-pass, exact discretisation of the RC filter.
  const double alpha = 1 - std::exp(-2 * M_PI * cutoff_hz_ * dt);
  linear_ += alpha * (v - linear_);
  angular_ += alpha * (w - angular_);
  last_ = pose;
  last_ns_ = stamp_ns;
}

}  // namespace haptic::spidar
