// Stability catalogue, video room (tests/stability/meson.build lists the
// rooms): frame sizes, strides and formats, caps changes, time stamps, seeks
// and scene content that break naive motion estimation. Each case runs the 2DOF chain
// featuretrack ! flowvelocity ! gaincontrol under GstHarness (the seek case
// a real pipeline on a generated file) and checks what the user feels:
// finite metas, |F| ≤ fmax, the right force where there is motion to feel,
// recovery after the stretch that has none.
//
// usage: stability-video HAPTICGEN
#include <gst/video/video.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unistd.h>
#include <vector>

#include "harness_util.h"
#include "stability_util.h"
#include "synth/scene.h"

namespace synth = haptic::synth;
using stability::Chain;
using stability::expect_sane_metas;
using test_util::buffer_from_gray;
using test_util::caps_string;

namespace {

stability::GstOnce gst_once;
std::string g_hapticgen;

constexpr GstClockTime kFrame = GST_SECOND / 30;
constexpr double kFmaxN = 2.0;
// reference-height=0: the tests here check the tracker and the time line
// against px/s of the frame at hand (the reference height has its own tests
// in tests/elements/gaincontrol_test.cpp and tests/integration).
const char *const kChain = "featuretrack ! flowvelocity ! gaincontrol fmax=2 reference-height=0";

// The arctan law on |V| with the direction kept (gaincontrol's default),
// image velocity in px/s to device force in N: eq. (7), written out here.
cv::Vec2d expected_force(cv::Vec2d v_img) {
  const double speed = cv::norm(v_img);
  if (speed == 0) return {0, 0};
  const double mag = 2.0 * kFmaxN / M_PI * std::atan(0.01 * speed);
  return {mag * v_img[0] / speed, -mag * v_img[1] / speed};  // image y down → device y up
}

cv::Vec2d force_of(GstBuffer *out) {
  const GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(out);
  if (!f) return {NAN, NAN};
  return {f->force[0], f->force[1]};
}

cv::Vec2d velocity_of(GstBuffer *out) {
  const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
  if (!m || !(m->valid & GST_HAPTIC_DOF_X)) return {NAN, NAN};
  return {m->linear[0], m->linear[1]};
}

synth::SceneRenderer pan_scene(int w, int h, cv::Vec2d v = {120, -40}, uint32_t seed = 1) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, w, h);
  sp.pan_velocity_px_s = v;
  sp.seed = seed;
  return synth::SceneRenderer(sp);
}

// Frame i of `scene` stamped `pts` (NONE allowed), pushed through `c`.
GstBuffer *push_scene(Chain &c, const synth::SceneRenderer &scene, int i, GstClockTime pts,
                      GstVideoFormat format = GST_VIDEO_FORMAT_GRAY8,
                      GstClockTime duration = kFrame) {
  cv::Mat gray;
  scene.render_gray(i, gray);
  return c.push(buffer_from_gray(gray, format, pts, duration));
}

GstBuffer *push_flat(Chain &c, int w, int h, int level, GstClockTime pts) {
  cv::Mat flat(h, w, CV_8UC1, cv::Scalar(level));
  return c.push(buffer_from_gray(flat, GST_VIDEO_FORMAT_GRAY8, pts, kFrame));
}

::testing::AssertionResult force_near(GstBuffer *out, cv::Vec2d want, double tol) {
  const cv::Vec2d got = force_of(out);
  if (cv::norm(got - want) < tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "force (" << got[0] << ", " << got[1] << ") N, want ("
                                       << want[0] << ", " << want[1] << ")";
}

}  // namespace

// A 1×1 frame: nothing to track, nothing to feel, and nothing breaks.
TEST(Video, Frame1x1) {
  for (GstVideoFormat format : {GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_I420,
                                GST_VIDEO_FORMAT_YUY2, GST_VIDEO_FORMAT_NV12}) {
    Chain c(kChain, caps_string(format, 1, 1));
    for (int i = 0; i < 4; ++i) {
      cv::Mat px(1, 1, CV_8UC1, cv::Scalar(i * 60));
      GstBuffer *out = c.push(buffer_from_gray(px, format, i * kFrame, kFrame));
      ASSERT_NE(out, nullptr);
      expect_sane_metas(out, kFmaxN, 10, "1x1");
      EXPECT_EQ(force_of(out), cv::Vec2d(0, 0));
      gst_buffer_unref(out);
    }
    std::string texts;
    EXPECT_EQ(c.warnings(&texts), 1) << texts;  // the textureless warning, once
    EXPECT_NE(texts.find("textureless"), std::string::npos) << texts;
  }
}

// 2×2: a corner detector may find something, LK has no room; finite, bounded.
TEST(Video, Frame2x2) {
  Chain c(kChain, caps_string(GST_VIDEO_FORMAT_I420, 2, 2));
  for (int i = 0; i < 6; ++i) {
    cv::Mat px = (cv::Mat_<uint8_t>(2, 2) << 0, 255, 255, 0);
    if (i % 2) cv::flip(px, px, 1);  // a checkerboard that "moves" by a pixel
    GstBuffer *out = c.push(buffer_from_gray(px, GST_VIDEO_FORMAT_I420, i * kFrame, kFrame));
    ASSERT_NE(out, nullptr);
    expect_sane_metas(out, kFmaxN, 10, "2x2");
    const GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(out);
    ASSERT_NE(t, nullptr);
    for (guint k = 0; k < t->n_tracks; ++k) {
      EXPECT_GE(t->tracks[k].x, 0);
      EXPECT_LE(t->tracks[k].x, 2);
    }
    gst_buffer_unref(out);
  }
}

// 8K: the pan is felt as it is at 640×480 (three GRAY8 frames only; the
// first is a 1920×1080 render tiled 4×4, the later ones it shifted by whole
// pixels, 4 px right and 2 px up a frame: rendering 8K would take longer
// than the case).
TEST(Video, Frame7680x4320) {
  const synth::SceneRenderer scene = pan_scene(1920, 1080, {120, -60});
  cv::Mat tile, first;
  scene.render_gray(0, tile);
  cv::repeat(tile, 4, 4, first);
  ASSERT_EQ(first.size(), cv::Size(7680, 4320));
  Chain c(kChain, caps_string(GST_VIDEO_FORMAT_GRAY8, 7680, 4320));
  for (int i = 0; i < 3; ++i) {
    cv::Mat gray;
    const cv::Matx23d shift(1, 0, 4.0 * i, 0, 1, -2.0 * i);
    cv::warpAffine(first, gray, shift, first.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT);
    GstBuffer *out = c.push(buffer_from_gray(gray, GST_VIDEO_FORMAT_GRAY8, i * kFrame, kFrame));
    ASSERT_NE(out, nullptr);
    expect_sane_metas(out, kFmaxN, 10, "8K");
    if (i > 0) {
      EXPECT_LT(cv::norm(velocity_of(out) - cv::Vec2d(120, -60)), 3.0)
          << velocity_of(out)[0] << ", " << velocity_of(out)[1];
      EXPECT_TRUE(force_near(out, expected_force({120, -60}), 0.02));
    }
    gst_buffer_unref(out);
  }
}

// Odd width and height, so every plane has a padded stride, in every format
// featuretrack accepts: the same velocity in each.
TEST(Video, OddWidthPaddedStrideEveryFormat) {
  const GstVideoFormat formats[] = {
      GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_I420, GST_VIDEO_FORMAT_YV12, GST_VIDEO_FORMAT_NV12,
      GST_VIDEO_FORMAT_NV21,  GST_VIDEO_FORMAT_Y41B, GST_VIDEO_FORMAT_Y42B, GST_VIDEO_FORMAT_Y444,
      GST_VIDEO_FORMAT_A420,  GST_VIDEO_FORMAT_YUY2, GST_VIDEO_FORMAT_UYVY, GST_VIDEO_FORMAT_YVYU};
  const int w = 321, h = 241;
  const synth::SceneRenderer scene = pan_scene(w, h);
  for (GstVideoFormat format : formats) {
    SCOPED_TRACE(gst_video_format_to_string(format));
    GstVideoInfo info;
    gst_video_info_set_format(&info, format, w, h);
    EXPECT_NE(GST_VIDEO_INFO_PLANE_STRIDE(&info, 0),
              w * GST_VIDEO_FORMAT_INFO_PSTRIDE(info.finfo, 0))
        << "stride not padded: the case is not exercised";
    Chain c(kChain, caps_string(format, w, h));
    for (int i = 0; i < 4; ++i) {
      GstBuffer *out = push_scene(c, scene, i, scene.pts_ns(i), format);
      ASSERT_NE(out, nullptr);
      expect_sane_metas(out, kFmaxN, 10, gst_video_format_to_string(format));
      const GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(out);
      ASSERT_NE(t, nullptr);
      EXPECT_GT(t->n_tracks, 30u);
      for (guint k = 0; k < t->n_tracks; ++k) {
        EXPECT_LT(t->tracks[k].x, w);
        EXPECT_LT(t->tracks[k].y, h);
      }
      if (i > 0) {
        EXPECT_LT(cv::norm(velocity_of(out) - cv::Vec2d(120, -40)), 3.0);
      }
      gst_buffer_unref(out);
    }
  }
}

// Size and format change mid-stream: tracks start anew in the new geometry
// (no stale positions, no velocity across the change), then the new motion
// is felt.
TEST(Video, CapsChangeMidStreamSizeAndFormat) {
  const synth::SceneRenderer a = pan_scene(320, 240, {120, -40});
  const synth::SceneRenderer b = pan_scene(641, 479, {-90, 60}, 7);
  Chain c(kChain, caps_string(GST_VIDEO_FORMAT_GRAY8, 320, 240));
  for (int i = 0; i < 4; ++i) gst_buffer_unref(push_scene(c, a, i, a.pts_ns(i)));
  gst_harness_set_src_caps_str(c.h, caps_string(GST_VIDEO_FORMAT_NV12, 641, 479).c_str());
  const GstClockTime base = 4 * kFrame;
  for (int i = 0; i < 4; ++i) {
    GstBuffer *out = push_scene(c, b, i, base + b.pts_ns(i), GST_VIDEO_FORMAT_NV12);
    ASSERT_NE(out, nullptr);
    expect_sane_metas(out, kFmaxN, 10, "after caps change");
    const GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(out);
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->roi.width, 641);
    if (i == 0) {
      EXPECT_FALSE(GST_CLOCK_TIME_IS_VALID(t->dt)) << "Δt across the caps change";
      for (guint k = 0; k < t->n_tracks; ++k) EXPECT_EQ(t->tracks[k].status, GST_HAPTIC_TRACK_NEW);
      EXPECT_EQ(force_of(out), cv::Vec2d(0, 0));
    } else {
      EXPECT_LT(cv::norm(velocity_of(out) - cv::Vec2d(-90, 60)), 3.0);
      EXPECT_TRUE(force_near(out, expected_force({-90, 60}), 0.03));
    }
    gst_buffer_unref(out);
  }
  // And back down, to the small size in GRAY8.
  gst_harness_set_src_caps_str(c.h, caps_string(GST_VIDEO_FORMAT_GRAY8, 320, 240).c_str());
  for (int i = 0; i < 3; ++i) {
    GstBuffer *out = push_scene(c, a, i, 10 * kFrame + a.pts_ns(i));
    ASSERT_NE(out, nullptr);
    expect_sane_metas(out, kFmaxN, 10, "back to 320x240");
    if (i > 0) {
      EXPECT_LT(cv::norm(velocity_of(out) - cv::Vec2d(120, -40)), 3.0);
    }
    gst_buffer_unref(out);
  }
}

// Frame intervals from 10 to 100 ms at framerate 0/1: the velocity is that
// of the scene in px/s whatever the interval (Δt from the PTS, eq. (1)).
TEST(Video, VariableFrameRate) {
  // One scene at 1000 fps so any interval in ms is a whole number of its frames.
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 320, 240);
  sp.fps = 1000;
  sp.n_frames = 2000;
  sp.pan_velocity_px_s = {150, 50};
  const synth::SceneRenderer scene(sp);
  Chain c(kChain, caps_string(GST_VIDEO_FORMAT_I420, 320, 240, 0));
  const int steps_ms[] = {33, 10, 50, 17, 100, 40, 25, 66, 12};
  int at_ms = 0;
  gst_buffer_unref(push_scene(c, scene, 0, 0, GST_VIDEO_FORMAT_I420, GST_CLOCK_TIME_NONE));
  for (int step : steps_ms) {
    at_ms += step;
    GstBuffer *out = push_scene(c, scene, at_ms, static_cast<GstClockTime>(at_ms) * GST_MSECOND,
                                GST_VIDEO_FORMAT_I420, GST_CLOCK_TIME_NONE);
    ASSERT_NE(out, nullptr);
    expect_sane_metas(out, kFmaxN, 10, "vfr");
    EXPECT_EQ(gst_buffer_get_haptic_tracks_meta(out)->dt,
              static_cast<GstClockTime>(step) * GST_MSECOND);
    EXPECT_LT(cv::norm(velocity_of(out) - cv::Vec2d(150, 50)), 4.0)
        << "after " << step << " ms: " << velocity_of(out)[0] << ", " << velocity_of(out)[1];
    gst_buffer_unref(out);
  }
}

namespace {

// Pushes the pan scene with the given PTS per frame (duration one frame);
// frames from `check_from` on must give the scene's velocity.
void expect_pts_pattern(const std::vector<GstClockTime> &pts, int check_from, const char *what) {
  SCOPED_TRACE(what);
  const synth::SceneRenderer scene = pan_scene(320, 240);
  Chain c(kChain, caps_string(GST_VIDEO_FORMAT_GRAY8, 320, 240));
  for (size_t i = 0; i < pts.size(); ++i) {
    GstBuffer *out = push_scene(c, scene, static_cast<int>(i), pts[i]);
    ASSERT_NE(out, nullptr);
    expect_sane_metas(out, kFmaxN, 10, what);
    if (static_cast<int>(i) >= check_from) {
      const GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(out);
      EXPECT_EQ(t->dt, kFrame) << "frame " << i;
      EXPECT_LT(cv::norm(velocity_of(out) - cv::Vec2d(120, -40)), 3.0) << "frame " << i;
      EXPECT_TRUE(force_near(out, expected_force({120, -40}), 0.03));
    }
    gst_buffer_unref(out);
  }
}

}  // namespace

TEST(Video, PtsDuplicated) {
  expect_pts_pattern({0, kFrame, kFrame, kFrame, 4 * kFrame, 4 * kFrame, 6 * kFrame}, 1,
                     "duplicated");
}

TEST(Video, PtsMissing) {
  const GstClockTime none = GST_CLOCK_TIME_NONE;
  expect_pts_pattern({none, none, 2 * kFrame, none, 4 * kFrame, none, none}, 1, "missing");
}

TEST(Video, PtsBackwards) {
  expect_pts_pattern({10 * kFrame, 11 * kFrame, 5 * kFrame, 6 * kFrame, 2 * kFrame, 0, kFrame}, 1,
                     "backwards");
}

TEST(Video, PtsJumpByHours) {
  const GstClockTime hours = 3 * 3600 * GST_SECOND;
  expect_pts_pattern({0, kFrame, hours, hours + kFrame, 2 * hours, 2 * hours + kFrame, kFrame}, 1,
                     "jump by hours");
}

// A seek (flush) mid-stream: no velocity across it, force back after one
// frame; and a real pipeline seeking back and forth ends at EOS with every
// rendered force finite and bounded.
TEST(Video, SeekAndFlushMidStream) {
  const synth::SceneRenderer scene = pan_scene(320, 240);
  {
    Chain c("featuretrack ! flowvelocity ! gaincontrol fmax=2 method=linear",
            caps_string(GST_VIDEO_FORMAT_GRAY8, 320, 240));
    for (int i = 0; i < 5; ++i) gst_buffer_unref(push_scene(c, scene, i, scene.pts_ns(i)));
    c.flush();
    // Seek to frame 40 (the plane is elsewhere): first frame has no Δt.
    GstBuffer *out = push_scene(c, scene, 40, scene.pts_ns(40));
    ASSERT_NE(out, nullptr);
    EXPECT_FALSE(GST_CLOCK_TIME_IS_VALID(gst_buffer_get_haptic_tracks_meta(out)->dt));
    EXPECT_EQ(force_of(out), cv::Vec2d(0, 0));
    gst_buffer_unref(out);
    out = push_scene(c, scene, 41, scene.pts_ns(41));
    expect_sane_metas(out, kFmaxN, 10, "after flush");
    // Linear law, Vmax(T) reset by the flush: the pan is felt at fmax again.
    EXPECT_NEAR(cv::norm(force_of(out)), kFmaxN, 1e-6);
    gst_buffer_unref(out);
  }
  ASSERT_FALSE(g_hapticgen.empty());
  const std::string dir = ::testing::TempDir();
  const std::string file = dir + "stability_seek.webm", csv = dir + "stability_seek.csv";
  const std::string cmd = g_hapticgen + " -q --scene pan --size 320x240 --frames 90 -o " + file;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string desc = "filesrc location=" + file +
                           " ! decodebin ! featuretrack ! flowvelocity ! gaincontrol fmax=2 ! "
                           "spidarsink sync=false device=record location=" +
                           csv;
  GstElement *pipe = gst_parse_launch(desc.c_str(), nullptr);
  ASSERT_NE(pipe, nullptr);
  gst_element_set_state(pipe, GST_STATE_PAUSED);
  ASSERT_NE(gst_element_get_state(pipe, nullptr, nullptr, 10 * GST_SECOND),
            GST_STATE_CHANGE_FAILURE);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  // Seek while playing, three times, forward and back.
  for (GstClockTime to : {2 * GST_SECOND, GST_SECOND / 2, 2 * GST_SECOND + GST_SECOND / 3}) {
    g_usleep(30000);
    EXPECT_TRUE(gst_element_seek_simple(
        pipe, GST_FORMAT_TIME,
        static_cast<GstSeekFlags>(GST_SEEK_FLAG_FLUSH | GST_SEEK_FLAG_ACCURATE),
        static_cast<gint64>(to)));
  }
  const stability::RunEnd end = stability::run_to_end(pipe, 30 * GST_SECOND);
  gst_object_unref(pipe);
  EXPECT_TRUE(end.eos) << end.error;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  int rows = 0, felt = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::getline(ss, cell, ',');
    double f[6];
    for (double &v : f) {
      std::getline(ss, cell, ',');
      v = std::stod(cell);
    }
    ASSERT_TRUE(std::isfinite(f[0]) && std::isfinite(f[1])) << line;
    EXPECT_LE(std::hypot(f[0], f[1]), kFmaxN) << line;
    felt += f[0] > 0.5;  // the pan is rightwards
    ++rows;
  }
  EXPECT_GT(rows, 20);
  EXPECT_GT(felt, rows / 2) << "the pan is not felt after the seeks";
  unlink(file.c_str());
  unlink(csv.c_str());
}

// An accurate seek to a point between two frames: the decoder clips the
// first frame's PTS up to the seek point, so its PTS step to the next frame
// is a fraction of a frame (6 ms at 30 fps) while the picture moved by a
// whole one. The force rendered just after the seek must be that of the
// frames around it, not five times the velocity.
TEST(Video, AccurateSeekBetweenFramesGivesNoForceJump) {
  ASSERT_FALSE(g_hapticgen.empty());
  const std::string dir = ::testing::TempDir();
  const std::string file = dir + "stability_accurate_seek.webm",
                    csv = dir + "stability_accurate_seek.csv";
  const std::string cmd = g_hapticgen +
                          " -q --scene pan --size 320x240 --fps 30 --frames 60 --velocity 120,0 "
                          "-o " +
                          file;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string desc = "filesrc location=" + file +
                           " ! decodebin ! featuretrack ! flowvelocity ! gaincontrol fmax=2 ! "
                           "spidarsink sync=false device=record location=" +
                           csv;
  GstElement *pipe = gst_parse_launch(desc.c_str(), nullptr);
  ASSERT_NE(pipe, nullptr);
  gst_element_set_state(pipe, GST_STATE_PAUSED);
  ASSERT_NE(gst_element_get_state(pipe, nullptr, nullptr, 10 * GST_SECOND),
            GST_STATE_CHANGE_FAILURE);
  // Frame 30 is at 1000 ms, frame 31 at 1033 ms: seek to 1027 ms.
  const GstClockTime seek_to = GST_SECOND + 27 * GST_MSECOND;
  ASSERT_TRUE(gst_element_seek_simple(
      pipe, GST_FORMAT_TIME,
      static_cast<GstSeekFlags>(GST_SEEK_FLAG_FLUSH | GST_SEEK_FLAG_ACCURATE),
      static_cast<gint64>(seek_to)));
  ASSERT_NE(gst_element_get_state(pipe, nullptr, nullptr, 10 * GST_SECOND),
            GST_STATE_CHANGE_FAILURE);
  const stability::RunEnd end = stability::run_to_end(pipe, 30 * GST_SECOND);
  gst_object_unref(pipe);
  ASSERT_TRUE(end.eos) << end.error;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::pair<int64_t, double>> felt;  // pts (ns), |F| (N), after the seek
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::getline(ss, cell, ',');
    const int64_t pts = std::stoll(cell);
    double f[6];
    for (double &v : f) {
      std::getline(ss, cell, ',');
      v = std::stod(cell);
    }
    const double mag = std::hypot(f[0], f[1]);
    if (pts >= static_cast<int64_t>(seek_to) && mag > 0.05) felt.emplace_back(pts, mag);
  }
  ASSERT_GT(felt.size(), 10u);
  // The first force after the seek against the frames after it: within
  // their spread (a clipped Δt would give about 1.7 N against 1.1 N).
  double lo = 1e9, hi = 0;
  for (size_t i = 1; i < felt.size(); ++i) {
    lo = std::min(lo, felt[i].second);
    hi = std::max(hi, felt[i].second);
  }
  const double noise = std::max(0.05, hi - lo);
  EXPECT_NEAR(felt[0].second, 0.5 * (lo + hi), noise)
      << "first force after the seek at " << felt[0].first << " ns; later ones " << lo << ".." << hi
      << " N";
  EXPECT_LT(hi - lo, 0.2) << "the force of a steady pan varies";
  unlink(file.c_str());
  unlink(csv.c_str());
}

// Flat grey, then texture: one warning that says why nothing is felt, zero
// force meanwhile, and force again as soon as there is texture.
TEST(Video, TexturelessThenTexture) {
  const synth::SceneRenderer scene = pan_scene(320, 240);
  Chain c(kChain, caps_string(GST_VIDEO_FORMAT_GRAY8, 320, 240));
  for (int i = 0; i < 8; ++i) {
    GstBuffer *out = push_flat(c, 320, 240, 128, i * kFrame);
    ASSERT_NE(out, nullptr);
    expect_sane_metas(out, kFmaxN, 10, "textureless");
    EXPECT_EQ(force_of(out), cv::Vec2d(0, 0));
    gst_buffer_unref(out);
  }
  std::string texts;
  EXPECT_EQ(c.warnings(&texts), 1) << texts;
  EXPECT_NE(texts.find("textureless"), std::string::npos) << texts;
  for (int i = 8; i < 12; ++i) {
    GstBuffer *out = push_scene(c, scene, i, i * kFrame);
    expect_sane_metas(out, kFmaxN, 10, "texture");
    if (i > 8) {
      EXPECT_TRUE(force_near(out, expected_force({120, -40}), 0.03));
    }
    gst_buffer_unref(out);
  }
  EXPECT_EQ(c.warnings(), 0);
}

// A strobe: flat black and white frames alternating (nothing to feel, no
// false motion), then a textured pan under a flashing light (every other
// frame brighter): bounded throughout, and the pan felt when the light steadies.
TEST(Video, Strobe) {
  const synth::SceneRenderer scene = pan_scene(320, 240);
  for (const char *law : {"arctan", "linear"}) {
    SCOPED_TRACE(law);
    Chain c(
        std::string("featuretrack ! flowvelocity ! gaincontrol fmax=2 reference-height=0 method=") +
            law,
        caps_string(GST_VIDEO_FORMAT_GRAY8, 320, 240));
    int i = 0;
    for (; i < 10; ++i) {
      GstBuffer *out = push_flat(c, 320, 240, i % 2 ? 255 : 0, i * kFrame);
      expect_sane_metas(out, kFmaxN, 10, "black/white");
      EXPECT_EQ(force_of(out), cv::Vec2d(0, 0));
      gst_buffer_unref(out);
    }
    for (; i < 30; ++i) {
      cv::Mat gray;
      scene.render_gray(i, gray);
      if (i % 2) gray = gray * 0.3 + 170;  // the flash: bright, low contrast
      GstBuffer *out = c.push(buffer_from_gray(gray, GST_VIDEO_FORMAT_GRAY8, i * kFrame, kFrame));
      expect_sane_metas(out, kFmaxN, 10, "flashing");
      gst_buffer_unref(out);
    }
    for (int k = 0; k < 4; ++k, ++i) {
      GstBuffer *out = push_scene(c, scene, i, i * kFrame);
      expect_sane_metas(out, kFmaxN, 10, "steady");
      if (k > 0 && std::string(law) == "arctan") {
        EXPECT_TRUE(force_near(out, expected_force({120, -40}), 0.05));
      }
      if (k > 0 && std::string(law) == "linear") {
        EXPECT_GT(force_of(out)[0], 0);
      }
      gst_buffer_unref(out);
    }
  }
}

// A cut to a different scene: the frame of the cut may give any motion, but
// bounded; within three frames the force is that of the new scene.
TEST(Video, OneFrameCut) {
  const synth::SceneRenderer a = pan_scene(320, 240, {120, -40}, 1);
  const synth::SceneRenderer b = pan_scene(320, 240, {-60, -100}, 99);
  Chain c(kChain, caps_string(GST_VIDEO_FORMAT_GRAY8, 320, 240));
  int i = 0;
  for (; i < 10; ++i) {
    GstBuffer *out = push_scene(c, a, i, i * kFrame);
    if (i > 0) {
      EXPECT_TRUE(force_near(out, expected_force({120, -40}), 0.03));
    }
    gst_buffer_unref(out);
  }
  for (int k = 0; k < 6; ++k, ++i) {
    GstBuffer *out = push_scene(c, b, i, i * kFrame);
    expect_sane_metas(out, kFmaxN, 10, "cut");
    if (k >= 3) {
      EXPECT_TRUE(force_near(out, expected_force({-60, -100}), 0.05)) << "frame " << k;
    }
    gst_buffer_unref(out);
  }
}

// A hard cut between two different generated shots (a pan, then the
// moving-objects scene under other light): the cut is flagged on the tracks
// meta, nothing is felt on its frame, no frame around it jumps above 1.25×
// the largest of the five before it plus 0.1 N, and roi-mode=lock says it
// lost its object at the cut.
TEST(Video, HardCutGivesNoForceSpikeAndLockLosesItsObject) {
  const synth::SceneRenderer a = pan_scene(320, 240, {120, -40}, 1);
  synth::SceneParams bp = synth::default_objects_scene(320, 240);
  bp.seed = 5;
  const synth::SceneRenderer b(bp);
  auto frame = [&](int i, int cut_at) {
    cv::Mat gray;
    if (i < cut_at) {
      a.render_gray(i, gray);
    } else {
      b.render_gray(i - cut_at, gray);
      gray.convertTo(gray, CV_8UC1, 0.6, 10);  // another shot, another light
    }
    return gray;
  };
  constexpr int kCut = 15, kEnd = 30;
  for (const char *props : {"", "roi-mode=lock roi-size=0.4"}) {
    SCOPED_TRACE(props);
    Chain c(std::string("featuretrack ") + props +
                " ! flowvelocity ! gaincontrol fmax=2 reference-height=0",
            caps_string(GST_VIDEO_FORMAT_GRAY8, 320, 240));
    std::vector<double> felt;
    for (int i = 0; i < kEnd; ++i) {
      GstBuffer *out =
          c.push(buffer_from_gray(frame(i, kCut), GST_VIDEO_FORMAT_GRAY8, i * kFrame, kFrame));
      ASSERT_NE(out, nullptr);
      expect_sane_metas(out, kFmaxN, 10, "hard cut");
      const GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(out);
      ASSERT_NE(t, nullptr);
      EXPECT_EQ((t->flags & GST_HAPTIC_TRACKS_FLAG_CUT) != 0, i == kCut) << "frame " << i;
      felt.push_back(cv::norm(force_of(out)));
      if (i == kCut) {
        for (guint k = 0; k < t->n_tracks; ++k)
          EXPECT_NE(t->tracks[k].status, GST_HAPTIC_TRACK_TRACKED);
        EXPECT_EQ(felt.back(), 0.0) << "nothing felt across the cut";
      }
      gst_buffer_unref(out);
    }
    EXPECT_GT(felt[kCut - 1], 0.5) << "the pan was felt before the cut";
    for (int i = 5; i < kEnd; ++i) {
      const double before = *std::max_element(felt.begin() + i - 5, felt.begin() + i);
      EXPECT_LE(felt[i], 1.25 * before + 0.1) << "frame " << i << " (cut at " << kCut << ")";
    }
    std::string texts;
    const int warnings = c.warnings(&texts);
    if (std::string(props).find("lock") != std::string::npos) {
      EXPECT_GE(warnings, 1);
      EXPECT_NE(texts.find("shot cut"), std::string::npos) << texts;
    } else {
      EXPECT_EQ(texts.find("shot cut"), std::string::npos) << texts;
    }
  }
}

int main(int argc, char **argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc > 1) g_hapticgen = argv[1];
  return RUN_ALL_TESTS();
}
