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
  EXPECT_EQ(G_PARAM_SPEC_UINT(g_object_class_find_property(k, "reference-height"))->default_value,
            480u);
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
  guint reference_height = 0;
  g_object_get(e, "reference-height", &reference_height, nullptr);
  EXPECT_EQ(reference_height, 480u);
  // The blurbs say the units the laws see: s/px or s/mm for α, s/deg for β.
  const std::string alpha_blurb = g_param_spec_get_blurb(g_object_class_find_property(k, "alpha"));
  EXPECT_NE(alpha_blurb.find("s/px"), std::string::npos) << alpha_blurb;
  EXPECT_NE(alpha_blurb.find("s/mm"), std::string::npos) << alpha_blurb;
  const std::string beta_blurb = g_param_spec_get_blurb(g_object_class_find_property(k, "beta"));
  EXPECT_NE(beta_blurb.find("s/deg"), std::string::npos) << beta_blurb;
  gst_object_unref(e);
}

TEST(GainControl, ArctanByDefaultImageYIsDeviceMinusY) {
  GstHarness *hh = gst_harness_new_parse("flowvelocity estimator=mean ! gaincontrol fmax=2");
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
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
  GstHarness *hh = gst_harness_new_parse("flowvelocity estimator=mean ! gaincontrol name=g fmax=1");
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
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
  GstHarness *hh = gst_harness_new_parse("flowvelocity estimator=mean ! gaincontrol method=linear");
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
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

namespace {

// One buffer of image motion through flowvelocity ! gaincontrol <props> with
// frames `height` lines tall (4:3): a single track moving (dx, dy) px in dt.
// Returns the force (N, device frame). flowvelocity never maps the buffer, so
// the caps alone say the frame size.
cv::Vec3d force_at_height(int height, const std::string &props, float dx, float dy,
                          GstClockTime dt = GST_SECOND / 4) {
  GstHarness *hh =
      gst_harness_new_parse(("flowvelocity estimator=mean ! gaincontrol " + props).c_str());
  gst_harness_set_src_caps_str(hh,
                               caps_string(GST_VIDEO_FORMAT_GRAY8, height * 4 / 3, height).c_str());
  gst_harness_push(hh, buffer_with_tracks({{0, 0, dx, dy}}, dt));
  GstBuffer *out = gst_harness_pull(hh);
  cv::Vec3d f(NAN, NAN, NAN);
  if (const GstHapticForceMeta *m = gst_buffer_get_haptic_force_meta(out))
    f = cv::Vec3d(m->force[0], m->force[1], m->force[2]);
  // The motion meta still carries raw px/s of this frame.
  const GstHapticMotionMeta *motion = gst_buffer_get_haptic_motion_meta(out);
  EXPECT_NE(motion, nullptr);
  if (motion) {
    EXPECT_NEAR(motion->linear[0], dx * GST_SECOND / static_cast<double>(dt), 1e-3);
  }
  gst_buffer_unref(out);
  gst_harness_teardown(hh);
  return f;
}

}  // namespace

TEST(GainControl, SameSceneMotionFeelsTheSameAtAnyFrameHeight) {
  // The same scene motion (a fifth of the frame height right and a tenth down
  // in 0.25 s) at 240, 480 and 960 lines: px/s double with the height, the
  // force does not.
  const cv::Vec3d f480 = force_at_height(480, "fmax=2", 0.2f * 480, 0.1f * 480);
  // At 480 lines the factor is 1: the thesis's α on raw px/s.
  const double v480 = std::hypot(0.2 * 480, 0.1 * 480) * 4;
  EXPECT_NEAR(cv::norm(f480), arctan_law(v480, 2.0, 0.01), 1e-9);
  for (int h : {240, 960}) {
    const cv::Vec3d f = force_at_height(h, "fmax=2", 0.2f * h, 0.1f * h);
    EXPECT_NEAR(cv::norm(f), cv::norm(f480), 0.01 * cv::norm(f480)) << h << " lines";
    EXPECT_NEAR(f[0], f480[0], 0.01 * cv::norm(f480)) << h << " lines";
    EXPECT_NEAR(f[1], f480[1], 0.01 * cv::norm(f480)) << h << " lines";
  }
}

TEST(GainControl, ReferenceHeightZeroRendersRawPixelsPerSecond) {
  // reference-height=0: the law sees px/s of the frame at hand, so the
  // taller copy of the same scene feels stronger ...
  const cv::Vec3d f240 = force_at_height(240, "reference-height=0", 0.2f * 240, 0);
  const cv::Vec3d f960 = force_at_height(960, "reference-height=0", 0.2f * 960, 0);
  EXPECT_NEAR(f240[0], arctan_law(0.2 * 240 * 4, 2.0, 0.01), 1e-9);
  EXPECT_NEAR(f960[0], arctan_law(0.2 * 960 * 4, 2.0, 0.01), 1e-9);
  EXPECT_GT(f960[0], 1.25 * f240[0]);  // atan(7.68) against atan(1.92)
  // ... and, where atan is still linear (small α), force is proportional to
  // px/s: four times the px/s, four times the force.
  const cv::Vec3d s240 = force_at_height(240, "reference-height=0 alpha=0.00001", 0.2f * 240, 0);
  const cv::Vec3d s960 = force_at_height(960, "reference-height=0 alpha=0.00001", 0.2f * 960, 0);
  ASSERT_GT(s240[0], 0.0);
  EXPECT_NEAR(s960[0] / s240[0], 4.0, 0.01 * 4.0);
  // With the default the small-α forces agree instead.
  const cv::Vec3d d240 = force_at_height(240, "alpha=0.00001", 0.2f * 240, 0);
  const cv::Vec3d d960 = force_at_height(960, "alpha=0.00001", 0.2f * 960, 0);
  EXPECT_NEAR(d960[0] / d240[0], 1.0, 0.01);
}

TEST(GainControl, LinearLawIsUnaffectedByTheReferenceHeight) {
  // F = (Fmax / Vmax(T))·V is scale-free: on a 960-line frame the default and
  // reference-height=0 give the same force, direction and size.
  for (const char *ref : {"", "reference-height=0"}) {
    GstHarness *hh = gst_harness_new_parse(
        (std::string("flowvelocity estimator=mean ! gaincontrol method=linear fmax=1 ") + ref)
            .c_str());
    gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 1280, 960).c_str());
    const std::vector<std::array<float, 2>> moves = {{30, -40}, {-15, 20}, {6, 8}};
    const std::vector<std::array<double, 2>> want = {{0.6, 0.8}, {-0.3, -0.4}, {0.12, -0.16}};
    for (size_t i = 0; i < moves.size(); ++i) {
      gst_harness_push(hh, buffer_with_tracks({{0, 0, moves[i][0], moves[i][1]}}, GST_SECOND));
      GstBuffer *out = gst_harness_pull(hh);
      const GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(out);
      ASSERT_NE(f, nullptr);
      EXPECT_NEAR(f->force[0], want[i][0], 1e-9) << ref << " step " << i;
      EXPECT_NEAR(f->force[1], want[i][1], 1e-9) << ref << " step " << i;  // image y → device −y
      gst_buffer_unref(out);
    }
    gst_harness_teardown(hh);
  }
}

TEST(GainControl, ReferenceHeightChangeWhilePlayingTakesEffectOnNextBuffer) {
  GstHarness *hh = gst_harness_new_parse("flowvelocity estimator=mean ! gaincontrol fmax=1");
  gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 1280, 960).c_str());
  GstElement *g = gst_harness_find_element(hh, "gaincontrol");
  auto push = [&]() {
    gst_harness_push(hh, buffer_with_tracks({{0, 0, 200, 0}}, GST_SECOND));  // 200 px/s
    GstBuffer *out = gst_harness_pull(hh);
    const double fx = gst_buffer_get_haptic_force_meta(out)->force[0];
    gst_buffer_unref(out);
    return fx;
  };
  EXPECT_NEAR(push(), arctan_law(100, 1, 0.01), 1e-9);  // 200 px/s of 960 lines = 100 of 480
  g_object_set(g, "reference-height", 0u, nullptr);
  EXPECT_NEAR(push(), arctan_law(200, 1, 0.01), 1e-9);
  g_object_set(g, "reference-height", 1920u, nullptr);
  EXPECT_NEAR(push(), arctan_law(400, 1, 0.01), 1e-9);
  guint ref = 0;
  g_object_get(g, "reference-height", &ref, nullptr);
  EXPECT_EQ(ref, 1920u);
  gst_object_unref(g);
  gst_harness_teardown(hh);
}

TEST(GainControl, PoseMotionIsNotScaledByTheFrameHeight) {
  // Metres are not pixels: 0.05 m/s on a 960-line frame is 50 mm/s to the law
  // whatever the reference height.
  for (const char *ref : {"", "reference-height=0"}) {
    GstHarness *hh = gst_harness_new_parse((std::string("gaincontrol fmax=1 ") + ref).c_str());
    gst_harness_set_src_caps_str(hh, caps_string(GST_VIDEO_FORMAT_GRAY8, 1280, 960).c_str());
    GstBuffer *in = gst_buffer_new_allocate(nullptr, 16, nullptr);
    GstHapticMotionMeta *m = gst_buffer_add_haptic_motion_meta(in);
    m->linear[0] = 0.05;
    m->valid = GST_HAPTIC_DOF_X;
    m->units = GST_HAPTIC_UNITS_METRES;
    gst_harness_push(hh, in);
    GstBuffer *out = gst_harness_pull(hh);
    const GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(out);
    ASSERT_NE(f, nullptr);
    EXPECT_NEAR(f->force[0], arctan_law(50, 1, 0.01), 1e-9) << ref;
    gst_buffer_unref(out);
    gst_harness_teardown(hh);
  }
}
