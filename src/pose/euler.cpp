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

cv::Vec3d rotation_log(const cv::Matx33d &r) {
  const double cos_angle = std::clamp(0.5 * (cv::trace(r) - 1.0), -1.0, 1.0);
  // v = sin(angle)·axis, from the antisymmetric part.
  const cv::Vec3d v(0.5 * (r(2, 1) - r(1, 2)), 0.5 * (r(0, 2) - r(2, 0)),
                    0.5 * (r(1, 0) - r(0, 1)));
  const double sin_angle = cv::norm(v);
  const double angle = std::atan2(sin_angle, cos_angle);
  if (cos_angle > 0.0) {
    // angle < π/2: v/sin is a good axis; angle/sin → 1 as the angle → 0.
    if (sin_angle < 1e-12) return v;
    return v * (angle / sin_angle);
  }
  // Near π, sin → 0 and v loses the axis: read it from the symmetric part,
  // (R + Rᵀ)/2 − cos·I = (1 − cos)·a·aᵀ, using its largest diagonal entry.
  const double one_minus_cos = 1.0 - cos_angle;  // ≥ 1 here
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (r(i, i) > r(k, k)) k = i;
  cv::Vec3d axis;
  axis[k] = std::sqrt(std::max(0.0, (r(k, k) - cos_angle) / one_minus_cos));
  for (int i = 0; i < 3; ++i)
    if (i != k) axis[i] = 0.5 * (r(i, k) + r(k, i)) / (one_minus_cos * axis[k]);
  if (axis.dot(v) < 0.0) axis = -axis;
  const double n = cv::norm(axis);
  return axis * (angle / n);
}

bool nearest_rotation(const cv::Matx33d &m, cv::Matx33d *out) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(m.val[i])) return false;
  const double scale = cv::norm(m);  // Frobenius
  if (!(scale > 0.0)) return false;
  const double det = cv::determinant(m);
  if (det > 1e-9 * scale * scale * scale) {
    // Polar factor by Newton's iteration X ← (X + X⁻ᵀ)/2: for det > 0 it
    // converges (quadratically) to the rotation nearest to m, without the
    // heap allocations of cv::SVD; 3×3 Matx inverses are closed form.
    cv::Matx33d x = m * (std::sqrt(3.0) / scale);
    for (int it = 0; it < 30; ++it) {
      const cv::Matx33d next = 0.5 * (x + x.inv().t());
      const double change = cv::norm(next - x);
      x = next;
      if (change < 1e-15) break;
    }
    if (cv::norm(x * x.t() - cv::Matx33d::eye()) < 1e-12) {
      *out = x;
      return true;
    }
  }
  // det ≤ 0 (a reflection or worse) or no convergence: through the SVD.
  cv::Matx33d u, vt;
  cv::Vec3d w;
  cv::SVD::compute(m, w, u, vt);
  if (!(w[0] > 0.0) || w[1] < 1e-12 * w[0]) return false;
  const cv::Matx33d s(1, 0, 0, 0, 1, 0, 0, 0, cv::determinant(u * vt) < 0 ? -1.0 : 1.0);
  *out = u * s * vt;
  return true;
}

}  // namespace haptic::pose
