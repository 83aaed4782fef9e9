// Stability catalogue, device room: the 1 kHz servo against the
// simulated SPIDAR-G with the link misbehaving — encoders wrapping both ways
// every few ticks, garbage IN packets, a controller that stops answering,
// unplug and replug — and the tension QP and grip at their limits. What the
// user needs: the grip pose the servo reports stays the true one (or the
// last good one) and finite, tensions stay within their limits, force within
// fmax, recovery when the link comes back, and a failure message that says
// what happened and what to do. (Short IN packets, which only a USB transfer
// can produce, are in device_usb_test.cpp under umockdev.)
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "spidar/kinematics.h"
#include "spidar/protocol.h"
#include "spidar/servo.h"
#include "spidar/sim_controller.h"
#include "spidar/tension_distribution.h"

namespace haptic::spidar {
namespace {

using namespace std::chrono_literals;

SimConfig held_hand(double k = 2000) {
  SimConfig s;
  s.hand_stiffness_n_m = k;
  s.hand_damping_n_s_m = 2 * std::sqrt(k * s.grip_mass_kg);
  s.hand_rot_stiffness_nm_rad = 2.0;
  s.hand_rot_damping_nm_s_rad = 0.02;
  return s;
}

// The simulated controller behind a link that can corrupt what comes back,
// and that counts how often each encoder wrapped, in each direction.
class FaultyLink final : public Transport {
 public:
  explicit FaultyLink(SimConfig cfg) : sim_(std::move(cfg)) {}

  TransportStatus exchange(const Packet &out, Packet *in) noexcept override {
    const TransportStatus s = sim_.exchange(out, in);
    if (s != TransportStatus::kOk) return s;
    InReport r;
    parse_in(*in, &r);
    if (primed_) {
      for (int i = 0; i < kStrings; ++i) {
        const int d = static_cast<int>(r.encoder[i]) - static_cast<int>(last_[i]);
        if (d < -0x8000) wraps_up_.fetch_add(1, std::memory_order_relaxed);
        if (d > 0x8000) wraps_down_.fetch_add(1, std::memory_order_relaxed);
      }
    }
    last_ = r.encoder;
    primed_ = true;
    const int every = garbage_every_.load(std::memory_order_relaxed);
    if (every > 0 && ++count_ % every == 0) {
      for (auto &b : *in) b = static_cast<uint8_t>(rng_());
      garbage_sent_.fetch_add(1, std::memory_order_relaxed);
    }
    return s;
  }
  std::string error_message() const override { return sim_.error_message(); }
  std::string description() const override { return "faulty link to " + sim_.description(); }

  SimController &sim() { return sim_; }
  void set_garbage_every(int n) { garbage_every_.store(n); }
  int wraps_up() const { return wraps_up_.load(); }
  int wraps_down() const { return wraps_down_.load(); }
  int garbage_sent() const { return garbage_sent_.load(); }

 private:
  SimController sim_;
  EncoderCounts16 last_{};
  bool primed_ = false;
  std::atomic<int> wraps_up_{0}, wraps_down_{0};
  std::atomic<int> garbage_every_{0}, garbage_sent_{0};
  uint64_t count_ = 0;
  std::mt19937 rng_{42};
};

struct Rig {
  FaultyLink *link = nullptr;
  std::unique_ptr<Servo> servo;
  ServoConfig cfg;
};

Rig make_rig(SimConfig sim_cfg, ServoConfig cfg = {}) {
  Rig rig;
  auto link = std::make_unique<FaultyLink>(std::move(sim_cfg));
  rig.link = link.get();
  rig.cfg = cfg;
  rig.servo = std::make_unique<Servo>(std::move(link), cfg);
  return rig;
}

bool finite(const cv::Vec3d &v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// What the user can be hurt or fooled by, checked on one sample.
void expect_sane(const Rig &rig, const char *where) {
  const GripState g = rig.servo->grip();
  const ServoStats s = rig.servo->stats();
  if (s.ticks == 0) return;  // no tick has published its tensions yet
  EXPECT_TRUE(finite(g.position_m) && finite(g.velocity_m_s) && finite(g.angular_velocity_rad_s))
      << where;
  for (double v : g.orientation.val) EXPECT_TRUE(std::isfinite(v)) << where;
  for (double t : s.tension_n) {
    EXPECT_TRUE(std::isfinite(t)) << where;
    EXPECT_GE(t, rig.cfg.tension_min_n - 1e-9) << where;
    EXPECT_LE(t, rig.cfg.tension_max_n + 1e-9) << where;
  }
  EXPECT_TRUE(finite(s.applied_force_n)) << where;
  EXPECT_LE(cv::norm(s.target_force_n), rig.cfg.fmax_n + 1e-9) << where;
}

// Largest distance between the pose the servo reports and the true one,
// sampled every 5 ms for `d` while holding a force target.
double track_error_m(Rig &rig, std::chrono::milliseconds d, const cv::Vec3d &force_n,
                     const char *where) {
  double worst = 0;
  const auto end = std::chrono::steady_clock::now() + d;
  int n = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (n++ % 6 == 0) rig.servo->set_target(force_n, cv::Vec3d(0, 0, 0), Servo::now_ns());
    const GripState g = rig.servo->grip();
    const SimSnapshot sim = rig.link->sim().snapshot();
    worst = std::max(worst, cv::norm(g.position_m - sim.grip.position_m));
    expect_sane(rig, where);
    std::this_thread::sleep_for(5ms);
  }
  return worst;
}

}  // namespace

// Encoders wrapping both ways every few ticks: first the extender alone
// against a known count sequence, then the servo with every count starting
// on the wrap and the hand shaking the grip about it at 25 Hz.
TEST(Device, EncoderWrapBothWaysEveryFewTicks) {
  EncoderExtender ext;
  EncoderCounts16 raw;
  int64_t truth[kStrings];
  for (int i = 0; i < kStrings; ++i) {
    truth[i] = 0x7FFF * (i % 2 ? -1 : 1) + i;  // some start near the int16 edge
    raw[i] = static_cast<uint16_t>(truth[i] & 0xFFFF);
  }
  ext.reset(raw);
  int64_t offset[kStrings];  // extended counts start at the raw value: a fixed offset
  for (int i = 0; i < kStrings; ++i) offset[i] = ext.counts()[i] - truth[i];
  for (int tick = 1; tick < 20000; ++tick) {
    for (int i = 0; i < kStrings; ++i) {
      // ±0x5000 pulses a tick in a pattern that wraps every 2-3 ticks.
      const int64_t step = ((tick / (2 + i % 2)) % 2 ? 0x5000 : -0x5000) + (tick % 7) - 3;
      truth[i] += step;
      raw[i] = static_cast<uint16_t>(truth[i] & 0xFFFF);
    }
    const EncoderCounts &c = ext.update(raw);
    for (int i = 0; i < kStrings; ++i) ASSERT_EQ(c[i] - truth[i], offset[i]) << "tick " << tick;
  }

  SimConfig sc = held_hand(20000);
  sc.encoder_at_start = {0x0000, 0xFFFF, 0x0000, 0xFFFF, 0x0001, 0xFFFE, 0x0000, 0xFFFF};
  for (int k = 0; k <= 3000; ++k) {  // 3 s of a 25 Hz, 1 mm shake in x, y and z
    const double t = k * 1e-3;
    const double a = 1e-3 * std::sin(2 * M_PI * 25 * t);
    sc.hand_path.push_back(HandPathPoint{t, cv::Vec3d(a, -0.7 * a, 0.5 * a)});
  }
  Rig rig = make_rig(sc);
  std::string error;
  ASSERT_TRUE(rig.servo->start(&error)) << error;
  const double worst = track_error_m(rig, 1500ms, cv::Vec3d(1, 0.5, 0), "wrap");
  const ServoStats s = rig.servo->stats();
  rig.servo->stop();
  EXPECT_FALSE(rig.servo->failure().has_value());
  EXPECT_EQ(s.transport_errors, 0u);
  // Every string crosses its wrap twice a shake, 25 shakes a second.
  EXPECT_GT(rig.link->wraps_up(), 100) << "the case is not exercised";
  EXPECT_GT(rig.link->wraps_down(), 100) << "the case is not exercised";
  // The grip moves up to 0.16 mm a tick, so grip() and the sim's snapshot,
  // read a tick or two apart, differ by that much; one wrong wrap would be
  // 65536 pulses, over a metre of string.
  EXPECT_LT(worst, 1e-3) << "the reported grip left the true one";
}

// Random bytes in place of every 7th IN packet for half a second: the pose
// the servo reports never jumps (what the hand would feel as the force
// swinging), tensions stay in their limits, and the servo keeps running.
TEST(Device, GarbageInPackets) {
  Rig rig = make_rig(held_hand());
  std::string error;
  ASSERT_TRUE(rig.servo->start(&error)) << error;
  track_error_m(rig, 200ms, cv::Vec3d(2, 0, 0), "before");
  rig.link->set_garbage_every(7);
  const double during = track_error_m(rig, 500ms, cv::Vec3d(2, 0, 0), "garbage");
  rig.link->set_garbage_every(0);
  std::this_thread::sleep_for(50ms);
  const double after = track_error_m(rig, 300ms, cv::Vec3d(2, 0, 0), "after");
  const ServoStats s = rig.servo->stats();
  const GripState g = rig.servo->grip();
  rig.servo->stop();
  EXPECT_GT(rig.link->garbage_sent(), 50);
  EXPECT_FALSE(rig.servo->failure().has_value()) << *rig.servo->failure();
  EXPECT_LT(during, 1e-3) << "garbage moved the reported grip";
  EXPECT_LT(after, 2e-4) << "the reported grip did not come back";
  EXPECT_LT(cv::norm(g.velocity_m_s), 0.05);
  EXPECT_GE(s.transport_errors, static_cast<uint64_t>(rig.link->garbage_sent()))
      << "garbage packets are not counted";
}

// The controller stops answering: a few missed answers are ridden out, a
// long silence ends the servo with a sentence naming it, and the strings are
// left at minimum tension.
TEST(Device, ControllerStopsAnswering) {
  ServoConfig cfg;
  cfg.max_consecutive_errors = 30;
  cfg.watchdog_ms = 10000;  // one target for the whole test: no watchdog ramp mid-check
  Rig rig = make_rig(held_hand(), cfg);
  ASSERT_TRUE(rig.servo->start(nullptr));
  track_error_m(rig, 100ms, cv::Vec3d(0, 3, 0), "before");
  rig.link->sim().fail_next_exchanges(10);  // 10 ms of silence
  const double brief = track_error_m(rig, 200ms, cv::Vec3d(0, 3, 0), "brief silence");
  EXPECT_TRUE(rig.servo->running());
  EXPECT_FALSE(rig.servo->failure().has_value());
  EXPECT_LT(brief, 2e-4);
  EXPECT_NEAR(rig.servo->stats().target_force_n[1], 3.0, 1e-6) << "force not back after it";
  rig.link->sim().fail_next_exchanges(1 << 30);
  for (int i = 0; i < 200 && rig.servo->running(); ++i) std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(rig.servo->running()) << "servo still running on a silent controller";
  ASSERT_TRUE(rig.servo->failure().has_value());
  const std::string m = *rig.servo->failure();
  EXPECT_NE(m.find("stopped answering"), std::string::npos) << m;
  EXPECT_NE(m.find("timeout"), std::string::npos) << m;
  const ServoStats s = rig.servo->stats();
  for (double t : s.tension_n) EXPECT_DOUBLE_EQ(t, cfg.tension_min_n);
  rig.servo->stop();
}

// Unplugged mid-run: the servo ends with a sentence saying so; replugged, a
// new start calibrates again and the force follows the target.
TEST(Device, UnplugAndReplug) {
  ServoConfig cfg;
  cfg.smoothing_ms = 10;
  Rig rig = make_rig(held_hand(), cfg);
  ASSERT_TRUE(rig.servo->start(nullptr));
  track_error_m(rig, 100ms, cv::Vec3d(2, 0, 0), "before");
  // Released before the unplug, so the grip is back at the centre where a
  // new start calibrates (src/spidar/README.md, "Kinematics").
  track_error_m(rig, 150ms, cv::Vec3d(0, 0, 0), "released");
  rig.link->sim().set_unplugged(true);
  for (int i = 0; i < 100 && rig.servo->running(); ++i) std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(rig.servo->running());
  ASSERT_TRUE(rig.servo->failure().has_value());
  EXPECT_NE(rig.servo->failure()->find("unplugged"), std::string::npos) << *rig.servo->failure();
  rig.servo->stop();
  std::string error;
  EXPECT_FALSE(rig.servo->start(&error)) << "started while unplugged";
  EXPECT_NE(error.find("did not answer"), std::string::npos) << error;
  rig.link->sim().set_unplugged(false);
  ASSERT_TRUE(rig.servo->start(&error)) << error;
  EXPECT_FALSE(rig.servo->failure().has_value());
  const double worst = track_error_m(rig, 300ms, cv::Vec3d(0, -2, 1), "replugged");
  const ServoStats s = rig.servo->stats();
  const SimSnapshot sim = rig.link->sim().snapshot();
  rig.servo->stop();
  EXPECT_LT(worst, 2e-4);
  EXPECT_LT(cv::norm(s.target_force_n - cv::Vec3d(0, -2, 1)), 1e-9);
  EXPECT_LT(cv::norm(sim.string_force_n - cv::Vec3d(0, -2, 1)), s.qp_force_residual_n + 0.1);
}

// The tension QP asked for wrenches that put every string at a limit (and
// beyond what the strings can give), at the centre and near the frame's
// corners, with both weightings: tensions in [min, max], finite, the
// residual reported, the force it does give pointing the asked way.
TEST(Device, QpAllStringsAtLimits) {
  const FramePreset frame = g6x3_frame();
  const Kinematics kin(frame);
  for (const TensionWeights &w : {TensionWeights::spec(), TensionWeights::accurate()}) {
    TensionDistribution qp(frame.tension_min_n, frame.tension_max_n, w);
    for (const cv::Vec3d &p :
         {cv::Vec3d(0, 0, 0), cv::Vec3d(0.03, 0.05, 0.03), cv::Vec3d(-0.03, -0.05, -0.03)}) {
      Pose pose;
      pose.position_m = p;
      StringGeometry g;
      kin.geometry(pose, &g);
      const struct {
        cv::Vec3d f, t;
      } asks[] = {{{0, 0, 0}, {0, 0, 0}},            // all at minimum
                  {{1e3, 0, 0}, {0, 0, 0}},          // far beyond: some at max, rest at min
                  {{0, -1e6, 1e6}, {0, 0, 1e3}},     // absurd
                  {{-60, 60, -60}, {5, -5, 5}},      // every string saturates one way
                  {{NAN, 0, 0}, {0, INFINITY, 0}}};  // not numbers
      for (const auto &a : asks) {
        const TensionResult r = qp.solve(g.a, a.f, a.t);
        int at_limit = 0;
        for (int i = 0; i < kStrings; ++i) {
          ASSERT_TRUE(std::isfinite(r.tension_n[i]));
          EXPECT_GE(r.tension_n[i], frame.tension_min_n - 1e-9);
          EXPECT_LE(r.tension_n[i], frame.tension_max_n + 1e-9);
          at_limit += ((r.at_max_mask | r.at_min_mask) >> i) & 1;
        }
        EXPECT_TRUE(finite(r.force_n) && finite(r.torque_nm));
        if (!finite(a.f) || !finite(a.t)) continue;
        EXPECT_TRUE(std::isfinite(r.force_residual_n) && std::isfinite(r.torque_residual_nm));
        // What it cannot give is reported, not hidden (near the corners even
        // minimum tensions leave a net pull toward the centre).
        EXPECT_NEAR(r.force_residual_n, cv::norm(r.force_n - a.f), 1e-6 * (1 + cv::norm(a.f)));
        if (cv::norm(a.f) >= 1e6) {
          EXPECT_EQ(at_limit, kStrings) << "absurd wrench: every string at a limit, at " << p;
        }
        if (finite(a.f) && cv::norm(a.f) >= 1e3 && cv::norm(a.t) == 0) {
          EXPECT_GT(r.force_n.dot(a.f) / (cv::norm(a.f) * cv::norm(r.force_n)), 0.7)
              << "saturated force points elsewhere, at " << p;
          EXPECT_GT(r.force_residual_n, 100) << "the shortfall is not reported";
        }
      }
    }
  }
  // Both limits equal: nothing to distribute, and nothing divides by zero.
  TensionDistribution flat(2.0, 2.0);
  StringGeometry g;
  kin.geometry(Pose{}, &g);
  const TensionResult r = flat.solve(g.a, cv::Vec3d(3, 0, 0), cv::Vec3d(0, 0, 0));
  for (double t : r.tension_n) EXPECT_DOUBLE_EQ(t, 2.0);
}

// The hand takes the grip to the edge of the workspace (a few mm from the
// strings' exits) and pushes beyond it: the reported grip is the true one,
// the force is the target's (or the strings' best, reported), the pointer
// position stays finite.
TEST(Device, GripAtWorkspaceEdge) {
  ServoConfig cfg;
  cfg.smoothing_ms = 10;
  SimConfig sc = held_hand(3000);
  Rig rig = make_rig(sc, cfg);
  ASSERT_TRUE(rig.servo->start(nullptr));
  const FramePreset f = g6x3_frame();
  // Inside the frame's box less the grip attachments, by 5 mm.
  const cv::Vec3d edge(f.half_size_m[0] * 0.55, f.half_size_m[1] * 0.85, f.half_size_m[2] * 0.55);
  for (const cv::Vec3d &to :
       {edge, cv::Vec3d(-edge[0], -edge[1], edge[2]), cv::Vec3d(edge[0], -edge[1], -edge[2])}) {
    Pose rest;
    rest.position_m = to;
    rig.link->sim().set_hand_rest(rest);
    track_error_m(rig, 300ms, cv::Vec3d(0, 0, 0), "moving to the edge");
    const double worst = track_error_m(rig, 200ms, to * (8 / cv::norm(to)), "pushing outwards");
    const GripState g = rig.servo->grip();
    const ServoStats s = rig.servo->stats();
    const SimSnapshot sim = rig.link->sim().snapshot();
    EXPECT_LT(worst, 5e-4) << to;
    EXPECT_LT(cv::norm(g.position_m - to), 0.01) << "the grip did not reach " << to;
    EXPECT_TRUE(finite(sim.string_force_n));
    EXPECT_LT(cv::norm(sim.string_force_n - s.applied_force_n), 0.1) << to;
    EXPECT_LE(cv::norm(s.applied_force_n), cfg.fmax_n + 0.1);
    EXPECT_EQ(s.qp_failures, 0u);
  }
  rig.servo->stop();
  EXPECT_FALSE(rig.servo->failure().has_value());
}

}  // namespace haptic::spidar
