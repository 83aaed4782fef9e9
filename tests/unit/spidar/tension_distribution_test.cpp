// Tension QP (src/spidar/README.md, "Tension QP"): feasible wrenches come
// back, infeasible ones report saturation, tensions always in [min, max],
// and the spec()-weighted optimum satisfies its KKT conditions.
#include "spidar/kinematics.h"
#include "spidar/tension_distribution.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace haptic::spidar {
namespace {

StructureMatrix matrix_at(const Pose &p) {
  const Kinematics k(g6x3_frame());
  StringGeometry g;
  k.geometry(p, &g);
  return g.a;
}

Pose random_pose(std::mt19937 &rng) {
  std::uniform_real_distribution<double> pos(-0.025, 0.025), rot(-0.4, 0.4);
  Pose p;
  p.position_m = cv::Vec3d(pos(rng), pos(rng), pos(rng));
  p.orientation = rotation_exp(cv::Vec3d(rot(rng), rot(rng), rot(rng)));
  return p;
}

double objective(const StructureMatrix &a, const Tensions &t, const cv::Vec3d &f,
                 const cv::Vec3d &tau, const TensionWeights &w) {
  cv::Vec3d af(0, 0, 0), at(0, 0, 0);
  double tt = 0;
  for (int i = 0; i < kStrings; ++i) {
    af += t[i] * cv::Vec3d(a(i, 0), a(i, 1), a(i, 2));
    at += t[i] * cv::Vec3d(a(i, 3), a(i, 4), a(i, 5));
    tt += t[i] * t[i];
  }
  return w.lambda_t * (f - af).dot(f - af) + w.lambda_r * (tau - at).dot(tau - at) + w.s * tt;
}

void expect_in_box(const TensionResult &r, double lo, double hi) {
  for (int i = 0; i < kStrings; ++i) {
    EXPECT_GE(r.tension_n[i], lo) << i;
    EXPECT_LE(r.tension_n[i], hi) << i;
  }
}

TEST(TensionDistribution, FeasibleWrenchReproduced) {
  // Wrenches made from tensions inside the box are feasible by construction;
  // with a small regulariser they come back to µN / µN·m.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> tens(0.5, 19.5);
  TensionDistribution qp(0.3, 20.0, TensionWeights{1.0, 6.0, 1e-10});
  for (int n = 0; n < 500; ++n) {
    const StructureMatrix a = matrix_at(random_pose(rng));
    cv::Vec3d f(0, 0, 0), tau(0, 0, 0);
    for (int i = 0; i < kStrings; ++i) {
      const double t = tens(rng);
      f += t * cv::Vec3d(a(i, 0), a(i, 1), a(i, 2));
      tau += t * cv::Vec3d(a(i, 3), a(i, 4), a(i, 5));
    }
    const TensionResult r = qp.solve(a, f, tau);
    ASSERT_TRUE(r.ok);
    expect_in_box(r, 0.3, 20.0);
    EXPECT_LT(r.force_residual_n, 1e-4) << n;
    EXPECT_LT(r.torque_residual_nm, 1e-5) << n;
  }
}

TEST(TensionDistribution, SpecWeightsReachTheOptimum) {
  // With spec() (s = 0.3) the optimum is not the exact wrench: check
  // KKT against the objective and that no feasible perturbation does better.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> fd(-8, 8), td(-0.2, 0.2), unit(-1, 1);
  const TensionWeights w = TensionWeights::spec();
  TensionDistribution qp(0.3, 20.0, w);
  for (int n = 0; n < 300; ++n) {
    const StructureMatrix a = matrix_at(random_pose(rng));
    const cv::Vec3d f(fd(rng), fd(rng), fd(rng)), tau(td(rng), td(rng), td(rng));
    const TensionResult r = qp.solve(a, f, tau);
    ASSERT_TRUE(r.ok);
    expect_in_box(r, 0.3, 20.0);
    const double best = objective(a, r.tension_n, f, tau, w);
    for (int k = 0; k < 50; ++k) {
      Tensions t = r.tension_n;
      for (double &x : t) x = std::clamp(x + 0.05 * unit(rng), 0.3, 20.0);
      ASSERT_GE(objective(a, t, f, tau, w), best - 1e-9);
    }
    // The residual it reports is the one it produces.
    EXPECT_NEAR(cv::norm(r.force_n - f), r.force_residual_n, 1e-12);
  }
}

TEST(TensionDistribution, SpecWeightsForceShortfallAtCentre) {
  // Documents the bias of s = 0.3: a 5 N push at the centre comes back ~10 % short.
  TensionDistribution qp(0.3, 20.0);
  const TensionResult r = qp.solve(matrix_at(Pose{}), cv::Vec3d(5, 0, 0), cv::Vec3d(0, 0, 0));
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.force_n[0], 4.0);
  EXPECT_LT(r.force_n[0], 5.0);
  EXPECT_NEAR(r.force_residual_n, cv::norm(cv::Vec3d(5, 0, 0) - r.force_n), 1e-12);
}

TEST(TensionDistribution, ZeroWrenchAtCentreIsMinimumTension) {
  TensionDistribution qp(0.3, 20.0);
  const TensionResult r = qp.solve(matrix_at(Pose{}), cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0));
  ASSERT_TRUE(r.ok);
  for (double t : r.tension_n) EXPECT_DOUBLE_EQ(t, 0.3);
  EXPECT_EQ(r.at_min_mask, 0xFF);
  // The layout is not quite symmetric (strings 2, 3 share an attachment):
  // 8 x 0.3 N leaves a few centinewtons of net force.
  EXPECT_LT(r.force_residual_n, 0.05);
}

TEST(TensionDistribution, InfeasibleWrenchReportsSaturation) {
  TensionDistribution qp(0.3, 20.0);
  const StructureMatrix a = matrix_at(Pose{});
  for (const cv::Vec3d &f :
       {cv::Vec3d(1000, 0, 0), cv::Vec3d(0, -1e6, 0), cv::Vec3d(300, 300, -300)}) {
    const TensionResult r = qp.solve(a, f, cv::Vec3d(0, 0, 0));
    ASSERT_TRUE(r.ok);
    expect_in_box(r, 0.3, 20.0);
    EXPECT_GT(r.saturated(), 0) << f;
    EXPECT_GT(r.force_residual_n, 0.5 * cv::norm(f)) << f;
    // It still pushes the way it was asked.
    EXPECT_GT(r.force_n.dot(f), 0) << f;
  }
  // A 1e6 N push drives every string to a bound: the ones pulling along it to
  // the maximum, the others to the minimum.
  const TensionResult all = qp.solve(a, cv::Vec3d(0, 1e6, 0), cv::Vec3d(0, 0, 0));
  EXPECT_EQ(all.at_max_mask | all.at_min_mask, 0xFF);
  EXPECT_EQ(all.saturated(), 4);
}

TEST(TensionDistribution, AlwaysInBoxForWildInput) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> big(-1e4, 1e4);
  TensionDistribution qp(0.3, 20.0);
  for (int n = 0; n < 500; ++n) {
    const StructureMatrix a = matrix_at(random_pose(rng));
    const TensionResult r = qp.solve(a, cv::Vec3d(big(rng), big(rng), big(rng)),
                                     cv::Vec3d(big(rng), big(rng), big(rng)) * 1e-2);
    EXPECT_TRUE(r.ok);
    expect_in_box(r, 0.3, 20.0);
  }
  const TensionResult bad = qp.solve(matrix_at(Pose{}), cv::Vec3d(NAN, 0, 0), cv::Vec3d(0, 0, 0));
  EXPECT_FALSE(bad.ok);
  for (double t : bad.tension_n) EXPECT_DOUBLE_EQ(t, 0.3);
}

TEST(TensionDistribution, WarmStartGivesTheSameAnswer) {
  std::mt19937 rng(4);
  TensionDistribution warm(0.3, 20.0), cold(0.3, 20.0);
  std::uniform_real_distribution<double> fd(-30, 30);
  for (int n = 0; n < 200; ++n) {
    const StructureMatrix a = matrix_at(random_pose(rng));
    const cv::Vec3d f(fd(rng), fd(rng), fd(rng));
    cold.reset();
    const TensionResult rw = warm.solve(a, f, cv::Vec3d(0, 0, 0));
    const TensionResult rc = cold.solve(a, f, cv::Vec3d(0, 0, 0));
    for (int i = 0; i < kStrings; ++i) EXPECT_NEAR(rw.tension_n[i], rc.tension_n[i], 1e-9);
  }
}

}  // namespace
}  // namespace haptic::spidar
