// Velocity of eq. (1)/(9) and its mean (2)/(10) on known motion.
#include "motion/flow_velocity.h"

#include <gtest/gtest.h>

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
