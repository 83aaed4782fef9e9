// The posit-pose element under GstHarness: tracks metas from the synthetic
// cube's exact projections in, pose and motion metas out. The element is
// compiled into this test and registered statically, so the test does not
// depend on the plugin (tests/elements/meson.build).
#include <gst/check/gstharness.h>
#include <gst/haptic/hapticmeta.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "cube_points.h"
#include "gstpositpose.h"
#include "pose/euler.h"

using namespace pose_test;

namespace {

struct GstOnce {
  GstOnce() {
    gst_init(nullptr, nullptr);
    GST_ELEMENT_REGISTER(positpose, nullptr);
  }
} gst_once;

const Cube &cube() {
  static const Cube c;
  return c;
}

std::string cube_model_file() {
  static const std::string path = [] {
    const std::string p = ::testing::TempDir() + "posit_pose_cube.yml";
    haptic::synth::write_model_file(p, cube().file);
    return p;
  }();
  return path;
}

std::string write_text(const std::string &name, const std::string &text) {
  const std::string path = ::testing::TempDir() + "posit_pose_" + name;
  std::ofstream(path) << text;
  return path;
}

constexpr GstClockTime kFrame = GST_SECOND / 30;

// The cube's frame, rendered once (GRAY8 640×480), for re-acquisition.
const cv::Mat &cube_gray(int frame) {
  static std::vector<cv::Mat> frames;
  if (frames.size() <= size_t(frame)) frames.resize(size_t(frame) + 1);
  if (frames[size_t(frame)].empty()) cube().scene.render_gray(frame, frames[size_t(frame)]);
  return frames[size_t(frame)];
}

// Frame `frame` of the cube with a tracks meta: every model point whose row
// is in `rows` (all when empty), at its exact projection, as TRACKED.
GstBuffer *cube_buffer(int frame, GstClockTime pts, const std::vector<int> &rows = {},
                       bool with_tracks = true) {
  const cv::Mat &g = cube_gray(frame);
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, g.total(), nullptr);
  gst_buffer_fill(buf, 0, g.data, g.total());
  GST_BUFFER_PTS(buf) = pts;
  GST_BUFFER_DURATION(buf) = kFrame;
  if (!with_tracks) return buf;
  const auto truth = cube().truth(frame);
  const auto prev = cube().truth(frame > 0 ? frame - 1 : 0);
  std::vector<int> r = rows;
  if (r.empty())
    for (size_t i = 0; i < cube().file.model_points_m.size(); ++i) r.push_back(int(i));
  GstHapticTracksMeta *t = gst_buffer_add_haptic_tracks_meta(buf, guint(r.size()));
  t->roi = GstHapticRect{0, 0, 640, 480};
  t->dt = frame > 0 ? kFrame : GST_CLOCK_TIME_NONE;
  for (size_t i = 0; i < r.size(); ++i) {
    const cv::Point3d &m = cube().file.model_points_m[size_t(r[i])];
    const cv::Point2d p = project(cube().k, truth.rotation, truth.translation_m, m);
    const cv::Point2d q = project(cube().k, prev.rotation, prev.translation_m, m);
    t->tracks[i] =
        GstHapticTrack{guint32(r[i]), guint32(frame),           float(q.x), float(q.y), float(p.x),
                       float(p.y),    GST_HAPTIC_TRACK_TRACKED, {0, 0, 0}};
  }
  return buf;
}

struct Element {
  GstElement *element = nullptr;
  GstBus *bus = nullptr;
  GstHarness *h = nullptr;

  explicit Element(const std::string &model, const char *props = nullptr) {
    element = gst_element_factory_make("posit-pose", nullptr);
    EXPECT_NE(element, nullptr);
    gst_object_ref_sink(element);  // the harness takes a reference of its own
    g_object_set(element, "model-file", model.c_str(), nullptr);
    if (props) apply(props);
    bus = gst_bus_new();
    gst_element_set_bus(element, bus);
    h = gst_harness_new_with_element(element, "sink", "src");
    gst_harness_set_src_caps_str(h,
                                 "video/x-raw,format=GRAY8,width=640,height=480,"
                                 "framerate=30/1");
  }
  ~Element() {
    // Messages nobody popped hold the element, which holds the bus.
    gst_bus_set_flushing(bus, TRUE);
    gst_harness_teardown(h);
    gst_object_unref(element);
    gst_object_unref(bus);
  }
  // "name=value name=value", values as gst-launch would take them.
  void apply(const std::string &props) {
    size_t at = 0;
    while (at < props.size()) {
      size_t end = props.find(' ', at);
      if (end == std::string::npos) end = props.size();
      const std::string kv = props.substr(at, end - at);
      const size_t eq = kv.find('=');
      gst_util_set_object_arg(G_OBJECT(element), kv.substr(0, eq).c_str(),
                              kv.substr(eq + 1).c_str());
      at = end + 1;
    }
  }
  GstBuffer *push(GstBuffer *in) {
    EXPECT_EQ(gst_harness_push(h, in), GST_FLOW_OK);
    return gst_harness_pull(h);
  }
  // Warnings posted since the last call, their texts joined.
  int warnings(std::string *texts = nullptr) {
    int n = 0;
    while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
      GError *err = nullptr;
      gchar *dbg = nullptr;
      gst_message_parse_warning(m, &err, &dbg);
      if (texts) *texts += std::string(err->message) + " | " + (dbg ? dbg : "") + "\n";
      g_error_free(err);
      g_free(dbg);
      gst_message_unref(m);
      ++n;
    }
    return n;
  }
};

void expect_finite(const GstHapticPoseMeta *p, const GstHapticMotionMeta *m) {
  for (double v : p->rotation) EXPECT_TRUE(std::isfinite(v));
  for (double v : p->translation) EXPECT_TRUE(std::isfinite(v));
  for (double v : p->euler) EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(std::isfinite(p->reprojection_error_px));
  for (double v : m->linear) EXPECT_TRUE(std::isfinite(v));
  for (double v : m->angular) EXPECT_TRUE(std::isfinite(v));
}

cv::Matx33d rotation_of(const GstHapticPoseMeta *p) {
  cv::Matx33d r;
  for (int i = 0; i < 9; ++i) r.val[i] = p->rotation[i];
  return r;
}

// Starts the element in PAUSED and returns the error text ("" if it started).
std::string start_error(const std::string &model) {
  GstElement *e = gst_element_factory_make("posit-pose", nullptr);
  if (!model.empty()) g_object_set(e, "model-file", model.c_str(), nullptr);
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  const GstStateChangeReturn r = gst_element_set_state(e, GST_STATE_PAUSED);
  std::string text;
  if (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    GError *err = nullptr;
    gst_message_parse_error(m, &err, nullptr);
    text = err->message;
    g_error_free(err);
    gst_message_unref(m);
  }
  EXPECT_EQ(r == GST_STATE_CHANGE_FAILURE, !text.empty()) << text;
  gst_element_set_state(e, GST_STATE_NULL);
  gst_bus_set_flushing(bus, TRUE);  // the state messages hold the element
  gst_object_unref(bus);
  gst_object_unref(e);
  return text;
}

}  // namespace

TEST(PositPose, PoseAndVelocityOfTheCubeMatchTheTruth) {
  for (const char *method : {"posit", "epnp", "sqpnp", "iterative", "ippe"}) {
    for (const char *angular : {"relative", "euler"}) {
      // The velocity filters off: the exact velocity, frame by frame.
      Element el(cube_model_file(),
                 (std::string("method=") + method + " angular-velocity=" + angular +
                  " linear-min-cutoff=0 linear-beta=0 angular-min-cutoff=0 angular-beta=0")
                     .c_str());
      for (int f = 0; f < 30; ++f) {
        GstBuffer *out = el.push(cube_buffer(f, GstClockTime(cube().scene.pts_ns(f))));
        ASSERT_NE(out, nullptr);
        const GstHapticPoseMeta *p = gst_buffer_get_haptic_pose_meta(out);
        const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
        ASSERT_NE(p, nullptr);
        ASSERT_NE(m, nullptr);
        expect_finite(p, m);
        const auto truth = cube().truth(f);
        ASSERT_TRUE(p->valid) << method << " frame " << f;
        EXPECT_EQ(p->n_points, cube().file.model_points_m.size());
        // Float px in the tracks meta: ~1e-5 px of rounding.
        EXPECT_LT(rotation_error_deg(rotation_of(p), truth.rotation), 1e-3) << method;
        EXPECT_LT(translation_error_pct(cv::Vec3d(p->translation), truth.translation_m), 1e-3);
        EXPECT_LT(p->reprojection_error_px, 1e-3);
        const cv::Vec3d euler = haptic::pose::euler_from_rotation(truth.rotation).theta_rad;
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(p->euler[i], euler[i], 1e-4);
        EXPECT_EQ(m->units, GST_HAPTIC_UNITS_METRES);
        if (f == 0) {
          EXPECT_EQ(m->valid, guint(GST_HAPTIC_DOF_NONE));
        } else {
          EXPECT_EQ(m->valid, guint(GST_HAPTIC_DOF_LINEAR | GST_HAPTIC_DOF_ANGULAR));
          EXPECT_EQ(m->dt, GstClockTime(cube().scene.pts_ns(f) - cube().scene.pts_ns(f - 1)));
          const double ratio = 1e9 / 30.0 / double(m->dt);
          EXPECT_LT(cv::norm(cv::Vec3d(m->linear) - truth.linear_velocity_m_s * ratio), 2e-3)
              << method << " frame " << f;
          if (std::string(angular) == "relative") {
            EXPECT_LT(cv::norm(cv::Vec3d(m->angular) - truth.angular_velocity_rad_s * ratio), 5e-3)
                << method << " frame " << f;
          } else {
            // Away from the identity Euler rates are not ω: compare with eq. (34)/(35)
            // on the true poses (minus: eq. (16)-(18) turn by −θ, see pose_velocity.h).
            const cv::Vec3d now = haptic::pose::euler_from_rotation(truth.rotation).theta_rad;
            const cv::Vec3d before =
                haptic::pose::euler_from_rotation(cube().truth(f - 1).rotation).theta_rad;
            const cv::Vec3d rate = -(now - before) * (1e9 / double(m->dt));
            EXPECT_LT(cv::norm(cv::Vec3d(m->angular) - rate), 5e-3) << method << " frame " << f;
          }
        }
        gst_buffer_unref(out);
      }
      std::string texts;
      const int n = el.warnings(&texts);
      // ippe on the cube's three faces falls back to SQPnP: said once.
      EXPECT_EQ(n, std::string(method) == "ippe" ? 1 : 0) << texts;
    }
  }
}

// Tracks that slide off the object: rows 2, 11 and 20 drift away from their
// model point from frame 6 on (15 px by frame 8, then further). The gate
// marks them LOST in the tracks meta before their residual is 10 px, the
// pose stays exact, and once they are lost the element finds them again
// where the pose puts them (on the rendered frames) and reports them
// TRACKED there, within a px of the truth.
TEST(PositPose, SlidingTracksAreRejectedAndReacquired) {
  for (const char *method : {"iterative", "posit", "sqpnp"}) {
    Element el(cube_model_file(), (std::string("method=") + method).c_str());
    const std::vector<int> sliding = {2, 11, 20};
    int lost_frames = 0, reacquired_frames = 0;
    for (int f = 0; f < 24; ++f) {
      GstBuffer *in = cube_buffer(f, GstClockTime(f) * kFrame);
      GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(in);
      const double drift_px = f >= 6 ? 5.0 * (f - 5) : 0.0;
      for (guint i = 0; i < t->n_tracks; ++i)
        if (std::find(sliding.begin(), sliding.end(), int(t->tracks[i].id)) != sliding.end()) {
          t->tracks[i].x += float(drift_px);
          t->tracks[i].y += float(0.5 * drift_px);
        }
      GstBuffer *out = el.push(in);
      ASSERT_NE(out, nullptr);
      const GstHapticPoseMeta *p = gst_buffer_get_haptic_pose_meta(out);
      const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
      const GstHapticTracksMeta *o = gst_buffer_get_haptic_tracks_meta(out);
      ASSERT_TRUE(p && m && o);
      ASSERT_TRUE(p->valid) << method << " frame " << f;
      const auto truth = cube().truth(f);
      EXPECT_LT(rotation_error_deg(rotation_of(p), truth.rotation), 0.05) << method << " " << f;
      EXPECT_LT(p->reprojection_error_px, 0.5) << method << " frame " << f;
      int lost = 0, near_truth = 0;
      for (guint i = 0; i < o->n_tracks; ++i) {
        const GstHapticTrack &k = o->tracks[i];
        if (std::find(sliding.begin(), sliding.end(), int(k.id)) == sliding.end()) {
          EXPECT_NE(k.status, GST_HAPTIC_TRACK_LOST) << "row " << k.id << " frame " << f;
          continue;
        }
        const cv::Point2d at = project(cube().k, truth.rotation, truth.translation_m,
                                       cube().file.model_points_m[k.id]);
        const double off = cv::norm(cv::Point2d(k.x, k.y) - at);
        if (k.status == GST_HAPTIC_TRACK_LOST) {
          ++lost;
        } else {
          // Fed to the pose: never more than the gate's 10 px off.
          EXPECT_LT(off, 10.0) << method << " row " << k.id << " frame " << f;
          if (f >= 8 && off < 1.0) ++near_truth;
        }
      }
      lost_frames += lost > 0;
      reacquired_frames += f >= 8 && near_truth == int(sliding.size());
      if (lost > 0) {
        EXPECT_LT(m->confidence, 1.0);
      }
      gst_buffer_unref(out);
    }
    EXPECT_GE(lost_frames, 1) << method;         // rejected ...
    EXPECT_GE(reacquired_frames, 10) << method;  // ... and found again
    EXPECT_EQ(el.warnings(), 0) << method;
  }
}

// Every track drifts the same way (as LK's accumulated error does): the
// gate cannot see it, the pose follows it. Re-anchoring on the first frame's
// appearance brings the tracks, and so the pose, back to the cube; without
// it (anchor-period=0) they stay off. The tracks meta out carries the
// corrected positions.
TEST(PositPose, CommonDriftIsCorrectedByReanchoring) {
  double off_px[2] = {0, 0}, rot_deg[2] = {0, 0};
  for (int anchored = 0; anchored < 2; ++anchored) {
    Element el(cube_model_file(), anchored ? nullptr : "anchor-period=0");
    const int frames = 48;
    std::vector<double> off, rot;
    for (int f = 0; f < frames; ++f) {
      GstBuffer *in = cube_buffer(f, GstClockTime(f) * kFrame);
      GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(in);
      const float dx = 0.06f * float(f), dy = -0.04f * float(f);  // px: 2.9, -1.9 at the end
      for (guint i = 0; i < t->n_tracks; ++i) {
        t->tracks[i].x += dx, t->tracks[i].y += dy;
        t->tracks[i].prev_x += dx - 0.06f, t->tracks[i].prev_y += dy + 0.04f;
      }
      GstBuffer *out = el.push(in);
      ASSERT_NE(out, nullptr);
      const GstHapticPoseMeta *p = gst_buffer_get_haptic_pose_meta(out);
      const GstHapticTracksMeta *o = gst_buffer_get_haptic_tracks_meta(out);
      ASSERT_TRUE(p && o);
      ASSERT_TRUE(p->valid) << "frame " << f;
      if (f >= frames - 8) {
        const auto truth = cube().truth(f);
        rot.push_back(rotation_error_deg(rotation_of(p), truth.rotation));
        for (guint i = 0; i < o->n_tracks; ++i) {
          const GstHapticTrack &k = o->tracks[i];
          if (k.status == GST_HAPTIC_TRACK_LOST) continue;
          const cv::Point2d at = project(cube().k, truth.rotation, truth.translation_m,
                                         cube().file.model_points_m[k.id]);
          off.push_back(cv::norm(cv::Point2d(k.x, k.y) - at));
        }
      }
      gst_buffer_unref(out);
    }
    std::sort(off.begin(), off.end());
    std::sort(rot.begin(), rot.end());
    off_px[anchored] = off[off.size() / 2];
    rot_deg[anchored] = rot[rot.size() / 2];
  }
  std::printf(
      "common drift of 3.5 px: tracks %.2f px off the truth, rotation %.3f° off without "
      "anchoring; %.2f px, %.3f° with\n",
      off_px[0], rot_deg[0], off_px[1], rot_deg[1]);
  EXPECT_GT(off_px[0], 2.5);  // the drift is there ...
  EXPECT_LT(off_px[1], 0.6);  // ... and corrected
  EXPECT_LT(rot_deg[1], rot_deg[0]);
}

TEST(PositPose, LostPointsWarnOncePerEpisodeAndNeverNaN) {
  Element el(cube_model_file());
  const std::vector<int> three = {0, 1, 2};
  int f = 0;
  const auto push = [&](const std::vector<int> &rows) {
    GstBuffer *out = el.push(cube_buffer(f, GstClockTime(f) * kFrame, rows));
    ++f;
    const GstHapticPoseMeta *p = gst_buffer_get_haptic_pose_meta(out);
    const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
    EXPECT_NE(p, nullptr);
    EXPECT_NE(m, nullptr);
    expect_finite(p, m);
    const bool valid = p->valid;
    const bool moving = m->valid != GST_HAPTIC_DOF_NONE;
    gst_buffer_unref(out);
    return std::make_pair(valid, moving);
  };
  EXPECT_EQ(push({}), std::make_pair(true, false));
  EXPECT_EQ(push({}), std::make_pair(true, true));
  for (int k = 0; k < 5; ++k) EXPECT_EQ(push(three), std::make_pair(false, false));
  std::string texts;
  EXPECT_EQ(el.warnings(&texts), 1) << texts;
  EXPECT_NE(texts.find("Fewer than 4"), std::string::npos) << texts;
  // Back: the velocity spans the gap (6 frames, under the 0.5 s limit).
  EXPECT_EQ(push({}), std::make_pair(true, true));
  EXPECT_EQ(el.warnings(), 0);
  // A new episode warns again.
  EXPECT_EQ(push(three), std::make_pair(false, false));
  EXPECT_EQ(el.warnings(), 1);
  // None at all.
  EXPECT_EQ(push({}), std::make_pair(true, true));
  GstBuffer *out = el.push(cube_buffer(f, GstClockTime(f) * kFrame, {0}));
  gst_buffer_unref(out);
}

TEST(PositPose, CoplanarPointsFallBackWithOneWarning) {
  Element el(cube_model_file(), "method=posit");
  std::vector<int> face;
  const auto &m = cube().file.model_points_m;
  for (size_t i = 0; i < m.size(); ++i)
    if (std::abs(m[i].x - m[0].x) < 1e-12) face.push_back(int(i));
  for (int f = 0; f < 5; ++f) {
    GstBuffer *out = el.push(cube_buffer(f, GstClockTime(f) * kFrame, face));
    const GstHapticPoseMeta *p = gst_buffer_get_haptic_pose_meta(out);
    ASSERT_TRUE(p->valid);
    EXPECT_LT(rotation_error_deg(rotation_of(p), cube().truth(f).rotation), 1e-2);
    gst_buffer_unref(out);
  }
  std::string texts;
  EXPECT_EQ(el.warnings(&texts), 1) << texts;
  EXPECT_NE(texts.find("used ippe"), std::string::npos) << texts;
}

// One Δt policy with featuretrack (src/motion/frame_clock.h): a duplicated
// stamp is a broken stamp, not zero time, so Δt is the buffer duration and
// the next good stamp measures one frame from there. (Before the frame
// clock, posit-pose took the duplicate as Δt = 0 and gave no velocity for
// that frame, then 2 frames for the next.)
TEST(PositPose, DuplicateAndMissingStampsFallBackToDurationNeverNaN) {
  Element el(cube_model_file());
  GstBuffer *out = el.push(cube_buffer(0, 0));
  gst_buffer_unref(out);
  out = el.push(cube_buffer(1, 0));  // same PTS: the buffer duration
  const GstHapticMotionMeta *m = gst_buffer_get_haptic_motion_meta(out);
  const GstHapticPoseMeta *p = gst_buffer_get_haptic_pose_meta(out);
  EXPECT_TRUE(p->valid);
  EXPECT_EQ(m->valid, guint(GST_HAPTIC_DOF_LINEAR | GST_HAPTIC_DOF_ANGULAR));
  EXPECT_EQ(m->dt, kFrame);
  EXPECT_LT(cv::norm(cv::Vec3d(m->linear) - cube().truth(1).linear_velocity_m_s), 2e-3)
      << "the velocity of one frame";
  expect_finite(p, m);
  gst_buffer_unref(out);
  out = el.push(cube_buffer(2, 2 * kFrame));
  m = gst_buffer_get_haptic_motion_meta(out);
  EXPECT_EQ(m->valid, guint(GST_HAPTIC_DOF_LINEAR | GST_HAPTIC_DOF_ANGULAR));
  EXPECT_EQ(m->dt, kFrame);  // from the duplicate's time, PTS 0 + one duration
  gst_buffer_unref(out);
  // No PTS: the buffer duration carries the time on.
  out = el.push(cube_buffer(3, GST_CLOCK_TIME_NONE));
  m = gst_buffer_get_haptic_motion_meta(out);
  EXPECT_EQ(m->valid, guint(GST_HAPTIC_DOF_LINEAR | GST_HAPTIC_DOF_ANGULAR));
  EXPECT_EQ(m->dt, kFrame);
  expect_finite(gst_buffer_get_haptic_pose_meta(out), m);
  gst_buffer_unref(out);
  EXPECT_EQ(el.warnings(), 0);
}

// The first frame of featuretrack's model points (NEW, id = row, at its
// file's image_points) is checked against posit-pose's own file.
GstBuffer *seeded_buffer(const std::vector<cv::Point2d> &image_px) {
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, 640 * 480, nullptr);  // GRAY8 640×480
  GST_BUFFER_PTS(buf) = 0;
  GST_BUFFER_DURATION(buf) = kFrame;
  GstHapticTracksMeta *t = gst_buffer_add_haptic_tracks_meta(buf, guint(image_px.size()));
  t->roi = GstHapticRect{0, 0, 640, 480};
  t->dt = GST_CLOCK_TIME_NONE;
  for (size_t i = 0; i < image_px.size(); ++i)
    t->tracks[i] = GstHapticTrack{guint32(i),           0,
                                  float(image_px[i].x), float(image_px[i].y),
                                  float(image_px[i].x), float(image_px[i].y),
                                  GST_HAPTIC_TRACK_NEW, {0, 0, 0}};
  return buf;
}

TEST(PositPose, SameModelFileGivesNoWarningOnTheFirstFrame) {
  Element el(cube_model_file());
  gst_buffer_unref(el.push(seeded_buffer(cube().file.image_points_px)));
  std::string texts;
  EXPECT_EQ(el.warnings(&texts), 0) << texts;
}

TEST(PositPose, ModelFilesThatDifferInPositionsAreNamed) {
  Element el(cube_model_file());
  std::vector<cv::Point2d> other = cube().file.image_points_px;
  other[5] += cv::Point2d(12, -4);  // another file: a point 12.6 px off
  other[9] += cv::Point2d(3, 0);
  for (int f = 0; f < 3; ++f) gst_buffer_unref(el.push(seeded_buffer(other)));
  std::string texts;
  EXPECT_EQ(el.warnings(&texts), 1) << texts;
  EXPECT_NE(texts.find("do not read the same model file"), std::string::npos) << texts;
  EXPECT_NE(texts.find("point 5"), std::string::npos) << texts;
  EXPECT_NE(texts.find("2 of 27 points"), std::string::npos) << texts;
  EXPECT_EQ(texts.find("cannot handle"), std::string::npos) << texts;
}

TEST(PositPose, ModelFilesThatDifferInRowsAreNamed) {
  Element el(cube_model_file());
  std::vector<cv::Point2d> more = cube().file.image_points_px;
  for (int k = 0; k < 4; ++k) more.emplace_back(100 + 10 * k, 100);
  gst_buffer_unref(el.push(seeded_buffer(more)));
  std::string texts;
  EXPECT_EQ(el.warnings(&texts), 1) << texts;
  EXPECT_NE(texts.find("ids up to 30"), std::string::npos) << texts;
  EXPECT_NE(texts.find("has 27 rows"), std::string::npos) << texts;
  EXPECT_EQ(texts.find("Some tracks are not model points"), std::string::npos) << texts;
}

TEST(PositPose, NoTracksMetaWarnsOnceAndAddsNothing) {
  Element el(cube_model_file());
  for (int f = 0; f < 3; ++f) {
    GstBuffer *out = el.push(cube_buffer(f, GstClockTime(f) * kFrame, {}, false));
    EXPECT_EQ(gst_buffer_get_haptic_pose_meta(out), nullptr);
    EXPECT_EQ(gst_buffer_get_haptic_motion_meta(out), nullptr);
    gst_buffer_unref(out);
  }
  std::string texts;
  EXPECT_EQ(el.warnings(&texts), 1);
  EXPECT_NE(texts.find("featuretrack"), std::string::npos) << texts;
}

TEST(PositPose, TrackIdsOutsideTheModelAreIgnoredWithAWarning) {
  Element el(cube_model_file());
  GstBuffer *in = cube_buffer(0, 0);
  GstHapticTracksMeta *t = gst_buffer_get_haptic_tracks_meta(in);
  t->tracks[0].id = 1000;
  GstBuffer *out = el.push(in);
  const GstHapticPoseMeta *p = gst_buffer_get_haptic_pose_meta(out);
  EXPECT_TRUE(p->valid);
  EXPECT_EQ(p->n_points, cube().file.model_points_m.size() - 1);
  gst_buffer_unref(out);
  std::string texts;
  EXPECT_EQ(el.warnings(&texts), 1);
  EXPECT_NE(texts.find("same model-file"), std::string::npos) << texts;
}

TEST(PositPose, FlushSegmentAndCapsStartTheVelocityAnew) {
  Element el(cube_model_file());
  const auto moving_after = [&](int f) {
    GstBuffer *out = el.push(cube_buffer(f, GstClockTime(f) * kFrame));
    const bool moving = gst_buffer_get_haptic_motion_meta(out)->valid != GST_HAPTIC_DOF_NONE;
    gst_buffer_unref(out);
    return moving;
  };
  EXPECT_FALSE(moving_after(0));
  EXPECT_TRUE(moving_after(1));
  gst_harness_push_event(el.h, gst_event_new_flush_start());
  gst_harness_push_event(el.h, gst_event_new_flush_stop(TRUE));
  GstSegment seg;
  gst_segment_init(&seg, GST_FORMAT_TIME);
  gst_harness_push_event(el.h, gst_event_new_segment(&seg));
  EXPECT_FALSE(moving_after(2));
  EXPECT_TRUE(moving_after(3));
  gst_harness_push_event(el.h, gst_event_new_segment(&seg));
  EXPECT_FALSE(moving_after(4));
  EXPECT_TRUE(moving_after(5));
  gst_harness_set_src_caps_str(el.h,
                               "video/x-raw,format=GRAY8,width=640,height=480,"
                               "framerate=25/1");
  EXPECT_FALSE(moving_after(6));
  EXPECT_TRUE(moving_after(7));
}

TEST(PositPose, FocalLengthOverrideIsUsed) {
  // Telling it a wrong focal length gives a different (wrong) depth: the
  // property reaches the estimator.
  Element el(cube_model_file(), "focal-length=1152 method=iterative");
  GstBuffer *out = el.push(cube_buffer(0, 0));
  const GstHapticPoseMeta *p = gst_buffer_get_haptic_pose_meta(out);
  ASSERT_TRUE(p->valid);
  // Twice the focal length: about twice as far (not exactly: the perspective no longer fits).
  EXPECT_GT(p->translation[2], 1.8 * cube().truth(0).translation_m[2]);
  EXPECT_LT(p->translation[2], 2.2 * cube().truth(0).translation_m[2]);
  gst_buffer_unref(out);
}

TEST(PositPose, BadModelFilesStopAtStartNamingTheField) {
  EXPECT_NE(start_error("").find("model-file"), std::string::npos);
  EXPECT_NE(start_error("/nonexistent/cube.yml").find("not found"), std::string::npos);
  const std::string e1 = start_error(write_text("bad1.yml",
                                                "model_points: [[0, 0, 0], [1, 0, 0]]\n"
                                                "image_points: [[1, 2], [3, 4]]\n"));
  EXPECT_NE(e1.find("model_points: has 2 points"), std::string::npos) << e1;
  const std::string e2 =
      start_error(write_text("bad2.yml",
                             "model_points: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
                             "image_points: [[1, 2], [3, 4], [5, 6]]\n"));
  EXPECT_NE(e2.find("image_points: has 3 rows"), std::string::npos) << e2;
  const std::string e3 =
      start_error(write_text("bad3.yml",
                             "model_points: [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
                             "image_points: [[1, 2], [3, 4], [5, 6], [7, 8]]\n"
                             "focal_length: -3\n"));
  EXPECT_NE(e3.find("focal_length"), std::string::npos) << e3;
  EXPECT_EQ(start_error(cube_model_file()), "");
}

TEST(PositPose, PropertiesAndEnumsAreInspectable) {
  GstElement *e = gst_element_factory_make("posit-pose", nullptr);
  ASSERT_NE(e, nullptr);
  gst_util_set_object_arg(G_OBJECT(e), "method", "sqpnp");
  gst_util_set_object_arg(G_OBJECT(e), "angular-velocity", "euler");
  gint method = -1, angular = -1;
  gboolean refine = TRUE;
  g_object_get(e, "method", &method, "angular-velocity", &angular, "refine", &refine, nullptr);
  EXPECT_EQ(method, GST_POSIT_POSE_METHOD_SQPNP);
  EXPECT_EQ(angular, GST_POSIT_POSE_ANGULAR_EULER);
  EXPECT_FALSE(refine);
  gst_object_unref(e);
}
