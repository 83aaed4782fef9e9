#include "region/pointer_region.h"

#include <algorithm>
#include <cmath>

namespace haptic {

cv::Point2d pointer_to_image(const cv::Vec3d &position_m, const cv::Vec3d &workspace_m,
                             cv::Size image_px) {
  const double W = image_px.width, H = image_px.height;
  const double X = workspace_m[0] > 0 ? workspace_m[0] : 1.0;
  const double Y = workspace_m[1] > 0 ? workspace_m[1] : 1.0;
  const double w = W / 2 + (W / X) * position_m[0];     // eq. (8a)
  const double h = H / 2 + (H / Y) * (-position_m[1]);  // eq. (8b)
  return {w, h};
}

double pointer_side_fraction(double z_m, double depth_m, double base_fraction,
                             double min_fraction) {
  if (!(depth_m > 0) || !std::isfinite(z_m)) return std::clamp(base_fraction, min_fraction, 1.0);
  return std::clamp(base_fraction * (1.0 + 2.0 * z_m / depth_m), min_fraction, 1.0);
}

}  // namespace haptic
