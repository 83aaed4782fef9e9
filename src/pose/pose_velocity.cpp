#include "pose/pose_velocity.h"

#include <algorithm>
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
  n_history_ = 0;
  rotation_ = cv::Matx33d::eye();
  translation_m_ = cv::Vec3d(0, 0, 0);
  euler_rad_ = cv::Vec3d(0, 0, 0);
  time_ns_ = 0;
  velocity_ = PoseVelocity();
  linear_filter_.reset();
  angular_filter_.reset();
}

void PoseVelocityEstimator::store(const cv::Matx33d &r, const cv::Vec3d &t, int64_t time_ns,
                                  const cv::Vec3d &euler_rad) {
  rotation_ = r;
  translation_m_ = t;
  time_ns_ = time_ns;
  euler_rad_ = euler_rad;
  have_previous_ = true;
  head_ = (head_ + 1) % kMaxVelocityWindow;
  history_[size_t(head_)] = Sample{r, t, euler_rad, time_ns};
  n_history_ = std::min(n_history_ + 1, kMaxVelocityWindow);
}

namespace {

// Solves the k×k system a·h = g (k ≤ 3, a symmetric positive definite: the
// normal equations of distinct times) by Gaussian elimination with pivoting.
bool solve_small(int k, double a[3][3], double g[3], double h[3]) {
  for (int c = 0; c < k; ++c) {
    int p = c;
    for (int r = c + 1; r < k; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[p][c])) p = r;
    if (!(std::fabs(a[p][c]) > 1e-12)) return false;
    for (int j = 0; j < k; ++j) std::swap(a[c][j], a[p][j]);
    std::swap(g[c], g[p]);
    for (int r = c + 1; r < k; ++r) {
      const double f = a[r][c] / a[c][c];
      for (int j = c; j < k; ++j) a[r][j] -= f * a[c][j];
      g[r] -= f * g[c];
    }
  }
  for (int c = k - 1; c >= 0; --c) {
    double x = g[c];
    for (int j = c + 1; j < k; ++j) x -= a[c][j] * h[j];
    h[c] = x / a[c][c];
  }
  return true;
}

}  // namespace

// The local fit of the header (README.md, "Velocity you can feel"): the
// weights c_k of the slope at τ = −L of the least-squares polynomial through
// (τ_k, y_k) are c_k = gᵀ (XᵀX)⁻¹ x_k, x_k = (1, τ_k, τ_k²), g = (0, 1, −2L);
// τ in mean frame intervals Δ, so the slope per second is Σ c_k y_k / Δ.
void PoseVelocityEstimator::fit(int n, const cv::Vec3d &relative_newest, PoseVelocity *v) const {
  const Sample &s0 = sample(0);
  cv::Vec3d y[kMaxVelocityWindow];
  y[0] = cv::Vec3d(0, 0, 0);
  y[1] = relative_newest * -1.0;  // log(R(t_1)·R(t_0)ᵀ) = −log(R(t_0)·R(t_1)ᵀ)
  int m = 2;
  for (; m < n; ++m) {  // the log map wraps at π: keep only what it can say
    y[m] = rotation_log(sample(m).rotation * s0.rotation.t());
    if (cv::norm(y[m]) > 2.5) break;
  }
  n = m;
  if (n < 3) return;  // the difference stands
  const double delta_s = double(s0.time_ns - sample(n - 1).time_ns) * 1e-9 / double(n - 1);
  if (!(delta_s > 0.0)) return;
  double tau[kMaxVelocityWindow];
  for (int a = 0; a < n; ++a) tau[a] = double(sample(a).time_ns - s0.time_ns) * 1e-9 / delta_s;
  const double centre = 0.5 * double(n - 1);
  const double lag = std::clamp(options_.lag_frames, 0.0, centre);
  const int k = (n >= 4 && lag < centre - 1e-6) ? 3 : 2;  // quadratic, or a line
  double xtx[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (int a = 0; a < n; ++a) {
    const double x[3] = {1.0, tau[a], tau[a] * tau[a]};
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) xtx[i][j] += x[i] * x[j];
  }
  double g[3] = {0.0, 1.0, -2.0 * lag}, h[3] = {0, 0, 0};
  if (!solve_small(k, xtx, g, h)) return;
  cv::Vec3d w(0, 0, 0), lin(0, 0, 0), eul(0, 0, 0);
  for (int a = 0; a < n; ++a) {
    const double c = (h[0] + h[1] * tau[a] + (k == 3 ? h[2] * tau[a] * tau[a] : 0.0)) / delta_s;
    const Sample &s = sample(a);
    w += c * y[a];
    lin += c * (s.translation_m - s0.translation_m);
    eul += c * (s.euler_rad - s0.euler_rad);
  }
  v->linear_m_s = lin;
  v->angular_rad_s = options_.angular == AngularVelocityMode::RelativeRotation ? w : -eul;
  v->n_fitted = n;
}

const PoseVelocity &PoseVelocityEstimator::update(const cv::Matx33d &r, const cv::Vec3d &t,
                                                  int64_t time_ns) {
  PoseVelocity &v = measure(r, t, time_ns);
  if (v.valid()) {
    // The 1€ filter (one_euro_filter.h): smooth when slow, little lag when fast.
    linear_filter_.set_options(options_.linear_filter);
    angular_filter_.set_options(options_.angular_filter);
    const double te_s = 1e-9 * double(v.dt_ns);
    v.linear_m_s = linear_filter_.filter(v.linear_m_s, te_s);
    v.angular_rad_s = angular_filter_.filter(v.angular_rad_s, te_s);
  } else if (v.status != VelocityStatus::ZeroInterval) {
    linear_filter_.reset();  // a restart: the old velocity says nothing now
    angular_filter_.reset();
  }
  return v;
}

PoseVelocity &PoseVelocityEstimator::measure(const cv::Matx33d &r, const cv::Vec3d &t,
                                             int64_t time_ns) {
  PoseVelocity &v = velocity_;
  v = PoseVelocity();
  if (!have_previous_) {
    v.status = VelocityStatus::NoPrevious;
    n_history_ = 0;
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
    n_history_ = 0;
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
  v.n_fitted = 2;
  store(r, t, time_ns, euler);
  const int window = std::clamp(options_.window_frames, 2, kMaxVelocityWindow);
  if (window > 2) fit(std::min(window, n_history_), relative, &v);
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
