#include "motion/flow_velocity.h"

#include <algorithm>
#include <cmath>

namespace haptic {

namespace {

double median_of(std::vector<double> &v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  const double upper = v[mid];
  if (v.size() % 2) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + mid);
  return 0.5 * (lower + upper);
}

}  // namespace

FlowVelocityResult FlowVelocity::estimate(const std::vector<MotionSample> &samples, int64_t dt_ns,
                                          double min_displacement_px, VelocityEstimator estimator) {
  FlowVelocityResult r;
  r.n_samples = static_cast<int>(samples.size());
  if (dt_ns <= 0 || samples.empty()) return r;
  r.valid = true;
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  const double min_d2 = min_displacement_px * min_displacement_px;
  vx_.clear();
  vy_.clear();
  double sum_x = 0.0, sum_y = 0.0;
  for (const MotionSample &s : samples) {
    const double dx = static_cast<double>(s.cur_px.x) - s.prev_px.x;
    const double dy = static_cast<double>(s.cur_px.y) - s.prev_px.y;
    if (!std::isfinite(dx) || !std::isfinite(dy)) continue;
    if (dx * dx + dy * dy < min_d2) continue;
    const double vx = dx / dt_s, vy = dy / dt_s;  // eq. (1)/(9)
    sum_x += vx;
    sum_y += vy;
    if (estimator == VelocityEstimator::Median) {
      vx_.push_back(vx);
      vy_.push_back(vy);
    }
    ++r.n_moved;
  }
  if (r.n_moved == 0) return r;  // nothing moved: V = 0, a valid measurement
  if (estimator == VelocityEstimator::Median) {
    r.velocity_px_s = {median_of(vx_), median_of(vy_)};
  } else {
    r.velocity_px_s = {sum_x / r.n_moved, sum_y / r.n_moved};  // eq. (2)/(10)
  }
  return r;
}

}  // namespace haptic
