#include "pose/euler.h"

#include <algorithm>
#include <cmath>

namespace haptic::pose {

namespace {

constexpr double kPi = 3.14159265358979323846;

// x shifted by a multiple of 2π into (near − π, near + π].
double near_angle_rad(double x, double near) {
  return near + wrap_angle_difference_rad(x, near);
}

}  // namespace

double wrap_angle_difference_rad(double a, double b) {
  double d = std::remainder(a - b, 2.0 * kPi);  // [−π, π]
  if (d <= -kPi) d += 2.0 * kPi;
  return d;
}

cv::Matx33d rotation_from_euler(const cv::Vec3d &theta_rad) {
  const double a = std::cos(theta_rad[0]), b = std::sin(theta_rad[0]);
  const double c = std::cos(theta_rad[1]), d = std::sin(theta_rad[1]);
  const double e = std::cos(theta_rad[2]), f = std::sin(theta_rad[2]);
  const cv::Matx33d rx(1, 0, 0, 0, a, b, 0, -b, a);  // eq. (16)
  const cv::Matx33d ry(c, 0, -d, 0, 1, 0, d, 0, c);  // eq. (17)
  const cv::Matx33d rz(e, f, 0, -f, e, 0, 0, 0, 1);  // eq. (18)
  return rz * ry * rx;                               // eq. (19)
}

EulerAngles euler_from_rotation(const cv::Matx33d &r, const cv::Vec3d *previous_rad) {
  EulerAngles out;
  // cos θy ≥ 0 on the principal branch; from the first column, eq. (22): (ce, −cf, d).
  const double cos_y = std::hypot(r(0, 0), r(1, 0));
  const double sin_y = std::clamp(r(2, 0), -1.0, 1.0);
  if (cos_y < kGimbalLockCos || !std::isfinite(cos_y)) {
    // Gimbal lock, eq. (22) with c = 0, d = ±1: r01 = sin(θx + θz), r11 = cos(θx + θz)
    // for d = +1; r01 = sin(θz − θx), r11 = cos(θz − θx) for d = −1.
    out.gimbal_lock = true;
    const double combined = std::atan2(r(0, 1), r(1, 1));
    double theta_y = sin_y >= 0.0 ? kPi / 2 : -kPi / 2;
    double theta_z = previous_rad ? (*previous_rad)[2] : 0.0;
    double theta_x = sin_y >= 0.0 ? combined - theta_z : theta_z - combined;
    if (previous_rad) {
      theta_y = near_angle_rad(theta_y, (*previous_rad)[1]);
      theta_x = near_angle_rad(theta_x, (*previous_rad)[0]);
    } else {
      theta_x = wrap_angle_difference_rad(theta_x, 0.0);
    }
    out.theta_rad = cv::Vec3d(theta_x, theta_y, theta_z);
    return out;
  }
  // eq. (20)-(22) write R out with a..f = cos/sin of θx, θy, θz; then
  // r21 = −bc, r22 = ac give b/a = −r21/r22, eq. (23)/(24) → (25);
  // r20 = d gives d/c = (r20/r22)·cos θx, eq. (26)/(27) → (28);
  // r10 = −cf, r00 = ce give f/e = −r10/r00, eq. (29)/(30) → (31).
  const double theta_x = std::atan2(-r(2, 1), r(2, 2));  // eq. (25)
  const double theta_y = std::atan2(sin_y, cos_y);       // eq. (28)
  const double theta_z = std::atan2(-r(1, 0), r(0, 0));  // eq. (31)
  if (!previous_rad) {
    out.theta_rad = cv::Vec3d(theta_x, theta_y, theta_z);
    return out;
  }
  // The other triple with the same R: (θx + π, π − θy, θz + π). Take whichever is
  // nearer the previous angles, so that θy may pass ±90° without a jump.
  const cv::Vec3d &p = *previous_rad;
  const cv::Vec3d a(near_angle_rad(theta_x, p[0]), near_angle_rad(theta_y, p[1]),
                    near_angle_rad(theta_z, p[2]));
  const cv::Vec3d b(near_angle_rad(theta_x + kPi, p[0]), near_angle_rad(kPi - theta_y, p[1]),
                    near_angle_rad(theta_z + kPi, p[2]));
  out.theta_rad = cv::norm(a - p) <= cv::norm(b - p) ? a : b;
  return out;
}

}  // namespace haptic::pose
