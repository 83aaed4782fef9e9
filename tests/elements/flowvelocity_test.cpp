// flowvelocity under GstHarness: velocity of the moving tracks.
#include <gst/check/gstharness.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <string>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "harness_util.h"
#include "synth/scene.h"

namespace synth = haptic::synth;
using namespace test_util;

TEST(FlowVelocity, MeanAndMedianOfMovingTracks) {
  for (const char *launch : {"flowvelocity estimator=mean", "flowvelocity estimator=median"}) {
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

// estimator=robust is the default: 30 % of the moving tracks slid onto
// something else (random displacements); V is the majority's, the
// confidence full.
TEST(FlowVelocity, RobustByDefaultGivesTheMajoritysVelocity) {
  GstHarness *hh = gst_harness_new_parse("flowvelocity");
  gint estimator = -1;
  GstElement *fv = gst_harness_find_element(hh, "flowvelocity");  // a new reference
  g_object_get(fv, "estimator", &estimator, nullptr);
  gst_object_unref(fv);
  EXPECT_EQ(estimator, 2) << "robust";
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
  cv::RNG rng(3);
  std::vector<std::array<float, 4>> moves;
  for (int i = 0; i < 40; ++i) {
    const float x = rng.uniform(0.f, 640.f), y = rng.uniform(0.f, 480.f);
    if (i % 10 < 7)
      moves.push_back({x, y, x + 5.0f + rng.uniform(-0.2f, 0.2f), y - 2.0f});
    else
      moves.push_back({x, y, x + rng.uniform(-30.f, 30.f), y + rng.uniform(-30.f, 30.f)});
  }
  gst_harness_push(hh, buffer_with_tracks(moves, GST_SECOND / 10));
  GstBuffer *out = gst_harness_pull(hh);
  const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
  ASSERT_NE(m, nullptr);
  EXPECT_NEAR(m->linear[0], 50.0, 1.0);
  EXPECT_NEAR(m->linear[1], -20.0, 1.0);
  EXPECT_DOUBLE_EQ(m->confidence, 1.0);
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}

// Four surviving tracks moving fast and together: the velocity is theirs,
// but its confidence is low and the felt force far from fmax.
TEST(FlowVelocity, FourTracksCannotDriveTheDeviceHard) {
  GstHarness *hh = gst_harness_new_parse("flowvelocity ! gaincontrol fmax=2");
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
  // 190 px in 0.1 s: 1900 px/s, atan(19) ≈ 97 % of fmax by the law alone.
  gst_harness_push(
      hh, buffer_with_tracks(
              {{100, 100, 290, 20}, {150, 120, 340, 40}, {120, 160, 310, 80}, {180, 170, 370, 90}},
              GST_SECOND / 10));
  GstBuffer *out = gst_harness_pull(hh);
  const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
  const GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(out);
  ASSERT_NE(m, nullptr);
  ASSERT_NE(f, nullptr);
  EXPECT_NEAR(m->linear[0], 1900.0, 1.0);
  EXPECT_LT(m->confidence, 0.3);
  EXPECT_GT(m->confidence, 0.0);
  const double felt = std::hypot(f->force[0], f->force[1]);
  EXPECT_LT(felt, 0.3 * 2.0);
  EXPECT_NEAR(felt, m->confidence * arctan_law(std::hypot(1900.0, 800.0), 2.0, 0.01), 1e-6);
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
}

// A shot cut on the tracks meta: measured, nothing to feel, whatever
// tracks came with it.
TEST(FlowVelocity, ShotCutGivesNoMotion) {
  for (const char *est : {"mean", "median", "robust"}) {
    GstHarness *hh = gst_harness_new_parse(
        (std::string("flowvelocity estimator=") + est + " ! gaincontrol fmax=2").c_str());
    gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
    std::vector<std::array<float, 4>> moves;
    for (int i = 0; i < 20; ++i) moves.push_back({10.f * i, 5.f, 10.f * i + 40.f, 45.f});
    GstBuffer *in = buffer_with_tracks(moves, GST_SECOND / 30);
    gst_buffer_get_haptic_tracks_meta(in)->flags = GST_HAPTIC_TRACKS_FLAG_CUT;
    gst_harness_push(hh, in);
    GstBuffer *out = gst_harness_pull(hh);
    const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
    const GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(out);
    ASSERT_NE(m, nullptr);
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(m->confidence, 0.0) << est;
    EXPECT_EQ(m->linear[0], 0.0) << est;
    EXPECT_EQ(f->force[0], 0.0) << est;
    EXPECT_EQ(f->force[1], 0.0) << est;
    gst_buffer_unref(out);
    gst_harness_teardown(hh);
  }
}
