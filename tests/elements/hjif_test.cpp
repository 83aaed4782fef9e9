// hjifsink and hjifsrc against the plugin in the build tree: a stream of
// force metas written as a track and played back through spidarsink's
// recorder, the force at every frame time within one amplitude step; errors
// on unwritable and malformed files; seeks; playing beside a video.
#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct GstOnce {
  GstOnce() { gst_init(nullptr, nullptr); }
} gst_once;

constexpr double kFmax = 4.0, kTauMax = 0.5;
constexpr int kFps = 25;

struct Frame {
  GstClockTime pts;
  double f[3], t[3];
};

std::vector<Frame> make_frames(int n) {
  std::vector<Frame> v;
  for (int i = 0; i < n; ++i) {
    const double u = double(i) / kFps;
    Frame fr;
    fr.pts = GstClockTime(i) * GST_SECOND / kFps;
    // Within the limits: |F| ≤ 3.8 N < fmax, |τ| ≤ 0.4 N·m < τmax.
    fr.f[0] = 2.0 * std::cos(u);
    fr.f[1] = 2.0 * std::sin(2.1 * u);
    fr.f[2] = -2.0 * std::sin(0.5 * u);
    fr.t[0] = 0.0;
    fr.t[1] = 0.1;
    fr.t[2] = 0.3 * std::cos(u);
    v.push_back(fr);
  }
  return v;
}

std::string run(const std::string &desc, GstElement **keep = nullptr) {
  GError *err = nullptr;
  GstElement *p = gst_parse_launch(desc.c_str(), &err);
  if (!p) {
    std::string m = err ? err->message : "parse failed";
    g_clear_error(&err);
    return m;
  }
  g_clear_error(&err);  // a warning on success
  if (keep)
    *keep = p;
  else
    gst_object_unref(p);
  return "";
}

// Plays p to EOS or error; returns the error text, empty on EOS.
std::string play(GstElement *p, GstClockTime timeout = 60 * GST_SECOND) {
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  GstMessage *m =
      gst_bus_timed_pop_filtered(bus, timeout, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  std::string out;
  if (!m) {
    out = "timeout";
  } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
    GError *e = nullptr;
    gst_message_parse_error(m, &e, nullptr);
    out = e->message;
    g_error_free(e);
  }
  if (m) gst_message_unref(m);
  gst_object_unref(bus);
  gst_element_set_state(p, GST_STATE_NULL);
  return out;
}

std::string write_track(const std::string &path, const std::vector<Frame> &frames) {
  GstElement *p = nullptr;
  std::string e =
      run("appsrc name=src format=time caps=video/x-raw,format=GRAY8,width=8,height=8,"
          "framerate=25/1 ! hjifsink name=sink fmax=4 tau-max=0.5 location=" +
              path,
          &p);
  if (!e.empty()) return e;
  GstElement *src = gst_bin_get_by_name(GST_BIN(p), "src");
  gst_element_set_state(p, GST_STATE_PLAYING);
  for (const Frame &fr : frames) {
    GstBuffer *b = gst_buffer_new_allocate(nullptr, 64, nullptr);
    gst_buffer_memset(b, 0, 0, 64);
    GST_BUFFER_PTS(b) = fr.pts;
    GST_BUFFER_DURATION(b) = GST_SECOND / kFps;
    GstHapticForceMeta *m = gst_buffer_add_haptic_force_meta(b);
    for (int i = 0; i < 3; ++i) {
      m->force[i] = fr.f[i];
      m->torque[i] = fr.t[i];
    }
    m->valid = GST_HAPTIC_DOF_LINEAR | GST_HAPTIC_DOF_ANGULAR;
    gst_app_src_push_buffer(GST_APP_SRC(src), b);
  }
  gst_app_src_end_of_stream(GST_APP_SRC(src));
  gst_object_unref(src);
  const std::string result = play(p);
  gst_object_unref(p);
  return result;
}

std::vector<std::vector<double>> read_csv(const std::string &path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

class Hjif : public ::testing::TestWithParam<const char *> {};

TEST_P(Hjif, PlaybackRendersTheRecordedForceWithinOneStep) {
  const std::string dir = ::testing::TempDir();
  const std::string track = dir + "hjif_elements." + GetParam();
  const std::string csv = dir + "hjif_elements_" + GetParam() + ".csv";
  const std::vector<Frame> frames = make_frames(250);  // 10 s at 25 fps
  ASSERT_EQ(write_track(track, frames), "");
  GstElement *p = nullptr;
  ASSERT_EQ(run("hjifsrc location=" + track +
                    " ! spidarsink device=record sync=false fmax=4 tau-max=0.5 location=" + csv,
                &p),
            "");
  ASSERT_EQ(play(p), "");
  gst_object_unref(p);
  const auto rows = read_csv(csv);
  ASSERT_EQ(rows.size(), frames.size());
  double worst_f = 0, worst_t = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    // Frame times are 40 ms apart: each is a keyframe time, exactly.
    EXPECT_EQ(GstClockTime(rows[i][0]), frames[i].pts) << i;
    for (int a = 0; a < 3; ++a) {
      worst_f = std::max(worst_f, std::abs(rows[i][1 + a] - frames[i].f[a]));
      worst_t = std::max(worst_t, std::abs(rows[i][4 + a] - frames[i].t[a]));
    }
  }
  std::printf("%s: worst |ΔF| %.5f N (one step %.5f N), worst |Δτ| %.6f N·m (step %.6f)\n",
              GetParam(), worst_f, kFmax * 2 / 255, worst_t, kTauMax * 2 / 255);
  EXPECT_LE(worst_f, kFmax * 2.0 / 255.0 + 1e-6);  // CSV keeps 6 decimals
  EXPECT_LE(worst_t, kTauMax * 2.0 / 255.0 + 1e-6);
}

TEST_P(Hjif, SeekStartsAtTheFirstTimeAfterTheTarget) {
  const std::string track = ::testing::TempDir() + "hjif_seek." + GetParam();
  ASSERT_EQ(write_track(track, make_frames(250)), "");
  GstElement *p = nullptr;
  ASSERT_EQ(run("hjifsrc location=" + track + " ! appsink name=out sync=false", &p), "");
  GstElement *out = gst_bin_get_by_name(GST_BIN(p), "out");
  gst_element_set_state(p, GST_STATE_PAUSED);
  ASSERT_EQ(gst_element_get_state(p, nullptr, nullptr, 10 * GST_SECOND), GST_STATE_CHANGE_SUCCESS);
  gint64 dur = 0;
  ASSERT_TRUE(gst_element_query_duration(p, GST_FORMAT_TIME, &dur));
  EXPECT_EQ(dur, gint64(9960 * GST_MSECOND));
  ASSERT_TRUE(gst_element_seek_simple(p, GST_FORMAT_TIME,
                                      GstSeekFlags(GST_SEEK_FLAG_FLUSH | GST_SEEK_FLAG_ACCURATE),
                                      gint64(2010 * GST_MSECOND)));
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstSample *s = gst_app_sink_try_pull_sample(GST_APP_SINK(out), 10 * GST_SECOND);
  ASSERT_NE(s, nullptr);
  GstBuffer *b = gst_sample_get_buffer(s);
  EXPECT_EQ(GST_BUFFER_PTS(b), 2040 * GST_MSECOND);  // the next frame time after 2.01 s
  const GstHapticForceMeta *m = gst_buffer_get_haptic_force_meta(b);
  ASSERT_NE(m, nullptr);
  EXPECT_NEAR(m->force[0], 2.0 * std::cos(2.04), kFmax * 2 / 255);
  GstCaps *caps = gst_sample_get_caps(s);
  EXPECT_TRUE(gst_structure_has_name(gst_caps_get_structure(caps, 0), "haptics/x-hjif"));
  gst_sample_unref(s);
  gst_object_unref(out);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(p);
}

INSTANTIATE_TEST_SUITE_P(Formats, Hjif, ::testing::Values("hjif", "hmpg"));

TEST(HjifErrors, UnwritablePathIsAnErrorNamingIt) {
  const std::string e = write_track("/nonexistent-dir/x.hjif", make_frames(3));
  EXPECT_NE(e.find("/nonexistent-dir/x.hjif"), std::string::npos) << e;
  EXPECT_NE(e.find("for writing"), std::string::npos) << e;
  const std::string e2 = write_track(::testing::TempDir() + "x.csv", make_frames(3));
  EXPECT_NE(e2.find(".hjif"), std::string::npos) << e2;
}

TEST(HjifErrors, MalformedTrackIsAnErrorNamingFieldAndPath) {
  const std::string path = ::testing::TempDir() + "hjif_bad.hjif";
  ASSERT_EQ(write_track(path, make_frames(10)), "");
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const size_t at = text.find("\"timescale\": 1000");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 17, "\"timescale\": -5");
  std::ofstream(path) << text;
  GstElement *p = nullptr;
  ASSERT_EQ(run("hjifsrc location=" + path + " ! fakesink", &p), "");
  const std::string e = play(p);
  gst_object_unref(p);
  EXPECT_NE(e.find("/timescale"), std::string::npos) << e;
  EXPECT_NE(e.find(path), std::string::npos) << e;
}

// A video and a track in one pipeline, both synced to its clock: they end
// together, in real time.
TEST(HjifSync, PlaysBesideAVideo) {
  const std::string track = ::testing::TempDir() + "hjif_sync.hjif";
  const std::string csv = ::testing::TempDir() + "hjif_sync.csv";
  ASSERT_EQ(write_track(track, make_frames(25)), "");  // 1 s
  GstElement *p = nullptr;
  ASSERT_EQ(run("videotestsrc num-buffers=25 ! video/x-raw,framerate=25/1,width=64,height=48 ! "
                "fakesink sync=true  hjifsrc location=" +
                    track + " ! spidarsink device=record sync=true location=" + csv,
                &p),
            "");
  const gint64 t0 = g_get_monotonic_time();
  ASSERT_EQ(play(p), "");
  const double s = double(g_get_monotonic_time() - t0) * 1e-6;
  gst_object_unref(p);
  EXPECT_GT(s, 0.9);  // 0.96 s of track on the clock, not as fast as possible
  EXPECT_EQ(read_csv(csv).size(), 25u);
}

// hapticplay --export writes what it renders; --track plays it back
// instead of analysing: the same force at every frame (within one step).
std::string tool(const char *name) {
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return "";
  exe[n] = 0;
  std::string dir(exe);
  dir.erase(dir.rfind('/'));
  const std::string p = dir + "/../../gst/tools/" + name;
  return access(p.c_str(), X_OK) == 0 ? p : "";
}

int sh(const std::string &cmd) {
  return std::system(cmd.c_str());
}

TEST(HjifHapticplay, ExportThenTrackRendersTheSameForce) {
  const std::string play = tool("hapticplay"), gen = tool("hapticgen");
  if (play.empty() || gen.empty()) GTEST_SKIP() << "hapticplay or hapticgen not built";
  const std::string d = ::testing::TempDir();
  const std::string clip = d + "hjif_pan.webm", track = d + "hjif_pan.hjif";
  const std::string a = d + "hjif_pan_a.csv", b = d + "hjif_pan_b.csv";
  ASSERT_EQ(sh("'" + gen + "' -q --scene pan --size 160x120 --frames 20 --velocity 100,0 -o '" +
               clip + "'"),
            0);
  ASSERT_EQ(sh("DISPLAY= WAYLAND_DISPLAY= '" + play + "' '" + clip +
               "' -q --fast --fmax 2 --device 'record:" + a + "' --export '" + track + "'"),
            0);
  ASSERT_EQ(sh("DISPLAY= WAYLAND_DISPLAY= '" + play + "' '" + clip +
               "' -q --fast --fmax 2 --device 'record:" + b + "' --track '" + track + "'"),
            0);
  const auto ra = read_csv(a), rb = read_csv(b);
  ASSERT_EQ(ra.size(), 20u);
  ASSERT_EQ(rb.size(), ra.size());
  double worst = 0, biggest = 0;
  for (size_t i = 0; i < ra.size(); ++i) {
    // Positions are whole ms (timescale 1000): a 30 fps frame at 33.333 ms
    // plays at 33 ms.
    EXPECT_LE(std::abs(rb[i][0] - ra[i][0]), 0.5e6) << "pts of frame " << i;
    for (int k = 1; k <= 3; ++k) {
      worst = std::max(worst, std::abs(rb[i][size_t(k)] - ra[i][size_t(k)]));
      biggest = std::max(biggest, std::abs(ra[i][size_t(k)]));
    }
  }
  EXPECT_GT(biggest, 0.5);  // the pan is felt
  EXPECT_LE(worst, 2.0 * 2.0 / 255.0 + 1e-6);
  // The track is refused with a sentence when it is not .hjif or .hmpg.
  EXPECT_NE(sh("'" + play + "' '" + clip + "' --track x.csv 2>/dev/null"), 0);
}

}  // namespace
