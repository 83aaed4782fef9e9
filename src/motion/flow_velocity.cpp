#include "motion/flow_velocity.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

// A similarity in complex form: z' = m·z + t, m = a + i·b (rotation and
// scale), t = tx + i·ty (flow_velocity.h).
struct Similarity {
  double a = 1, b = 0, tx = 0, ty = 0;
  cv::Point2d apply(const cv::Point2d &p) const {
    return {a * p.x - b * p.y + tx, b * p.x + a * p.y + ty};
  }
};

// Between two consecutive frames a region does not shrink or grow by more
// than this factor: a hypothesis outside it is a pair of wrong tracks.
constexpr double kMaxScaleStep = 2.0;

bool plausible(const Similarity &m) {
  const double s2 = m.a * m.a + m.b * m.b;
  return s2 >= 1.0 / (kMaxScaleStep * kMaxScaleStep) && s2 <= kMaxScaleStep * kMaxScaleStep;
}

// Least squares over the selected features: with centred points
// p' = p − p̄, q' = q − q̄, m = Σ q'·conj(p') / Σ |p'|², t = q̄ − m·p̄.
// False when the points coincide (then m is unknown).
bool fit(const std::vector<cv::Point2d> &from, const std::vector<cv::Point2d> &to,
         const std::vector<uchar> *use, Similarity &out) {
  cv::Point2d pm(0, 0), qm(0, 0);
  int n = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    if (use && !(*use)[i]) continue;
    pm += from[i];
    qm += to[i];
    ++n;
  }
  if (n < 2) return false;
  pm *= 1.0 / n;
  qm *= 1.0 / n;
  double sre = 0, sim = 0, spp = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    if (use && !(*use)[i]) continue;
    const cv::Point2d p = from[i] - pm, q = to[i] - qm;
    sre += q.x * p.x + q.y * p.y;  // Re(q·conj(p))
    sim += q.y * p.x - q.x * p.y;  // Im(q·conj(p))
    spp += p.x * p.x + p.y * p.y;
  }
  if (spp < 1e-9) return false;
  out.a = sre / spp;
  out.b = sim / spp;
  out.tx = qm.x - (out.a * pm.x - out.b * pm.y);
  out.ty = qm.y - (out.b * pm.x + out.a * pm.y);
  return true;
}

double residual2(const Similarity &m, const cv::Point2d &p, const cv::Point2d &q) {
  const cv::Point2d e = m.apply(p) - q;
  return e.x * e.x + e.y * e.y;
}

}  // namespace

FlowVelocityResult FlowVelocity::estimate(const std::vector<MotionSample> &samples, int64_t dt_ns,
                                          double min_displacement_px, VelocityEstimator estimator) {
  FlowVelocitySettings s;
  s.min_displacement_px = min_displacement_px;
  s.estimator = estimator;
  return estimate(samples, dt_ns, s);
}

FlowVelocityResult FlowVelocity::estimate(const std::vector<MotionSample> &samples, int64_t dt_ns,
                                          const FlowVelocitySettings &settings) {
  const double min_displacement_px = settings.min_displacement_px;
  const VelocityEstimator estimator = settings.estimator;
  FlowVelocityResult r;
  r.n_samples = static_cast<int>(samples.size());
  if (dt_ns <= 0 || samples.empty()) return r;
  r.valid = true;
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  const double min_d2 = min_displacement_px * min_displacement_px;
  vx_.clear();
  vy_.clear();
  from_.clear();
  to_.clear();
  const bool robust_est = estimator == VelocityEstimator::Robust;
  double sum_x = 0.0, sum_y = 0.0;
  for (const MotionSample &s : samples) {
    const double dx = static_cast<double>(s.cur_px.x) - s.prev_px.x;
    const double dy = static_cast<double>(s.cur_px.y) - s.prev_px.y;
    if (!std::isfinite(dx) || !std::isfinite(dy)) continue;
    if (dx * dx + dy * dy < min_d2) continue;
    const double vx = dx / dt_s, vy = dy / dt_s;  // eq. (1)/(9)
    sum_x += vx;
    sum_y += vy;
    if (estimator != VelocityEstimator::Mean) {
      vx_.push_back(vx);
      vy_.push_back(vy);
    }
    if (robust_est) {
      from_.emplace_back(s.prev_px.x, s.prev_px.y);
      to_.emplace_back(s.cur_px.x, s.cur_px.y);
    }
    ++r.n_moved;
  }
  if (r.n_moved == 0) return r;  // nothing moved: V = 0, a valid measurement
  if (robust_est) {
    robust(r, dt_s, settings);
  } else if (estimator == VelocityEstimator::Median) {
    r.velocity_px_s = {median_of(vx_), median_of(vy_)};
  } else {
    r.velocity_px_s = {sum_x / r.n_moved, sum_y / r.n_moved};  // eq. (2)/(10)
  }
  return r;
}

// RANSAC with the MSAC score (each feature costs min(e², t²)), a fixed
// pseudo-random sequence (the same input gives the same answer), and as many
// hypotheses as 99 % certainty of one all-inlier pair needs at the best
// inlier ratio seen so far, at most kMaxHypotheses.
void FlowVelocity::robust(FlowVelocityResult &r, double dt_s, const FlowVelocitySettings &s) {
  const int n = r.n_moved;
  const double t = std::max(1e-3, s.inlier_threshold_px), t2 = t * t;
  if (n < kMinRobustSamples) {
    r.velocity_px_s = {median_of(vx_), median_of(vy_)};
    r.n_inliers = 0;
    r.confidence = 0.0;
    return;
  }
  constexpr int kMaxHypotheses = 200;
  inlier_.resize(n);
  best_inlier_.assign(n, 0);
  double best_cost = std::numeric_limits<double>::infinity();
  int best_count = 0;
  uint32_t rng = 0x9e3779b9u;
  auto next = [&rng]() {  // xorshift32
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng;
  };
  int needed = kMaxHypotheses;
  for (int h = 0; h < needed && h < kMaxHypotheses; ++h) {
    const int i = static_cast<int>(next() % static_cast<uint32_t>(n));
    int j = static_cast<int>(next() % static_cast<uint32_t>(n - 1));
    if (j >= i) ++j;
    const cv::Point2d dp = from_[j] - from_[i];
    const double d2 = dp.x * dp.x + dp.y * dp.y;
    if (d2 < 1.0) continue;  // nearly the same point: rotation and scale unknown
    // m = (q_j − q_i) / (p_j − p_i), t = q_i − m·p_i
    const cv::Point2d dq = to_[j] - to_[i];
    Similarity m;
    m.a = (dq.x * dp.x + dq.y * dp.y) / d2;
    m.b = (dq.y * dp.x - dq.x * dp.y) / d2;
    if (!plausible(m)) continue;
    m.tx = to_[i].x - (m.a * from_[i].x - m.b * from_[i].y);
    m.ty = to_[i].y - (m.b * from_[i].x + m.a * from_[i].y);
    double cost = 0;
    int count = 0;
    for (int k = 0; k < n; ++k) {
      const double e2 = residual2(m, from_[k], to_[k]);
      const bool in = e2 < t2;
      inlier_[k] = in;
      count += in;
      cost += in ? e2 : t2;
    }
    if (cost < best_cost) {
      best_cost = cost;
      best_count = count;
      best_inlier_.swap(inlier_);
      const double w = static_cast<double>(count) / n;
      const double miss = 1.0 - w * w;  // chance a pair is not all inliers
      needed = miss <= 1e-12 ? 1
                             : static_cast<int>(std::min<double>(
                                   kMaxHypotheses, std::ceil(std::log(0.01) / std::log(miss))));
    }
  }
  Similarity m;
  if (best_count < 2 || !fit(from_, to_, &best_inlier_, m)) {
    r.velocity_px_s = {median_of(vx_), median_of(vy_)};
    r.n_inliers = 0;
    r.confidence = 0.0;
    return;
  }
  // One more pass with the refitted model: its inliers, then the mean of
  // their displacements (the model's displacement at their centroid).
  double sx = 0, sy = 0, se2 = 0;
  int count = 0;
  for (int k = 0; k < n; ++k) {
    const double e2 = residual2(m, from_[k], to_[k]);
    if (e2 >= t2) continue;
    sx += to_[k].x - from_[k].x;
    sy += to_[k].y - from_[k].y;
    se2 += e2;
    ++count;
  }
  if (count < 2) {  // the refit moved off its own support: keep the hypothesis's
    count = 0;
    sx = sy = se2 = 0;
    for (int k = 0; k < n; ++k) {
      if (!best_inlier_[k]) continue;
      sx += to_[k].x - from_[k].x;
      sy += to_[k].y - from_[k].y;
      se2 += std::min(residual2(m, from_[k], to_[k]), t2);
      ++count;
    }
  }
  r.n_inliers = count;
  r.velocity_px_s = {sx / count / dt_s, sy / count / dt_s};
  r.residual_rms_px = std::sqrt(se2 / count);
  const double n0 = kMinRobustSamples - 1;
  const double n1 = std::max(n0 + 1, static_cast<double>(s.confident_inliers));
  const double by_count = std::clamp((count - n0) / (n1 - n0), 0.0, 1.0);
  const double by_share =
      std::clamp(static_cast<double>(count) / n / kConfidentInlierShare, 0.0, 1.0);
  r.confidence = by_count * by_share;
}

}  // namespace haptic
