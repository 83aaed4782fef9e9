// gaincontrol under GstHarness: the laws, the swap while playing, and the
// 2DOF chain end to end on a pan.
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

TEST(GainControl, PropertyDefaultsAreGainSettingsDefaults) {
  // One source for each default: src/gain/gain_law.h's GainSettings{}. The
  // numbers are spelled out too, so a change there is a change here.
  GstElement *e = gst_element_factory_make("gaincontrol", nullptr);
  ASSERT_NE(e, nullptr);
  GObjectClass *k = G_OBJECT_GET_CLASS(e);
  auto default_double = [&](const char *name) {
    GParamSpec *p = g_object_class_find_property(k, name);
    EXPECT_NE(p, nullptr) << name;
    return p ? G_PARAM_SPEC_DOUBLE(p)->default_value : NAN;
  };
  EXPECT_DOUBLE_EQ(default_double("fmax"), 2.0);
  EXPECT_DOUBLE_EQ(default_double("alpha"), 0.01);
  EXPECT_DOUBLE_EQ(default_double("tau-max"), 0.05);
  EXPECT_DOUBLE_EQ(default_double("beta"), 0.01);
  EXPECT_FALSE(G_PARAM_SPEC_BOOLEAN(g_object_class_find_property(k, "per-axis"))->default_value);
  EXPECT_EQ(G_PARAM_SPEC_ENUM(g_object_class_find_property(k, "method"))->default_value,
            GST_HAPTIC_LAW_ARCTAN);
  // A fresh element holds the defaults it advertises.
  gdouble fmax = 0, alpha = 0, tau_max = 0, beta = 0;
  gboolean per_axis = TRUE;
  gint method = -1;
  g_object_get(e, "fmax", &fmax, "alpha", &alpha, "tau-max", &tau_max, "beta", &beta, "per-axis",
               &per_axis, "method", &method, nullptr);
  EXPECT_DOUBLE_EQ(fmax, default_double("fmax"));
  EXPECT_DOUBLE_EQ(alpha, default_double("alpha"));
  EXPECT_DOUBLE_EQ(tau_max, default_double("tau-max"));
  EXPECT_DOUBLE_EQ(beta, default_double("beta"));
  EXPECT_FALSE(per_axis);
  EXPECT_EQ(method, GST_HAPTIC_LAW_ARCTAN);
  // The blurbs say the units the laws see: s/px or s/mm for α, s/deg for β.
  const std::string alpha_blurb = g_param_spec_get_blurb(g_object_class_find_property(k, "alpha"));
  EXPECT_NE(alpha_blurb.find("s/px"), std::string::npos) << alpha_blurb;
  EXPECT_NE(alpha_blurb.find("s/mm"), std::string::npos) << alpha_blurb;
  const std::string beta_blurb = g_param_spec_get_blurb(g_object_class_find_property(k, "beta"));
  EXPECT_NE(beta_blurb.find("s/deg"), std::string::npos) << beta_blurb;
  gst_object_unref(e);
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
