// Velocity of eq. (1)/(9) and its mean (2)/(10) on known motion.
#include "motion/flow_velocity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

using haptic::FlowVelocity;
using haptic::MotionSample;
using haptic::VelocityEstimator;

namespace {
constexpr int64_t k30fps_ns = 33'333'333;
}

TEST(FlowVelocity, MeanOfMovingFeatures) {
  FlowVelocity fv;
  // Three features moved (4, −1) px in one 30 fps frame; two stayed put.
  std::vector<MotionSample> s = {{{10, 10}, {14, 9}},
                                 {{50, 60}, {54, 59}},
                                 {{100, 20}, {104, 19}},
                                 {{200, 200}, {200.05f, 200}},
                                 {{300, 300}, {300, 300}}};
  const auto r = fv.estimate(s, k30fps_ns, 0.25, VelocityEstimator::Mean);
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.n_moved, 3);
  EXPECT_EQ(r.n_samples, 5);
  EXPECT_NEAR(r.velocity_px_s[0], 4.0 / 0.033333333, 1e-3);
  EXPECT_NEAR(r.velocity_px_s[1], -1.0 / 0.033333333, 1e-3);
}

TEST(FlowVelocity, MedianIgnoresAnOutlier) {
  FlowVelocity fv;
  std::vector<MotionSample> s = {
      {{0, 0}, {2, 0}}, {{10, 0}, {12, 0}}, {{20, 0}, {22, 0}}, {{30, 0}, {130, 50}}};
  const auto mean = fv.estimate(s, 1'000'000'000, 0.0, VelocityEstimator::Mean);
  const auto median = fv.estimate(s, 1'000'000'000, 0.0, VelocityEstimator::Median);
  EXPECT_NEAR(mean.velocity_px_s[0], 26.5, 1e-9);
  EXPECT_NEAR(median.velocity_px_s[0], 2.0, 1e-9);
  EXPECT_NEAR(median.velocity_px_s[1], 0.0, 1e-9);
}

TEST(FlowVelocity, NothingMovedIsZeroAndValid) {
  FlowVelocity fv;
  std::vector<MotionSample> s = {{{5, 5}, {5, 5}}, {{8, 8}, {8.1f, 8}}};
  const auto r = fv.estimate(s, k30fps_ns, 0.25, VelocityEstimator::Mean);
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.n_moved, 0);
  EXPECT_EQ(r.velocity_px_s, cv::Vec2d(0, 0));
}

TEST(FlowVelocity, NoDtOrNoSamplesIsInvalidNeverNaN) {
  FlowVelocity fv;
  std::vector<MotionSample> s = {{{5, 5}, {9, 5}}};
  auto r = fv.estimate(s, 0, 0.25, VelocityEstimator::Mean);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.velocity_px_s, cv::Vec2d(0, 0));
  r = fv.estimate({}, k30fps_ns, 0.25, VelocityEstimator::Median);
  EXPECT_FALSE(r.valid);
  r = fv.estimate(s, 1, 0.25, VelocityEstimator::Mean);  // Δt of 1 ns: huge but finite
  EXPECT_TRUE(std::isfinite(r.velocity_px_s[0]));
  EXPECT_NEAR(r.velocity_px_s[0], 4e9, 1.0);
}

namespace {

// n features at random places in a 640×480 frame, moved by `d` px.
std::vector<MotionSample> moved_by(int n, cv::Point2f d, uint64_t seed) {
  cv::RNG rng(seed);
  std::vector<MotionSample> s;
  for (int i = 0; i < n; ++i) {
    const cv::Point2f p(rng.uniform(0.f, 640.f), rng.uniform(0.f, 480.f));
    s.push_back({p, p + d + cv::Point2f(rng.uniform(-0.1f, 0.1f), rng.uniform(-0.1f, 0.1f))});
  }
  return s;
}

haptic::FlowVelocitySettings robust_settings(double min_displacement_px = 0.25) {
  haptic::FlowVelocitySettings s;
  s.estimator = VelocityEstimator::Robust;
  s.min_displacement_px = min_displacement_px;
  return s;
}

}  // namespace

TEST(FlowVelocity, RobustIsTheDefault) {
  EXPECT_EQ(haptic::FlowVelocitySettings().estimator, VelocityEstimator::Robust);
}

// 30 % of the tracks sit on a static background, 70 % on the object moving
// (4, −2) px a frame; every track counts (min displacement 0): the mean is
// pulled to 70 % of the motion, the robust estimator gives the object's.
TEST(FlowVelocity, RobustGivesTheMajoritysVelocityOverAStaticBackground) {
  std::vector<MotionSample> s = moved_by(70, {4, -2}, 1);
  for (const MotionSample &b : moved_by(30, {0, 0}, 2)) s.push_back(b);
  FlowVelocity fv;
  haptic::FlowVelocitySettings mean = robust_settings(0.0);
  mean.estimator = VelocityEstimator::Mean;
  const auto m = fv.estimate(s, k30fps_ns, mean);
  const auto r = fv.estimate(s, k30fps_ns, robust_settings(0.0));
  EXPECT_NEAR(m.velocity_px_s[0], 0.7 * 120.0, 1.0);
  EXPECT_NEAR(r.velocity_px_s[0], 120.0, 0.5);
  EXPECT_NEAR(r.velocity_px_s[1], -60.0, 0.5);
  EXPECT_EQ(r.n_inliers, 70);
  EXPECT_DOUBLE_EQ(r.confidence, 1.0);
  EXPECT_DOUBLE_EQ(m.confidence, 1.0);
}

// 30 % of the moved tracks slid onto something else (random displacements
// up to 20 px): robust gives the majority's, the mean and even the median
// are off.
TEST(FlowVelocity, RobustLeavesOutTracksThatSlid) {
  std::vector<MotionSample> s = moved_by(70, {-3, 1}, 3);
  cv::RNG rng(4);
  for (int i = 0; i < 30; ++i) {
    const cv::Point2f p(rng.uniform(0.f, 640.f), rng.uniform(0.f, 480.f));
    s.push_back({p, p + cv::Point2f(rng.uniform(5.f, 20.f), rng.uniform(5.f, 20.f))});
  }
  FlowVelocity fv;
  const auto r = fv.estimate(s, k30fps_ns, robust_settings());
  const auto m = fv.estimate(s, k30fps_ns, 0.25, VelocityEstimator::Mean);
  EXPECT_NEAR(r.velocity_px_s[0], -90.0, 0.5);
  EXPECT_NEAR(r.velocity_px_s[1], 30.0, 0.5);
  EXPECT_GT(std::abs(m.velocity_px_s[0] + 90.0), 50.0);
  EXPECT_EQ(r.n_inliers, 70);
  EXPECT_DOUBLE_EQ(r.confidence, 1.0);
}

// A region turning about its centre (a similarity): the model takes all of
// it; V is the motion of the features' centroid.
TEST(FlowVelocity, RobustFitsRotationAndScale) {
  cv::RNG rng(5);
  std::vector<MotionSample> s;
  const double th = 0.03, k = 1.02;  // rad and scale per frame
  const cv::Point2d c(300, 200), shift(2, 1);
  cv::Point2d centroid(0, 0), moved(0, 0);
  for (int i = 0; i < 60; ++i) {
    const cv::Point2d p(rng.uniform(200.0, 400.0), rng.uniform(100.0, 300.0));
    const cv::Point2d q = c +
                          k * cv::Point2d(std::cos(th) * (p.x - c.x) - std::sin(th) * (p.y - c.y),
                                          std::sin(th) * (p.x - c.x) + std::cos(th) * (p.y - c.y)) +
                          shift;
    s.push_back({cv::Point2f(p), cv::Point2f(q)});
    centroid += p;
    moved += q - p;
  }
  FlowVelocity fv;
  const auto r = fv.estimate(s, 1'000'000'000, robust_settings());
  EXPECT_EQ(r.n_inliers, 60);
  EXPECT_NEAR(r.velocity_px_s[0], moved.x / 60, 1e-3);
  EXPECT_NEAR(r.velocity_px_s[1], moved.y / 60, 1e-3);
  EXPECT_LT(r.residual_rms_px, 1e-3);
}

// The confidence law of flow_velocity.h: count and share of inliers.
TEST(FlowVelocity, RobustConfidenceFromInlierCountAndShare) {
  FlowVelocity fv;
  const auto four = fv.estimate(moved_by(4, {30, 0}, 6), k30fps_ns, robust_settings());
  EXPECT_EQ(four.n_inliers, 4);
  EXPECT_NEAR(four.confidence, (4.0 - 2.0) / (12.0 - 2.0), 1e-9);
  const auto two = fv.estimate(moved_by(2, {30, 0}, 6), k30fps_ns, robust_settings());
  EXPECT_TRUE(two.valid);
  EXPECT_EQ(two.confidence, 0.0);
  EXPECT_NEAR(two.velocity_px_s[0], 900.0, 5.0);
  // 12 agree, 36 go their own ways: a quarter of the moved are inliers.
  std::vector<MotionSample> s = moved_by(12, {5, 5}, 7);
  cv::RNG rng(8);
  for (int i = 0; i < 36; ++i) {
    const cv::Point2f p(rng.uniform(0.f, 640.f), rng.uniform(0.f, 480.f));
    s.push_back({p, p + cv::Point2f(rng.uniform(-40.f, 40.f), rng.uniform(-40.f, 40.f))});
  }
  const auto spread = fv.estimate(s, k30fps_ns, robust_settings());
  EXPECT_GE(spread.n_inliers, 12);
  EXPECT_LE(spread.n_inliers, 14);
  EXPECT_NEAR(spread.confidence, spread.n_inliers / 48.0 / haptic::kConfidentInlierShare, 1e-9);
  // Nothing moved: V = 0, trusted.
  const auto still = fv.estimate(moved_by(50, {0, 0}, 9), k30fps_ns, robust_settings());
  EXPECT_TRUE(still.valid);
  EXPECT_EQ(still.n_moved, 0);
  EXPECT_EQ(still.confidence, 1.0);
}

// The same input gives the same answer (a fixed pseudo-random sequence).
TEST(FlowVelocity, RobustIsDeterministic) {
  std::vector<MotionSample> s = moved_by(40, {1, 2}, 10);
  for (const MotionSample &o : moved_by(20, {9, -7}, 11)) s.push_back(o);
  FlowVelocity a, b;
  const auto ra = a.estimate(s, k30fps_ns, robust_settings());
  const auto rb = b.estimate(s, k30fps_ns, robust_settings());
  EXPECT_EQ(ra.velocity_px_s, rb.velocity_px_s);
  EXPECT_EQ(ra.n_inliers, rb.n_inliers);
}
