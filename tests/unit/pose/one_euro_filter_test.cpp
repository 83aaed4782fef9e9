// The 1€ filter on known signals: noise reduction on a constant, lag on a
// ramp, and the speed-dependent cut-off (Casiez et al. CHI 2012).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "pose/one_euro_filter.h"

using haptic::pose::OneEuroFilter3;
using haptic::pose::OneEuroOptions;

namespace {

constexpr double kTe = 1.0 / 30.0;  // s, 30 fps

double stddev(const std::vector<double> &v) {
  double m = 0, s = 0;
  for (double x : v) m += x;
  m /= double(v.size());
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size()));
}

// Lag in frames: the delay that best aligns the output with the input
// (least squares over integer delays 0..10).
int lag_frames(const std::vector<double> &in, const std::vector<double> &out) {
  int best = 0;
  double best_err = 1e300;
  for (int d = 0; d <= 10; ++d) {
    double e = 0;
    for (size_t i = 40; i < in.size(); ++i) e += std::pow(out[i] - in[i - size_t(d)], 2);
    if (e < best_err) best_err = e, best = d;
  }
  return best;
}

}  // namespace

TEST(OneEuroFilter, AlphaIsTheFirstOrderLowPassOfThePaper) {
  // α = 1 / (1 + τ/Te), τ = 1/(2π fc)
  const double fc = 2.0, tau = 1.0 / (2.0 * M_PI * fc);
  EXPECT_NEAR(haptic::pose::one_euro_alpha(fc, kTe), 1.0 / (1.0 + tau / kTe), 1e-12);
  EXPECT_EQ(haptic::pose::one_euro_alpha(0.0, kTe), 1.0);  // no cut-off: no filtering
}

TEST(OneEuroFilter, SmoothsNoiseOnASlowSignal) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  OneEuroFilter3 f(OneEuroOptions{1.0, 0.0, 1.0});
  std::vector<double> raw, out;
  for (int i = 0; i < 600; ++i) {
    const cv::Vec3d x(2.0 + noise(rng), noise(rng), -1.0 + noise(rng));
    const cv::Vec3d y = f.filter(x, kTe);
    if (i >= 60) raw.push_back(x[0]), out.push_back(y[0]);
  }
  // fc = 1 Hz at 30 fps: α ≈ 0.17, std ratio sqrt(α/(2−α)) ≈ 0.31
  const double ratio = stddev(out) / stddev(raw);
  EXPECT_LT(ratio, 0.4);
  EXPECT_GT(ratio, 0.2);
}

TEST(OneEuroFilter, BetaCutsTheLagOfAFastSignal) {
  // A 1 Hz swing of amplitude 3 (a hand turning an object to and fro): a
  // fixed 1 Hz low-pass lags ~τ/Te = 4.8 frames; β raises the cut-off with speed.
  std::vector<double> in;
  for (int i = 0; i < 200; ++i) in.push_back(std::sin(2 * M_PI * 1.0 * i * kTe) * 3.0);
  auto run = [&](const OneEuroOptions &o) {
    OneEuroFilter3 f(o);
    std::vector<double> out;
    for (double x : in) out.push_back(f.filter(cv::Vec3d(x, 0, 0), kTe)[0]);
    return lag_frames(in, out);
  };
  const int fixed = run(OneEuroOptions{1.0, 0.0, 1.0});
  const int adaptive = run(OneEuroOptions{1.0, 1.0, 1.0});
  EXPECT_GE(fixed, 3);
  EXPECT_LE(adaptive, 2);
  EXPECT_LT(adaptive, fixed);
}

TEST(OneEuroFilter, FirstSamplePassesAndBadIntervalsKeepTheValue) {
  OneEuroFilter3 f;
  EXPECT_EQ(f.filter(cv::Vec3d(1, 2, 3), kTe), cv::Vec3d(1, 2, 3));
  EXPECT_EQ(f.filter(cv::Vec3d(9, 9, 9), 0.0), cv::Vec3d(1, 2, 3));
  EXPECT_EQ(f.filter(cv::Vec3d(9, 9, 9), std::nan("")), cv::Vec3d(1, 2, 3));
  f.reset();
  EXPECT_EQ(f.filter(cv::Vec3d(4, 5, 6), kTe), cv::Vec3d(4, 5, 6));
}
