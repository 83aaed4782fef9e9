// The 1 kHz servo against the simulated controller, in real time: stats,
// the force the simulated grip feels against the target, stop() leaving
// minimum tension, stiff hands, clamping, NaN rejection, watchdog, failures.
#include "spidar/servo.h"
#include "spidar/sim_controller.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <new>
#include <thread>

// Counts every heap allocation in this test program, to show that the servo
// loop makes none per tick. (GCC flags free() in a replaced operator delete
// once it inlines both; they do match here.)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<long> g_allocations{0};
void *operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void *p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void *p) noexcept {
  std::free(p);
}
void operator delete(void *p, std::size_t) noexcept {
  std::free(p);
}

namespace haptic::spidar {
namespace {

using namespace std::chrono_literals;

struct Rig {
  SimController *sim = nullptr;
  std::unique_ptr<Servo> servo;
};

Rig make_rig(SimConfig sim_cfg = {}, ServoConfig cfg = {}) {
  Rig rig;
  auto sim = std::make_unique<SimController>(std::move(sim_cfg));
  rig.sim = sim.get();
  rig.servo = std::make_unique<Servo>(std::move(sim), cfg);
  return rig;
}

SimConfig held_hand(double k = 2000) {
  SimConfig s;
  s.hand_stiffness_n_m = k;
  s.hand_damping_n_s_m = 2 * std::sqrt(k * s.grip_mass_kg);
  s.hand_rot_stiffness_nm_rad = 2.0;
  s.hand_rot_damping_nm_s_rad = 0.02;
  return s;
}

// Holds a target for `d`, re-sending at 30 Hz like a video stream would.
void hold(Servo &servo, const cv::Vec3d &f, const cv::Vec3d &t, std::chrono::milliseconds d) {
  const auto end = std::chrono::steady_clock::now() + d;
  while (std::chrono::steady_clock::now() < end) {
    servo.set_target(f, t, Servo::now_ns());
    std::this_thread::sleep_for(33ms);
  }
}

TEST(Servo, RunsAtRateWithSaneStats) {
  Rig rig = make_rig(held_hand());
  std::string error;
  ASSERT_TRUE(rig.servo->start(&error)) << error;
  EXPECT_TRUE(rig.servo->grip().valid);
  hold(*rig.servo, cv::Vec3d(1, 0, 0), cv::Vec3d(0, 0, 0), 1500ms);
  const ServoStats s = rig.servo->stats();
  rig.servo->stop();
  EXPECT_TRUE(s.running);
  EXPECT_GT(s.ticks, 1300u);
  EXPECT_LT(s.ticks, 1700u);
  EXPECT_NEAR(s.rate_hz, 1000.0, 20.0);
  EXPECT_GT(s.period_error_p50_ns, 0);
  EXPECT_LT(s.period_error_p50_ns, 200'000);
  EXPECT_LE(s.period_error_p50_ns, s.period_error_p99_ns);
  EXPECT_LE(s.period_error_p99_ns, s.period_error_max_ns + 1000);
  EXPECT_EQ(s.qp_failures, 0u);
  EXPECT_EQ(s.transport_errors, 0u);
  EXPECT_EQ(s.rejected_targets, 0u);
  EXPECT_GT(s.accepted_targets, 30u);
  EXPECT_GT(s.latency_max_ns, 0);
  EXPECT_LT(s.latency_p50_ns, 2'000'000);
  EXPECT_LT(s.pose_residual_m, 1e-4);
  EXPECT_FALSE(rig.servo->failure().has_value());
  EXPECT_FALSE(rig.servo->stats().running);
  RecordProperty("realtime", s.realtime ? "yes" : "no");
}

TEST(Servo, NoHeapAllocationPerTick) {
  Rig rig = make_rig(held_hand());
  ASSERT_TRUE(rig.servo->start(nullptr));
  rig.servo->set_target(cv::Vec3d(2, 0, 1), cv::Vec3d(0, 0.02, 0), 0);
  std::this_thread::sleep_for(50ms);
  const long before = g_allocations.load();
  const uint64_t ticks_before = rig.servo->stats().ticks;
  for (int i = 0; i < 10; ++i) {
    rig.servo->set_target(cv::Vec3d(2, 0, i * 0.1), cv::Vec3d(0, 0.02, 0), 0);
    (void)rig.servo->grip();
    std::this_thread::sleep_for(30ms);
  }
  const long allocations = g_allocations.load() - before;
  const uint64_t ticks = rig.servo->stats().ticks - ticks_before;
  rig.servo->stop();
  EXPECT_GT(ticks, 200u);
  EXPECT_EQ(allocations, 0) << "over " << ticks << " ticks";
}

TEST(Servo, GripForceFollowsTarget) {
  ServoConfig cfg;
  cfg.smoothing_ms = 20;
  // The Springhead weights, whose shortfall the residual must account for
  // (ServoConfig{} uses accurate(): ServoTick.StringsPullWhatTheQpPlanned).
  cfg.weights = TensionWeights::spec();
  Rig rig = make_rig(held_hand(), cfg);
  ASSERT_TRUE(rig.servo->start(nullptr));
  const cv::Vec3d zero(0, 0, 0);
  for (const auto &[f, t] :
       {std::pair{cv::Vec3d(3, -2, 1), zero}, std::pair{cv::Vec3d(-4, 0, 2), zero},
        std::pair{cv::Vec3d(0, 5, 0), cv::Vec3d(0, 0.05, 0)}}) {
    hold(*rig.servo, f, t, 300ms);
    const ServoStats s = rig.servo->stats();
    const SimSnapshot sim = rig.sim->snapshot();
    // The shaped target has arrived.
    EXPECT_LT(cv::norm(s.target_force_n - f), 1e-9) << f;
    // What the strings do to the simulated grip is what the QP planned at the
    // estimated pose, up to DA quantisation and pose error...
    EXPECT_LT(cv::norm(sim.string_force_n - s.applied_force_n), 0.05) << f;
    EXPECT_LT(cv::norm(sim.string_torque_nm - s.applied_torque_nm), 2e-3) << f;
    // ...and it misses the target by no more than the residual the QP reports.
    EXPECT_LT(cv::norm(sim.string_force_n - f), s.qp_force_residual_n + 0.05) << f;
    EXPECT_LT(cv::norm(sim.string_torque_nm - t), s.qp_torque_residual_nm + 2e-3) << f;
    // spec() costs some force (s = 0.3), but it points the right way.
    EXPECT_GT(sim.string_force_n.dot(f) / (cv::norm(f) * cv::norm(sim.string_force_n)), 0.98);
  }
  rig.servo->stop();
}

TEST(Servo, DefaultWeightsReproduceTheTarget) {
  ServoConfig cfg;  // TensionWeights::accurate()
  cfg.smoothing_ms = 20;
  Rig rig = make_rig(held_hand(), cfg);
  ASSERT_TRUE(rig.servo->start(nullptr));
  const cv::Vec3d f(3, -2, 1);
  hold(*rig.servo, f, cv::Vec3d(0, 0, 0), 300ms);
  const ServoStats s = rig.servo->stats();
  const SimSnapshot sim = rig.sim->snapshot();
  rig.servo->stop();
  EXPECT_LT(s.qp_force_residual_n, 1e-3);
  EXPECT_LT(cv::norm(sim.string_force_n - f), 0.05);
}

TEST(Servo, TargetStepIsRampedOverSmoothing) {
  ServoConfig cfg;
  cfg.smoothing_ms = 40;
  Rig rig = make_rig(held_hand(), cfg);
  ASSERT_TRUE(rig.servo->start(nullptr));
  rig.servo->set_target(cv::Vec3d(4, 0, 0), cv::Vec3d(0, 0, 0), 0);
  std::this_thread::sleep_for(15ms);
  const double mid = rig.servo->stats().target_force_n[0];
  std::this_thread::sleep_for(60ms);
  const double end = rig.servo->stats().target_force_n[0];
  rig.servo->stop();
  EXPECT_GT(mid, 0.5);
  EXPECT_LT(mid, 3.5);
  EXPECT_DOUBLE_EQ(end, 4.0);
}

TEST(Servo, StopLeavesMinimumTensionOnTheWire) {
  ServoConfig cfg;
  Rig rig = make_rig(held_hand(), cfg);
  ASSERT_TRUE(rig.servo->start(nullptr));
  hold(*rig.servo, cv::Vec3d(0, -6, 3), cv::Vec3d(0, 0, 0), 200ms);
  EXPECT_GT(rig.sim->snapshot().tension_n[0] + rig.sim->snapshot().tension_n[3], 1.0);
  rig.servo->stop();
  const SimSnapshot s = rig.sim->snapshot();
  const int16_t da_min = tension_to_da(cfg.tension_min_n, cfg.frame.volts_per_newton);
  for (int i = 0; i < kStrings; ++i) EXPECT_EQ(s.da[i], da_min) << i;
  EXPECT_FALSE(rig.servo->running());
  rig.servo->stop();  // idempotent
}

TEST(Servo, StiffHandTenKiloNewtonPerMetreStable) {
  Rig rig = make_rig(held_hand(10000));
  ASSERT_TRUE(rig.servo->start(nullptr));
  hold(*rig.servo, cv::Vec3d(8, 0, -5), cv::Vec3d(0, 0, 0), 500ms);
  hold(*rig.servo, cv::Vec3d(-8, 3, 0), cv::Vec3d(0, 0, 0), 300ms);
  const SimSnapshot sim = rig.sim->snapshot();
  const GripState g = rig.servo->grip();
  const ServoStats s = rig.servo->stats();
  rig.servo->stop();
  EXPECT_LT(cv::norm(sim.grip.position_m), 2e-3);
  EXPECT_LT(cv::norm(sim.velocity_m_s), 0.05);
  EXPECT_LT(cv::norm(g.position_m - sim.grip.position_m), 1e-4);
  EXPECT_EQ(s.qp_failures, 0u);
  EXPECT_LT(cv::norm(sim.string_force_n - cv::Vec3d(-8, 3, 0)), s.qp_force_residual_n + 0.05);
}

TEST(Servo, HugeTargetClampedDirectionKept) {
  ServoConfig cfg;
  cfg.fmax_n = 6;
  cfg.taumax_nm = 0.1;
  Rig rig = make_rig(held_hand(), cfg);
  ASSERT_TRUE(rig.servo->start(nullptr));
  const cv::Vec3d huge(1e6, -1e6, 0);
  rig.servo->set_target(huge, cv::Vec3d(0, 0, 1e6), 0);
  std::this_thread::sleep_for(100ms);
  const ServoStats s = rig.servo->stats();
  rig.servo->stop();
  EXPECT_EQ(s.clamped_targets, 1u);
  EXPECT_NEAR(cv::norm(s.target_force_n), 6.0, 1e-9);
  EXPECT_NEAR(s.target_force_n[0], -s.target_force_n[1], 1e-9);
  EXPECT_NEAR(s.target_torque_nm[2], 0.1, 1e-9);
  for (double t : s.tension_n) {
    EXPECT_GE(t, cfg.tension_min_n);
    EXPECT_LE(t, cfg.tension_max_n);
  }
}

TEST(Servo, NonFiniteTargetsRejectedAndCounted) {
  Rig rig = make_rig(held_hand());
  ASSERT_TRUE(rig.servo->start(nullptr));
  rig.servo->set_target(cv::Vec3d(2, 0, 0), cv::Vec3d(0, 0, 0), 0);
  std::this_thread::sleep_for(60ms);
  rig.servo->set_target(cv::Vec3d(NAN, 0, 0), cv::Vec3d(0, 0, 0), 1);
  rig.servo->set_target(cv::Vec3d(0, 0, 0), cv::Vec3d(0, INFINITY, 0), 2);
  rig.servo->set_target(cv::Vec3d(-INFINITY, 1, 0), cv::Vec3d(0, 0, 0), 3);
  std::this_thread::sleep_for(60ms);
  const ServoStats s = rig.servo->stats();
  const SimSnapshot sim = rig.sim->snapshot();
  rig.servo->stop();
  EXPECT_EQ(s.rejected_targets, 3u);
  EXPECT_EQ(s.accepted_targets, 1u);
  EXPECT_DOUBLE_EQ(s.target_force_n[0], 2.0);  // the last good target still holds
  for (double t : sim.tension_n) EXPECT_TRUE(std::isfinite(t));
}

TEST(Servo, WatchdogRampsToZeroForce) {
  ServoConfig cfg;
  cfg.watchdog_ms = 100;
  cfg.smoothing_ms = 10;
  Rig rig = make_rig(held_hand(), cfg);
  ASSERT_TRUE(rig.servo->start(nullptr));
  rig.servo->set_target(cv::Vec3d(0, 5, 0), cv::Vec3d(0, 0, 0), 0);
  std::this_thread::sleep_for(60ms);
  const ServoStats before = rig.servo->stats();
  EXPECT_FALSE(before.watchdog_active);
  EXPECT_DOUBLE_EQ(before.target_force_n[1], 5.0);
  std::this_thread::sleep_for(250ms);  // past 100 ms watchdog + 50 ms ramp
  const ServoStats after = rig.servo->stats();
  const SimSnapshot sim = rig.sim->snapshot();
  EXPECT_TRUE(after.watchdog_active);
  EXPECT_EQ(after.watchdog_trips, 1u);
  EXPECT_LT(cv::norm(after.target_force_n), 1e-12);
  EXPECT_LT(cv::norm(sim.string_force_n), 0.1);
  // A fresh target re-arms it.
  rig.servo->set_target(cv::Vec3d(1, 0, 0), cv::Vec3d(0, 0, 0), 0);
  std::this_thread::sleep_for(30ms);
  EXPECT_FALSE(rig.servo->stats().watchdog_active);
  rig.servo->stop();
}

TEST(Servo, UnplugIsReportedAndTheThreadEnds) {
  Rig rig = make_rig(held_hand());
  ASSERT_TRUE(rig.servo->start(nullptr));
  std::this_thread::sleep_for(50ms);
  rig.sim->set_unplugged(true);
  for (int i = 0; i < 100 && rig.servo->running(); ++i) std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(rig.servo->running());
  ASSERT_TRUE(rig.servo->failure().has_value());
  EXPECT_NE(rig.servo->failure()->find("unplugged"), std::string::npos);
  rig.servo->stop();
}

TEST(Servo, RepeatedTimeoutsFailTransientOnesDoNot) {
  ServoConfig cfg;
  cfg.max_consecutive_errors = 20;
  Rig rig = make_rig(held_hand(), cfg);
  ASSERT_TRUE(rig.servo->start(nullptr));
  rig.sim->fail_next_exchanges(5);
  std::this_thread::sleep_for(60ms);
  EXPECT_TRUE(rig.servo->running());
  EXPECT_EQ(rig.servo->stats().transport_errors, 5u);
  EXPECT_FALSE(rig.servo->failure().has_value());
  rig.sim->fail_next_exchanges(1000);
  for (int i = 0; i < 100 && rig.servo->running(); ++i) std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(rig.servo->running());
  ASSERT_TRUE(rig.servo->failure().has_value());
  EXPECT_NE(rig.servo->failure()->find("stopped answering"), std::string::npos)
      << *rig.servo->failure();
  rig.servo->stop();
}

TEST(Servo, StartFailsClearly) {
  ServoConfig cfg;
  cfg.tension_max_n = 30;
  Rig rig = make_rig({}, cfg);
  std::string error;
  EXPECT_FALSE(rig.servo->start(&error));
  EXPECT_NE(error.find("g6x3 limits"), std::string::npos) << error;

  Rig dead = make_rig();
  dead.sim->set_unplugged(true);
  EXPECT_FALSE(dead.servo->start(&error));
  EXPECT_NE(error.find("did not answer"), std::string::npos) << error;
}

TEST(Servo, RestartsAfterStop) {
  Rig rig = make_rig(held_hand());
  ASSERT_TRUE(rig.servo->start(nullptr));
  std::this_thread::sleep_for(100ms);
  rig.servo->stop();
  std::string error;
  ASSERT_TRUE(rig.servo->start(&error)) << error;
  rig.servo->set_target(cv::Vec3d(0, 2, 0), cv::Vec3d(0, 0, 0), 0);
  std::this_thread::sleep_for(150ms);
  const ServoStats s = rig.servo->stats();
  rig.servo->stop();
  EXPECT_GT(s.ticks, 100u);
  EXPECT_LT(s.ticks, 200u);
  EXPECT_DOUBLE_EQ(s.target_force_n[1], 2.0);
  EXPECT_FALSE(rig.servo->failure().has_value());
}

TEST(Servo, GripFollowsTheHand) {
  Rig rig = make_rig(held_hand(3000));
  ASSERT_TRUE(rig.servo->start(nullptr));
  Pose rest;
  rest.position_m = cv::Vec3d(0.012, -0.008, 0.005);
  rest.orientation = rotation_exp(cv::Vec3d(0.1, 0, 0));
  rig.sim->set_hand_rest(rest);
  hold(*rig.servo, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), 300ms);
  const GripState g = rig.servo->grip();
  const SimSnapshot sim = rig.sim->snapshot();
  rig.servo->stop();
  EXPECT_TRUE(g.valid);
  EXPECT_LT(cv::norm(g.position_m - sim.grip.position_m), 1e-4);
  EXPECT_LT(cv::norm(g.position_m - rest.position_m), 1e-3);
  EXPECT_LT(cv::norm(rotation_log(g.orientation * sim.grip.orientation.t())), 5e-3);
  EXPECT_LT(cv::norm(g.velocity_m_s), 0.01);
  EXPECT_GT(g.stamp_ns, 0);
}

}  // namespace
}  // namespace haptic::spidar
