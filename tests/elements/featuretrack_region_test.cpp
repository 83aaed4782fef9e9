// 3DOF active (thesis 3.2): the region under the pointer, from the haptic
// pointer, from navigation events, and locked on a moving object.
#include <gst/check/gstharness.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/video/navigation.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include <cmath>

#include "harness_util.h"
#include "synth/scene.h"

namespace synth = haptic::synth;
using test_util::buffer_from_gray;
using test_util::caps_string;

namespace {

constexpr int kW = 640, kH = 480;

struct Chain {
  GstHarness *h;
  explicit Chain(const std::string &track_props)
      : h(gst_harness_new_parse(
            ("featuretrack " + track_props + " ! flowvelocity ! gaincontrol fmax=1").c_str())) {
    gst_harness_set_src_caps_str(h, caps_string(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
  }
  ~Chain() { gst_harness_teardown(h); }
  // Pushes frame i; returns (force x, force y, roi) of the output.
  struct Out {
    double fx, fy;
    GstHapticRect roi;
    guint n_tracks;
  };
  Out push(const synth::SceneRenderer &scene, int i) {
    cv::Mat gray;
    scene.render_gray(i, gray);
    EXPECT_EQ(gst_harness_push(h, buffer_from_gray(gray, GST_VIDEO_FORMAT_GRAY8, scene.pts_ns(i),
                                                   scene.frame_duration_ns())),
              GST_FLOW_OK);
    GstBuffer *b = gst_harness_pull(h);
    Out o{0, 0, {0, 0, 0, 0}, 0};
    if (auto *f = gst_buffer_get_haptic_force_meta(b)) {
      o.fx = f->force[0];
      o.fy = f->force[1];
    }
    if (auto *t = gst_buffer_get_haptic_tracks_meta(b)) {
      o.roi = t->roi;
      o.n_tracks = t->n_tracks;
    }
    gst_buffer_unref(b);
    return o;
  }
};

double arctan_law(double v, double fmax) {
  return 2 * fmax / M_PI * std::atan(0.01 * v);
}

GstEvent *pointer_event(double x, double y, double z) {
  GstHapticPointer p = {{x, y, z}, {1, 0, 0, 0}, {0.12, 0.152, 0.12}, GST_CLOCK_TIME_NONE};
  return gst_haptic_pointer_event_new(&p);
}

}  // namespace

// Two textured objects moving opposite ways over a static background: a
// fixed region on each feels that object; the whole frame feels their mix.
TEST(Active3Dof, FixedRegionOnEachObjectFeelsThatObject) {
  const synth::SceneParams sp = synth::default_objects_scene(kW, kH);
  synth::SceneRenderer scene(sp);
  const double speed = cv::norm(sp.objects[0].velocity_px_s);
  const double expected = arctan_law(speed, 1.0);
  struct Case {
    const char *props;
    double sign;
  } cases[] = {{"roi-mode=fixed roi-x=0.225 roi-y=0.27 roi-size=0.2", +1.0},
               {"roi-mode=fixed roi-x=0.725 roi-y=0.70 roi-size=0.2", -1.0}};
  for (const Case &c : cases) {
    Chain chain(c.props);
    for (int i = 0; i < 8; ++i) {
      const auto o = chain.push(scene, i);
      if (i < 2) continue;
      EXPECT_NEAR(o.fx, c.sign * expected * sp.objects[0].velocity_px_s[0] / speed, 0.05 * expected)
          << c.props << " frame " << i;
      EXPECT_NEAR(o.fy, -c.sign * expected * sp.objects[0].velocity_px_s[1] / speed,
                  0.05 * expected);
    }
  }
  Chain full("roi-mode=full");
  double mix = 0;
  for (int i = 0; i < 8; ++i) {
    const auto o = full.push(scene, i);
    if (i >= 2) mix = std::max(mix, std::hypot(o.fx, o.fy));
  }
  EXPECT_LT(mix, 0.5 * expected) << "the whole frame mixes both objects";
}

TEST(Active3Dof, PointerEventMovesAndSizesTheRegion) {
  synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Pan, kW, kH));
  Chain chain("roi-mode=pointer roi-size=0.2");
  auto o = chain.push(scene, 0);
  EXPECT_FLOAT_EQ(o.roi.x + o.roi.width / 2, 320);  // no pointer yet: roi-x/roi-y
  // Pointer right and up of the centre: eq. (8a) w = W/2 + (W/X)·x, (8b) h = H/2 − (H/Y)·y.
  ASSERT_TRUE(gst_harness_push_upstream_event(chain.h, pointer_event(0.03, 0.038, 0.0)));
  o = chain.push(scene, 1);
  EXPECT_NEAR(o.roi.x + o.roi.width / 2, 320 + 640 / 0.12 * 0.03, 1.0);
  EXPECT_NEAR(o.roi.y + o.roi.height / 2, 240 - 480 / 0.152 * 0.038, 1.0);
  EXPECT_NEAR(o.roi.width, 0.2 * 480, 1.0);
  // Toward the user (+z) widens, away (−z) narrows (thesis 3.2.1).
  gst_harness_push_upstream_event(chain.h, pointer_event(0.0, 0.0, 0.03));
  o = chain.push(scene, 2);
  EXPECT_NEAR(o.roi.width, 0.2 * 1.5 * 480, 1.0);
  gst_harness_push_upstream_event(chain.h, pointer_event(0.0, 0.0, -0.03));
  o = chain.push(scene, 3);
  EXPECT_NEAR(o.roi.width, 0.2 * 0.5 * 480, 1.0);
  // 1 kHz of events between two frames: coalesced, the last one counts.
  for (int k = 0; k < 1000; ++k)
    gst_harness_push_upstream_event(chain.h, pointer_event(-0.05 + k * 1e-5, 0.0, 0.0));
  o = chain.push(scene, 4);
  EXPECT_NEAR(o.roi.x + o.roi.width / 2, 320 + 640 / 0.12 * (-0.05 + 999e-5), 1.0);
  // Missing fields: ignored, the region stays.
  GstEvent *partial = gst_event_new_custom(
      GST_EVENT_CUSTOM_UPSTREAM,
      gst_structure_new(GST_HAPTIC_POINTER_EVENT_NAME, "x", G_TYPE_DOUBLE, 0.05, nullptr));
  gst_harness_push_upstream_event(chain.h, partial);
  const auto o2 = chain.push(scene, 5);
  EXPECT_FLOAT_EQ(o2.roi.x, o.roi.x);
}

// The pointer jumps from one object to the other: the frame of the jump must
// not feel a false, large motion (tracks the new crop cannot hold end there).
TEST(Active3Dof, PointerJumpGivesNoFalseMotion) {
  const synth::SceneParams sp = synth::default_objects_scene(kW, kH);
  synth::SceneRenderer scene(sp);
  const double expected = arctan_law(cv::norm(sp.objects[0].velocity_px_s), 1.0);
  Chain chain("roi-mode=pointer roi-size=0.2");
  auto point_at = [&](int object, int i) {
    const cv::Rect2d b = scene.truth(i).objects[object].box_px;
    const double w = b.x + b.width / 2, h = b.y + b.height / 2;
    // Inverse of eq. (8a)/(8b) for the 0.12 × 0.152 m workspace.
    gst_harness_push_upstream_event(
        chain.h, pointer_event((w - kW / 2.0) * 0.12 / kW, -(h - kH / 2.0) * 0.152 / kH, 0.0));
  };
  for (int i = 0; i < 16; ++i) {
    point_at(i < 8 ? 1 : 2, i);
    const auto o = chain.push(scene, i);
    EXPECT_LE(std::hypot(o.fx, o.fy), expected * 1.1) << "frame " << i;
    if (i >= 2 && i < 8) {
      EXPECT_GT(o.fx, 0.8 * expected) << "object 1, frame " << i;
    }
    if (i >= 10) {
      EXPECT_LT(o.fx, -0.8 * expected) << "object 2, frame " << i;
    }
  }
}

TEST(Active3Dof, NavigationEventsMoveAndSizeTheRegion) {
  synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Pan, kW, kH));
  Chain chain("roi-mode=navigation roi-size=0.2");
  chain.push(scene, 0);
  gst_harness_push_upstream_event(
      chain.h, gst_navigation_event_new_mouse_move(100, 400, GST_NAVIGATION_MODIFIER_NONE));
  auto o = chain.push(scene, 1);
  EXPECT_NEAR(o.roi.x + o.roi.width / 2, 100, 1.0);
  EXPECT_NEAR(o.roi.y + o.roi.height / 2, 400, 1.0);
  gst_harness_push_upstream_event(
      chain.h, gst_navigation_event_new_mouse_scroll(100, 400, 0, 2, GST_NAVIGATION_MODIFIER_NONE));
  o = chain.push(scene, 2);
  EXPECT_LT(o.roi.width, 0.2 * 480);  // wheel up narrows
}

TEST(Active3Dof, LockFollowsTheObjectAcrossTheFrame) {
  synth::SceneParams sp = synth::default_objects_scene(kW, kH);
  sp.n_frames = 60;
  synth::SceneRenderer scene(sp);
  Chain chain("roi-mode=lock roi-x=0.225 roi-y=0.27 roi-size=0.15");
  double fx_late = 0;
  Chain::Out o{};
  for (int i = 0; i < 60; ++i) {
    o = chain.push(scene, i);
    if (i == 59) fx_late = o.fx;
  }
  const cv::Rect2d box = scene.truth(59).objects[1].box_px;  // object 1 (id 1)
  const double cx = o.roi.x + o.roi.width / 2, cy = o.roi.y + o.roi.height / 2;
  std::printf("lock: region centre (%.1f, %.1f), object centre (%.1f, %.1f)\n", cx, cy,
              box.x + box.width / 2, box.y + box.height / 2);
  EXPECT_NEAR(cx, box.x + box.width / 2, 12.0);
  EXPECT_NEAR(cy, box.y + box.height / 2, 12.0);
  // A fixed region would have been left behind (object moved ~180 px).
  EXPECT_GT(box.x + box.width / 2 - 144, 150);
  const cv::Vec2d v = sp.objects[0].velocity_px_s;
  EXPECT_NEAR(fx_late, arctan_law(cv::norm(v), 1.0) * v[0] / cv::norm(v), 0.02)
      << "still feeling the object";
}

TEST(Active3Dof, RegionsOutsideTinyOrWholeNeverCrash) {
  synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Pan, kW, kH));
  for (const char *props :
       {"roi-mode=fixed roi-x=0 roi-y=0 roi-size=0.3", "roi-mode=fixed roi-x=1 roi-y=1",
        "roi-mode=fixed roi-size=0.002", "roi-mode=fixed roi-size=1"}) {
    Chain chain(props);
    for (int i = 0; i < 3; ++i) {
      const auto o = chain.push(scene, i);
      EXPECT_TRUE(std::isfinite(o.fx) && std::isfinite(o.fy)) << props;
      EXPECT_GE(o.roi.x, 0);
      EXPECT_LE(o.roi.x + o.roi.width, kW);
    }
  }
  // A pointer far outside the workspace: region wholly outside → clipped, empty.
  Chain chain("roi-mode=pointer");
  gst_harness_push_upstream_event(chain.h, pointer_event(5.0, -5.0, 0.0));
  const auto o = chain.push(scene, 0);
  EXPECT_EQ(o.n_tracks, 0u);
  EXPECT_EQ(o.fx, 0.0);
}

// locked=FALSE lets go: the region stays where it was and no longer follows;
// locked=TRUE picks again at roi-x/roi-y.
TEST(Active3Dof, LockedFalseLetsGoAndTruePicksAgain) {
  synth::SceneParams sp = synth::default_objects_scene(kW, kH);
  sp.n_frames = 40;
  synth::SceneRenderer scene(sp);
  Chain chain("roi-mode=lock roi-x=0.225 roi-y=0.27 roi-size=0.15");
  GstElement *track = gst_harness_find_element(chain.h, "featuretrack");
  ASSERT_NE(track, nullptr);
  Chain::Out o{};
  for (int i = 0; i < 10; ++i) o = chain.push(scene, i);
  EXPECT_GT(o.roi.x, 0.225 * kW - 0.075 * kH + 20) << "followed the object right";
  g_object_set(track, "locked", FALSE, nullptr);
  gboolean locked = TRUE;
  g_object_get(track, "locked", &locked, nullptr);
  EXPECT_FALSE(locked);
  const Chain::Out let_go = chain.push(scene, 10);
  for (int i = 11; i < 20; ++i) {
    o = chain.push(scene, i);
    EXPECT_FLOAT_EQ(o.roi.x, let_go.roi.x) << "frame " << i;
    EXPECT_FLOAT_EQ(o.roi.y, let_go.roi.y) << "frame " << i;
  }
  g_object_set(track, "locked", TRUE, nullptr);
  o = chain.push(scene, 20);
  EXPECT_NEAR(o.roi.x + o.roi.width / 2, 0.225 * kW, 1.0) << "picked again at roi-x";
  gst_object_unref(track);
}
