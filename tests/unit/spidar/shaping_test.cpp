// The target shaper and the stop ramp against time given as numbers (ns),
// no clock and no sleeps: the linear ramp over smoothing_ms, retargeting
// mid-ramp, the watchdog and its re-arming, the stop ramp to minimum.
#include "spidar/shaping.h"

#include <gtest/gtest.h>

namespace haptic::spidar {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kT0 = 5'000'000'000;  // any CLOCK_MONOTONIC time

Wrench force(double x, double y, double z) {
  Wrench w;
  w.force_n = cv::Vec3d(x, y, z);
  return w;
}

TEST(TargetShaper, RampsLinearlyToANewTargetOverSmoothing) {
  TargetShaper s(40.0, 250.0);
  s.reset(kT0);
  EXPECT_EQ(s.at(kT0).force_n, cv::Vec3d(0, 0, 0));
  s.take(force(4, 0, -2), kT0);
  EXPECT_EQ(s.at(kT0).force_n, cv::Vec3d(0, 0, 0));
  EXPECT_NEAR(s.at(kT0 + 10 * kMs).force_n[0], 1.0, 1e-12);
  EXPECT_NEAR(s.at(kT0 + 20 * kMs).force_n[2], -1.0, 1e-12);
  EXPECT_EQ(s.at(kT0 + 40 * kMs).force_n, cv::Vec3d(4, 0, -2));
  EXPECT_EQ(s.at(kT0 + 200 * kMs).force_n, cv::Vec3d(4, 0, -2));
  EXPECT_FALSE(s.watchdog_active());
}

TEST(TargetShaper, ANewTargetMidRampStartsFromWhereTheWrenchStands) {
  TargetShaper s(40.0, 250.0);
  s.reset(kT0);
  s.take(force(4, 0, 0), kT0);
  EXPECT_NEAR(s.at(kT0 + 20 * kMs).force_n[0], 2.0, 1e-12);
  s.take(force(-2, 0, 0), kT0 + 20 * kMs);  // no jump: from 2 N, not from 4 N or 0
  EXPECT_NEAR(s.at(kT0 + 20 * kMs).force_n[0], 2.0, 1e-12);
  EXPECT_NEAR(s.at(kT0 + 40 * kMs).force_n[0], 0.0, 1e-12);
  EXPECT_NEAR(s.at(kT0 + 60 * kMs).force_n[0], -2.0, 1e-12);
}

TEST(TargetShaper, TorqueIsShapedLikeForce) {
  TargetShaper s(10.0, 250.0);
  s.reset(kT0);
  Wrench w;
  w.torque_nm = cv::Vec3d(0, 0.05, 0);
  s.take(w, kT0);
  EXPECT_NEAR(s.at(kT0 + 5 * kMs).torque_nm[1], 0.025, 1e-15);
  EXPECT_EQ(s.at(kT0 + 10 * kMs).torque_nm, w.torque_nm);
}

TEST(TargetShaper, NoSmoothingStepsAtOnce) {
  TargetShaper s(0.0, 250.0);
  s.reset(kT0);
  s.take(force(0, 3, 0), kT0 + kMs);
  EXPECT_EQ(s.at(kT0 + kMs).force_n, cv::Vec3d(0, 3, 0));
}

TEST(TargetShaper, WatchdogRampsToZeroWhenTargetsStop) {
  TargetShaper s(10.0, 100.0);
  s.reset(kT0);
  s.take(force(0, 5, 0), kT0);
  EXPECT_EQ(s.at(kT0 + 100 * kMs).force_n, cv::Vec3d(0, 5, 0));  // 100 ms: not yet
  EXPECT_FALSE(s.watchdog_active());
  const int64_t trip = kT0 + 101 * kMs;
  EXPECT_EQ(s.at(trip).force_n, cv::Vec3d(0, 5, 0));  // tripped, ramp starts here
  EXPECT_TRUE(s.watchdog_active());
  EXPECT_EQ(s.watchdog_trips(), 1u);
  // The ramp down takes max(smoothing, 50 ms): 50 ms here, not 10.
  EXPECT_NEAR(s.at(trip + 25 * kMs).force_n[1], 2.5, 1e-12);
  EXPECT_EQ(s.at(trip + 50 * kMs).force_n, cv::Vec3d(0, 0, 0));
  EXPECT_EQ(s.at(trip + 10'000 * kMs).force_n, cv::Vec3d(0, 0, 0));
  EXPECT_EQ(s.watchdog_trips(), 1u);  // counted once per stall
}

TEST(TargetShaper, WatchdogRampIsSmoothingWhenLonger) {
  TargetShaper s(80.0, 100.0);
  s.reset(kT0);
  s.take(force(8, 0, 0), kT0);
  const int64_t trip = kT0 + 101 * kMs;
  s.at(trip);
  EXPECT_NEAR(s.at(trip + 40 * kMs).force_n[0], 4.0, 1e-12);
  EXPECT_EQ(s.at(trip + 80 * kMs).force_n, cv::Vec3d(0, 0, 0));
}

TEST(TargetShaper, AFreshTargetReArmsTheWatchdog) {
  TargetShaper s(10.0, 100.0);
  s.reset(kT0);
  s.take(force(1, 0, 0), kT0);
  s.at(kT0 + 150 * kMs);
  ASSERT_TRUE(s.watchdog_active());
  s.take(force(2, 0, 0), kT0 + 300 * kMs);
  EXPECT_FALSE(s.watchdog_active());
  EXPECT_EQ(s.at(kT0 + 310 * kMs).force_n, cv::Vec3d(2, 0, 0));
  EXPECT_FALSE(s.watchdog_active());
  s.at(kT0 + 411 * kMs);
  EXPECT_TRUE(s.watchdog_active());
  EXPECT_EQ(s.watchdog_trips(), 2u);
}

TEST(TargetShaper, WatchdogOnZeroTargetIsNoTrip) {
  // Paused streams send zero (set_zero()): the watchdog then takes nothing away.
  TargetShaper s(10.0, 100.0);
  s.reset(kT0);
  s.at(kT0 + 500 * kMs);
  EXPECT_TRUE(s.watchdog_active());
  EXPECT_EQ(s.watchdog_trips(), 0u);
  EXPECT_EQ(s.shaped().force_n, cv::Vec3d(0, 0, 0));
}

TEST(StopRamp, TensionsGoToMinimumOverTheRamp) {
  StopRamp r(30.0, 0.3);
  EXPECT_FALSE(r.active());
  Tensions from;
  for (int i = 0; i < kStrings; ++i) from[i] = 0.3 + 3.0 * i;
  r.begin(from, kT0);
  EXPECT_TRUE(r.active());
  bool done = true;
  const Tensions t0 = r.at(kT0, &done);
  EXPECT_FALSE(done);
  for (int i = 0; i < kStrings; ++i) EXPECT_DOUBLE_EQ(t0[i], from[i]);
  const Tensions mid = r.at(kT0 + 15 * kMs, &done);
  EXPECT_FALSE(done);
  for (int i = 0; i < kStrings; ++i) EXPECT_NEAR(mid[i], 0.3 + 1.5 * i, 1e-12) << i;
  const Tensions end = r.at(kT0 + 30 * kMs, &done);
  EXPECT_TRUE(done);
  for (int i = 0; i < kStrings; ++i) EXPECT_DOUBLE_EQ(end[i], 0.3) << i;
  r.at(kT0 + 1000 * kMs, &done);
  EXPECT_TRUE(done);
}

TEST(StopRamp, NoRampIsDoneAtOnce) {
  StopRamp r(0.0, 0.5);
  Tensions from;
  from.fill(12.0);
  r.begin(from, kT0);
  bool done = false;
  const Tensions t = r.at(kT0, &done);
  EXPECT_TRUE(done);
  for (double v : t) EXPECT_DOUBLE_EQ(v, 0.5);
}

}  // namespace
}  // namespace haptic::spidar
