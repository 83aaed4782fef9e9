// flowvelocity under GstHarness: velocity of the moving tracks.
#include <gst/check/gstharness.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "harness_util.h"
#include "synth/scene.h"

namespace synth = haptic::synth;
using namespace test_util;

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
