// The simulated SH4 controller: real bytes in and out, 16-bit wrapping
// encoders, the string force it applies, and an integrator that stays stable
// for a 10 kN/m hand at 1 kHz.
#include "spidar/kinematics.h"
#include "spidar/sim_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace haptic::spidar {
namespace {

DaValues da_for(double tension_n) {
  DaValues da;
  da.fill(tension_to_da(tension_n, g6x3_frame().volts_per_newton));
  return da;
}

TEST(SimController, SpeaksTheWireProtocol) {
  SimController sim;
  Packet out, in;
  encode_out(da_for(1.0), &out);
  ASSERT_EQ(sim.exchange(out, &in), TransportStatus::kOk);
  InReport r;
  parse_in(in, &r);
  EXPECT_EQ(r.da_echo, da_for(1.0));
  // The grip starts at the centre: the encoders read their power-on values.
  EXPECT_EQ(r.encoder, SimConfig{}.encoder_at_start);
  EXPECT_NEAR(adc_to_volts(r.adc[0]), 21.11, 0.01);
  const SimSnapshot s = sim.snapshot();
  EXPECT_EQ(s.exchanges, 1u);
  EXPECT_NEAR(s.tension_n[0], 1.0, 0.01);

  Packet bad = out;
  bad[0] = 0x02;
  encode_out(da_for(3.0), &out);
  ASSERT_EQ(sim.exchange(bad, &in), TransportStatus::kOk);
  EXPECT_EQ(sim.snapshot().bad_packets, 1u);
  EXPECT_NEAR(sim.snapshot().tension_n[0], 1.0, 0.01);  // ignored, last DA held
}

TEST(SimController, EncodersWrapAndDecodeToThePose) {
  SimConfig cfg;
  cfg.hand_stiffness_n_m = 2000;
  cfg.hand_damping_n_s_m = 20;
  SimController sim(cfg);
  Kinematics kin(cfg.frame);
  EncoderExtender ext;
  Packet out, in;
  encode_out(da_for(0.3), &out);
  sim.exchange(out, &in);
  InReport r;
  parse_in(in, &r);
  ext.reset(r.encoder);
  kin.calibrate(ext.counts());
  Pose rest;
  rest.position_m = cv::Vec3d(0.015, -0.02, 0.01);
  rest.orientation = rotation_exp(cv::Vec3d(0, 0.2, 0));
  sim.set_hand_rest(rest);
  Pose est;
  bool wrapped = false;
  for (int tick = 0; tick < 3000; ++tick) {
    sim.exchange(out, &in);
    const EncoderCounts16 before = r.encoder;
    parse_in(in, &r);
    for (int i = 0; i < kStrings; ++i)
      wrapped |= std::abs(int(r.encoder[i]) - int(before[i])) > 0x8000;
    StringLengths l;
    kin.lengths_from_counts(ext.update(r.encoder), &l);
    kin.solve_pose(l, &est, 2);
  }
  EXPECT_TRUE(wrapped);
  const SimSnapshot s = sim.snapshot();
  EXPECT_LT(cv::norm(est.position_m - s.grip.position_m), 1e-4);
  EXPECT_LT(cv::norm(rotation_log(est.orientation * s.grip.orientation.t())), 5e-3);
}

TEST(SimController, StringForcePullsTheGripAgainstTheHand) {
  // Strings 0 and 1 at 10 N, the rest at minimum: the grip settles where the
  // hand spring balances the string force.
  SimConfig cfg;
  cfg.hand_stiffness_n_m = 1000;
  cfg.hand_damping_n_s_m = 10;
  SimController sim(cfg);
  DaValues da = da_for(0.3);
  da[0] = da[1] = tension_to_da(10.0, cfg.frame.volts_per_newton);
  sim.advance(da, 2.0);
  sim.advance(da, 1e-3);  // string_force_n is the mean over the last call
  const SimSnapshot s = sim.snapshot();
  const cv::Vec3d spring = -cfg.hand_stiffness_n_m * s.grip.position_m;
  EXPECT_LT(cv::norm(s.string_force_n + spring), 1e-3);
  EXPECT_GT(cv::norm(s.string_force_n), 5.0);
  // Strings 0 and 1 leave the grip toward their motors at (±PX, −PY, +PZ): down.
  EXPECT_LT(s.grip.position_m[1], -0.001);
}

double energy(const SimSnapshot &s, const SimConfig &cfg, const cv::Vec3d &rest) {
  const cv::Vec3d d = s.grip.position_m - rest;
  return 0.5 * cfg.grip_mass_kg * s.velocity_m_s.dot(s.velocity_m_s) +
         0.5 * cfg.hand_stiffness_n_m * d.dot(d);
}

class StiffHand : public ::testing::TestWithParam<int> {};

TEST_P(StiffHand, TenKiloNewtonPerMetreStableAtOneKilohertz) {
  // A 10 kN/m undamped hand spring, a 1 cm step of the hand and bang-bang
  // string tensions (min/max every tick): explicit Euler would diverge at
  // ω·h = 0.45; the implicit spring-damper update must not gain energy.
  SimConfig cfg;
  cfg.hand_stiffness_n_m = 10000;
  cfg.hand_damping_n_s_m = 0;
  cfg.hand_rot_damping_nm_s_rad = 0;
  cfg.substeps = GetParam();
  SimController sim(cfg);
  Pose rest;
  rest.position_m = cv::Vec3d(0.01, 0, 0);
  sim.set_hand_rest(rest);
  const double e0 = energy(sim.snapshot(), cfg, rest.position_m);
  double peak = 0;
  DaValues lo = da_for(0.3), hi = da_for(20.0);
  for (int tick = 0; tick < 5000; ++tick) {
    sim.advance(tick % 2 ? hi : lo, 1e-3);
    const SimSnapshot s = sim.snapshot();
    ASSERT_TRUE(std::isfinite(s.grip.position_m[0]));
    peak = std::max(peak, cv::norm(s.grip.position_m - rest.position_m));
  }
  // Bounded: never further than the step plus the static deflection of
  // 8 x 20 N on 10 kN/m (1.6 cm), and energy no more than the step put in
  // plus the work the strings can do over that range.
  EXPECT_LT(peak, 0.01 + 0.016);
  const double e = energy(sim.snapshot(), cfg, rest.position_m);
  EXPECT_LT(e, e0 + 0.5 * 10000 * 0.016 * 0.016 + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Substeps, StiffHand, ::testing::Values(1, 10));

TEST(SimController, DampedStiffHandSettles) {
  SimConfig cfg;
  cfg.hand_stiffness_n_m = 10000;
  cfg.hand_damping_n_s_m = 5;
  cfg.substeps = 1;
  SimController sim(cfg);
  Pose rest;
  rest.position_m = cv::Vec3d(0, 0.01, 0);
  sim.set_hand_rest(rest);
  sim.advance(da_for(0.0), 1.0);
  EXPECT_LT(cv::norm(sim.snapshot().grip.position_m - rest.position_m), 1e-5);
  EXPECT_LT(cv::norm(sim.snapshot().velocity_m_s), 1e-4);
}

TEST(SimController, ScriptedHandPathFromCsv) {
  const std::string path = ::testing::TempDir() + "hand_path.csv";
  {
    std::ofstream f(path);
    f << "t_s,x_m,y_m,z_m\n0,0,0,0\n0.5,0.02,0,0\n1.0,0.02,0.01,-0.01\n";
  }
  SimConfig cfg;
  std::string error;
  ASSERT_TRUE(load_hand_path_csv(path, &cfg.hand_path, &error)) << error;
  ASSERT_EQ(cfg.hand_path.size(), 3u);
  cfg.hand_stiffness_n_m = 5000;
  cfg.hand_damping_n_s_m = 30;
  SimController sim(cfg);
  Packet out, in;
  encode_out(da_for(0.0), &out);
  for (int i = 0; i < 250; ++i) sim.exchange(out, &in);
  EXPECT_NEAR(sim.snapshot().hand_position_m[0], 0.01, 1e-4);
  EXPECT_NEAR(sim.snapshot().grip.position_m[0], 0.01, 2e-4);
  for (int i = 0; i < 1000; ++i) sim.exchange(out, &in);
  EXPECT_LT(cv::norm(sim.snapshot().grip.position_m - cv::Vec3d(0.02, 0.01, -0.01)), 1e-4);

  {
    std::ofstream f(path);
    f << "0,0,0,0\n0.1,0.02,oops,0\n";
  }
  std::vector<HandPathPoint> pts;
  EXPECT_FALSE(load_hand_path_csv(path, &pts, &error));
  EXPECT_NE(error.find(":2:"), std::string::npos) << error;
  EXPECT_FALSE(load_hand_path_csv(path + ".missing", &pts, &error));
  std::remove(path.c_str());
}

TEST(SimController, InjectedFailures) {
  SimController sim;
  Packet out{}, in;
  sim.fail_next_exchanges(2, TransportStatus::kTimeout);
  EXPECT_EQ(sim.exchange(out, &in), TransportStatus::kTimeout);
  EXPECT_EQ(sim.exchange(out, &in), TransportStatus::kTimeout);
  EXPECT_EQ(sim.exchange(out, &in), TransportStatus::kOk);
  sim.set_unplugged(true);
  EXPECT_EQ(sim.exchange(out, &in), TransportStatus::kNoDevice);
  EXPECT_NE(sim.error_message().find("unplugged"), std::string::npos);
}

}  // namespace
}  // namespace haptic::spidar
