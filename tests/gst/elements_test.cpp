// The four 2DOF elements under GstHarness, on synthetic frames.
#include <gst/check/gstharness.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <unistd.h>
#include <sstream>

#include "harness_util.h"
#include "synth/scene.h"

namespace synth = haptic::synth;
using test_util::buffer_from_gray;
using test_util::caps_string;

namespace {

struct GstOnce {
  GstOnce() { gst_init(nullptr, nullptr); }
} gst_once;

constexpr GstClockTime kFrame = GST_SECOND / 30;

GstHarness *harness(const char *launch, GstVideoFormat format, int w, int h) {
  GstHarness *hh = gst_harness_new_parse(launch);
  gst_harness_set_src_caps_str(hh, caps_string(format, w, h).c_str());
  return hh;
}

// Pushes frame i of the scene, returns the output buffer (owned by caller).
GstBuffer *push_frame(GstHarness *hh, const synth::SceneRenderer &scene, int i,
                      GstVideoFormat format = GST_VIDEO_FORMAT_GRAY8) {
  cv::Mat gray;
  scene.render_gray(i, gray);
  GstBuffer *in = buffer_from_gray(gray, format, static_cast<GstClockTime>(scene.pts_ns(i)),
                                   static_cast<GstClockTime>(scene.frame_duration_ns()));
  EXPECT_EQ(gst_harness_push(hh, in), GST_FLOW_OK);
  return gst_harness_pull(hh);
}

double arctan_law(double v, double fmax, double alpha) {
  return 2.0 * fmax / M_PI * std::atan(alpha * v);  // eq. (7), independent of src/
}

}  // namespace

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

static GstBuffer *buffer_with_tracks(const std::vector<std::array<float, 4>> &moves,
                                     GstClockTime dt) {
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, 16, nullptr);
  GstHapticTracksMeta *m = gst_buffer_add_haptic_tracks_meta(buf, moves.size());
  m->dt = dt;
  m->roi = GstHapticRect{0, 0, 4, 4};
  for (size_t i = 0; i < moves.size(); ++i) {
    m->tracks[i].id = i;
    m->tracks[i].status = GST_HAPTIC_TRACK_TRACKED;
    m->tracks[i].prev_x = moves[i][0];
    m->tracks[i].prev_y = moves[i][1];
    m->tracks[i].x = moves[i][2];
    m->tracks[i].y = moves[i][3];
  }
  return buf;
}

TEST(FlowVelocity, MeanAndMedianOfMovingTracks) {
  for (const char *launch : {"flowvelocity", "flowvelocity estimator=median"}) {
    GstHarness *hh = gst_harness_new_parse(launch);
    gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 4, 4).c_str());
    // Three tracks moved 2 px right in 0.1 s, one stayed, one is an outlier.
    gst_harness_push(
        hh,
        buffer_with_tracks({{0, 0, 2, 0}, {5, 5, 7, 5}, {9, 9, 11, 9}, {3, 3, 3, 3}, {1, 1, 41, 1}},
                           GST_SECOND / 10));
    GstBuffer *out = gst_harness_pull(hh);
    GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->valid, static_cast<guint>(GST_HAPTIC_DOF_X | GST_HAPTIC_DOF_Y));
    EXPECT_EQ(m->units, GST_HAPTIC_UNITS_PIXELS);
    EXPECT_EQ(m->n_samples, 4u);
    EXPECT_NEAR(m->linear[0], strstr(launch, "median") ? 20.0 : (20 * 3 + 400) / 4.0, 1e-4);
    gst_buffer_unref(out);
    gst_harness_teardown(hh);
  }
}

TEST(GainControl, ArctanByDefaultImageYIsDeviceMinusY) {
  GstHarness *hh = gst_harness_new_parse("flowvelocity ! gaincontrol fmax=2");
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 4, 4).c_str());
  // 30 px right, 40 px down in 0.25 s: V = (120, 160) px/s, |V| = 200.
  gst_harness_push(hh, buffer_with_tracks({{0, 0, 30, 40}}, GST_SECOND / 4));
  GstBuffer *out = gst_harness_pull(hh);
  GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(out);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->law, GST_HAPTIC_LAW_ARCTAN);
  EXPECT_EQ(f->valid, static_cast<guint>(GST_HAPTIC_DOF_X | GST_HAPTIC_DOF_Y));
  const double mag = arctan_law(200, 2.0, 0.01);
  EXPECT_NEAR(f->force[0], mag * 0.6, 1e-9);
  EXPECT_NEAR(f->force[1], -mag * 0.8, 1e-9);  // image down → device down (−y)
  EXPECT_EQ(f->force[2], 0.0);
  EXPECT_EQ(f->torque[0], 0.0);  // 2DOF: no torque
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}

TEST(GainControl, MethodSwapTakesEffectOnNextBufferAndFlushResetsVmax) {
  GstHarness *hh = gst_harness_new_parse("flowvelocity ! gaincontrol name=g fmax=1");
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 4, 4).c_str());
  GstElement *g = gst_harness_find_element(hh, "gaincontrol");
  auto push = [&](float dx) {
    gst_harness_push(hh, buffer_with_tracks({{0, 0, dx, 0}}, GST_SECOND));
    GstBuffer *out = gst_harness_pull(hh);
    GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(out);
    const double fx = f->force[0];
    const GstHapticLaw law = f->law;
    gst_buffer_unref(out);
    return std::make_pair(fx, law);
  };
  EXPECT_NEAR(push(100).first, arctan_law(100, 1, 0.01), 1e-9);
  g_object_set(g, "method", GST_HAPTIC_LAW_LINEAR, nullptr);
  auto r = push(100);  // Vmax(T) = 100 → F = fmax
  EXPECT_EQ(r.second, GST_HAPTIC_LAW_LINEAR);
  EXPECT_NEAR(r.first, 1.0, 1e-9);
  EXPECT_NEAR(push(50).first, 0.5, 1e-9);
  EXPECT_NEAR(push(1e6).first, 1.0, 1e-9);  // huge jump: never above fmax
  EXPECT_NEAR(push(100).first, 1e-4, 1e-9);
  gst_harness_push_event(hh, gst_event_new_flush_start());
  gst_harness_push_event(hh, gst_event_new_flush_stop(TRUE));
  GstSegment seg;
  gst_segment_init(&seg, GST_FORMAT_TIME);
  gst_harness_push_event(hh, gst_event_new_segment(&seg));
  EXPECT_NEAR(push(50).first, 1.0, 1e-9) << "running Vmax was not reset by the flush";
  gst_object_unref(g);
  gst_harness_teardown(hh);
}

TEST(GainControl, NoMotionLinearGivesZeroNotNaN) {
  GstHarness *hh = gst_harness_new_parse("flowvelocity ! gaincontrol method=linear");
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 4, 4).c_str());
  for (int i = 0; i < 3; ++i) {
    gst_harness_push(hh, buffer_with_tracks({{1, 1, 1, 1}, {2, 2, 2, 2}}, kFrame));
    GstBuffer *out = gst_harness_pull(hh);
    GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(out);
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(f->force[0], 0.0);
    EXPECT_EQ(f->force[1], 0.0);
    gst_buffer_unref(out);
  }
  gst_harness_teardown(hh);
}

TEST(Chain, PanGivesForceOfTheRightDirectionAndSize) {
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 640, 480);
  sp.pan_velocity_px_s = {-150, 80};
  synth::SceneRenderer scene(sp);
  GstHarness *hh = harness("featuretrack ! flowvelocity ! gaincontrol fmax=1.5",
                           GST_VIDEO_FORMAT_I420, 640, 480);
  for (int i = 0; i < 10; ++i) {
    GstBuffer *out = push_frame(hh, scene, i, GST_VIDEO_FORMAT_I420);
    GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(out);
    ASSERT_NE(f, nullptr);
    if (i > 0) {
      const double speed = std::hypot(150.0, 80.0);
      const double mag = arctan_law(speed, 1.5, 0.01);
      EXPECT_NEAR(f->force[0], mag * -150 / speed, 0.01 * mag);
      EXPECT_NEAR(f->force[1], mag * -80 / speed, 0.01 * mag);  // image +y → device −y
    }
    gst_buffer_unref(out);
  }
  gst_harness_teardown(hh);
}

TEST(SpidarSink, RecordsOneRowPerBufferAndZeroesOnEos) {
  char path[] = "/tmp/spidarsink-test-XXXXXX.csv";
  const int fd = g_mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  const std::string launch =
      std::string(
          "flowvelocity ! gaincontrol ! spidarsink name=s sync=false device=record "
          "location=") +
      path;
  GstHarness *hh = gst_harness_new_parse(launch.c_str());
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 4, 4).c_str());
  GstElement *sink = gst_harness_find_element(hh, "spidarsink");
  for (int i = 0; i < 5; ++i) {
    GstBuffer *b = buffer_with_tracks({{0, 0, 3, -4}}, kFrame);
    GST_BUFFER_PTS(b) = i * kFrame;
    ASSERT_EQ(gst_harness_push(hh, b), GST_FLOW_OK);
  }
  GstStructure *stats = nullptr;
  g_object_get(sink, "stats", &stats, nullptr);
  double fx = 0, fy = 0;
  guint64 rendered = 0;
  gst_structure_get_double(stats, "fx", &fx);
  gst_structure_get_double(stats, "fy", &fy);
  gst_structure_get_uint64(stats, "rendered", &rendered);
  gst_structure_free(stats);
  EXPECT_EQ(rendered, 5u);
  EXPECT_GT(fx, 0.0);
  EXPECT_GT(fy, 0.0);  // image up (−y) → device up (+y)
  ASSERT_TRUE(gst_harness_push_event(hh, gst_event_new_eos()));
  g_object_get(sink, "stats", &stats, nullptr);
  gst_structure_get_double(stats, "fx", &fx);
  gst_structure_free(stats);
  EXPECT_EQ(fx, 0.0) << "force not zeroed on EOS";
  gst_object_unref(sink);
  gst_harness_teardown(hh);

  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm");
  int rows = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string pts, fxs;
    std::getline(ss, pts, ',');
    std::getline(ss, fxs, ',');
    EXPECT_EQ(std::stoull(pts), rows * kFrame);
    EXPECT_NEAR(std::stod(fxs), arctan_law(150, 2.0, 0.01) * 0.6, 1e-5);
    ++rows;
  }
  EXPECT_EQ(rows, 5);
  unlink(path);
}

TEST(SpidarSink, RecordWithoutLocationIsAnError) {
  GstElement *pipe =
      gst_parse_launch("videotestsrc num-buffers=1 ! spidarsink device=record", nullptr);
  ASSERT_NE(pipe, nullptr);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *msg = gst_bus_timed_pop_filtered(
      bus, 5 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
  ASSERT_NE(msg, nullptr);
  ASSERT_EQ(GST_MESSAGE_TYPE(msg), GST_MESSAGE_ERROR);
  GError *err = nullptr;
  gst_message_parse_error(msg, &err, nullptr);
  EXPECT_NE(std::string(err->message).find("location"), std::string::npos) << err->message;
  g_error_free(err);
  gst_message_unref(msg);
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(pipe);
}

TEST(SpidarSink, ProposesVideoMetaSoATeeKeepsIt) {
  GstElement *sink = gst_element_factory_make("spidarsink", nullptr);
  ASSERT_NE(sink, nullptr);
  GstPad *pad = gst_element_get_static_pad(sink, "sink");
  GstCaps *caps = gst_caps_from_string(caps_string(GST_VIDEO_FORMAT_I420, 64, 48).c_str());
  GstQuery *q = gst_query_new_allocation(caps, TRUE);
  gst_element_set_state(sink, GST_STATE_PAUSED);
  EXPECT_TRUE(gst_pad_query(pad, q));
  EXPECT_TRUE(gst_query_find_allocation_meta(q, GST_VIDEO_META_API_TYPE, nullptr));
  gst_element_set_state(sink, GST_STATE_NULL);
  gst_query_unref(q);
  gst_caps_unref(caps);
  gst_object_unref(pad);
  gst_object_unref(sink);
}
