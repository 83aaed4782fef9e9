// evdevffsink on a force-feedback node emulated under umockdev
// (tests/common/fake_evdev_ff.h, run under umockdev-wrapper): the effects
// the node receives against the forces the base recorded (location CSV) —
// level within one 16-bit step, direction within 1° — the update rate, the
// effect stopped on EOS, pause and flush, erased with gain and autocentre
// restored on stop, unplug ending the stream, the modes, and the properties
// changed in PLAYING.
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fake_evdev_ff.h"

using haptic::evdev::fake::FakeFf;
using haptic::evdev::fake::FakeFfTestbed;
using haptic::evdev::fake::Upload;

namespace {

constexpr GstClockTime kFrameNs = 40 * GST_MSECOND;  // 25 fps

GstBuffer *frame(int i, double fx, double fy, double fz = 0) {
  GstBuffer *b = gst_buffer_new_allocate(nullptr, 16 * 16, nullptr);
  gst_buffer_memset(b, 0, 0, 16 * 16);
  GST_BUFFER_PTS(b) = i * kFrameNs;
  GST_BUFFER_DURATION(b) = kFrameNs;
  GstHapticForceMeta *f = gst_buffer_add_haptic_force_meta(b);
  f->force[0] = fx;
  f->force[1] = fy;
  f->force[2] = fz;
  f->valid = GST_HAPTIC_DOF_LINEAR;
  return b;
}

std::vector<std::array<double, 3>> read_csv(const std::string &path) {
  std::vector<std::array<double, 3>> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::array<double, 7> v{};
    for (double &x : v) {
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    rows.push_back({v[1], v[2], v[3]});
  }
  return rows;
}

template <typename P>
bool eventually(P pred, int ms = 3000) {
  for (int i = 0; i < ms / 10; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

// The angle (degrees) between ff.rst's direction word d, pointing along
// (-sin d, -cos d) in the device frame, and the force (fx, fy).
double angle_to(uint16_t word, double fx, double fy) {
  const double d = word * 2 * M_PI / 65536;
  const double c = (-std::sin(d) * fx - std::cos(d) * fy) / std::hypot(fx, fy);
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180 / M_PI;
}

class EvdevFfSinkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    bed_ = std::make_unique<FakeFfTestbed>();
    if (!FakeFfTestbed::available()) GTEST_SKIP() << "not under umockdev-wrapper";
    gst_init(nullptr, nullptr);
  }
  void TearDown() override {
    if (pipe_) {
      gst_element_set_state(pipe_, GST_STATE_NULL);
      gst_object_unref(src_);
      gst_object_unref(sink_);
      gst_object_unref(pipe_);
    }
    bed_.reset();
  }
  void launch(const std::string &sink_props) {
    csv_ = ::testing::TempDir() + "evdevffsink_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".csv";
    const std::string desc =
        "appsrc name=src format=time caps=video/x-raw,format=GRAY8,width=16,height=16,"
        "framerate=25/1 ! evdevffsink name=e location=" +
        csv_ + " " + sink_props;
    GError *err = nullptr;
    pipe_ = gst_parse_launch(desc.c_str(), &err);
    ASSERT_EQ(err, nullptr) << err->message;
    src_ = gst_bin_get_by_name(GST_BIN(pipe_), "src");
    sink_ = gst_bin_get_by_name(GST_BIN(pipe_), "e");
  }
  void push(GstBuffer *b) { gst_app_src_push_buffer(GST_APP_SRC(src_), b); }
  // EOS or the first error within `timeout_s`; error text in *error.
  bool wait_end(std::string *error, int timeout_s = 30) {
    GstBus *bus = gst_element_get_bus(pipe_);
    GstMessage *m = gst_bus_timed_pop_filtered(
        bus, timeout_s * GST_SECOND,
        static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    gst_object_unref(bus);
    if (!m) return false;
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
      GError *e = nullptr;
      gst_message_parse_error(m, &e, nullptr);
      *error = e->message;
      g_error_free(e);
    }
    gst_message_unref(m);
    return true;
  }
  GstStructure *stats() {
    GstStructure *s = nullptr;
    g_object_get(sink_, "stats", &s, nullptr);
    return s;
  }

  // The emulated devices outlive the testbed and the pipeline (TearDown).
  FakeFf fake, pad, wheel, stick;
  std::unique_ptr<FakeFfTestbed> bed_;
  GstElement *pipe_ = nullptr, *src_ = nullptr, *sink_ = nullptr;
  std::string csv_;
};

}  // namespace

TEST_F(EvdevFfSinkTest, EffectFollowsTheRecordedForceThenNothingStays) {
  const std::string node = bed_->add(5, &fake);
  launch("device=" + node + " fmax=2.0 mode=constant");
  constexpr int kFrames = 30;
  ASSERT_NE(gst_element_set_state(pipe_, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  for (int i = 0; i < kFrames; ++i) {
    const double r = 0.2 + 1.7 * (i % 7) / 6.0, a = i * 13.0 * M_PI / 180;
    push(frame(i, r * std::cos(a), r * std::sin(a)));
  }
  // The base zeroes the moment EOS arrives, which with sync=true is right
  // after the last frame renders: let the last frame's force reach the
  // device first, as it would in a stream that goes on.
  const double last_r = 0.2 + 1.7 * ((kFrames - 1) % 7) / 6.0;
  const double last_a = (kFrames - 1) * 13.0 * M_PI / 180;
  const double last_fx = last_r * std::cos(last_a), last_fy = last_r * std::sin(last_a);
  ASSERT_TRUE(eventually(
      [&] {
        return fake.with([&](FakeFf &f) {
          if (f.uploads.empty()) return false;
          const ff_effect &e = f.uploads.back().effect;
          return std::fabs(e.u.constant.level - last_r / 2.0 * 32767) <= 1.0 &&
                 angle_to(e.direction, last_fx, last_fy) <= 1.0;
        });
      },
      20000));
  gst_app_src_end_of_stream(GST_APP_SRC(src_));
  std::string error;
  ASSERT_TRUE(wait_end(&error));
  ASSERT_EQ(error, "");
  // EOS zeroes: the effect stops but stays uploaded until stop.
  EXPECT_TRUE(eventually([&] { return fake.with([](FakeFf &f) { return f.playing.empty(); }); }));
  const std::vector<Upload> uploads = fake.with([](FakeFf &f) { return f.uploads; });
  const auto rows = read_csv(csv_);
  ASSERT_EQ(rows.size(), static_cast<size_t>(kFrames));
  // Each upload is the force of a recorded frame, in order: 40 ms frames
  // under a 10 ms update period make it every frame, unless the machine is
  // so loaded that a frame's force is replaced before it is sent (the
  // newest wins); the last frame's always arrives.
  double worst_deg = 0, worst_level = 0;
  size_t row = 0;
  for (const Upload &u : uploads) {
    const ff_effect &e = u.effect;
    EXPECT_EQ(e.type, FF_CONSTANT);
    EXPECT_EQ(e.id, uploads[0].effect.id);  // one effect, updated in place
    auto level_error = [&](size_t k) {
      return std::fabs(e.u.constant.level - std::hypot(rows[k][0], rows[k][1]) / 2.0 * 32767);
    };
    auto deg_error = [&](size_t k) { return angle_to(e.direction, rows[k][0], rows[k][1]); };
    while (row < rows.size() && !(level_error(row) <= 1.0 && deg_error(row) <= 1.0)) ++row;
    ASSERT_LT(row, rows.size()) << "an upload that is no recorded force: level "
                                << e.u.constant.level << ", direction " << e.direction;
    worst_level = std::max(worst_level, level_error(row));
    worst_deg = std::max(worst_deg, deg_error(row));
    ++row;
  }
  EXPECT_EQ(row, rows.size());  // the last upload is the last frame's
  std::printf(
      "constant: %zu uploads for %zu frames, worst level error %.3f of 32767, worst "
      "direction %.4f deg\n",
      uploads.size(), rows.size(), worst_level, worst_deg);
  EXPECT_GE(uploads.size(), rows.size() / 2);
  GstStructure *s = stats();
  gint64 min_interval = 0;
  ASSERT_TRUE(gst_structure_get_int64(s, "min-upload-interval-ns", &min_interval));
  EXPECT_GE(min_interval, 10 * 1000 * 1000);
  gst_structure_free(s);
  // Stop: erased, gain and autocentre restored.
  gst_element_set_state(pipe_, GST_STATE_NULL);
  fake.with([](FakeFf &f) {
    EXPECT_TRUE(f.effects.empty());
    EXPECT_TRUE(f.playing.empty());
    EXPECT_EQ(f.erased, 1);
    EXPECT_EQ(f.autocenters.front(), 0);
    EXPECT_EQ(f.autocenters.back(), 0xFFFF);
    EXPECT_EQ(f.gains.back(), 0xFFFF);
    return 0;
  });
}

TEST_F(EvdevFfSinkTest, UploadsStayUnderTheUpdateRate) {
  const std::string node = bed_->add(5, &fake);
  launch("device=" + node + " sync=false update-rate=50");
  ASSERT_NE(gst_element_set_state(pipe_, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 400; ++i) {
    push(frame(i, 0.9 * std::cos(i * 0.1), 0.9 * std::sin(i * 0.1)));
    if (i % 20 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  gst_app_src_end_of_stream(GST_APP_SRC(src_));
  std::string error;
  ASSERT_TRUE(wait_end(&error));
  ASSERT_EQ(error, "");
  gst_element_set_state(pipe_, GST_STATE_NULL);
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  GstStructure *s = stats();
  guint64 uploads = 0;
  gint64 min_interval = 0;
  ASSERT_TRUE(gst_structure_get_uint64(s, "uploads", &uploads));
  ASSERT_TRUE(gst_structure_get_int64(s, "min-upload-interval-ns", &min_interval));
  gst_structure_free(s);
  std::printf(
      "update-rate=50: 400 frames, %lu uploads in %.3f s (%.1f intervals/s), min interval "
      "%.3f ms\n",
      static_cast<unsigned long>(uploads), elapsed_s, (uploads - 1) / elapsed_s,
      min_interval * 1e-6);
  EXPECT_EQ(uploads, fake.with([](FakeFf &f) { return f.uploads.size(); }));
  EXPECT_GT(uploads, 3u);
  EXPECT_LE(uploads, elapsed_s * 50 + 1);
  EXPECT_GE(min_interval, 20 * 1000 * 1000);
  EXPECT_TRUE(fake.with([](FakeFf &f) { return f.effects.empty() && f.playing.empty(); }));
}

TEST_F(EvdevFfSinkTest, PauseAndFlushStopTheEffect) {
  const std::string node = bed_->add(5, &fake);
  launch("device=" + node);
  ASSERT_NE(gst_element_set_state(pipe_, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  for (int i = 0; i < 150; ++i) push(frame(i, 0.5, 0.2));
  auto playing = [&] { return fake.with([](FakeFf &f) { return f.playing.size() == 1; }); };
  auto stopped = [&] { return fake.with([](FakeFf &f) { return f.playing.empty(); }); };
  ASSERT_TRUE(eventually(playing));
  gst_element_set_state(pipe_, GST_STATE_PAUSED);
  EXPECT_TRUE(eventually(stopped)) << "pause";
  EXPECT_EQ(fake.with([](FakeFf &f) { return f.effects.size(); }), 1u);
  gst_element_set_state(pipe_, GST_STATE_PLAYING);
  EXPECT_TRUE(eventually(playing)) << "resume";
  GstPad *sinkpad = gst_element_get_static_pad(sink_, "sink");
  gst_pad_send_event(sinkpad, gst_event_new_flush_start());
  EXPECT_TRUE(eventually(stopped)) << "flush";
  gst_pad_send_event(sinkpad, gst_event_new_flush_stop(TRUE));
  gst_object_unref(sinkpad);
  gst_element_set_state(pipe_, GST_STATE_NULL);
  EXPECT_TRUE(fake.with([](FakeFf &f) { return f.effects.empty() && f.playing.empty(); }));
}

TEST_F(EvdevFfSinkTest, UnplugEndsTheStreamWithAnError) {
  const std::string node = bed_->add(5, &fake);
  launch("device=" + node);
  ASSERT_NE(gst_element_set_state(pipe_, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  for (int i = 0; i < 100; ++i) push(frame(i, 0.3 + 0.005 * i, 0.1));
  gst_app_src_end_of_stream(GST_APP_SRC(src_));
  ASSERT_TRUE(
      eventually([&] { return fake.with([](FakeFf &f) { return f.uploads.size() > 3; }); }));
  fake.unplugged = true;  // the kernel: every call ENODEV, effects gone
  std::string error;
  ASSERT_TRUE(wait_end(&error, 10));
  EXPECT_NE(error.find("unplugged"), std::string::npos) << error;
  const size_t at_unplug = fake.with([](FakeFf &f) { return f.uploads.size(); });
  gst_element_set_state(pipe_, GST_STATE_NULL);  // no hang, no I/O on the dead node
  EXPECT_EQ(fake.with([](FakeFf &f) { return f.uploads.size(); }), at_unplug);
}

TEST_F(EvdevFfSinkTest, AutoTakesConstantElseRumble) {
  pad.constant = false;
  pad.name = "Fake Rumble Pad";
  bed_->add(2, &pad);
  launch("device=auto fmax=1.0");
  ASSERT_NE(gst_element_set_state(pipe_, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  for (int i = 0; i < 5; ++i) push(frame(i, 0.3, 0.4));
  gst_app_src_end_of_stream(GST_APP_SRC(src_));
  std::string error;
  ASSERT_TRUE(wait_end(&error));
  ASSERT_EQ(error, "");
  GstStructure *s = stats();
  EXPECT_STREQ(gst_structure_get_string(s, "mode"), "rumble");
  EXPECT_STREQ(gst_structure_get_string(s, "path"), "/dev/input/event2");
  gst_structure_free(s);
  pad.with([](FakeFf &f) {
    EXPECT_FALSE(f.uploads.empty());
    if (f.uploads.empty()) return 0;
    EXPECT_EQ(f.uploads[0].effect.type, FF_RUMBLE);
    EXPECT_EQ(f.uploads[0].effect.u.rumble.strong_magnitude, std::lround(0.5 * 65535));
    return 0;
  });
}

TEST_F(EvdevFfSinkTest, WheelTakesFxOnItsAxis) {
  wheel.name = "Fake Racing Wheel";
  bed_->add(1, &stick);
  bed_->add(4, &wheel);
  launch("device=auto device-name=wheel mode=wheel fmax=2.0");
  ASSERT_NE(gst_element_set_state(pipe_, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  push(frame(0, -0.5, 1.5));
  push(frame(1, 1.0, -1.5));
  ASSERT_TRUE(
      eventually([&] { return wheel.with([](FakeFf &f) { return f.uploads.size() == 2; }); }));
  gst_app_src_end_of_stream(GST_APP_SRC(src_));
  std::string error;
  ASSERT_TRUE(wait_end(&error));
  ASSERT_EQ(error, "");
  EXPECT_TRUE(stick.with([](FakeFf &f) { return f.uploads.empty(); }));
  wheel.with([](FakeFf &f) {
    EXPECT_EQ(f.uploads.size(), 2u);
    if (f.uploads.size() < 2) return 0;
    EXPECT_EQ(f.uploads[0].effect.direction, 0xC000);
    EXPECT_EQ(f.uploads[0].effect.u.constant.level, std::lround(-0.25 * 32767));
    EXPECT_EQ(f.uploads[1].effect.u.constant.level, std::lround(0.5 * 32767));
    return 0;
  });
}

TEST_F(EvdevFfSinkTest, GainAndRateChangeInPlaying) {
  const std::string node = bed_->add(5, &fake);
  launch("device=" + node + " gain=0.25");
  ASSERT_NE(gst_element_set_state(pipe_, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  for (int i = 0; i < 25; ++i) push(frame(i, 0.02 * i, 0.3));
  ASSERT_TRUE(eventually([&] { return fake.with([](FakeFf &f) { return !f.uploads.empty(); }); }));
  g_object_set(sink_, "gain", 0.5, "update-rate", 20.0, "level-step", 100, nullptr);
  gst_app_src_end_of_stream(GST_APP_SRC(src_));
  std::string error;
  ASSERT_TRUE(wait_end(&error));
  ASSERT_EQ(error, "");
  fake.with([](FakeFf &f) {
    EXPECT_EQ(f.gains.front(), std::lround(0.25 * 0xFFFF));
    EXPECT_NE(std::find(f.gains.begin(), f.gains.end(), std::lround(0.5 * 0xFFFF)), f.gains.end());
    return 0;
  });
}

TEST_F(EvdevFfSinkTest, MissingDeviceIsAnErrorNamingIt) {
  launch("device=/dev/input/event9");
  EXPECT_EQ(gst_element_set_state(pipe_, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  std::string error;
  ASSERT_TRUE(wait_end(&error, 5));
  EXPECT_NE(error.find("/dev/input/event9"), std::string::npos) << error;
}
