// Gain laws of thesis 3.1.4 against the thesis's own figure points.
#include "gain/gain_law.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using haptic::arctan_gain;
using haptic::GainController;
using haptic::GainLaw;
using haptic::GainSettings;
using haptic::linear_gain;
using haptic::RunningVmax;

namespace {
constexpr double kJnd = 0.07;  // force JND ≈ 7 % (Jones 1989, force discrimination)
}

// Fig. 12: at V1 = 200 and V2 = 400 px/s, α = 0.1 saturates (the change is not
// felt), α = 0.001 is weak, α = 0.01 gives a felt change with a strong force.
TEST(ArctanGain, ThesisFigure12Points) {
  const double fmax = 1.0;
  // (2/π)·atan(αV), values worked out by hand.
  EXPECT_NEAR(arctan_gain(200, fmax, 0.1), 0.968195, 1e-6);    // atan(20)
  EXPECT_NEAR(arctan_gain(400, fmax, 0.1), 0.984088, 1e-6);    // atan(40)
  EXPECT_NEAR(arctan_gain(200, fmax, 0.01), 0.704833, 1e-6);   // atan(2)
  EXPECT_NEAR(arctan_gain(400, fmax, 0.01), 0.844042, 1e-6);   // atan(4)
  EXPECT_NEAR(arctan_gain(200, fmax, 0.001), 0.125666, 1e-6);  // atan(0.2)
  EXPECT_NEAR(arctan_gain(400, fmax, 0.001), 0.242238, 1e-6);  // atan(0.4)

  auto relative_change = [&](double alpha) {
    const double f1 = arctan_gain(200, fmax, alpha), f2 = arctan_gain(400, fmax, alpha);
    return (f2 - f1) / f1;
  };
  EXPECT_LT(relative_change(0.1), kJnd);                  // saturated: the doubling is not felt
  EXPECT_GT(relative_change(0.01), kJnd);                 // felt
  EXPECT_LT(arctan_gain(400, fmax, 0.001), 0.25 * fmax);  // weak even at 400 px/s
  EXPECT_GT(arctan_gain(200, fmax, 0.01), 0.5 * fmax);    // strong already at 200 px/s
}

TEST(ArctanGain, OddThroughOriginBounded) {
  EXPECT_EQ(arctan_gain(0.0, 2.0, 0.01), 0.0);
  for (double v : {1e-9, 1.0, 37.5, 400.0, 1e9}) {
    EXPECT_DOUBLE_EQ(arctan_gain(-v, 2.0, 0.01), -arctan_gain(v, 2.0, 0.01));
    EXPECT_LE(std::abs(arctan_gain(v, 2.0, 0.01)), 2.0);
    EXPECT_LE(std::abs(arctan_gain(v, 2.0, 1e6)), 2.0);
  }
  EXPECT_EQ(arctan_gain(std::numeric_limits<double>::quiet_NaN(), 2.0, 0.01), 0.0);
  EXPECT_EQ(arctan_gain(100.0, 2.0, 0.0), 0.0);  // α = 0: no force, never NaN
}

TEST(LinearGain, ZeroVmaxGivesZeroNotNaN) {
  EXPECT_EQ(linear_gain(0.0, 2.0, 0.0), 0.0);
  EXPECT_EQ(linear_gain(5.0, 2.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(linear_gain(50.0, 2.0, 100.0), 1.0);  // k = 2/100 N per px/s
  EXPECT_DOUBLE_EQ(linear_gain(100.0, 2.0, 100.0), 2.0);
}

TEST(RunningVmax, KeepsTheLargestSoFarAndResets) {
  RunningVmax m;
  EXPECT_EQ(m.value(), 0.0);
  EXPECT_EQ(m.update(10.0), 10.0);
  EXPECT_EQ(m.update(3.0), 10.0);
  EXPECT_EQ(m.update(std::numeric_limits<double>::infinity()), 10.0);
  EXPECT_EQ(m.update(std::numeric_limits<double>::quiet_NaN()), 10.0);
  EXPECT_EQ(m.update(25.0), 25.0);
  m.reset();
  EXPECT_EQ(m.value(), 0.0);
  EXPECT_EQ(m.update(1.0), 1.0);
}

TEST(GainController, LinearLawFollowsRunningMaximum) {
  GainController c;
  GainSettings s;
  s.law = GainLaw::Linear;
  s.fmax_n = 2.0;
  // First sample defines Vmax: full force along its direction, eq. (3)-(5).
  cv::Vec3d f = c.force({30, 40, 0}, s);
  EXPECT_NEAR(cv::norm(f), 2.0, 1e-12);
  EXPECT_NEAR(f[0], 1.2, 1e-12);
  EXPECT_NEAR(f[1], 1.6, 1e-12);
  // Half the speed later: half the force.
  f = c.force({15, 20, 0}, s);
  EXPECT_NEAR(cv::norm(f), 1.0, 1e-12);
  // A huge jump raises Vmax: force never exceeds fmax.
  f = c.force({1e9, 0, 0}, s);
  EXPECT_NEAR(cv::norm(f), 2.0, 1e-9);
  f = c.force({50, 0, 0}, s);
  EXPECT_NEAR(f[0], 2.0 * 50 / 1e9, 1e-15);
  c.reset();
  EXPECT_EQ(c.vmax(), 0.0);
  // No motion at all: zero force.
  f = c.force({0, 0, 0}, s);
  EXPECT_EQ(cv::norm(f), 0.0);
}

TEST(GainController, ArctanKeepsDirectionOnMagnitude) {
  GainController c;
  GainSettings s;  // arctan, α = 0.01
  s.fmax_n = 1.0;
  const cv::Vec3d v(120, -160, 0);  // |V| = 200 px/s
  const cv::Vec3d f = c.force(v, s);
  EXPECT_NEAR(cv::norm(f), arctan_gain(200, 1.0, 0.01), 1e-12);
  EXPECT_NEAR(f[0] / f[1], v[0] / v[1], 1e-12);
}

TEST(GainController, PerAxisIsClampedToFmax) {
  GainController c;
  GainSettings s;
  s.per_axis = true;
  s.fmax_n = 1.0;
  s.alpha = 1e6;  // every component saturates near fmax
  const cv::Vec3d f = c.force({500, 500, 0}, s);
  EXPECT_LE(cv::norm(f), 1.0 + 1e-12);
  EXPECT_NEAR(f[0], f[1], 1e-12);  // clamp by scaling keeps direction
  EXPECT_NEAR(c.force({200, 0, 0}, {GainLaw::Arctan, true, 1.0, 0.01, 0.05, 0.01})[0],
              arctan_gain(200, 1.0, 0.01), 1e-12);
}

TEST(GainController, TorqueHasItsOwnMaximum) {
  GainController c;
  GainSettings s;
  s.law = GainLaw::Linear;
  s.tau_max_nm = 0.05;
  s.fmax_n = 2.0;
  c.force({100, 0, 0}, s);
  const cv::Vec3d t = c.torque({0, 0, 0.5}, s);  // eq. (37)/(39): first ω sets ωmax
  EXPECT_NEAR(t[2], 0.05, 1e-12);
  EXPECT_EQ(c.vmax(), 100.0);
  EXPECT_EQ(c.wmax(), 0.5);
}

TEST(GainController, NonFiniteInputGivesZero) {
  GainController c;
  GainSettings s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(cv::norm(c.force({nan, 1, 0}, s)), 0.0);
  s.fmax_n = 0.0;
  EXPECT_EQ(cv::norm(c.force({100, 1, 0}, s)), 0.0);
}

TEST(CameraToDevice, ImageDownIsDeviceDown) {
  // Image y grows downwards; device y grows upwards: image motion down is −y.
  const cv::Vec3d d = haptic::camera_to_device({3, 4, 5});
  EXPECT_EQ(d, cv::Vec3d(3, -4, -5));
}

TEST(ImageMotionToLaw, IsReferenceHeightOverFrameHeight) {
  using haptic::image_motion_to_law;
  EXPECT_EQ(GainSettings{}.reference_height_px, 480);
  EXPECT_DOUBLE_EQ(image_motion_to_law(480, 480), 1.0);  // the default is identity at 480 lines
  EXPECT_DOUBLE_EQ(image_motion_to_law(480, 240), 2.0);
  EXPECT_DOUBLE_EQ(image_motion_to_law(480, 960), 0.5);
  EXPECT_DOUBLE_EQ(image_motion_to_law(480, 576), 480.0 / 576.0);
  EXPECT_DOUBLE_EQ(image_motion_to_law(720, 2160), 1.0 / 3.0);
}

TEST(ImageMotionToLaw, ZeroReferenceOrUnknownHeightIsRawPixels) {
  using haptic::image_motion_to_law;
  EXPECT_EQ(image_motion_to_law(0, 1080), 1.0);   // reference-height=0: px/s of the frame at hand
  EXPECT_EQ(image_motion_to_law(-5, 1080), 1.0);  // nonsense reference: raw
  EXPECT_EQ(image_motion_to_law(480, 0), 1.0);    // caps without a height
  EXPECT_EQ(image_motion_to_law(480, -1), 1.0);
}

TEST(ImageMotionToLaw, SameSceneGivesSameArctanForceAtAnyHeight) {
  // A pan across a fifth of the frame height per second, seen at three sizes.
  GainSettings s;
  const double f480 = cv::norm(GainController().force({0.2 * 480, 0, 0}, s));
  for (int h : {240, 576, 960, 2160}) {
    const double v_px_s = 0.2 * h;
    const double scaled = v_px_s * haptic::image_motion_to_law(s.reference_height_px, h);
    EXPECT_NEAR(cv::norm(GainController().force({scaled, 0, 0}, s)), f480, 1e-12) << h;
    // Raw px/s: the taller frame feels stronger, the thing the factor removes.
    const double raw = cv::norm(GainController().force({v_px_s, 0, 0}, s));
    if (h > 480) {
      EXPECT_GT(raw, f480 * 1.05) << h;
    } else {
      EXPECT_LT(raw, f480 * 0.95) << h;
    }
  }
}

TEST(ImageMotionToLaw, LinearLawIsScaleFreeInSizeAndDirection) {
  // F = (Fmax / Vmax(T))·V: a constant factor on every V cancels.
  GainSettings s;
  s.law = GainLaw::Linear;
  GainController raw, scaled;
  const double k = haptic::image_motion_to_law(480, 1152);
  for (const cv::Vec3d &v : {cv::Vec3d(30, -40, 0), cv::Vec3d(-10, 5, 0), cv::Vec3d(60, 80, 0)}) {
    const cv::Vec3d a = raw.force(v, s), b = scaled.force(v * k, s);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-12);
  }
}

// Confidence scales the felt force (gain_law.h): the arctan law's force
// times c, direction kept; c = 0 or NaN gives nothing; out of range clamps.
TEST(GainController, ConfidenceScalesTheArctanForce) {
  GainController g;
  GainSettings s;
  const cv::Vec3d v(1500, -800, 0);
  const cv::Vec3d full = g.force(v, s);
  const cv::Vec3d part = g.force(v, s, 0.25);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(part[i], 0.25 * full[i], 1e-12);
  EXPECT_GT(cv::norm(full), 0.9 * s.fmax_n) << "the law alone nearly saturates";
  EXPECT_LT(cv::norm(part), 0.3 * s.fmax_n);
  EXPECT_EQ(cv::norm(g.force(v, s, 0.0)), 0.0);
  EXPECT_EQ(cv::norm(g.force(v, s, std::numeric_limits<double>::quiet_NaN())), 0.0);
  EXPECT_EQ(g.force(v, s, 7.0), full);
  EXPECT_EQ(cv::norm(g.force(v, s, -1.0)), 0.0);
}

// The linear law's running maximum sees c·|V|: an untrusted spike neither
// drives the device hard nor mutes the trusted motion after it.
TEST(GainController, ConfidenceKeepsUntrustedSpeedsOutOfVmax) {
  GainSettings s;
  s.law = GainLaw::Linear;
  s.fmax_n = 1.0;
  GainController g;
  EXPECT_NEAR(g.force({100, 0, 0}, s)[0], 1.0, 1e-12);         // Vmax(T) = 100
  EXPECT_NEAR(g.force({2000, 0, 0}, s, 0.04)[0], 0.8, 1e-12);  // c|V| = 80 < 100
  EXPECT_DOUBLE_EQ(g.vmax(), 100.0);
  EXPECT_NEAR(g.force({50, 0, 0}, s)[0], 0.5, 1e-12) << "not muted by the spike";
  // A trusted faster motion still raises it; |F| ≤ Fmax at any confidence.
  EXPECT_NEAR(g.force({400, 0, 0}, s, 0.5)[0], 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.vmax(), 200.0);
  EXPECT_LE(cv::norm(g.force({1e6, 0, 0}, s, 1.0)), 1.0 + 1e-12);
  // Torque likewise.
  const cv::Vec3d t = g.torque({0, 0, 100}, GainSettings{}, 0.5);
  const cv::Vec3d t1 = GainController().torque({0, 0, 100}, GainSettings{});
  EXPECT_NEAR(t[2], 0.5 * t1[2], 1e-12);
}
