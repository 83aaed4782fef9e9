// Linear and angular velocity from poses, eq. (32)-(35): against the cube's
// truth, through θy = ±90° and θz = ±180°, and never NaN (Δt = 0).
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "cube_points.h"
#include "pose/euler.h"
#include "pose/pose_velocity.h"

using namespace haptic::pose;
using namespace pose_test;

namespace {

cv::Matx33d active(const cv::Vec3d &rvec) {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  return r;
}

constexpr int64_t kFrameNs = 33333333;  // 30 fps

void expect_finite(const PoseVelocity &v) {
  EXPECT_TRUE(finite(v.linear_m_s));
  EXPECT_TRUE(finite(v.angular_rad_s));
  EXPECT_TRUE(std::isfinite(v.rotation_angle_rad));
}

PoseVelocityOptions mode(AngularVelocityMode m) {
  PoseVelocityOptions o;
  o.angular = m;
  return o;
}

}  // namespace

TEST(PoseVelocity, MatchesTheCubeTruth) {
  const Cube cube;
  PoseVelocityOptions two;
  two.window_frames = 2;  // the two-pose difference: the chord over the rounded PTS
  PoseVelocityEstimator v(two), fit;
  for (int f = 0; f < 90; ++f) {
    const auto truth = cube.truth(f);
    const PoseVelocity &out = v.update(truth.rotation, truth.translation_m, cube.scene.pts_ns(f));
    const PoseVelocity &lf = fit.update(truth.rotation, truth.translation_m, cube.scene.pts_ns(f));
    expect_finite(out);
    expect_finite(lf);
    if (f == 0) {
      EXPECT_EQ(out.status, VelocityStatus::NoPrevious);
      EXPECT_EQ(out.linear_m_s, cv::Vec3d(0, 0, 0));
      continue;
    }
    ASSERT_TRUE(out.valid());
    // The truth is over exactly 1/fps; the PTS are rounded to ns.
    const double dt_ratio = (1e9 / 30.0) / double(out.dt_ns);
    EXPECT_LT(cv::norm(out.linear_m_s - truth.linear_velocity_m_s * dt_ratio), 1e-9);  // eq. (32)
    EXPECT_LT(cv::norm(out.angular_rad_s - truth.angular_velocity_rad_s * dt_ratio), 1e-9);
    // The local fit (the default) is exact for the cube's constant ω and V,
    // up to the PTS' rounding to ns (~3e-8 of a frame).
    ASSERT_TRUE(lf.valid());
    EXPECT_EQ(lf.n_fitted, std::min(f + 1, 10)) << f;
    EXPECT_LT(cv::norm(lf.linear_m_s - truth.linear_velocity_m_s),
              1e-7 * cv::norm(truth.linear_velocity_m_s));
    EXPECT_LT(cv::norm(lf.angular_rad_s - truth.angular_velocity_rad_s),
              1e-7 * cv::norm(truth.angular_velocity_rad_s));
  }
}

TEST(PoseVelocity, EulerDifferenceAgreesWithRelativeNearIdentity) {
  // Small turns about each camera axis: eq. (34) with the sign of the header
  // gives the same rate as the log map.
  for (const cv::Vec3d &w : {cv::Vec3d(0.5, 0, 0), cv::Vec3d(0, -0.5, 0), cv::Vec3d(0, 0, 0.5),
                             cv::Vec3d(0.2, 0.1, -0.3)}) {
    PoseVelocityEstimator rel(mode(AngularVelocityMode::RelativeRotation));
    PoseVelocityEstimator eul(mode(AngularVelocityMode::EulerDifference));
    for (int k = 0; k < 3; ++k) {
      const cv::Matx33d r = active(w * (k * 1e-3 / 30.0));
      rel.update(r, cv::Vec3d(0, 0, 1), k * kFrameNs);
      eul.update(r, cv::Vec3d(0, 0, 1), k * kFrameNs);
    }
    EXPECT_LT(cv::norm(rel.last().angular_rad_s - w * (1e-3 / 30.0 / (kFrameNs * 1e-9))), 1e-9);
    EXPECT_LT(cv::norm(eul.last().angular_rad_s - rel.last().angular_rad_s), 1e-3 * cv::norm(w))
        << w;
  }
}

// A constant turn about `axis` (camera frame) through a singular orientation
// of the thesis's angles: both modes stay finite and continuous; the relative
// one equals the true rate throughout.
void sweep(const cv::Vec3d &axis_rate_rad_s, const cv::Matx33d &start, int frames,
           bool euler_constant) {
  PoseVelocityEstimator rel(mode(AngularVelocityMode::RelativeRotation));
  PoseVelocityEstimator eul(mode(AngularVelocityMode::EulerDifference));
  cv::Vec3d previous_euler_w;
  double max_euler_step = 0;
  for (int k = 0; k <= frames; ++k) {
    const int64_t t_ns = k * kFrameNs;
    const cv::Matx33d r = active(axis_rate_rad_s * (t_ns * 1e-9)) * start;
    const cv::Vec3d pos(0.01 * k, 0, 0.5);
    const PoseVelocity &a = rel.update(r, pos, t_ns);
    const PoseVelocity &b = eul.update(r, pos, t_ns);
    expect_finite(a);
    expect_finite(b);
    if (k == 0) continue;
    ASSERT_TRUE(a.valid());
    ASSERT_TRUE(b.valid());
    EXPECT_LT(cv::norm(a.angular_rad_s - axis_rate_rad_s), 1e-9) << "frame " << k;
    EXPECT_NEAR(a.linear_m_s[0], 0.01 / (kFrameNs * 1e-9), 1e-9);
    if (euler_constant) {
      EXPECT_LT(cv::norm(b.angular_rad_s - axis_rate_rad_s), 1e-6) << k;
    }
    if (k > 1)
      max_euler_step = std::max(max_euler_step, cv::norm(b.angular_rad_s - previous_euler_w));
    previous_euler_w = b.angular_rad_s;
  }
  // No 2π / Δt jumps (that would be ~190 rad/s at 30 fps).
  EXPECT_LT(max_euler_step, 1.0) << "axis rate " << axis_rate_rad_s;
}

TEST(PoseVelocity, ThetaZThrough180) {
  // Pure turn about the camera's z axis from 170° to 230°: θz wraps at ±180°.
  const cv::Matx33d start = active({0, 0, 170.0 / kDeg});
  sweep(cv::Vec3d(0, 0, 1.0), start, 30, true);
  sweep(cv::Vec3d(0, 0, -1.0), active({0, 0, -170.0 / kDeg}), 30, true);
}

TEST(PoseVelocity, ThetaYThrough90) {
  // Pure turn about y from 80° to 110° and from −80° to −110°: the principal
  // branch of θy stops at 90°; the continuous branch carries on.
  sweep(cv::Vec3d(0, 1.0, 0), active({0, 80.0 / kDeg, 0}), 18, true);
  sweep(cv::Vec3d(0, -1.0, 0), active({0, -80.0 / kDeg, 0}), 18, true);
}

TEST(PoseVelocity, GeneralTurnNearGimbalLockRelativeStaysExact) {
  // Passing close to θy = 90° while also turning about x: the Euler rates
  // swing (that is the method), the relative rotation does not.
  PoseVelocityEstimator rel(mode(AngularVelocityMode::RelativeRotation));
  PoseVelocityEstimator eul(mode(AngularVelocityMode::EulerDifference));
  const cv::Vec3d w(0.3, 1.0, 0.0);
  const cv::Matx33d start = active({0, 70.0 / kDeg, 0});
  for (int k = 0; k <= 40; ++k) {
    const cv::Matx33d r = active(w * (k * kFrameNs * 1e-9)) * start;
    const PoseVelocity &a = rel.update(r, cv::Vec3d(0, 0, 0.5), k * kFrameNs);
    const PoseVelocity &b = eul.update(r, cv::Vec3d(0, 0, 0.5), k * kFrameNs);
    expect_finite(a);
    expect_finite(b);
    if (k > 0) {
      EXPECT_LT(cv::norm(a.angular_rad_s - w), 1e-9);
    }
  }
}

TEST(PoseVelocity, ExactlyAtGimbalLockIsFinite) {
  PoseVelocityEstimator eul(mode(AngularVelocityMode::EulerDifference));
  const cv::Matx33d locked = rotation_from_euler({0.3, kPi / 2, 0.2});
  for (int k = 0; k < 5; ++k) {
    const PoseVelocity &b = eul.update(locked, cv::Vec3d(0, 0, 1), k * kFrameNs);
    expect_finite(b);
    if (k > 0) {
      EXPECT_LT(cv::norm(b.angular_rad_s), 1e-9);  // not moving
    }
  }
  const PoseVelocity &b =
      eul.update(rotation_from_euler({0.3, kPi / 2 - 1e-3, 0.2}), cv::Vec3d(0, 0, 1), 5 * kFrameNs);
  expect_finite(b);
  EXPECT_TRUE(b.valid());
}

TEST(PoseVelocity, ZeroIntervalNeverNaN) {
  for (const auto m :
       {AngularVelocityMode::RelativeRotation, AngularVelocityMode::EulerDifference}) {
    PoseVelocityEstimator v(mode(m));
    const cv::Matx33d r0 = active({0.1, 0.2, 0.3}), r1 = active({0.12, 0.2, 0.3});
    v.update(r0, cv::Vec3d(0, 0, 1), 1000);
    const PoseVelocity &z = v.update(r1, cv::Vec3d(0.1, 0, 1), 1000);  // Δt = 0
    EXPECT_EQ(z.status, VelocityStatus::ZeroInterval);
    EXPECT_FALSE(z.valid());
    expect_finite(z);
    EXPECT_EQ(z.linear_m_s, cv::Vec3d(0, 0, 0));
    EXPECT_EQ(z.angular_rad_s, cv::Vec3d(0, 0, 0));
    // The older pose is kept: the next frame differences over the real interval.
    const PoseVelocity &n = v.update(r1, cv::Vec3d(0.1, 0, 1), 1000 + kFrameNs);
    ASSERT_TRUE(n.valid());
    EXPECT_EQ(n.dt_ns, kFrameNs);
    EXPECT_NEAR(n.linear_m_s[0], 0.1 / (kFrameNs * 1e-9), 1e-9);
  }
}

TEST(PoseVelocity, TimeBackwardsLongGapsAndReset) {
  PoseVelocityEstimator v;
  const cv::Matx33d r = cv::Matx33d::eye();
  EXPECT_EQ(v.update(r, cv::Vec3d(0, 0, 1), 5 * kFrameNs).status, VelocityStatus::NoPrevious);
  EXPECT_EQ(v.update(r, cv::Vec3d(0, 0, 1), 4 * kFrameNs).status, VelocityStatus::TimeWentBack);
  EXPECT_TRUE(v.update(r, cv::Vec3d(0, 0, 1), 5 * kFrameNs).valid());
  EXPECT_EQ(v.update(r, cv::Vec3d(0, 0, 2), 5 * kFrameNs + 600000000).status,
            VelocityStatus::GapTooLong);
  const PoseVelocity &after =
      v.update(r, cv::Vec3d(0, 0, 2.01), 5 * kFrameNs + 600000000 + kFrameNs);
  ASSERT_TRUE(after.valid());
  EXPECT_NEAR(after.linear_m_s[2], 0.01 / (kFrameNs * 1e-9), 1e-9);
  v.reset();
  EXPECT_FALSE(v.has_previous());
  EXPECT_EQ(v.update(r, cv::Vec3d(0, 0, 1), 0).status, VelocityStatus::NoPrevious);
}

TEST(PoseVelocity, HalfTurnPerFrameIsFinite) {
  // A rotation of exactly π between frames: the log map's worst case.
  PoseVelocityEstimator v;
  v.update(cv::Matx33d::eye(), cv::Vec3d(0, 0, 1), 0);
  const PoseVelocity &out = v.update(active({0, kPi, 0}), cv::Vec3d(0, 0, 1), kFrameNs);
  expect_finite(out);
  EXPECT_NEAR(out.rotation_angle_rad, kPi, 1e-9);
  EXPECT_NEAR(cv::norm(out.angular_rad_s), kPi / (kFrameNs * 1e-9), 1e-6);
}

// --- the local fit (README.md, "Velocity you can feel") ----------------------

namespace {

// A known, varying motion: R(t) = exp(φ(t)·u)·exp(ω0·t)·R0 with
// φ = a·sin(2π f t), so ω(t) = φ'(t)·u + exp(φ(t)·u)·ω0 exactly; T(t) swings
// the same way, V(t) = V0 + b·2πf·cos(2π f t)·x̂.
struct Swing {
  cv::Vec3d w0{0.1, 0.2, 0.1}, u = cv::normalize(cv::Vec3d(1, 0, -1)), v0{0.01, 0, 0.03};
  double a = 0.04, b = 0.006, f_hz = 1.0;
  cv::Matx33d r0 = active({0.3, -0.2, 0.1});
  cv::Matx33d rotation(double t) const {
    return active(u * (a * std::sin(2 * kPi * f_hz * t))) * active(w0 * t) * r0;
  }
  cv::Vec3d translation(double t) const {
    return cv::Vec3d(0, 0, 0.45) + v0 * t + cv::Vec3d(b * std::sin(2 * kPi * f_hz * t), 0, 0);
  }
  cv::Vec3d w(double t) const {
    const double ph = 2 * kPi * f_hz * t;
    return u * (a * 2 * kPi * f_hz * std::cos(ph)) + active(u * (a * std::sin(ph))) * w0;
  }
  cv::Vec3d v(double t) const {
    return v0 + cv::Vec3d(b * 2 * kPi * f_hz * std::cos(2 * kPi * f_hz * t), 0, 0);
  }
};

struct Measured {
  double w_rms = 0, v_rms = 0;  // error against the truth delayed by the lag
  double w_lag = 0, v_lag = 0;  // frames: the delay that best aligns estimate and truth
};

// Feeds 600 frames at 30 fps of the swing with rotation noise σ_r (rad per
// axis) and translation noise σ_t (m) through the estimator.
Measured run_swing(const PoseVelocityOptions &o, double sigma_r, double sigma_t, unsigned seed,
                   bool swing = true) {
  Swing s;
  if (!swing) s.a = s.b = 0.0;
  std::mt19937 rng(seed);
  std::normal_distribution<double> nr(0.0, sigma_r), nt(0.0, sigma_t);
  PoseVelocityEstimator est(o);
  constexpr int kLags = 41;  // 0..4 frames, 0.1 steps
  std::vector<double> ew(kLags, 0.0), ev(kLags, 0.0);
  int n = 0;
  for (int k = 0; k < 600; ++k) {
    const double t = k / 30.0;
    const cv::Matx33d r = active(cv::Vec3d(nr(rng), nr(rng), nr(rng))) * s.rotation(t);
    const cv::Vec3d p = s.translation(t) + cv::Vec3d(nt(rng), nt(rng), nt(rng));
    const PoseVelocity &out = est.update(r, p, int64_t(std::llround(t * 1e9)));
    expect_finite(out);
    if (k < 40) continue;
    EXPECT_TRUE(out.valid());
    ++n;
    for (int d = 0; d < kLags; ++d) {
      ew[size_t(d)] += std::pow(cv::norm(out.angular_rad_s - s.w(t - 0.1 * d / 30.0)), 2);
      ev[size_t(d)] += std::pow(cv::norm(out.linear_m_s - s.v(t - 0.1 * d / 30.0)), 2);
    }
  }
  Measured m;
  const auto iw = std::min_element(ew.begin(), ew.end()),
             iv = std::min_element(ev.begin(), ev.end());
  m.w_lag = 0.1 * double(iw - ew.begin());
  m.v_lag = 0.1 * double(iv - ev.begin());
  m.w_rms = std::sqrt(*iw / n);
  m.v_rms = std::sqrt(*iv / n);
  return m;
}

PoseVelocityOptions window(int n, double lag) {
  PoseVelocityOptions o;
  o.window_frames = n;
  o.lag_frames = lag;
  return o;
}

}  // namespace

TEST(PoseVelocityFit, LagOfTheFitOnAVaryingTurn) {
  // Without noise, the lag is the one the README derives: the difference is
  // the chord, half a frame late; the quadratic fit over 10 poses read 1.5
  // frames back is 1.75 frames late at 1 Hz (1.5 for slower motion), and
  // the line over 5 poses is (5 − 1)/2 = 2 frames late at every frequency.
  const Measured diff = run_swing(window(2, 0), 0, 0, 1);
  EXPECT_NEAR(diff.w_lag, 0.5, 0.11);
  EXPECT_NEAR(diff.v_lag, 0.5, 0.11);
  const Measured fit = run_swing(PoseVelocityOptions(), 0, 0, 1);
  EXPECT_NEAR(fit.w_lag, 1.75, 0.11);
  EXPECT_NEAR(fit.v_lag, 1.75, 0.11);
  const Measured line = run_swing(window(5, 2.0), 0, 0, 1);
  EXPECT_NEAR(line.w_lag, 2.0, 0.11);
  EXPECT_NEAR(line.v_lag, 2.0, 0.11);
  // Once delayed, the fit follows the swing (amplitude a·2π = 0.25 rad/s)
  // to its gain at 1 Hz, 1.07 (the README; and the lag found to 0.1 frame).
  const double swing_rad_s = Swing().a * 2 * kPi;
  EXPECT_LT(fit.w_rms, 0.08 * swing_rad_s / std::sqrt(2.0));
  EXPECT_GT(fit.w_rms, 0.03 * swing_rad_s / std::sqrt(2.0));
  EXPECT_LT(line.w_rms, 0.03 * swing_rad_s / std::sqrt(2.0));  // gain 0.975
}

TEST(PoseVelocityFit, NoiseOfTheFitAgainstTheDifference) {
  // Pose noise σ = 2 mrad per axis and 0.2 mm: the difference's error is
  // √2·σ/Δt per component; the default fit's is 0.200 of it (README.md),
  // the line over 5 poses 0.224 of it. Over 4 seeds, on constant rates (on
  // the swing the fit's gain adds its part, checked above and below).
  double d_w = 0, d_v = 0, f_w = 0, f_v = 0, l_w = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const Measured d = run_swing(window(2, 0), 2e-3, 2e-4, seed, false);
    const Measured f = run_swing(PoseVelocityOptions(), 2e-3, 2e-4, seed, false);
    const Measured l = run_swing(window(5, 2.0), 2e-3, 2e-4, seed, false);
    d_w += d.w_rms, d_v += d.v_rms, f_w += f.w_rms, f_v += f.v_rms, l_w += l.w_rms;
    // With the noise, on the swing: still ≤ 2 frames late, error ≤ 1/4 of the difference's.
    const Measured ds = run_swing(window(2, 0), 2e-3, 2e-4, seed);
    const Measured fs = run_swing(PoseVelocityOptions(), 2e-3, 2e-4, seed);
    EXPECT_LE(fs.w_lag, 2.0);
    EXPECT_LE(fs.v_lag, 2.0);
    EXPECT_LT(fs.w_rms, 0.25 * ds.w_rms);
    EXPECT_LT(fs.v_rms, 0.3 * ds.v_rms);
  }
  const double expected = std::sqrt(3.0 * 2.0) * 2e-3 * 30.0;  // 3 axes of √2·σ/Δt
  EXPECT_NEAR(d_w / 4, expected, 0.1 * expected);
  EXPECT_NEAR(f_w / d_w, 0.200, 0.03);
  EXPECT_NEAR(f_v / d_v, 0.200, 0.03);
  EXPECT_NEAR(l_w / d_w, 0.224, 0.03);
}

TEST(PoseVelocityFit, ExactForConstantRatesWithJitteredTimesAndFastTurns) {
  // Constant ω and V: the fit is exact whatever the frame times (jittered
  // PTS, a dropped frame) and however fast the turn (at 20 rad/s ten poses
  // span 6 rad: the log map would wrap, the window shortens instead).
  for (const double rate : {0.5, 20.0}) {
    const cv::Vec3d w = cv::normalize(cv::Vec3d(0.3, -1, 0.4)) * rate, v(0.1, -0.05, 0.2);
    PoseVelocityEstimator est;
    std::mt19937 rng(3);
    std::uniform_int_distribution<int64_t> jitter(-4000000, 4000000);
    int max_fitted = 0;
    for (int k = 0; k < 40; ++k) {
      if (k == 17) continue;  // a dropped frame
      const int64_t t_ns = k * kFrameNs + jitter(rng);
      const double t = t_ns * 1e-9;
      const PoseVelocity &out =
          est.update(active(w * t) * active({0.2, 0.1, 0}), cv::Vec3d(0, 0, 0.5) + v * t, t_ns);
      if (k == 0) continue;
      ASSERT_TRUE(out.valid());
      max_fitted = std::max(max_fitted, out.n_fitted);
      EXPECT_LT(cv::norm(out.angular_rad_s - w), 1e-6 * rate) << rate << " frame " << k;
      EXPECT_LT(cv::norm(out.linear_m_s - v), 1e-6) << rate << " frame " << k;
    }
    EXPECT_EQ(max_fitted, rate < 1 ? 10 : 4) << rate;  // 2.5 rad / (20 rad/s · 33 ms) + 1
  }
}

TEST(PoseVelocityFit, RestartsAfterAGapAndEulerModeFitsToo) {
  PoseVelocityEstimator est;
  const cv::Vec3d w(0, 0.3, 0);
  for (int k = 0; k < 12; ++k) est.update(active(w * (k / 30.0)), cv::Vec3d(0, 0, 1), k * kFrameNs);
  EXPECT_EQ(est.last().n_fitted, 10);
  EXPECT_EQ(est.update(cv::Matx33d::eye(), cv::Vec3d(0, 0, 1), 12 * kFrameNs + 600000000).status,
            VelocityStatus::GapTooLong);
  const PoseVelocity &after =
      est.update(active(w * (1 / 30.0)), cv::Vec3d(0, 0, 1), 13 * kFrameNs + 600000000);
  ASSERT_TRUE(after.valid());
  EXPECT_EQ(after.n_fitted, 2);  // nothing from before the gap
  EXPECT_LT(cv::norm(after.angular_rad_s - w), 1e-6);
  // Near the identity the Euler mode's fit agrees with the log map's.
  PoseVelocityEstimator rel, eul(mode(AngularVelocityMode::EulerDifference));
  const cv::Vec3d w2(0.2, 0.1, -0.3);
  for (int k = 0; k < 12; ++k) {
    const cv::Matx33d r = active(w2 * (k * 1e-3));
    rel.update(r, cv::Vec3d(0, 0, 1), k * kFrameNs);
    eul.update(r, cv::Vec3d(0, 0, 1), k * kFrameNs);
  }
  EXPECT_EQ(eul.last().n_fitted, 10);
  EXPECT_LT(cv::norm(eul.last().angular_rad_s - rel.last().angular_rad_s),
            2e-3 * cv::norm(rel.last().angular_rad_s));
}

// The optional 1€ stage (options' linear_filter, angular_filter): off by
// default (the velocity passes through), on it smooths the difference's
// noise, and it starts anew after a restart (the first velocity after a gap
// is the measured one, not pulled toward the old).
TEST(PoseVelocityFilter, OffByDefaultSmoothsWhenOnAndRestartsAfterAGap) {
  PoseVelocityOptions raw = window(2, 0), filtered = raw;
  filtered.angular_filter = OneEuroOptions{1.0, 0.0, 1.0};
  filtered.linear_filter = OneEuroOptions{1.0, 0.0, 1.0};
  const PoseVelocityOptions defaults;
  EXPECT_EQ(defaults.angular_filter.min_cutoff_hz, 0.0);
  EXPECT_EQ(defaults.linear_filter.min_cutoff_hz, 0.0);
  PoseVelocityEstimator a(raw), b(filtered);
  std::mt19937 gen(5);
  std::normal_distribution<double> noise(0.0, 2e-3);
  const cv::Vec3d w_true(0.0, 0.3, 0.0);  // rad/s
  double err_a = 0, err_b = 0;
  int n = 0;
  int64_t t = 0;
  for (int f = 0; f < 120; ++f, t += kFrameNs) {
    const cv::Vec3d rvec =
        w_true * (1e-9 * double(t)) + cv::Vec3d(noise(gen), noise(gen), noise(gen));
    const PoseVelocity va = a.update(active(rvec), cv::Vec3d(0, 0, 0.5), t);
    const PoseVelocity vb = b.update(active(rvec), cv::Vec3d(0, 0, 0.5), t);
    if (f < 30 || !va.valid()) continue;  // past the filter's settling
    err_a += cv::norm(va.angular_rad_s - w_true);
    err_b += cv::norm(vb.angular_rad_s - w_true);
    ++n;
  }
  ASSERT_GT(n, 80);
  EXPECT_LT(err_b, 0.5 * err_a) << "the 1 Hz stage did not smooth";
  // A gap: both restart; the first velocity after it is the same measurement.
  t += 10 * PoseVelocityOptions().max_gap_ns;
  for (int f = 0; f < 2; ++f, t += kFrameNs) {
    const cv::Vec3d rvec(0.0, 2.0 + 0.05 * f, 0.0);
    const PoseVelocity va = a.update(active(rvec), cv::Vec3d(0, 0, 0.5), t);
    const PoseVelocity vb = b.update(active(rvec), cv::Vec3d(0, 0, 0.5), t);
    EXPECT_EQ(va.status, vb.status);
    if (f == 1) {
      ASSERT_TRUE(vb.valid());
      EXPECT_NEAR(cv::norm(vb.angular_rad_s - va.angular_rad_s), 0.0, 1e-12);
    }
  }
}
