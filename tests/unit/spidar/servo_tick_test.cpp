// One servo tick at a time against the simulated controller, no thread and
// no clock between ticks (the simulation advances 1 ms an exchange):
// calibration, the QP's tensions on the wire, the pose following the grip,
// the DA echo check dropping garbage but taking an echo of the packet before,
// transport resets every third failure, giving up and the sentences it says.
#include "spidar/servo_tick.h"
#include "spidar/sim_controller.h"

#include <gtest/gtest.h>

namespace haptic::spidar {
namespace {

// The simulated controller behind a link that can corrupt the DA echo or
// delay it by one packet, and counts resets.
class TamperedLink final : public Transport {
 public:
  explicit TamperedLink(SimController &sim) : sim_(sim) {}
  TransportStatus exchange(const Packet &out, Packet *in) noexcept override {
    const TransportStatus s = sim_.exchange(out, in);
    if (s != TransportStatus::kOk) return s;
    InReport r;
    parse_in(*in, &r);
    const DaValues echo = r.da_echo;
    if (corrupt > 0) {
      --corrupt;
      r.da_echo[3] = static_cast<int16_t>(r.da_echo[3] ^ 0x5A5A);
    } else if (echo_packet_before) {
      r.da_echo = last_echo_;
    }
    last_echo_ = echo;
    encode_in(r, in);
    return s;
  }
  void reset() noexcept override { ++resets; }
  std::string error_message() const override { return sim_.error_message(); }
  std::string description() const override { return "tampered " + sim_.description(); }

  int corrupt = 0;                  // the next n answers echo something never sent
  bool echo_packet_before = false;  // answers echo the packet before this one
  int resets = 0;

 private:
  SimController &sim_;
  DaValues last_echo_{};
};

SimConfig held_hand() {
  SimConfig s;
  s.hand_stiffness_n_m = 2000;
  s.hand_damping_n_s_m = 2 * std::sqrt(2000 * s.grip_mass_kg);
  s.hand_rot_stiffness_nm_rad = 2.0;
  s.hand_rot_damping_nm_s_rad = 0.02;
  return s;
}

struct Rig {
  explicit Rig(ServoConfig c = {}) : sim(held_hand()), link(sim), cfg(c), tick(link, cfg) {}
  SimController sim;
  TamperedLink link;
  ServoConfig cfg;
  ServoTick tick;
};

Wrench force(double x, double y, double z) {
  Wrench w;
  w.force_n = cv::Vec3d(x, y, z);
  return w;
}

TEST(ServoTick, CalibratesWithTheGripAtTheCentre) {
  Rig rig;
  std::string error;
  ASSERT_TRUE(rig.tick.calibrate(&error)) << error;
  EXPECT_EQ(rig.tick.pose().position_m, cv::Vec3d(0, 0, 0));
  EXPECT_GT(rig.tick.pose_stamp_ns(), 0);
  const int16_t da_min = tension_to_da(rig.cfg.tension_min_n, rig.cfg.frame.volts_per_newton);
  for (int16_t da : rig.sim.snapshot().da) EXPECT_EQ(da, da_min);
}

TEST(ServoTick, StringsPullWhatTheQpPlanned) {
  Rig rig;  // ServoConfig{}: TensionWeights::accurate()
  ASSERT_TRUE(rig.tick.calibrate(nullptr));
  const Wrench target = force(3, -2, 1);
  for (int i = 0; i < 200; ++i) {
    const TickResult &r = rig.tick.run(target);
    ASSERT_EQ(r.status, TransportStatus::kOk) << i;
    ASSERT_TRUE(r.qp.ok) << i;
  }
  const TickResult &r = rig.tick.run(target);
  const SimSnapshot sim = rig.sim.snapshot();
  // accurate() reproduces a feasible wrench; what reaches the grip is that,
  // up to DA quantisation and pose error.
  EXPECT_LT(r.qp.force_residual_n, 1e-3);
  EXPECT_LT(cv::norm(sim.string_force_n - r.qp.force_n), 0.05);
  EXPECT_LT(cv::norm(sim.string_force_n - target.force_n), 0.05);
  for (int i = 0; i < kStrings; ++i) EXPECT_DOUBLE_EQ(rig.tick.tensions()[i], r.qp.tension_n[i]);
  EXPECT_GT(r.exchange_start_ns, 0);
  EXPECT_GE(r.read_ns, r.exchange_start_ns);
}

TEST(ServoTick, PoseFollowsTheGrip) {
  Rig rig;
  ASSERT_TRUE(rig.tick.calibrate(nullptr));
  Pose rest;
  rest.position_m = cv::Vec3d(0.012, -0.008, 0.005);
  rest.orientation = rotation_exp(cv::Vec3d(0.1, 0, -0.05));
  rig.sim.set_hand_rest(rest);
  for (int i = 0; i < 400; ++i) rig.tick.run(Wrench{});
  const SimSnapshot sim = rig.sim.snapshot();
  EXPECT_LT(cv::norm(rig.tick.pose().position_m - sim.grip.position_m), 1e-4);
  EXPECT_LT(cv::norm(rotation_log(rig.tick.pose().orientation * sim.grip.orientation.t())), 5e-3);
  EXPECT_LT(cv::norm(rig.tick.pose().position_m - rest.position_m), 1e-3);
  // (The velocity is over CLOCK_MONOTONIC stamps, which this test does not
  // pace: Servo.GripFollowsTheHand checks it in real time.)
}

TEST(ServoTick, GarbageAnswerIsDroppedAndThePoseKept) {
  Rig rig;
  ASSERT_TRUE(rig.tick.calibrate(nullptr));
  Pose rest;
  rest.position_m = cv::Vec3d(0.01, 0, 0);
  rig.sim.set_hand_rest(rest);
  for (int i = 0; i < 50; ++i) rig.tick.run(Wrench{});
  const Pose before = rig.tick.pose();
  const int64_t stamp_before = rig.tick.pose_stamp_ns();
  rig.link.corrupt = 2;
  for (int i = 0; i < 2; ++i) {
    const TickResult &r = rig.tick.run(Wrench{});
    EXPECT_EQ(r.status, TransportStatus::kIoError);
    EXPECT_TRUE(r.garbage);
    EXPECT_FALSE(r.give_up);
  }
  EXPECT_EQ(rig.tick.consecutive_errors(), 2);
  EXPECT_EQ(rig.tick.pose().position_m, before.position_m);  // the grip moved, the pose did not
  EXPECT_EQ(rig.tick.pose_stamp_ns(), stamp_before);
  const TickResult &r = rig.tick.run(Wrench{});
  EXPECT_EQ(r.status, TransportStatus::kOk);
  EXPECT_FALSE(r.garbage);
  EXPECT_EQ(rig.tick.consecutive_errors(), 0);
  EXPECT_NE(rig.tick.pose().position_m, before.position_m);
}

TEST(ServoTick, AnEchoOfThePacketBeforeIsNoGarbage) {
  Rig rig;
  ASSERT_TRUE(rig.tick.calibrate(nullptr));
  rig.link.echo_packet_before = true;
  Tensions last = rig.tick.tensions();
  int changed = 0;
  for (int i = 0; i < 40; ++i) {
    // Alternating targets: every packet differs from the one before.
    const TickResult &r = rig.tick.run(force(i % 2 ? 4 : -4, 0, 0));
    EXPECT_EQ(r.status, TransportStatus::kOk) << i;
    EXPECT_FALSE(r.garbage) << i;
    changed += r.qp.tension_n != last;
    last = r.qp.tension_n;
  }
  EXPECT_EQ(changed, 40);
}

TEST(ServoTick, EveryThirdFailureResetsAndTheLastGivesUp) {
  ServoConfig cfg;
  cfg.max_consecutive_errors = 7;
  Rig rig(cfg);
  ASSERT_TRUE(rig.tick.calibrate(nullptr));
  const int resets_before = rig.link.resets;
  rig.link.corrupt = 100;
  for (int i = 1; i < 7; ++i) {
    const TickResult &r = rig.tick.run(Wrench{});
    ASSERT_FALSE(r.give_up) << i;
    EXPECT_EQ(rig.link.resets - resets_before, i / 3) << i;
  }
  const TickResult &r = rig.tick.run(Wrench{});
  EXPECT_TRUE(r.give_up);
  EXPECT_EQ(rig.link.resets - resets_before, 2);  // no reset when giving up
  const std::string m = rig.tick.failure_message();
  EXPECT_NE(m.find("make no sense (7 in a row"), std::string::npos) << m;
  EXPECT_NE(m.find("0x0CEC:0x0205"), std::string::npos) << m;
}

TEST(ServoTick, TimeoutsSaySoAndUnplugGivesUpAtOnce) {
  ServoConfig cfg;
  cfg.max_consecutive_errors = 3;
  Rig rig(cfg);
  ASSERT_TRUE(rig.tick.calibrate(nullptr));
  rig.sim.fail_next_exchanges(3);
  rig.tick.run(Wrench{});
  rig.tick.run(Wrench{});
  EXPECT_TRUE(rig.tick.run(Wrench{}).give_up);
  EXPECT_NE(rig.tick.failure_message().find("stopped answering (3 failed exchanges in a row, "
                                            "last: timeout)"),
            std::string::npos)
      << rig.tick.failure_message();

  Rig unplugged;
  ASSERT_TRUE(unplugged.tick.calibrate(nullptr));
  unplugged.sim.set_unplugged(true);
  const TickResult &r = unplugged.tick.run(Wrench{});
  EXPECT_EQ(r.status, TransportStatus::kNoDevice);
  EXPECT_TRUE(r.give_up);
  EXPECT_NE(unplugged.tick.failure_message().find("unplugged"), std::string::npos);
}

TEST(ServoTick, SendPutsTensionsOnTheWireAsTheyAre) {
  Rig rig;
  ASSERT_TRUE(rig.tick.calibrate(nullptr));
  Tensions t;
  for (int i = 0; i < kStrings; ++i) t[i] = 1.0 + i;
  rig.link.corrupt = 1;  // the answer is not read: a garbage one changes nothing
  EXPECT_TRUE(rig.tick.send(t));
  const SimSnapshot s = rig.sim.snapshot();
  for (int i = 0; i < kStrings; ++i)
    EXPECT_EQ(s.da[i], tension_to_da(t[i], rig.cfg.frame.volts_per_newton)) << i;
  EXPECT_EQ(rig.tick.tensions(), t);
  rig.sim.set_unplugged(true);
  EXPECT_FALSE(rig.tick.send(t));
}

TEST(ServoTick, CalibrationFailuresSayWhatToDo) {
  Rig dead;
  dead.sim.set_unplugged(true);
  std::string error;
  EXPECT_FALSE(dead.tick.calibrate(&error));
  EXPECT_NE(error.find("did not answer at start (no device)"), std::string::npos) << error;

  Rig garbage;
  garbage.link.corrupt = 1;
  EXPECT_FALSE(garbage.tick.calibrate(&error));
  EXPECT_NE(error.find("first answer makes no sense"), std::string::npos) << error;

  Rig slow;
  slow.sim.fail_next_exchanges(4);  // four timeouts, the fifth try answers
  EXPECT_TRUE(slow.tick.calibrate(&error)) << error;
  EXPECT_EQ(slow.link.resets, 4);
}

}  // namespace
}  // namespace haptic::spidar
