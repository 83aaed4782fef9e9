// featuretrack under GstHarness on synthetic frames: every luma layout,
// restarts, the region, time stamps.
#include <gst/check/gstharness.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "harness_util.h"
#include "synth/scene.h"

namespace synth = haptic::synth;
using namespace test_util;

class FeatureTrackFormats : public ::testing::TestWithParam<GstVideoFormat> {};

// Every accepted luma layout gives the same tracks, and video passes untouched.
TEST_P(FeatureTrackFormats, TracksOnLumaWithoutCopy) {
  const GstVideoFormat format = GetParam();
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 322, 240);  // odd stride
  sp.pan_velocity_px_s = {90, 30};
  synth::SceneRenderer scene(sp);
  GstHarness *hh = harness("featuretrack", format, 322, 240);
  for (int i = 0; i < 4; ++i) {
    cv::Mat gray;
    scene.render_gray(i, gray);
    GstBuffer *in = buffer_from_gray(gray, format, scene.pts_ns(i), kFrame);
    GstMemory *in_mem = gst_buffer_peek_memory(in, 0);
    // Hold an extra ref like a tee does: the element must not copy pixels.
    gst_buffer_ref(in);
    ASSERT_EQ(gst_harness_push(hh, in), GST_FLOW_OK);
    GstBuffer *out = gst_harness_pull(hh);
    EXPECT_EQ(gst_buffer_peek_memory(out, 0), in_mem) << "pixels were copied";
    EXPECT_EQ(gst_buffer_get_haptic_tracks_meta(in), nullptr) << "input buffer was written";
    GstHapticTracksMeta *m = gst_buffer_get_haptic_tracks_meta(out);
    ASSERT_NE(m, nullptr);
    EXPECT_GT(m->n_tracks, 50u);
    EXPECT_EQ(m->roi.width, 322);
    if (i == 0) {
      EXPECT_FALSE(GST_CLOCK_TIME_IS_VALID(m->dt));
    } else {
      EXPECT_EQ(m->dt, static_cast<GstClockTime>(scene.pts_ns(i) - scene.pts_ns(i - 1)));
      guint tracked = 0;
      double dx = 0;
      for (guint k = 0; k < m->n_tracks; ++k)
        if (m->tracks[k].status == GST_HAPTIC_TRACK_TRACKED) {
          ++tracked;
          dx += m->tracks[k].x - m->tracks[k].prev_x;
        }
      ASSERT_GT(tracked, 50u);
      EXPECT_NEAR(dx / tracked, 3.0, 0.05);  // 90 px/s at 30 fps
    }
    gst_buffer_unref(in);
    gst_buffer_unref(out);
  }
  gst_harness_teardown(hh);
}

INSTANTIATE_TEST_SUITE_P(Luma, FeatureTrackFormats,
                         ::testing::Values(GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_I420,
                                           GST_VIDEO_FORMAT_NV12, GST_VIDEO_FORMAT_YUY2,
                                           GST_VIDEO_FORMAT_UYVY, GST_VIDEO_FORMAT_Y444),
                         [](const auto &info) {
                           return std::string(gst_video_format_to_string(info.param));
                         });

// A frame of `format` with the picture `gray`: every colour component of an
// RGB format equal to it (so its BT.601 luma is `gray` exactly), alpha and
// padding 0x55; a GRAY16 pixel gray·256 + 0x7F (its high byte is `gray`).
static GstBuffer *buffer_in_format(const cv::Mat &gray, GstVideoFormat format, GstClockTime pts) {
  GstVideoInfo info;
  gst_video_info_set_format(&info, format, gray.cols, gray.rows);
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
  gst_buffer_memset(buf, 0, 0x55, GST_VIDEO_INFO_SIZE(&info));
  GstVideoFrame frame;
  gst_video_frame_map(&frame, &info, buf, GST_MAP_WRITE);
  const bool rgb = GST_VIDEO_INFO_IS_RGB(&info);
  const bool le = GST_VIDEO_FORMAT_INFO_IS_LE(info.finfo);
  for (guint c = 0; c < (rgb ? 3u : 1u); ++c) {
    auto *data = static_cast<guint8 *>(GST_VIDEO_FRAME_COMP_DATA(&frame, c));
    const int stride = GST_VIDEO_FRAME_COMP_STRIDE(&frame, c);
    const int pstride = GST_VIDEO_FRAME_COMP_PSTRIDE(&frame, c);
    for (int y = 0; y < gray.rows; ++y)
      for (int x = 0; x < gray.cols; ++x) {
        guint8 *p = data + y * stride + x * pstride;
        if (rgb) {
          p[0] = gray.at<guint8>(y, x);
        } else {
          p[le ? 1 : 0] = gray.at<guint8>(y, x);
          p[le ? 0 : 1] = 0x7F;
        }
      }
  }
  gst_video_frame_unmap(&frame);
  GST_BUFFER_PTS(buf) = pts;
  GST_BUFFER_DURATION(buf) = kFrame;
  return buf;
}

// Tracks of four frames of a pan through featuretrack in `format`.
static std::vector<std::vector<GstHapticTrack>> tracks_in_format(GstVideoFormat format,
                                                                 bool check_untouched) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 322, 240);
  sp.pan_velocity_px_s = {90, 30};
  synth::SceneRenderer scene(sp);
  GstHarness *hh = harness("featuretrack", format, 322, 240);
  std::vector<std::vector<GstHapticTrack>> out;
  for (int i = 0; i < 4; ++i) {
    cv::Mat gray;
    scene.render_gray(i, gray);
    GstBuffer *in = buffer_in_format(gray, format, scene.pts_ns(i));
    GstMapInfo map;
    gst_buffer_map(in, &map, GST_MAP_READ);
    const std::vector<guint8> before(map.data, map.data + map.size);
    gst_buffer_unmap(in, &map);
    EXPECT_EQ(gst_harness_push(hh, in), GST_FLOW_OK);
    GstBuffer *o = gst_harness_pull(hh);
    if (check_untouched) {
      gst_buffer_map(o, &map, GST_MAP_READ);
      EXPECT_TRUE(map.size == before.size() && std::equal(before.begin(), before.end(), map.data))
          << "video was changed";
      gst_buffer_unmap(o, &map);
    }
    GstHapticTracksMeta *m = gst_buffer_get_haptic_tracks_meta(o);
    EXPECT_NE(m, nullptr);
    out.emplace_back(m ? std::vector<GstHapticTrack>(m->tracks, m->tracks + m->n_tracks)
                       : std::vector<GstHapticTrack>());
    gst_buffer_unref(o);
  }
  gst_harness_teardown(hh);
  return out;
}

class FeatureTrackWithoutLumaPlane : public ::testing::TestWithParam<GstVideoFormat> {};

// RGB in any channel order and 16-bit grey give the tracks of GRAY8 of the
// same picture, and the video passes untouched.
TEST_P(FeatureTrackWithoutLumaPlane, GivesTheTracksOfGray8OfTheSamePicture) {
  const auto want = tracks_in_format(GST_VIDEO_FORMAT_GRAY8, false);
  const auto got = tracks_in_format(GetParam(), true);
  ASSERT_EQ(got.size(), want.size());
  for (size_t f = 0; f < want.size(); ++f) {
    ASSERT_GT(want[f].size(), 50u);
    ASSERT_EQ(got[f].size(), want[f].size()) << "frame " << f;
    for (size_t k = 0; k < want[f].size(); ++k) {
      EXPECT_EQ(got[f][k].id, want[f][k].id);
      EXPECT_EQ(got[f][k].status, want[f][k].status);
      EXPECT_NEAR(got[f][k].x, want[f][k].x, 0.5);
      EXPECT_NEAR(got[f][k].y, want[f][k].y, 0.5);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, FeatureTrackWithoutLumaPlane,
                         ::testing::Values(GST_VIDEO_FORMAT_RGB, GST_VIDEO_FORMAT_BGR,
                                           GST_VIDEO_FORMAT_RGBx, GST_VIDEO_FORMAT_BGRx,
                                           GST_VIDEO_FORMAT_xRGB, GST_VIDEO_FORMAT_xBGR,
                                           GST_VIDEO_FORMAT_RGBA, GST_VIDEO_FORMAT_BGRA,
                                           GST_VIDEO_FORMAT_ARGB, GST_VIDEO_FORMAT_ABGR,
                                           GST_VIDEO_FORMAT_GRAY16_LE, GST_VIDEO_FORMAT_GRAY16_BE),
                         [](const auto &info) {
                           return std::string(gst_video_format_to_string(info.param));
                         });

TEST(FeatureTrack, RgbFromVideotestsrcNegotiatesWithoutVideoconvert) {
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(
      "videotestsrc num-buffers=5 pattern=ball ! video/x-raw,format=RGB,width=160,height=120 "
      "! featuretrack ! fakesink",
      &err);
  ASSERT_EQ(err, nullptr);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *msg = gst_bus_timed_pop_filtered(
      bus, 20 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  ASSERT_NE(msg, nullptr);
  if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
    GError *e = nullptr;
    gst_message_parse_error(msg, &e, nullptr);
    ADD_FAILURE() << e->message;
    g_error_free(e);
  }
  gst_message_unref(msg);
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(pipe);
}

TEST(FeatureTrack, FlushAndDiscontStartTracksAnew) {
  synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Pan, 320, 240));
  GstHarness *hh = harness("featuretrack", GST_VIDEO_FORMAT_GRAY8, 320, 240);
  gst_buffer_unref(push_frame(hh, scene, 0));
  GstBuffer *out = push_frame(hh, scene, 1);
  GstHapticTracksMeta *m = gst_buffer_get_haptic_tracks_meta(out);
  ASSERT_NE(m, nullptr);
  guint tracked = 0;
  for (guint k = 0; k < m->n_tracks; ++k)
    tracked += m->tracks[k].status == GST_HAPTIC_TRACK_TRACKED;
  EXPECT_GT(tracked, 50u);
  gst_buffer_unref(out);

  ASSERT_TRUE(gst_harness_push_event(hh, gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(hh, gst_event_new_flush_stop(TRUE)));
  GstSegment seg;
  gst_segment_init(&seg, GST_FORMAT_TIME);
  ASSERT_TRUE(gst_harness_push_event(hh, gst_event_new_segment(&seg)));
  out = push_frame(hh, scene, 2);
  m = gst_buffer_get_haptic_tracks_meta(out);
  for (guint k = 0; k < m->n_tracks; ++k) EXPECT_EQ(m->tracks[k].status, GST_HAPTIC_TRACK_NEW);
  EXPECT_FALSE(GST_CLOCK_TIME_IS_VALID(m->dt));
  gst_buffer_unref(out);

  cv::Mat gray;
  scene.render_gray(3, gray);
  GstBuffer *in = buffer_from_gray(gray, GST_VIDEO_FORMAT_GRAY8, scene.pts_ns(3), kFrame);
  GST_BUFFER_FLAG_SET(in, GST_BUFFER_FLAG_DISCONT);
  gst_harness_push(hh, in);
  out = gst_harness_pull(hh);
  m = gst_buffer_get_haptic_tracks_meta(out);
  for (guint k = 0; k < m->n_tracks; ++k) EXPECT_EQ(m->tracks[k].status, GST_HAPTIC_TRACK_NEW);
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}

TEST(FeatureTrack, FixedRegionIsReportedInPixels) {
  synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Pan, 640, 480));
  GstHarness *hh = harness("featuretrack roi-mode=fixed roi-x=0.25 roi-y=0.5 roi-size=0.4",
                           GST_VIDEO_FORMAT_GRAY8, 640, 480);
  GstBuffer *out = push_frame(hh, scene, 0);
  GstHapticTracksMeta *m = gst_buffer_get_haptic_tracks_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_FLOAT_EQ(m->roi.x, 64);
  EXPECT_FLOAT_EQ(m->roi.y, 144);
  EXPECT_FLOAT_EQ(m->roi.width, 192);
  ASSERT_GT(m->n_tracks, 0u);
  for (guint k = 0; k < m->n_tracks; ++k) {
    EXPECT_GE(m->tracks[k].x, 64);
    EXPECT_LT(m->tracks[k].x, 64 + 192);
  }
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}

// Duplicate and missing PTS: Δt falls back to the buffer duration, never 0.
TEST(FeatureTrack, DuplicateAndMissingPtsFallBackToDuration) {
  synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Pan, 320, 240));
  GstHarness *hh = harness("featuretrack ! flowvelocity", GST_VIDEO_FORMAT_GRAY8, 320, 240);
  const GstClockTime pts[] = {0, kFrame, kFrame, GST_CLOCK_TIME_NONE, 4 * kFrame};
  for (int i = 0; i < 5; ++i) {
    cv::Mat gray;
    scene.render_gray(i, gray);
    gst_harness_push(hh, buffer_from_gray(gray, GST_VIDEO_FORMAT_GRAY8, pts[i], kFrame));
    GstBuffer *out = gst_harness_pull(hh);
    GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(out);
    GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
    ASSERT_NE(m, nullptr);
    EXPECT_TRUE(std::isfinite(m->linear[0]) && std::isfinite(m->linear[1]));
    if (i > 0) {
      // i = 2 duplicates, i = 3 is missing, i = 4 follows a missing one.
      EXPECT_EQ(t->dt, kFrame) << "frame " << i;
      EXPECT_NEAR(m->linear[0], 120.0, 3.0) << "frame " << i;  // default pan (120, −40) px/s
    }
    gst_buffer_unref(out);
  }
  gst_harness_teardown(hh);
}

namespace {

// featuretrack from `props` on a bus of its own, so its warnings can be read.
struct Tracker {
  GstElement *element;
  GstBus *bus;
  GstHarness *h;
  Tracker(const char *props, int w, int h_px, int fps_n = 30) {
    element = gst_element_factory_make("featuretrack", nullptr);
    gst_object_ref_sink(element);     // the harness takes a reference of its own
    std::istringstream words(props);  // "name=value name=value", as gst-launch takes them
    for (std::string kv; words >> kv;)
      gst_util_set_object_arg(G_OBJECT(element), kv.substr(0, kv.find('=')).c_str(),
                              kv.substr(kv.find('=') + 1).c_str());
    bus = gst_bus_new();
    gst_element_set_bus(element, bus);
    h = gst_harness_new_with_element(element, "sink", "src");
    gst_harness_set_src_caps_str(h, caps_string(GST_VIDEO_FORMAT_GRAY8, w, h_px, fps_n).c_str());
  }
  ~Tracker() {
    // Messages nobody popped hold the element, which holds the bus; the
    // harness took its own reference to the element.
    gst_bus_set_flushing(bus, TRUE);
    gst_harness_teardown(h);
    gst_object_unref(element);
    gst_object_unref(bus);
  }
  // Warnings posted since the last call, their texts joined.
  int warnings(std::string *texts) {
    int n = 0;
    while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
      GError *err = nullptr;
      gst_message_parse_warning(m, &err, nullptr);
      *texts += std::string(err->message) + "\n";
      g_error_free(err);
      gst_message_unref(m);
      ++n;
    }
    return n;
  }
};

GstEvent *pointer_event(double x, double y) {
  GstHapticPointer p = {{x, y, 0}, {1, 0, 0, 0}, {0.12, 0.152, 0.12}, GST_CLOCK_TIME_NONE};
  return gst_haptic_pointer_event_new(&p);
}

}  // namespace

// roi-size=0, or a region wholly outside the frame, is an empty region, not
// a textureless video: the warning says which.
TEST(FeatureTrack, EmptyRegionIsWarnedAsEmptyNotTextureless) {
  synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Pan, 320, 240));
  for (const char *props : {"roi-mode=fixed roi-size=0", "roi-mode=pointer"}) {
    Tracker t(props, 320, 240);
    // Far outside the workspace: the square lies wholly outside the frame.
    if (std::string(props) == "roi-mode=pointer")
      gst_harness_push_upstream_event(t.h, pointer_event(5.0, -5.0));
    for (int i = 0; i < 4; ++i) gst_buffer_unref(push_frame(t.h, scene, i));
    std::string texts;
    EXPECT_EQ(t.warnings(&texts), 1) << props << ": " << texts;
    EXPECT_NE(texts.find("The region is empty"), std::string::npos) << texts;
    EXPECT_EQ(texts.find("textureless"), std::string::npos) << texts;
  }
  // A region with texture in it says nothing.
  Tracker t("roi-mode=fixed roi-size=0.5", 320, 240);
  for (int i = 0; i < 4; ++i) gst_buffer_unref(push_frame(t.h, scene, i));
  std::string texts;
  EXPECT_EQ(t.warnings(&texts), 0) << texts;
}

// Frames without time stamps or duration (multifilesrc ! pngdec): Δt from
// the caps frame rate when there is one; without, no Δt, and one warning
// that names the fix.
TEST(FeatureTrack, UnstampedFramesUseTheCapsRateOrSayHowToGiveOne) {
  synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Pan, 320, 240));
  for (int fps_n : {30, 0}) {
    Tracker t("", 320, 240, fps_n);
    cv::Mat gray;
    for (int i = 0; i < 6; ++i) {
      scene.render_gray(i, gray);
      ASSERT_EQ(gst_harness_push(t.h, buffer_from_gray(gray, GST_VIDEO_FORMAT_GRAY8,
                                                       GST_CLOCK_TIME_NONE, GST_CLOCK_TIME_NONE)),
                GST_FLOW_OK);
      GstBuffer *out = gst_harness_pull(t.h);
      const GstHapticTracksMeta *m = gst_buffer_get_haptic_tracks_meta(out);
      ASSERT_NE(m, nullptr);
      if (i > 0 && fps_n == 30)
        EXPECT_EQ(m->dt, gst_util_uint64_scale_int(GST_SECOND, 1, 30)) << "frame " << i;
      else
        EXPECT_FALSE(GST_CLOCK_TIME_IS_VALID(m->dt)) << "fps " << fps_n << " frame " << i;
      gst_buffer_unref(out);
    }
    std::string texts;
    EXPECT_EQ(t.warnings(&texts), fps_n == 30 ? 0 : 1) << texts;
    if (fps_n == 0) {
      EXPECT_NE(texts.find("no time stamps"), std::string::npos) << texts;
      EXPECT_NE(texts.find("framerate=30/1"), std::string::npos) << texts;
    }
  }
}

// roi-mode=pointer with nothing sending haptic-pointer events: one warning
// that names the fix, after 30 frames; none when the events come.
TEST(FeatureTrack, PointerModeWithoutAPointerSourceSaysHowToGetOne) {
  synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Pan, 320, 240));
  Tracker t("roi-mode=pointer roi-size=0.5", 320, 240);
  std::string texts;
  for (int i = 0; i < 29; ++i) gst_buffer_unref(push_frame(t.h, scene, i));
  EXPECT_EQ(t.warnings(&texts), 0) << texts;
  for (int i = 29; i < 60; ++i) gst_buffer_unref(push_frame(t.h, scene, i));
  EXPECT_EQ(t.warnings(&texts), 1) << texts;
  EXPECT_NE(texts.find("no haptic-pointer event"), std::string::npos) << texts;
  EXPECT_NE(texts.find("pointer=true"), std::string::npos) << texts;
  EXPECT_NE(texts.find("before any tee"), std::string::npos) << texts;

  Tracker fed("roi-mode=pointer roi-size=0.5", 320, 240);
  for (int i = 0; i < 60; ++i) {
    gst_harness_push_upstream_event(fed.h, pointer_event(0.0, 0.0));
    gst_buffer_unref(push_frame(fed.h, scene, i));
  }
  std::string none;
  EXPECT_EQ(fed.warnings(&none), 0) << none;
}

namespace {
int g_frame_lines = 0, g_state_lines = 0;

void count_featuretrack_lines(GstDebugCategory *category, GstDebugLevel level, const gchar *,
                              const gchar *, gint, GObject *, GstDebugMessage *message, gpointer) {
  if (std::string(gst_debug_category_get_name(category)) != "featuretrack") return;
  const std::string text = gst_debug_message_get(message);
  if (level == GST_LEVEL_LOG && text.rfind("frame ", 0) == 0) ++g_frame_lines;
  if (level == GST_LEVEL_DEBUG) ++g_state_lines;
}
}  // namespace

// GST_DEBUG=featuretrack:6 tells the story frame by frame: a LOG line per
// frame, DEBUG lines for state changes (start, detection).
TEST(FeatureTrack, DebugLevelSixHasALineForEveryFrame) {
  constexpr int kFrames = 20;
  gst_debug_set_active(TRUE);
  gst_debug_remove_log_function(gst_debug_log_default);
  gst_debug_add_log_function(count_featuretrack_lines, nullptr, nullptr);
  gst_debug_set_threshold_from_string("featuretrack:6", TRUE);
  GstElement *pipe = gst_parse_launch(
      ("videotestsrc pattern=ball num-buffers=" + std::to_string(kFrames) +
       " ! video/x-raw,format=GRAY8,width=160,height=120 ! featuretrack ! fakesink")
          .c_str(),
      nullptr);
  ASSERT_NE(pipe, nullptr);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 30 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_EOS);
  gst_message_unref(m);
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(pipe);
  gst_debug_set_threshold_from_string("featuretrack:0", TRUE);
  gst_debug_remove_log_function(count_featuretrack_lines);
  EXPECT_GE(g_frame_lines, kFrames);
  EXPECT_GE(g_state_lines, 1) << "start, caps and detection are said at DEBUG";
}

// The track checks and the cut detector as properties, defaults from
// haptic::TrackerParams; a cut between two shots sets the cut flag on that
// frame's tracks meta (every old track lost, none followed), and with
// cut-threshold=0 cut-lost-fraction=0 the same stream has no cut.
TEST(FeatureTrack, ShotCutIsFlaggedOnTheTracksMeta) {
  GstElement *e = gst_element_factory_make("featuretrack", nullptr);
  ASSERT_NE(e, nullptr);
  gdouble min_eigen = 0, max_error = 0, fb = 0, cut = 0, lost = 0;
  g_object_get(e, "min-eigen", &min_eigen, "max-error", &max_error, "fb-threshold", &fb,
               "cut-threshold", &cut, "cut-lost-fraction", &lost, nullptr);
  EXPECT_DOUBLE_EQ(min_eigen, 1e-4);
  EXPECT_DOUBLE_EQ(max_error, 40.0);
  EXPECT_DOUBLE_EQ(fb, 1.0);
  EXPECT_DOUBLE_EQ(cut, 0.08);
  EXPECT_DOUBLE_EQ(lost, 0.8);
  gst_object_unref(e);

  const synth::SceneRenderer a(synth::default_scene(synth::SceneKind::Pan, 320, 240));
  synth::SceneParams bp = synth::default_objects_scene(320, 240);
  bp.seed = 9;
  const synth::SceneRenderer b(bp);
  for (const char *launch : {"featuretrack", "featuretrack cut-threshold=0 cut-lost-fraction=0"}) {
    SCOPED_TRACE(launch);
    const bool detects = std::string(launch) == "featuretrack";
    GstHarness *hh = harness(launch, GST_VIDEO_FORMAT_GRAY8, 320, 240);
    for (int i = 0; i < 8; ++i) {
      cv::Mat gray;
      if (i < 5) {
        a.render_gray(i, gray);
      } else {
        b.render_gray(i - 5, gray);
        gray.convertTo(gray, CV_8UC1, 0.6, 10);
      }
      ASSERT_EQ(
          gst_harness_push(hh, buffer_from_gray(gray, GST_VIDEO_FORMAT_GRAY8, i * kFrame, kFrame)),
          GST_FLOW_OK);
      GstBuffer *out = gst_harness_pull(hh);
      const GstHapticTracksMeta *m = gst_buffer_get_haptic_tracks_meta(out);
      ASSERT_NE(m, nullptr);
      const bool flagged = (m->flags & GST_HAPTIC_TRACKS_FLAG_CUT) != 0;
      EXPECT_EQ(flagged, detects && i == 5) << "frame " << i;
      if (flagged) {
        guint lost_tracks = 0, fresh = 0;
        for (guint k = 0; k < m->n_tracks; ++k) {
          EXPECT_NE(m->tracks[k].status, GST_HAPTIC_TRACK_TRACKED);
          lost_tracks += m->tracks[k].status == GST_HAPTIC_TRACK_LOST;
          fresh += m->tracks[k].status == GST_HAPTIC_TRACK_NEW;
        }
        EXPECT_GT(lost_tracks, 50u);
        EXPECT_GT(fresh, 20u);
      }
      gst_buffer_unref(out);
    }
    gst_harness_teardown(hh);
  }
}
