#include "pose/pose_velocity.h"

#include <cmath>

#include "geometry/rotation.h"
#include "geometry/vec.h"
#include "pose/euler.h"

namespace haptic::pose {

const char *velocity_status_name(VelocityStatus s) {
  switch (s) {
    case VelocityStatus::Ok:
      return "ok";
    case VelocityStatus::NoPrevious:
      return "no previous pose";
    case VelocityStatus::ZeroInterval:
      return "zero time interval";
    case VelocityStatus::TimeWentBack:
      return "time went back";
    case VelocityStatus::GapTooLong:
      return "gap since the previous pose too long";
  }
  return "?";
}

void PoseVelocityEstimator::reset() {
  have_previous_ = false;
  rotation_ = cv::Matx33d::eye();
  translation_m_ = cv::Vec3d(0, 0, 0);
  euler_rad_ = cv::Vec3d(0, 0, 0);
  time_ns_ = 0;
  velocity_ = PoseVelocity();
}

void PoseVelocityEstimator::store(const cv::Matx33d &r, const cv::Vec3d &t, int64_t time_ns,
                                  const cv::Vec3d &euler_rad) {
  rotation_ = r;
  translation_m_ = t;
  time_ns_ = time_ns;
  euler_rad_ = euler_rad;
  have_previous_ = true;
}

const PoseVelocity &PoseVelocityEstimator::update(const cv::Matx33d &r, const cv::Vec3d &t,
                                                  int64_t time_ns) {
  PoseVelocity &v = velocity_;
  v = PoseVelocity();
  if (!have_previous_) {
    v.status = VelocityStatus::NoPrevious;
    store(r, t, time_ns, euler_from_rotation(r).theta_rad);
    return v;
  }
  const int64_t dt_ns = time_ns - time_ns_;
  v.dt_ns = dt_ns;
  if (dt_ns == 0) {
    v.status = VelocityStatus::ZeroInterval;  // keep the older pose: the next Δt is then real
    return v;
  }
  if (dt_ns < 0 || dt_ns > options_.max_gap_ns) {
    v.status = dt_ns < 0 ? VelocityStatus::TimeWentBack : VelocityStatus::GapTooLong;
    store(r, t, time_ns, euler_from_rotation(r).theta_rad);
    return v;
  }
  const double dt_s = double(dt_ns) * 1e-9;

  v.linear_m_s = (t - translation_m_) * (1.0 / dt_s);  // eq. (32)/(33)

  const cv::Vec3d relative = rotation_log(r * rotation_.t());
  v.rotation_angle_rad = cv::norm(relative);
  // The continuous Euler angles are tracked in both modes, so the mode can be
  // switched while playing.
  const cv::Vec3d euler = euler_from_rotation(r, &euler_rad_).theta_rad;
  if (options_.angular == AngularVelocityMode::RelativeRotation) {
    v.angular_rad_s = relative * (1.0 / dt_s);
  } else {
    // eq. (34)/(35); minus: eq. (16)-(18) turn by −θ (see the header).
    // euler_from_rotation already put each angle within π of its previous value.
    v.angular_rad_s = -(euler - euler_rad_) * (1.0 / dt_s);
  }
  store(r, t, time_ns, euler);
  if (!finite(v.linear_m_s) ||
      !finite(v.angular_rad_s)) {  // only with non-finite input, against the precondition
    reset();
    v = PoseVelocity();
    v.status = VelocityStatus::NoPrevious;
    return v;
  }
  v.status = VelocityStatus::Ok;
  return v;
}

}  // namespace haptic::pose
