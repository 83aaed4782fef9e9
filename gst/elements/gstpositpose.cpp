/**
 * SECTION:element-posit-pose
 * @title: posit-pose
 *
 * The 6DOF stage of the thesis (3.3): turns the tracked model points of
 * featuretrack (run with the same model-file, so that a track's id is the
 * row of its model point) into the object's pose and its linear and angular
 * velocity.
 *
 * - Pose, X_camera = R·X_model + T (eq. (13)-(15)), by POSIT (DeMenthon &
 *   Davis 1995, our own implementation, the thesis's method) or, through
 *   cv::solvePnP, EPnP, SQPnP, the iterative solver or IPPE; refine=true
 *   polishes it with cv::solvePnPRefineLM. Coplanar points (POSIT needs 3D
 *   spread), a solver that finds no pose and a pose with a point behind the
 *   camera fall back to another solver; see src/pose/pose_estimator.h.
 * - Outliers (src/pose/README.md): tracks whose reprojection is more than
 *   max-residual px (or less, with good tracks) off are rejected by a
 *   residual gate around the method and cv::solvePnPRansac, marked
 *   GST_HAPTIC_TRACK_LOST in the tracks meta, feed no pose, and are
 *   re-acquired (reacquire=true) by Lucas-Kanade from where the pose puts
 *   them; re-acquired points are followed here and written into the tracks
 *   meta. The motion meta's confidence is the share of points kept. IPPE's
 *   two solutions: the one continuous with the last poses; a pose that jumps
 *   more than 20° or 25 % of its distance is refused for that frame (pose
 *   meta not valid) unless it persists.
 * - Drift (src/pose/README.md, "Anchoring"): every anchor-period frames
 *   each point that feeds the pose is matched against its appearance in the
 *   first frame with a pose, warped into the current view by the pose, and
 *   its track corrected (the tracks meta carries the corrected position), so
 *   the tracks do not drift together, which the gate cannot see.
 * - Euler angles of R = Rz·Ry·Rx, eq. (25)/(28)/(31), with atan2 (principal
 *   branch, θy in [−90°, 90°]).
 * - Linear velocity ΔT/Δt, eq. (32)/(33), m/s in the camera frame (x right,
 *   y down, z forward); angular velocity in rad/s, camera frame, by default
 *   from the relative rotation, log(R(t+Δt)·R(t)ᵀ)/Δt
 *   (angular-velocity=relative), or by the thesis's differencing of the
 *   Euler angles, eq. (34)/(35) (angular-velocity=euler, unwrapped across
 *   ±180°). Δt by the chain's one time-stamp policy, haptic::FrameClock
 *   (src/motion/frame_clock.h): PTS, else the buffer duration, else the caps
 *   frame rate, exactly as featuretrack computes the tracks' Δt. Both
 *   velocities are the slope of a least-squares fit over the last
 *   velocity-window poses read velocity-lag frames back (src/pose/README.md,
 *   "Velocity you can feel"; velocity-window=2: the two-pose difference),
 *   then optionally a 1€ filter (Casiez et al. 2012;
 *   linear-/angular-min-cutoff and -beta; 0 and 0, the default: none).
 *
 * Every buffer with a #GstHapticTracksMeta gets a #GstHapticPoseMeta and a
 * #GstHapticMotionMeta (units metres, all six degrees of freedom valid when a
 * velocity could be measured, none otherwise); nothing in either is ever NaN.
 * Fewer than 4 tracked points, collinear points, a pose behind the camera or
 * a fallback are posted once as a warning when they begin, again only after
 * a good frame in between. State starts anew on flush, segment and caps.
 * On the first frame of featuretrack's model points (tracks NEW) their ids
 * and positions are checked against this element's own model file: a
 * featuretrack run with another file (or none) is named as such, once,
 * instead of the pose warnings it would cause. GST_DEBUG=posit-pose:6 gives
 * a LOG line per frame.
 *
 * The model file (OpenCV YAML or JSON): `model_points` N×3 (m),
 * `image_points` N×2 (px, first frame), optional `focal_length` (px, one
 * number or [fx, fy]), `principal_point` ([cx, cy] px) and `image_size`
 * ([w, h], to rescale those when the video is scaled). Without a camera the
 * focal length is the image width and the principal point the image centre.
 * `hapticgen --scene cube --model cube.yml` writes one.
 *
 * ## Example launch line
 * |[
 * hapticgen --scene cube -o cube.webm --model cube.yml
 * gst-launch-1.0 filesrc location=cube.webm ! decodebin ! videoconvert !
 *   featuretrack model-file=cube.yml ! posit-pose model-file=cube.yml method=posit !
 *   gaincontrol ! fakesink
 * ]|
 */
#include "gstpositpose.h"

#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>

#include <algorithm>
#include <memory>
#include <string>

#include <gst/haptic/hapticwarn-private.h>
#include "motion/frame_clock.h"
#include "pose/euler.h"
#include "pose/pose_estimator.h"
#include "pose/pose_velocity.h"
#include "pose/track_reacquirer.h"
#include "videoluma.h"

GST_DEBUG_CATEGORY_STATIC(gst_posit_pose_debug);
#define GST_CAT_DEFAULT gst_posit_pose_debug

namespace pose = haptic::pose;

enum {
  PROP_0,
  PROP_MODEL_FILE,
  PROP_METHOD,
  PROP_REFINE,
  PROP_ANGULAR_VELOCITY,
  PROP_FOCAL_LENGTH,
  PROP_PRINCIPAL_POINT_X,
  PROP_PRINCIPAL_POINT_Y,
  PROP_MAX_RESIDUAL,
  PROP_REACQUIRE,
  PROP_LINEAR_MIN_CUTOFF,
  PROP_LINEAR_BETA,
  PROP_ANGULAR_MIN_CUTOFF,
  PROP_ANGULAR_BETA,
  PROP_VELOCITY_WINDOW,
  PROP_VELOCITY_LAG,
  PROP_ANCHOR_PERIOD,
};

// The properties, with their defaults: the estimator's and the velocity's
// from src/pose; the camera overrides (0 or negative: the model file's, else
// the defaults of pose/camera.h) are the element's own.
struct PositPoseSettings {
  pose::PoseEstimatorOptions estimator;
  // Angular mode, the fit (window, lag) and the 1€ stage (off by default).
  pose::PoseVelocityOptions velocity;
  double focal_length_px = 0.0;
  double principal_point_x_px = -1.0, principal_point_y_px = -1.0;
  bool reacquire = true;
  // Re-anchoring on the seed frame (src/pose/README.md, "Anchoring"): each
  // fed point every this many frames (0: off).
  int anchor_period_frames = pose::ReacquireOptions().anchor_period_frames;
};

struct PositPoseState {
  pose::ModelFile model;
  bool model_loaded = false;
  std::unique_ptr<pose::PoseEstimator> estimator;  // made at caps, with the camera
  pose::PoseVelocityEstimator velocity;
  std::unique_ptr<pose::TrackReacquirer> reacquirer;  // made at start, one row per model point
  GstVideoInfo info;  // the caps, to find the luma plane for re-acquisition
  bool info_ok = false;
  cv::Mat kept_luma;                  // luma of formats without a luma plane, reused
  std::vector<int> track_of_row;      // index in the tracks meta, or -1
  std::vector<GstHapticTrack> grown;  // the meta's tracks and re-acquired rows it lacks
  // Δt from this element's own clock on the buffers' stamps, not from the
  // tracks meta's dt. Both are the same policy (featuretrack runs a
  // FrameClock on the same buffers and caps, and its dt is this clock's),
  // but the velocity of eq. (32)/(34) differences poses that may be frames
  // apart (frames without a pose in between), which needs a time line, not
  // one frame's Δt: from the meta it would have to be summed here, a second
  // policy again, and lost with a meta that a transform in between dropped.
  haptic::FrameClock clock;
  // Warned once per episode: posted when the condition begins, re-armed when
  // a frame comes without it (files_differ: until the next start).
  std::vector<pose::SeededPoint> seeded;  // first-frame points, for check_model_points
  GstHapticWarnOnce no_tracks, too_few, degenerate, behind_camera, solver_failed, fallback,
      unknown_ids, no_time, files_differ, no_luma;
};

struct _GstPositPose {
  GstBaseTransform parent;
  /* properties, under the object lock */
  gchar *model_file;
  PositPoseSettings settings;
  PositPoseState *state; /* streaming thread */
};

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));

G_DEFINE_TYPE(GstPositPose, gst_posit_pose, GST_TYPE_BASE_TRANSFORM)
GST_ELEMENT_REGISTER_DEFINE(positpose, "posit-pose", GST_RANK_NONE, GST_TYPE_POSIT_POSE)

static GType gst_posit_pose_method_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_POSIT_POSE_METHOD_POSIT,
       "POSIT, DeMenthon & Davis 1995, the thesis's method (needs 3D spread; coplanar points "
       "fall back to IPPE)",
       "posit"},
      {GST_POSIT_POSE_METHOD_EPNP,
       "EPnP (cv::solvePnP): least accurate under noise; planar models use IPPE", "epnp"},
      {GST_POSIT_POSE_METHOD_SQPNP,
       "SQPnP (cv::solvePnP): globally optimal; planar models use IPPE", "sqpnp"},
      {GST_POSIT_POSE_METHOD_ITERATIVE,
       "Levenberg-Marquardt on the reprojection error (cv::solvePnP), from the last pose",
       "iterative"},
      {GST_POSIT_POSE_METHOD_IPPE,
       "IPPE (cv::solvePnP), for planar models; other models fall back to SQPnP", "ippe"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstPositPoseMethod", values));
  return id;
}

static GType gst_posit_pose_angular_velocity_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_POSIT_POSE_ANGULAR_RELATIVE,
       "From the relative rotation log(R(t+dt) R(t)^T)/dt: exact, no singularities", "relative"},
      {GST_POSIT_POSE_ANGULAR_EULER,
       "Differences of the Euler angles, thesis eq. (34)/(35), unwrapped (singular at "
       "theta_y = +-90 deg)",
       "euler"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstPositPoseAngularVelocity", values));
  return id;
}

static GstPositPoseMethod from_pose_method(pose::PoseMethod m) {
  switch (m) {
    case pose::PoseMethod::Epnp:
      return GST_POSIT_POSE_METHOD_EPNP;
    case pose::PoseMethod::Sqpnp:
      return GST_POSIT_POSE_METHOD_SQPNP;
    case pose::PoseMethod::Iterative:
      return GST_POSIT_POSE_METHOD_ITERATIVE;
    case pose::PoseMethod::Ippe:
      return GST_POSIT_POSE_METHOD_IPPE;
    case pose::PoseMethod::Posit:
      break;
  }
  return GST_POSIT_POSE_METHOD_POSIT;
}

static pose::PoseMethod to_pose_method(GstPositPoseMethod m) {
  switch (m) {
    case GST_POSIT_POSE_METHOD_EPNP:
      return pose::PoseMethod::Epnp;
    case GST_POSIT_POSE_METHOD_SQPNP:
      return pose::PoseMethod::Sqpnp;
    case GST_POSIT_POSE_METHOD_ITERATIVE:
      return pose::PoseMethod::Iterative;
    case GST_POSIT_POSE_METHOD_IPPE:
      return pose::PoseMethod::Ippe;
    case GST_POSIT_POSE_METHOD_POSIT:
      break;
  }
  return pose::PoseMethod::Posit;
}

static void reset_state(GstPositPose *self, const char *why) {
  GST_DEBUG_OBJECT(self, "pose and velocity start anew: %s", why);
  PositPoseState *st = self->state;
  if (st->estimator) st->estimator->reset();
  if (st->reacquirer) st->reacquirer->reset();
  st->velocity.reset();
  st->clock.reset();
}

static void gst_posit_pose_set_property(GObject *object, guint prop_id, const GValue *value,
                                        GParamSpec *pspec) {
  GstPositPose *self = GST_POSIT_POSE(object);
  GST_OBJECT_LOCK(self);
  PositPoseSettings &s = self->settings;
  switch (prop_id) {
    case PROP_MODEL_FILE:
      g_free(self->model_file);
      self->model_file = g_value_dup_string(value);
      break;
    case PROP_METHOD:
      s.estimator.method = to_pose_method(static_cast<GstPositPoseMethod>(g_value_get_enum(value)));
      break;
    case PROP_REFINE:
      s.estimator.refine = g_value_get_boolean(value);
      break;
    case PROP_ANGULAR_VELOCITY:
      s.velocity.angular = g_value_get_enum(value) == GST_POSIT_POSE_ANGULAR_EULER
                               ? pose::AngularVelocityMode::EulerDifference
                               : pose::AngularVelocityMode::RelativeRotation;
      break;
    case PROP_FOCAL_LENGTH:
      s.focal_length_px = g_value_get_double(value);
      break;
    case PROP_PRINCIPAL_POINT_X:
      s.principal_point_x_px = g_value_get_double(value);
      break;
    case PROP_PRINCIPAL_POINT_Y:
      s.principal_point_y_px = g_value_get_double(value);
      break;
    case PROP_MAX_RESIDUAL:
      s.estimator.max_residual_px = g_value_get_double(value);
      break;
    case PROP_REACQUIRE:
      s.reacquire = g_value_get_boolean(value);
      break;
    case PROP_LINEAR_MIN_CUTOFF:
      s.velocity.linear_filter.min_cutoff_hz = g_value_get_double(value);
      break;
    case PROP_LINEAR_BETA:
      s.velocity.linear_filter.beta = g_value_get_double(value);
      break;
    case PROP_ANGULAR_MIN_CUTOFF:
      s.velocity.angular_filter.min_cutoff_hz = g_value_get_double(value);
      break;
    case PROP_ANGULAR_BETA:
      s.velocity.angular_filter.beta = g_value_get_double(value);
      break;
    case PROP_VELOCITY_WINDOW:
      s.velocity.window_frames = g_value_get_int(value);
      break;
    case PROP_VELOCITY_LAG:
      s.velocity.lag_frames = g_value_get_double(value);
      break;
    case PROP_ANCHOR_PERIOD:
      s.anchor_period_frames = g_value_get_int(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_posit_pose_get_property(GObject *object, guint prop_id, GValue *value,
                                        GParamSpec *pspec) {
  GstPositPose *self = GST_POSIT_POSE(object);
  GST_OBJECT_LOCK(self);
  const PositPoseSettings &s = self->settings;
  switch (prop_id) {
    case PROP_MODEL_FILE:
      g_value_set_string(value, self->model_file);
      break;
    case PROP_METHOD:
      g_value_set_enum(value, from_pose_method(s.estimator.method));
      break;
    case PROP_REFINE:
      g_value_set_boolean(value, s.estimator.refine);
      break;
    case PROP_ANGULAR_VELOCITY:
      g_value_set_enum(value, s.velocity.angular == pose::AngularVelocityMode::EulerDifference
                                  ? GST_POSIT_POSE_ANGULAR_EULER
                                  : GST_POSIT_POSE_ANGULAR_RELATIVE);
      break;
    case PROP_FOCAL_LENGTH:
      g_value_set_double(value, s.focal_length_px);
      break;
    case PROP_PRINCIPAL_POINT_X:
      g_value_set_double(value, s.principal_point_x_px);
      break;
    case PROP_PRINCIPAL_POINT_Y:
      g_value_set_double(value, s.principal_point_y_px);
      break;
    case PROP_MAX_RESIDUAL:
      g_value_set_double(value, s.estimator.max_residual_px);
      break;
    case PROP_REACQUIRE:
      g_value_set_boolean(value, s.reacquire);
      break;
    case PROP_LINEAR_MIN_CUTOFF:
      g_value_set_double(value, s.velocity.linear_filter.min_cutoff_hz);
      break;
    case PROP_LINEAR_BETA:
      g_value_set_double(value, s.velocity.linear_filter.beta);
      break;
    case PROP_ANGULAR_MIN_CUTOFF:
      g_value_set_double(value, s.velocity.angular_filter.min_cutoff_hz);
      break;
    case PROP_ANGULAR_BETA:
      g_value_set_double(value, s.velocity.angular_filter.beta);
      break;
    case PROP_VELOCITY_WINDOW:
      g_value_set_int(value, s.velocity.window_frames);
      break;
    case PROP_VELOCITY_LAG:
      g_value_set_double(value, s.velocity.lag_frames);
      break;
    case PROP_ANCHOR_PERIOD:
      g_value_set_int(value, s.anchor_period_frames);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

/* One frame's pose conditions, warned once per episode; what did not happen
 * this frame is re-armed. Not posted while the model files are known to
 * differ: that warning says why instead. */
static void warn_about_pose(GstPositPose *self, const pose::PoseEstimate &e, guint n_tracks) {
  PositPoseState *st = self->state;
  const bool quiet = st->files_differ.said();
  GstHapticWarnOnce *now = nullptr;
  switch (e.status) {
    case pose::PoseStatus::Ok:
    case pose::PoseStatus::Jumped:  // one frame without a pose, by design: no warning
      break;
    case pose::PoseStatus::TooFewPoints:
      now = &st->too_few;
      if (!quiet)
        GST_HAPTIC_WARN_ONCE(st->too_few, self, STREAM, FAILED,
                             ("Fewer than 4 model points are tracked: no pose until more come "
                              "back."),
                             ("%d usable of %u tracks", e.n_points, n_tracks));
      break;
    case pose::PoseStatus::Coincident:
    case pose::PoseStatus::Collinear:
      now = &st->degenerate;
      if (!quiet)
        GST_HAPTIC_WARN_ONCE(st->degenerate, self, STREAM, FAILED,
                             ("The tracked model points lie on one line: the rotation about it "
                              "cannot be found, so there is no pose."),
                             ("%s, %d points", pose::pose_status_name(e.status), e.n_points));
      break;
    case pose::PoseStatus::BehindCamera:
      now = &st->behind_camera;
      if (!quiet)
        GST_HAPTIC_WARN_ONCE(st->behind_camera, self, STREAM, FAILED,
                             ("Every pose found puts a model point behind the camera: the tracks "
                              "or the model file are wrong, so there is no pose."),
                             ("min depth %.3f m, %d points", e.min_depth_m, e.n_points));
      break;
    case pose::PoseStatus::SolverFailed:
      now = &st->solver_failed;
      if (!quiet)
        GST_HAPTIC_WARN_ONCE(st->solver_failed, self, STREAM, FAILED,
                             ("No pose could be found from the tracked points."),
                             ("method %s, %d points (%s)", pose::pose_method_name(e.method_used),
                              e.n_points, pose::point_geometry_name(e.geometry)));
      break;
  }
  const bool fallback = e.valid() && e.fallback;
  if (fallback && !quiet)
    GST_HAPTIC_WARN_ONCE(
        st->fallback, self, STREAM, FAILED,
        ("The pose method chosen cannot handle these points; another one is used."),
        ("method %s, used %s: points %s, POSIT %s",
         pose::pose_method_name(st->estimator->options().method),
         pose::pose_method_name(e.method_used), pose::point_geometry_name(e.geometry),
         pose::posit_status_name(e.posit_status)));
  for (GstHapticWarnOnce *w :
       {&st->too_few, &st->degenerate, &st->behind_camera, &st->solver_failed})
    if (w != now) w->arm();
  if (!fallback) st->fallback.arm();
}

/* featuretrack seeds its model points (status NEW) at its own model file's
 * image_points, id = row. On such a frame, ids beyond this element's rows
 * or positions more than 1 px from its image_points mean that the two
 * elements read different files (or featuretrack none): said once, naming
 * what differs. */
static void check_model_points(GstPositPose *self, const GstHapticTracksMeta *tracks) {
  PositPoseState *st = self->state;
  if (st->files_differ.said()) return;
  st->seeded.clear();  // capacity kept: no allocation once grown
  for (guint i = 0; i < tracks->n_tracks; ++i) {
    const GstHapticTrack &t = tracks->tracks[i];
    if (t.status == GST_HAPTIC_TRACK_NEW) st->seeded.push_back({t.id, cv::Point2d(t.x, t.y)});
  }
  if (st->seeded.empty()) return;
  const pose::SeedComparison c = pose::compare_seeded_points(st->model, st->seeded);
  if (!c.differ()) return;
  GST_OBJECT_LOCK(self);
  const std::string path = self->model_file ? self->model_file : "";
  GST_OBJECT_UNLOCK(self);
  const auto rows = static_cast<guint>(st->model.image_points_px.size());
  if (c.beyond_rows > 0) {
    GST_HAPTIC_WARN_ONCE(
        st->files_differ, self, STREAM, FAILED,
        ("featuretrack and posit-pose do not read the same model file: featuretrack starts "
         "%d points, ids up to %u, but posit-pose's %s has %u rows. Give both the same "
         "model-file.",
         c.seeded, c.max_id, path.c_str(), rows),
        ("%d new tracks beyond the model's rows, %d more than 1 px from its image_points",
         c.beyond_rows, c.moved));
  } else {
    const pose::SeededPoint &w = st->seeded[c.worst];
    const cv::Point2d &f = st->model.image_points_px[w.id];
    GST_HAPTIC_WARN_ONCE(
        st->files_differ, self, STREAM, FAILED,
        ("featuretrack and posit-pose do not read the same model file: featuretrack starts "
         "point %u at (%.1f, %.1f) px, posit-pose's %s has it at (%.1f, %.1f) px (%d of %d "
         "points more than 1 px apart). Give both the same model-file.",
         w.id, w.position_px.x, w.position_px.y, path.c_str(), f.x, f.y, c.moved, c.seeded),
        ("largest difference %.1f px", c.worst_px));
  }
}

/* What feeds the pose: each model row's upstream track, unless the outlier
 * gate has marked it lost, or its re-acquired position (TrackReacquirer). */
static guint add_points(PositPoseState *st, const GstHapticTracksMeta *tracks) {
  pose::PoseEstimator &est = *st->estimator;
  pose::TrackReacquirer &rq = *st->reacquirer;
  std::fill(st->track_of_row.begin(), st->track_of_row.end(), -1);
  guint unknown_ids = 0;
  for (guint i = 0; i < tracks->n_tracks; ++i) {
    const GstHapticTrack &t = tracks->tracks[i];
    if (t.status != GST_HAPTIC_TRACK_TRACKED && t.status != GST_HAPTIC_TRACK_NEW) continue;
    if (t.id >= est.model_size()) {
      ++unknown_ids;
      continue;
    }
    if (st->track_of_row[t.id] < 0) st->track_of_row[t.id] = static_cast<int>(i);
  }
  est.begin_frame();
  for (size_t row = 0; row < rq.rows(); ++row) {
    const int ti = st->track_of_row[row];
    const cv::Point2d up =
        ti >= 0 ? cv::Point2d(tracks->tracks[ti].x, tracks->tracks[ti].y) : cv::Point2d(0, 0);
    cv::Point2d p;
    if (rq.position(static_cast<int>(row), ti >= 0, up, &p))
      est.add_point(static_cast<int>(row), p);
  }
  return unknown_ids;
}

/* One model row into a track of the meta, the one place that does: a lost
 * row LOST; a re-acquired row at its own position (TRACKED); an upstream row
 * moved by the anchoring's correction (the position that fed the pose). */
static void write_row(const pose::TrackReacquirer &rq, size_t row, GstHapticTrack *t) {
  const int r = static_cast<int>(row);
  switch (rq.state(r)) {
    case pose::RowState::Lost:
      t->status = GST_HAPTIC_TRACK_LOST;
      break;
    case pose::RowState::Own: {
      const cv::Point2d &p = rq.own_position_px(r);
      const cv::Point2d &q = rq.previous_own_position_px(r);
      t->x = static_cast<gfloat>(p.x), t->y = static_cast<gfloat>(p.y);
      t->prev_x = static_cast<gfloat>(q.x), t->prev_y = static_cast<gfloat>(q.y);
      t->status = GST_HAPTIC_TRACK_TRACKED;
      break;
    }
    case pose::RowState::Upstream: {
      const cv::Point2d &o = rq.offset_px(r);
      t->x += static_cast<gfloat>(o.x), t->y += static_cast<gfloat>(o.y);
      t->prev_x += static_cast<gfloat>(o.x), t->prev_y += static_cast<gfloat>(o.y);
      break;
    }
  }
}

/* The gate's verdicts into the tracks meta (write_row), with the re-acquired
 * rows featuretrack no longer lists appended. */
static void update_tracks(GstPositPose *self, GstBuffer *buf, GstHapticTracksMeta *tracks) {
  PositPoseState *st = self->state;
  const pose::TrackReacquirer &rq = *st->reacquirer;
  guint missing = 0;
  for (size_t row = 0; row < rq.rows(); ++row) {
    const int ti = st->track_of_row[row];
    if (ti >= 0)
      write_row(rq, row, &tracks->tracks[ti]);
    else if (rq.state(static_cast<int>(row)) == pose::RowState::Own)
      ++missing;
  }
  if (missing == 0) return;
  // Rare (featuretrack dropped a track this element re-acquired): a meta
  // with room for them replaces the old one.
  st->grown.assign(tracks->tracks, tracks->tracks + tracks->n_tracks);
  for (size_t row = 0; row < rq.rows(); ++row) {
    if (st->track_of_row[row] >= 0 || rq.state(static_cast<int>(row)) != pose::RowState::Own)
      continue;
    GstHapticTrack t{};
    t.id = static_cast<guint32>(row);
    write_row(rq, row, &t);
    st->grown.push_back(t);
  }
  const GstHapticRect roi = tracks->roi;
  const GstClockTime dt = tracks->dt;
  gst_buffer_remove_meta(buf, reinterpret_cast<GstMeta *>(tracks));
  GstHapticTracksMeta *m =
      gst_buffer_add_haptic_tracks_meta(buf, static_cast<guint>(st->grown.size()));
  m->roi = roi;
  m->dt = dt;
  std::copy(st->grown.begin(), st->grown.end(), m->tracks);
  GST_LOG_OBJECT(self, "%u re-acquired rows added to the tracks meta", missing);
}

static GstFlowReturn gst_posit_pose_transform_ip(GstBaseTransform *trans, GstBuffer *buf) {
  GstPositPose *self = GST_POSIT_POSE(trans);
  PositPoseState *st = self->state;
  GST_OBJECT_LOCK(self);
  const PositPoseSettings settings = self->settings;
  GST_OBJECT_UNLOCK(self);

  if (!st->estimator) {  // no caps yet: cannot happen after negotiation
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("posit-pose received video before its caps."),
                      (nullptr));
    return GST_FLOW_NOT_NEGOTIATED;
  }
  // Δt of eq. (32)/(34), by the chain's policy (frame_clock.h); every buffer
  // ticks, with tracks or without, as in featuretrack.
  const bool first = !st->clock.has_previous();
  const haptic::FrameInterval dt = st->clock.tick(
      GST_BUFFER_PTS_IS_VALID(buf) ? static_cast<int64_t>(GST_BUFFER_PTS(buf)) : haptic::kNoTimeNs,
      GST_BUFFER_DURATION_IS_VALID(buf) ? static_cast<int64_t>(GST_BUFFER_DURATION(buf))
                                        : haptic::kNoTimeNs);
  if (st->clock.source_changed())
    GST_DEBUG_OBJECT(self, "Δt now from the %s", haptic::interval_source_name(dt.source));
  const bool time_ok = first || dt.source != haptic::IntervalSource::None;

  GstHapticTracksMeta *tracks = gst_buffer_get_haptic_tracks_meta(buf);
  if (!tracks) {
    GST_HAPTIC_WARN_ONCE(st->no_tracks, self, STREAM, FAILED,
                         ("No feature tracks on the video: put featuretrack model-file=... "
                          "before posit-pose."),
                         ("buffer without GstHapticTracksMeta"));
    return GST_FLOW_OK;
  }
  st->no_tracks.arm();
  check_model_points(self, tracks);

  pose::PoseEstimator &est = *st->estimator;
  est.set_options(settings.estimator);
  st->velocity.set_options(settings.velocity);
  // The frame's luma, read only, for following re-acquired points.
  GstVideoFrame frame;
  const bool mapped = settings.reacquire && st->info_ok &&
                      gst_video_frame_map(&frame, &st->info, buf, GST_MAP_READ);
  const cv::Mat luma = mapped ? gst_haptic_frame_luma(&frame, st->kept_luma) : cv::Mat();
  if (settings.reacquire && luma.empty())
    GST_HAPTIC_WARN_ONCE(
        st->no_luma, self, STREAM, FORMAT,
        ("posit-pose cannot read this video's luma, so tracks it rejects are "
         "not re-acquired: give it GRAY8, planar YUV or RGB."),
        ("caps %s", st->info_ok ? gst_video_format_to_string(GST_VIDEO_INFO_FORMAT(&st->info))
                                : "not raw video"));
  pose::ReacquireOptions reacquire_options = st->reacquirer->options();
  reacquire_options.anchor_period_frames = settings.anchor_period_frames;
  st->reacquirer->set_options(reacquire_options);
  st->reacquirer->begin_frame(luma);
  const guint unknown_ids = add_points(st, tracks);
  if (unknown_ids == 0)
    st->unknown_ids.arm();
  else if (!st->files_differ.said())
    GST_HAPTIC_WARN_ONCE(
        st->unknown_ids, self, STREAM, FAILED,
        ("Some tracks are not model points: run featuretrack with the same "
         "model-file as posit-pose."),
        ("%u track ids ≥ %u model points", unknown_ids, static_cast<guint>(est.model_size())));

  const pose::PoseEstimate &e = est.estimate();
  st->reacquirer->end_frame(est);  // copies the luma it keeps
  if (mapped) gst_video_frame_unmap(&frame);
  const guint n_tracks = tracks->n_tracks;
  const GstHapticRect roi = tracks->roi;
  update_tracks(self, buf, tracks);  // may replace the meta
  tracks = nullptr;
  warn_about_pose(self, e, n_tracks);

  pose::PoseVelocity velocity;  // invalid unless measured below
  if (e.valid()) {
    if (time_ok) {
      velocity = st->velocity.update(e.rotation, e.translation_m, st->clock.elapsed_ns());
      st->no_time.arm();
    } else {
      GST_HAPTIC_WARN_ONCE(st->no_time, self, STREAM, FAILED,
                           ("The video has no time stamps: no velocity can be measured."),
                           ("no PTS, no buffer duration and no frame rate in the caps"));
    }
  }

  GstHapticPoseMeta *pm = gst_buffer_add_haptic_pose_meta(buf);
  for (int i = 0; i < 9; ++i) pm->rotation[i] = e.rotation.val[i];      // row-major, eq. (14)
  for (int i = 0; i < 3; ++i) pm->translation[i] = e.translation_m[i];  // eq. (15)
  const cv::Vec3d euler =
      e.valid() ? pose::euler_from_rotation(e.rotation).theta_rad : cv::Vec3d(0, 0, 0);
  for (int i = 0; i < 3; ++i) pm->euler[i] = euler[i];  // eq. (25), (28), (31)
  pm->n_points = static_cast<guint>(e.n_points);
  pm->reprojection_error_px = e.reprojection_error_px;
  pm->valid = e.valid();

  GstHapticMotionMeta *mm = gst_buffer_add_haptic_motion_meta(buf);
  for (int i = 0; i < 3; ++i) {
    mm->linear[i] = velocity.linear_m_s[i];      // eq. (32)
    mm->angular[i] = velocity.angular_rad_s[i];  // log map, or eq. (34)
  }
  mm->valid =
      velocity.valid() ? (GST_HAPTIC_DOF_LINEAR | GST_HAPTIC_DOF_ANGULAR) : GST_HAPTIC_DOF_NONE;
  mm->units = GST_HAPTIC_UNITS_METRES;
  mm->n_samples = static_cast<guint>(e.n_points);
  mm->roi = roi;
  mm->dt = velocity.valid() ? static_cast<GstClockTime>(velocity.dt_ns) : GST_CLOCK_TIME_NONE;
  // The share of the offered points the outlier gate kept: a pose from a
  // third of its points is felt a third as strongly (gaincontrol).
  mm->confidence = e.valid() ? e.inlier_ratio() : 0.0;

  GST_LOG_OBJECT(self,
                 "pose %s (%s, %d points, %.2f px): T = (%.4f, %.4f, %.4f) m, θ = (%.2f, %.2f, "
                 "%.2f)°; V = (%.4f, %.4f, %.4f) m/s, ω = (%.3f, %.3f, %.3f) rad/s (%s)",
                 pose::pose_status_name(e.status), pose::pose_method_name(e.method_used),
                 e.n_points, e.reprojection_error_px, e.translation_m[0], e.translation_m[1],
                 e.translation_m[2], euler[0] * 57.29578, euler[1] * 57.29578, euler[2] * 57.29578,
                 velocity.linear_m_s[0], velocity.linear_m_s[1], velocity.linear_m_s[2],
                 velocity.angular_rad_s[0], velocity.angular_rad_s[1], velocity.angular_rad_s[2],
                 pose::velocity_status_name(velocity.status));
  return GST_FLOW_OK;
}

static gboolean gst_posit_pose_set_caps(GstBaseTransform *trans, GstCaps *incaps, GstCaps *) {
  GstPositPose *self = GST_POSIT_POSE(trans);
  PositPoseState *st = self->state;
  const GstStructure *s = gst_caps_get_structure(incaps, 0);
  gint w = 0, h = 0;
  if (!gst_structure_get_int(s, "width", &w) || !gst_structure_get_int(s, "height", &h) || w <= 0 ||
      h <= 0) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("posit-pose needs video caps with a size."),
                      ("caps %" GST_PTR_FORMAT, incaps));
    return FALSE;
  }
  if (!st->model_loaded) return FALSE;  // start() failed and said why

  GST_OBJECT_LOCK(self);
  const double focal_px = self->settings.focal_length_px;
  const double cx_px = self->settings.principal_point_x_px;
  const double cy_px = self->settings.principal_point_y_px;
  GST_OBJECT_UNLOCK(self);
  st->info_ok = gst_video_info_from_caps(&st->info, incaps);
  pose::CameraIntrinsics camera = pose::intrinsics_for_stream(st->model, cv::Size(w, h));
  if (focal_px > 0.0) camera.fx_px = camera.fy_px = focal_px;
  if (cx_px >= 0.0) camera.principal_point_px.x = cx_px;
  if (cy_px >= 0.0) camera.principal_point_px.y = cy_px;
  GST_INFO_OBJECT(self, "camera for %dx%d: f = (%.2f, %.2f) px, c = (%.2f, %.2f) px%s", w, h,
                  camera.fx_px, camera.fy_px, camera.principal_point_px.x,
                  camera.principal_point_px.y,
                  st->model.focal_length_px || focal_px > 0.0 ? "" : " (default focal length)");

  const pose::PoseEstimatorOptions options =
      st->estimator ? st->estimator->options() : pose::PoseEstimatorOptions();
  st->estimator = std::make_unique<pose::PoseEstimator>(st->model.model_points_m, camera, options);
  gint fps_n = 0, fps_d = 1;
  st->clock.set_frame_period(
      gst_structure_get_fraction(s, "framerate", &fps_n, &fps_d) && fps_n > 0 && fps_d > 0
          ? static_cast<int64_t>(gst_util_uint64_scale_int(GST_SECOND, fps_d, fps_n))
          : haptic::kNoTimeNs);
  reset_state(self, "caps");
  return TRUE;
}

static gboolean gst_posit_pose_sink_event(GstBaseTransform *trans, GstEvent *event) {
  GstPositPose *self = GST_POSIT_POSE(trans);
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_FLUSH_STOP:
      reset_state(self, "flush");
      break;
    case GST_EVENT_SEGMENT:
      reset_state(self, "new segment");
      break;
    default:
      break;
  }
  return GST_BASE_TRANSFORM_CLASS(gst_posit_pose_parent_class)->sink_event(trans, event);
}

// Reads the model file; a missing or malformed one stops the pipeline here,
// with a message naming the field, not later.
static gboolean gst_posit_pose_start(GstBaseTransform *trans) {
  GstPositPose *self = GST_POSIT_POSE(trans);
  PositPoseState *st = self->state;
  GST_OBJECT_LOCK(self);
  const std::string path = self->model_file ? self->model_file : "";
  GST_OBJECT_UNLOCK(self);

  st->model_loaded = false;
  st->estimator.reset();
  for (GstHapticWarnOnce *w :
       {&st->no_tracks, &st->too_few, &st->degenerate, &st->behind_camera, &st->solver_failed,
        &st->fallback, &st->unknown_ids, &st->no_time, &st->files_differ, &st->no_luma})
    w->arm();
  reset_state(self, "start");
  if (path.empty()) {
    GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND,
                      ("posit-pose needs a model file: set model-file (hapticgen --model writes "
                       "one)."),
                      ("model-file not set"));
    return FALSE;
  }
  if (!g_file_test(path.c_str(), G_FILE_TEST_IS_REGULAR)) {
    GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("Model file \"%s\" not found.", path.c_str()),
                      ("model-file=%s", path.c_str()));
    return FALSE;
  }
  std::string error;
  if (!pose::read_model_file(path, &st->model, &error)) {
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("Bad model file: %s", error.c_str()),
                      ("model-file=%s", path.c_str()));
    return FALSE;
  }
  const pose::PointGeometry g = pose::classify_point_geometry(st->model.model_points_m);
  GST_INFO_OBJECT(self, "model %s: %u points, %s", path.c_str(),
                  static_cast<guint>(st->model.model_points_m.size()),
                  pose::point_geometry_name(g));
  st->reacquirer = std::make_unique<pose::TrackReacquirer>(st->model.model_points_m.size());
  st->reacquirer->enable_anchoring(st->model.model_points_m);
  st->track_of_row.assign(st->model.model_points_m.size(), -1);
  st->model_loaded = true;
  return TRUE;
}

static gboolean gst_posit_pose_stop(GstBaseTransform *trans) {
  GstPositPose *self = GST_POSIT_POSE(trans);
  self->state->estimator.reset();
  self->state->model_loaded = false;
  return TRUE;
}

static void gst_posit_pose_finalize(GObject *object) {
  GstPositPose *self = GST_POSIT_POSE(object);
  delete self->state;
  self->state = nullptr;
  self->settings.~PositPoseSettings();
  g_free(self->model_file);
  self->model_file = nullptr;
  G_OBJECT_CLASS(gst_posit_pose_parent_class)->finalize(object);
}

static void gst_posit_pose_class_init(GstPositPoseClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS(klass);

  gobject_class->set_property = gst_posit_pose_set_property;
  gobject_class->get_property = gst_posit_pose_get_property;
  gobject_class->finalize = gst_posit_pose_finalize;

  const auto playing = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                                GST_PARAM_MUTABLE_PLAYING);
  const auto ready = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_READY);
  const PositPoseSettings defaults;
  g_object_class_install_property(
      gobject_class, PROP_MODEL_FILE,
      g_param_spec_string("model-file", "Model file",
                          "OpenCV YAML/JSON file with model_points (N×3, m) and image_points "
                          "(N×2, px, first frame); optional focal_length, principal_point, "
                          "image_size. The same file as featuretrack's (required)",
                          nullptr, ready));
  g_object_class_install_property(
      gobject_class, PROP_METHOD,
      g_param_spec_enum("method", "Method", "How the pose is found from the tracked points",
                        gst_posit_pose_method_get_type(),
                        from_pose_method(defaults.estimator.method), playing));
  g_object_class_install_property(
      gobject_class, PROP_REFINE,
      g_param_spec_boolean("refine", "Refine",
                           "Polish the pose by Levenberg-Marquardt on the reprojection error "
                           "(cv::solvePnPRefineLM)",
                           defaults.estimator.refine, playing));
  g_object_class_install_property(
      gobject_class, PROP_ANGULAR_VELOCITY,
      g_param_spec_enum("angular-velocity", "Angular velocity",
                        "How the angular velocity is found from two poses",
                        gst_posit_pose_angular_velocity_get_type(),
                        defaults.velocity.angular == pose::AngularVelocityMode::EulerDifference
                            ? GST_POSIT_POSE_ANGULAR_EULER
                            : GST_POSIT_POSE_ANGULAR_RELATIVE,
                        playing));
  g_object_class_install_property(
      gobject_class, PROP_FOCAL_LENGTH,
      g_param_spec_double("focal-length", "Focal length",
                          "Camera focal length in px (fx = fy); 0: the model file's, else the "
                          "image width. Read when caps are set",
                          0.0, 1e6, defaults.focal_length_px, ready));
  g_object_class_install_property(
      gobject_class, PROP_PRINCIPAL_POINT_X,
      g_param_spec_double("principal-point-x", "Principal point x",
                          "Principal point x in px; negative: the model file's, else the image "
                          "centre (width − 1)/2. Read when caps are set",
                          -1.0, 1e6, defaults.principal_point_x_px, ready));
  g_object_class_install_property(
      gobject_class, PROP_PRINCIPAL_POINT_Y,
      g_param_spec_double("principal-point-y", "Principal point y",
                          "Principal point y in px; negative: the model file's, else the image "
                          "centre (height − 1)/2. Read when caps are set",
                          -1.0, 1e6, defaults.principal_point_y_px, ready));

  g_object_class_install_property(
      gobject_class, PROP_MAX_RESIDUAL,
      g_param_spec_double("max-residual", "Max residual",
                          "Tracks whose reprojection under the pose is further than this (px) "
                          "from where they are tracked are rejected (marked LOST in the tracks "
                          "meta) and feed no pose; 0: no gate",
                          0.0, 1e6, defaults.estimator.max_residual_px, playing));
  g_object_class_install_property(
      gobject_class, PROP_REACQUIRE,
      g_param_spec_boolean("reacquire", "Re-acquire",
                           "Look for rejected model points again where the pose puts them, "
                           "and follow them here (Lucas-Kanade) once found",
                           defaults.reacquire, playing));
  g_object_class_install_property(
      gobject_class, PROP_LINEAR_MIN_CUTOFF,
      g_param_spec_double("linear-min-cutoff", "Linear min cut-off",
                          "1€ filter on the linear velocity: cut-off at rest (Hz); lower "
                          "smooths more and lags more; 0 with linear-beta 0: no filter",
                          0.0, 1000.0, defaults.velocity.linear_filter.min_cutoff_hz, playing));
  g_object_class_install_property(
      gobject_class, PROP_LINEAR_BETA,
      g_param_spec_double("linear-beta", "Linear beta",
                          "1€ filter on the linear velocity: cut-off rise per m/s² (Hz·s²/m)", 0.0,
                          1e6, defaults.velocity.linear_filter.beta, playing));
  g_object_class_install_property(
      gobject_class, PROP_ANGULAR_MIN_CUTOFF,
      g_param_spec_double("angular-min-cutoff", "Angular min cut-off",
                          "1€ filter on the angular velocity: cut-off at rest (Hz); 0 with "
                          "angular-beta 0: no filter",
                          0.0, 1000.0, defaults.velocity.angular_filter.min_cutoff_hz, playing));
  g_object_class_install_property(
      gobject_class, PROP_ANGULAR_BETA,
      g_param_spec_double("angular-beta", "Angular beta",
                          "1€ filter on the angular velocity: cut-off rise per rad/s² "
                          "(Hz·s²/rad)",
                          0.0, 1e6, defaults.velocity.angular_filter.beta, playing));
  g_object_class_install_property(
      gobject_class, PROP_VELOCITY_WINDOW,
      g_param_spec_int("velocity-window", "Velocity window",
                       "Poses the linear and angular velocity are fitted over (a quadratic in "
                       "time, its slope read velocity-lag frames back); more: less noise; "
                       "2: the difference of the last two poses",
                       2, pose::kMaxVelocityWindow, defaults.velocity.window_frames, playing));
  g_object_class_install_property(
      gobject_class, PROP_VELOCITY_LAG,
      g_param_spec_double("velocity-lag", "Velocity lag",
                          "Where on the fit the velocity is read, in frames before the newest "
                          "pose (at most (velocity-window − 1)/2, the window's centre: a line); "
                          "more: less noise, more delay",
                          0.0, 0.5 * (pose::kMaxVelocityWindow - 1), defaults.velocity.lag_frames,
                          playing));
  g_object_class_install_property(
      gobject_class, PROP_ANCHOR_PERIOD,
      g_param_spec_int("anchor-period", "Anchor period",
                       "Every this many frames (and after a large residual) each point that "
                       "feeds the pose is matched against its appearance in the first frame "
                       "with a pose, warped by the pose, and its track corrected: tracks then "
                       "do not drift together (needs reacquire and the luma); 0: never",
                       0, 10000, defaults.anchor_period_frames, playing));

  gst_element_class_set_static_metadata(
      element_class, "POSIT pose", "Filter/Analyzer/Video",
      "6DOF pose (POSIT or PnP), linear and angular velocity of a known object from its tracked "
      "model points; attaches GstHapticPoseMeta and GstHapticMotionMeta",
      "gst-haptic developers");
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);

  trans_class->transform_ip = gst_posit_pose_transform_ip;
  trans_class->transform_ip_on_passthrough = FALSE;
  trans_class->set_caps = gst_posit_pose_set_caps;
  trans_class->sink_event = gst_posit_pose_sink_event;
  trans_class->start = gst_posit_pose_start;
  trans_class->stop = gst_posit_pose_stop;

  GST_DEBUG_CATEGORY_INIT(gst_posit_pose_debug, "posit-pose", 0, "POSIT pose");
  gst_type_mark_as_plugin_api(gst_posit_pose_method_get_type(), static_cast<GstPluginAPIFlags>(0));
  gst_type_mark_as_plugin_api(gst_posit_pose_angular_velocity_get_type(),
                              static_cast<GstPluginAPIFlags>(0));
}

static void gst_posit_pose_init(GstPositPose *self) {
  self->model_file = nullptr;
  new (&self->settings) PositPoseSettings();
  self->state = new PositPoseState();
  gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
}
