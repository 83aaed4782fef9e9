// The metadata API: through videoscale (rescaled), through a tee (kept), and
// the haptic-pointer event round trip.
#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/check/gstharness.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include <cmath>

#include "harness_util.h"

namespace {

GstBuffer *buffer_with_all_metas(int w, int h) {
  cv::Mat gray(h, w, CV_8UC1, cv::Scalar(100));
  GstBuffer *buf = test_util::buffer_from_gray(gray, GST_VIDEO_FORMAT_I420, 0, GST_SECOND / 30);
  GstHapticTracksMeta *t = gst_buffer_add_haptic_tracks_meta(buf, 2);
  t->roi = GstHapticRect{40, 20, 200, 100};
  t->dt = GST_SECOND / 30;
  t->tracks[0] = GstHapticTrack{7, 3, 100, 50, 110, 60, GST_HAPTIC_TRACK_TRACKED, {0, 0, 0}};
  t->tracks[1] = GstHapticTrack{8, 0, 300, 200, 300, 200, GST_HAPTIC_TRACK_NEW, {0, 0, 0}};
  GstHapticMotionMeta *m = gst_buffer_add_haptic_motion_meta(buf);
  m->linear[0] = 300;
  m->linear[1] = -90;
  m->valid = GST_HAPTIC_DOF_X | GST_HAPTIC_DOF_Y;
  m->n_samples = 1;
  m->roi = t->roi;
  GstHapticForceMeta *f = gst_buffer_add_haptic_force_meta(buf);
  f->force[0] = 1.25;
  f->force[1] = 0.5;
  f->valid = GST_HAPTIC_DOF_X | GST_HAPTIC_DOF_Y;
  f->law = GST_HAPTIC_LAW_LINEAR;
  return buf;
}

}  // namespace

// As gst-plugins-base tests ROI meta through videoscale: pixel quantities are
// rescaled, newtons are not.
TEST(Meta, RescaledThroughVideoscale) {
  GstHarness *h =
      gst_harness_new_parse("videoscale ! capsfilter caps=\"video/x-raw,width=320,height=120\"");
  gst_harness_set_src_caps_str(h, test_util::caps_string(GST_VIDEO_FORMAT_I420, 640, 480).c_str());
  ASSERT_EQ(gst_harness_push(h, buffer_with_all_metas(640, 480)), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  ASSERT_NE(out, nullptr);
  GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(out);
  ASSERT_NE(t, nullptr) << "tracks meta dropped by videoscale";
  ASSERT_EQ(t->n_tracks, 2u);
  EXPECT_FLOAT_EQ(t->tracks[0].prev_x, 50);
  EXPECT_FLOAT_EQ(t->tracks[0].prev_y, 12.5);
  EXPECT_FLOAT_EQ(t->tracks[0].x, 55);
  EXPECT_FLOAT_EQ(t->tracks[0].y, 15);
  EXPECT_EQ(t->tracks[0].id, 7u);
  EXPECT_EQ(t->tracks[1].status, GST_HAPTIC_TRACK_NEW);
  EXPECT_FLOAT_EQ(t->roi.x, 20);
  EXPECT_FLOAT_EQ(t->roi.height, 25);
  EXPECT_EQ(t->dt, GST_SECOND / 30);
  GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_DOUBLE_EQ(m->linear[0], 150);
  EXPECT_DOUBLE_EQ(m->linear[1], -22.5);
  GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(out);
  ASSERT_NE(f, nullptr);
  EXPECT_DOUBLE_EQ(f->force[0], 1.25);
  EXPECT_EQ(f->law, GST_HAPTIC_LAW_LINEAR);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}

// A tee hands the same buffer to every branch: all metas on both.
TEST(Meta, KeptThroughTee) {
  GstElement *pipe = gst_parse_launch(
      "appsrc name=src format=time ! tee name=t t. ! queue ! appsink name=a sync=false "
      "t. ! queue ! videoconvert ! appsink name=b sync=false",
      nullptr);
  ASSERT_NE(pipe, nullptr);
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstCaps *caps =
      gst_caps_from_string(test_util::caps_string(GST_VIDEO_FORMAT_I420, 64, 48).c_str());
  g_object_set(src, "caps", caps, nullptr);
  gst_caps_unref(caps);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  gst_app_src_push_buffer(GST_APP_SRC(src), buffer_with_all_metas(64, 48));
  gst_app_src_end_of_stream(GST_APP_SRC(src));
  for (const char *name : {"a", "b"}) {
    GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), name);
    GstSample *s = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 5 * GST_SECOND);
    ASSERT_NE(s, nullptr) << name;
    GstBuffer *b = gst_sample_get_buffer(s);
    EXPECT_NE(gst_buffer_get_haptic_tracks_meta(b), nullptr) << name;
    EXPECT_NE(gst_buffer_get_haptic_motion_meta(b), nullptr) << name;
    GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(b);
    ASSERT_NE(f, nullptr) << name;
    EXPECT_DOUBLE_EQ(f->force[0], 1.25);
    gst_sample_unref(s);
    gst_object_unref(sink);
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(src);
  gst_object_unref(pipe);
}

TEST(Meta, CopyKeepsEverything) {
  GstBuffer *b = buffer_with_all_metas(64, 48);
  GstBuffer *c = gst_buffer_copy(b);
  GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(c);
  ASSERT_NE(t, nullptr);
  EXPECT_NE(t->tracks, gst_buffer_get_haptic_tracks_meta(b)->tracks);  // deep copy of the array
  EXPECT_FLOAT_EQ(t->tracks[0].x, 110);
  EXPECT_DOUBLE_EQ(gst_buffer_get_haptic_motion_meta(c)->linear[0], 300);
  gst_buffer_unref(b);
  gst_buffer_unref(c);
}

TEST(PointerEvent, RoundTripAndRejectsMissingFields) {
  GstHapticPointer p = {{0.01, -0.02, 0.03}, {1, 0, 0, 0}, {0.12, 0.152, 0.12}, 5 * GST_MSECOND};
  GstEvent *e = gst_haptic_pointer_event_new(&p);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(GST_EVENT_TYPE(e), GST_EVENT_CUSTOM_UPSTREAM);
  GstHapticPointer q;
  ASSERT_TRUE(gst_haptic_pointer_event_parse(e, &q));
  EXPECT_DOUBLE_EQ(q.position[1], -0.02);
  EXPECT_DOUBLE_EQ(q.workspace[1], 0.152);
  EXPECT_EQ(q.timestamp, 5 * GST_MSECOND);
  gst_event_unref(e);

  GstEvent *partial = gst_event_new_custom(
      GST_EVENT_CUSTOM_UPSTREAM,
      gst_structure_new(GST_HAPTIC_POINTER_EVENT_NAME, "x", G_TYPE_DOUBLE, 0.0, nullptr));
  EXPECT_FALSE(gst_haptic_pointer_event_parse(partial, &q));
  gst_event_unref(partial);
  GstEvent *nan_event = gst_event_new_custom(
      GST_EVENT_CUSTOM_UPSTREAM,
      gst_structure_new(GST_HAPTIC_POINTER_EVENT_NAME, "x", G_TYPE_DOUBLE, NAN, "y", G_TYPE_DOUBLE,
                        0.0, "z", G_TYPE_DOUBLE, 0.0, "qw", G_TYPE_DOUBLE, 1.0, "qx", G_TYPE_DOUBLE,
                        0.0, "qy", G_TYPE_DOUBLE, 0.0, "qz", G_TYPE_DOUBLE, 0.0, "workspace-x",
                        G_TYPE_DOUBLE, 0.1, "workspace-y", G_TYPE_DOUBLE, 0.1, "workspace-z",
                        G_TYPE_DOUBLE, 0.1, nullptr));
  EXPECT_FALSE(gst_haptic_pointer_event_parse(nan_event, &q));
  gst_event_unref(nan_event);
}
