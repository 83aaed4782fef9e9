#include "geometry/rotation.h"

#include "geometry/vec.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace haptic {

cv::Matx33d rotation_exp(const cv::Vec3d &w) noexcept {
  const double angle2 = w.dot(w);
  const double angle = std::sqrt(angle2);
  // sin θ/θ and (1 − cos θ)/θ²; their series past the θ⁴ term is below 1e-17
  // for θ < 1e-4, where the closed forms lose digits to cancellation.
  double a, b;
  if (angle < 1e-4) {
    a = 1.0 - angle2 / 6.0;
    b = 0.5 - angle2 / 24.0;
  } else {
    a = std::sin(angle) / angle;
    b = (1.0 - std::cos(angle)) / angle2;
  }
  const cv::Matx33d wx(0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0);
  return cv::Matx33d::eye() + a * wx + b * (wx * wx);
}

cv::Vec3d rotation_log(const cv::Matx33d &r) noexcept {
  if (!finite(r)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan, nan};
  }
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
  // From π/2 on, sin → 0 toward π and v loses the axis: read it from the
  // symmetric part, (R + Rᵀ)/2 − cos·I = (1 − cos)·a·aᵀ, through its largest
  // diagonal entry; the sign of v (where it has one) picks the direction.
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

bool nearest_rotation(const cv::Matx33d &m, cv::Matx33d *out) noexcept {
  if (!finite(m)) return false;
  const double scale = cv::norm(m);  // Frobenius
  if (!(scale > 0.0)) return false;
  const double det = cv::determinant(m);
  if (det > 1e-9 * scale * scale * scale) {
    // Polar factor by Newton's iteration X ← (X + X⁻ᵀ)/2: for det > 0 it
    // converges (quadratically) to the rotation nearest to m, without the
    // heap allocations of cv::SVD; 3×3 Matx inverses are closed form. An
    // almost-orthonormal m (a product of rotations) takes two steps.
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
  // det ≤ 0 (a reflection or worse) or no convergence: through the SVD, which
  // may allocate (and so throw).
  try {
    cv::Matx33d u, vt;
    cv::Vec3d w;
    cv::SVD::compute(m, w, u, vt);
    if (!(w[0] > 0.0) || w[1] < 1e-12 * w[0]) return false;
    const cv::Matx33d s(1, 0, 0, 0, 1, 0, 0, 0, cv::determinant(u * vt) < 0 ? -1.0 : 1.0);
    *out = u * s * vt;
    return true;
  } catch (...) {
    return false;
  }
}

}  // namespace haptic
