#include "gain/gain_law.h"

#include <algorithm>
#include <cmath>

namespace haptic {

namespace {

// One law on a vector: magnitude mode keeps the direction; per-axis mode
// applies the scalar law to each component.
cv::Vec3d apply_law(const cv::Vec3d &v, GainLaw law, bool per_axis, double max_out, double gain,
                    RunningVmax &running, double confidence) {
  const double c = std::isfinite(confidence) ? std::clamp(confidence, 0.0, 1.0) : 0.0;
  if (!finite(v) || !(max_out > 0.0)) return {0.0, 0.0, 0.0};
  const double speed = cv::norm(v);
  // Vmax(T) of eq. (5) sees c·|V|: a velocity not trusted cannot raise it
  // and make every later, trusted one feel weak (gain_law.h, confidence).
  const double vmax = running.update(c * speed);
  if (c == 0.0) return {0.0, 0.0, 0.0};
  cv::Vec3d out;
  if (law == GainLaw::Linear) {
    // eq. (3)/(36): F = k·V with k = Fmax / Vmax(T), eq. (4)/(38).
    for (int i = 0; i < 3; ++i) out[i] = linear_gain(v[i], max_out, vmax);
  } else if (per_axis) {
    for (int i = 0; i < 3; ++i) out[i] = arctan_gain(v[i], max_out, gain);
  } else {
    // eq. (7)/(44) on |V|, direction of V kept.
    if (speed == 0.0) return {0.0, 0.0, 0.0};
    out = v * (arctan_gain(speed, max_out, gain) / speed);
  }
  return clamp_magnitude(out * c, max_out);
}

}  // namespace

double arctan_gain(double v, double fmax, double alpha) {
  if (!std::isfinite(v) || !std::isfinite(alpha)) return 0.0;
  return (2.0 * fmax / M_PI) * std::atan(alpha * v);  // eq. (7)
}

double linear_gain(double v, double fmax, double vmax) {
  if (!(vmax > 0.0) || !std::isfinite(v) || !std::isfinite(vmax)) return 0.0;
  return (fmax / vmax) * v;  // eq. (3), k of eq. (4)
}

double image_motion_to_law(int reference_height_px, int frame_height_px) {
  if (reference_height_px <= 0 || frame_height_px <= 0) return 1.0;
  return static_cast<double>(reference_height_px) / frame_height_px;
}

double RunningVmax::update(double speed) {
  if (std::isfinite(speed) && speed > vmax_) vmax_ = speed;  // eq. (5)
  return vmax_;
}

cv::Vec3d GainController::force(const cv::Vec3d &v, const GainSettings &s, double confidence) {
  return apply_law(v, s.law, s.per_axis, s.fmax_n, s.alpha, vmax_, confidence);
}

cv::Vec3d GainController::torque(const cv::Vec3d &w, const GainSettings &s, double confidence) {
  // eq. (37)/(39)/(41) linear, eq. (45) arctan with β.
  return apply_law(w, s.law, s.per_axis, s.tau_max_nm, s.beta, wmax_, confidence);
}

void GainController::reset() {
  vmax_.reset();
  wmax_.reset();
}

}  // namespace haptic
