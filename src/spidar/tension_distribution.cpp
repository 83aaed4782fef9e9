#include "spidar/tension_distribution.h"

#include "geometry/small_linalg.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace haptic::spidar {
namespace {

enum class Bound : uint8_t { kFree, kLower, kUpper };
constexpr int kMaxIterations = 64;

}  // namespace

int TensionResult::saturated() const noexcept {
  int n = 0;
  for (int i = 0; i < kStrings; ++i) n += (at_max_mask >> i) & 1;
  return n;
}

TensionDistribution::TensionDistribution(double tension_min_n, double tension_max_n,
                                         TensionWeights w)
    : tmin_(tension_min_n), tmax_(tension_max_n), w_(w) {
  reset();
}

void TensionDistribution::reset() noexcept {
  for (int i = 0; i < kStrings; ++i) warm_[i] = tmin_;
}

TensionResult TensionDistribution::solve(const StructureMatrix &a, const cv::Vec3d &force_n,
                                         const cv::Vec3d &torque_nm) noexcept {
  using Vec8 = cv::Vec<double, kStrings>;
  using Mat8 = cv::Matx<double, kStrings, kStrings>;
  // Non-finite input never reaches the strings: minimum tension instead.
  bool finite = std::isfinite(force_n.dot(force_n)) && std::isfinite(torque_nm.dot(torque_nm));
  for (int i = 0; i < kStrings && finite; ++i)
    for (int k = 0; k < 6; ++k) finite = finite && std::isfinite(a(i, k));
  if (!finite) {
    TensionResult bad;
    bad.tension_n.fill(tmin_);
    bad.at_min_mask = 0xFF;
    bad.force_residual_n = bad.torque_residual_nm = std::numeric_limits<double>::infinity();
    reset();
    return bad;
  }
  // Expand the objective (README, "Tension QP") to ½tᵀQt − cᵀt (times 2):
  // Q = A·W·Aᵀ + s·I, c = A·W·[F; τ], W = diag(λt, λt, λt, λr, λr, λr).
  Mat8 q;
  Vec8 c;
  for (int i = 0; i < kStrings; ++i) {
    const cv::Vec3d ui(a(i, 0), a(i, 1), a(i, 2));
    const cv::Vec3d mi(a(i, 3), a(i, 4), a(i, 5));
    c[i] = w_.lambda_t * ui.dot(force_n) + w_.lambda_r * mi.dot(torque_nm);
    for (int j = 0; j <= i; ++j) {
      const cv::Vec3d uj(a(j, 0), a(j, 1), a(j, 2));
      const cv::Vec3d mj(a(j, 3), a(j, 4), a(j, 5));
      const double v = w_.lambda_t * ui.dot(uj) + w_.lambda_r * mi.dot(mj);
      q(i, j) = v;
      q(j, i) = v;
    }
    q(i, i) += w_.s;
  }
  double scale = 0;
  for (int i = 0; i < kStrings; ++i) scale = std::max(scale, q(i, i));
  const double tol = 1e-12 * std::max(1.0, scale * tmax_);

  // Primal active set: start at the previous solution (feasible after the
  // clamp), hold bounds that it sits on, minimise over the free face with a
  // ratio test that adds the first bound hit, and release the one bound with
  // the most negative multiplier until the KKT conditions hold.
  Vec8 t;
  Bound bound[kStrings];
  for (int i = 0; i < kStrings; ++i) {
    t[i] = std::clamp(warm_[i], tmin_, tmax_);
    bound[i] = t[i] <= tmin_ ? Bound::kLower : (t[i] >= tmax_ ? Bound::kUpper : Bound::kFree);
    if (bound[i] == Bound::kLower) t[i] = tmin_;
    if (bound[i] == Bound::kUpper) t[i] = tmax_;
  }
  TensionResult r;
  bool optimal = false;
  int changes = 0;
  while (changes < kMaxIterations) {
    // Minimise over the current face; each blocked step fixes one more string.
    for (int inner = 0; inner <= kStrings; ++inner) {
      int idx[kStrings];
      int n = 0;
      for (int i = 0; i < kStrings; ++i)
        if (bound[i] == Bound::kFree) idx[n++] = i;
      if (n == 0) break;
      Vec8 rhs = c;
      for (int k = 0; k < n; ++k) {
        const int i = idx[k];
        for (int j = 0; j < kStrings; ++j)
          if (bound[j] != Bound::kFree) rhs[i] -= q(i, j) * t[j];
      }
      Vec8 y = t;
      if (!cholesky_solve_subset<kStrings>(q, rhs, idx, n, &y)) {
        changes = kMaxIterations;  // cannot happen for s > 0; bail out feasibly
        break;
      }
      double alpha = 1.0;
      int block = -1;
      Bound block_side = Bound::kFree;
      for (int k = 0; k < n; ++k) {
        const int i = idx[k];
        const double d = y[i] - t[i];
        if (y[i] < tmin_ && d < 0) {
          const double s = (tmin_ - t[i]) / d;
          if (s < alpha) alpha = s, block = i, block_side = Bound::kLower;
        } else if (y[i] > tmax_ && d > 0) {
          const double s = (tmax_ - t[i]) / d;
          if (s < alpha) alpha = s, block = i, block_side = Bound::kUpper;
        }
      }
      alpha = std::max(alpha, 0.0);
      for (int k = 0; k < n; ++k) {
        const int i = idx[k];
        t[i] = std::clamp(t[i] + alpha * (y[i] - t[i]), tmin_, tmax_);
      }
      if (block < 0) break;
      bound[block] = block_side;
      t[block] = block_side == Bound::kLower ? tmin_ : tmax_;
      ++changes;
    }
    if (changes >= kMaxIterations) break;
    // KKT: at a lower bound the gradient Qt − c must be ≥ 0, at an upper ≤ 0.
    const Vec8 g = q * t - c;
    int worst = -1;
    double worst_mu = -tol;
    for (int i = 0; i < kStrings; ++i) {
      const double mu = bound[i] == Bound::kLower ? g[i] : (bound[i] == Bound::kUpper ? -g[i] : 0);
      if (mu < worst_mu) worst_mu = mu, worst = i;
    }
    if (worst < 0) {
      optimal = true;
      break;
    }
    bound[worst] = Bound::kFree;
    ++changes;
  }

  warm_ = t;
  r.ok = optimal;
  r.iterations = changes;
  cv::Vec3d f(0, 0, 0), tau(0, 0, 0);
  for (int i = 0; i < kStrings; ++i) {
    r.tension_n[i] = t[i];
    f += t[i] * cv::Vec3d(a(i, 0), a(i, 1), a(i, 2));
    tau += t[i] * cv::Vec3d(a(i, 3), a(i, 4), a(i, 5));
    if (t[i] >= tmax_) r.at_max_mask |= static_cast<uint8_t>(1u << i);
    if (t[i] <= tmin_) r.at_min_mask |= static_cast<uint8_t>(1u << i);
  }
  r.force_n = f;
  r.torque_nm = tau;
  r.force_residual_n = cv::norm(force_n - f);
  r.torque_residual_nm = cv::norm(torque_nm - tau);
  return r;
}

}  // namespace haptic::spidar
