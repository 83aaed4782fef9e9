#include "pose/one_euro_filter.h"

#include <cmath>

namespace haptic::pose {

double one_euro_alpha(double cutoff_hz, double te_s) {
  if (!(cutoff_hz > 0.0) || !std::isfinite(cutoff_hz)) return 1.0;  // no filtering
  const double tau_s = 1.0 / (2.0 * M_PI * cutoff_hz);
  return 1.0 / (1.0 + tau_s / te_s);
}

cv::Vec3d OneEuroFilter3::filter(const cv::Vec3d &x, double te_s) {
  if (!have_previous_) {
    x_hat_ = x;
    dx_hat_ = cv::Vec3d(0, 0, 0);
    have_previous_ = true;
    return x_hat_;
  }
  if (!(te_s > 0.0) || !std::isfinite(te_s)) return x_hat_;
  const cv::Vec3d dx = (x - x_hat_) * (1.0 / te_s);
  const double ad = one_euro_alpha(options_.d_cutoff_hz, te_s);
  dx_hat_ = ad * dx + (1.0 - ad) * dx_hat_;
  const double fc = options_.min_cutoff_hz + std::max(0.0, options_.beta) * cv::norm(dx_hat_);
  const double a = one_euro_alpha(fc, te_s);
  x_hat_ = a * x + (1.0 - a) * x_hat_;
  return x_hat_;
}

}  // namespace haptic::pose
