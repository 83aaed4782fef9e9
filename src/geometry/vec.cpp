#include "geometry/vec.h"

namespace haptic {

cv::Vec3d clamp_magnitude(const cv::Vec3d &v, double limit, bool *clamped) noexcept {
  cv::Vec3d out = v;
  if (!finite(v) || !(limit > 0.0)) {
    out = cv::Vec3d(0, 0, 0);
  } else {
    const double n = cv::norm(v);
    if (n > limit) out = v * (limit / n);
  }
  if (clamped) *clamped = out != v;  // NaN != 0: a non-finite v counts as clamped
  return out;
}

}  // namespace haptic
