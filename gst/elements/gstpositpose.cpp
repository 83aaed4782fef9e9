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
 * - Euler angles of R = Rz·Ry·Rx, eq. (25)/(28)/(31), with atan2 (principal
 *   branch, θy in [−90°, 90°]).
 * - Linear velocity ΔT/Δt, eq. (32)/(33), m/s in the camera frame (x right,
 *   y down, z forward); angular velocity in rad/s, camera frame, by default
 *   from the relative rotation, log(R(t+Δt)·R(t)ᵀ)/Δt
 *   (angular-velocity=relative), or by the thesis's differencing of the
 *   Euler angles, eq. (34)/(35) (angular-velocity=euler, unwrapped across
 *   ±180°). Δt from the buffer time stamps (else the tracks' Δt).
 *
 * Every buffer with a #GstHapticTracksMeta gets a #GstHapticPoseMeta and a
 * #GstHapticMotionMeta (units metres, all six degrees of freedom valid when a
 * velocity could be measured, none otherwise); nothing in either is ever NaN.
 * Fewer than 4 tracked points, collinear points, a pose behind the camera or
 * a fallback are posted once as a warning when they begin, again only after
 * a good frame in between. State starts anew on flush, segment and caps.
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

#include <memory>
#include <string>

#include "pose/euler.h"
#include "pose/pose_estimator.h"
#include "pose/pose_velocity.h"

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
};

#define DEFAULT_METHOD GST_POSIT_POSE_METHOD_POSIT
#define DEFAULT_REFINE FALSE
#define DEFAULT_ANGULAR_VELOCITY GST_POSIT_POSE_ANGULAR_RELATIVE
#define DEFAULT_FOCAL_LENGTH 0.0     /* px; 0: from the model file, else the image width */
#define DEFAULT_PRINCIPAL_POINT -1.0 /* px; negative: from the model file, else the centre */

// Conditions warned about once per episode: posted when they begin, re-armed
// when a frame comes without them.
enum Condition : unsigned {
  kNoTracks = 1u << 0,
  kTooFew = 1u << 1,
  kDegenerate = 1u << 2,  // coincident or collinear
  kBehindCamera = 1u << 3,
  kSolverFailed = 1u << 4,
  kFallback = 1u << 5,
  kUnknownIds = 1u << 6,
  kNoTime = 1u << 7,
};

struct PositPoseState {
  pose::ModelFile model;
  bool model_loaded = false;
  std::unique_ptr<pose::PoseEstimator> estimator;  // made at caps, with the camera
  pose::PoseVelocityEstimator velocity;
  // Time of this buffer (ns): its PTS, or without one the previous time plus
  // the tracks' Δt.
  bool have_time = false;
  int64_t time_ns = 0;
  unsigned warned = 0;
};

struct _GstPositPose {
  GstBaseTransform parent;
  /* properties, under the object lock */
  gchar *model_file;
  GstPositPoseMethod method;
  gboolean refine;
  GstPositPoseAngularVelocity angular_velocity;
  gdouble focal_length;
  gdouble principal_point_x, principal_point_y;
  PositPoseState *state;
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
  st->velocity.reset();
  st->have_time = false;
  st->time_ns = 0;
}

static void gst_posit_pose_set_property(GObject *object, guint prop_id, const GValue *value,
                                        GParamSpec *pspec) {
  GstPositPose *self = GST_POSIT_POSE(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_MODEL_FILE:
      g_free(self->model_file);
      self->model_file = g_value_dup_string(value);
      break;
    case PROP_METHOD:
      self->method = static_cast<GstPositPoseMethod>(g_value_get_enum(value));
      break;
    case PROP_REFINE:
      self->refine = g_value_get_boolean(value);
      break;
    case PROP_ANGULAR_VELOCITY:
      self->angular_velocity = static_cast<GstPositPoseAngularVelocity>(g_value_get_enum(value));
      break;
    case PROP_FOCAL_LENGTH:
      self->focal_length = g_value_get_double(value);
      break;
    case PROP_PRINCIPAL_POINT_X:
      self->principal_point_x = g_value_get_double(value);
      break;
    case PROP_PRINCIPAL_POINT_Y:
      self->principal_point_y = g_value_get_double(value);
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
  switch (prop_id) {
    case PROP_MODEL_FILE:
      g_value_set_string(value, self->model_file);
      break;
    case PROP_METHOD:
      g_value_set_enum(value, self->method);
      break;
    case PROP_REFINE:
      g_value_set_boolean(value, self->refine);
      break;
    case PROP_ANGULAR_VELOCITY:
      g_value_set_enum(value, self->angular_velocity);
      break;
    case PROP_FOCAL_LENGTH:
      g_value_set_double(value, self->focal_length);
      break;
    case PROP_PRINCIPAL_POINT_X:
      g_value_set_double(value, self->principal_point_x);
      break;
    case PROP_PRINCIPAL_POINT_Y:
      g_value_set_double(value, self->principal_point_y);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

// Posts `condition`'s warning if it was not posted in this episode.
#define WARN_ONCE(self, st, condition, text, ...)                     \
  G_STMT_START {                                                      \
    if (!((st)->warned & (condition))) {                              \
      (st)->warned |= (condition);                                    \
      GST_ELEMENT_WARNING(self, STREAM, FAILED, text, (__VA_ARGS__)); \
    }                                                                 \
  }                                                                   \
  G_STMT_END

static void warn_about_pose(GstPositPose *self, const pose::PoseEstimate &e, guint n_tracks) {
  PositPoseState *st = self->state;
  unsigned now = 0;
  switch (e.status) {
    case pose::PoseStatus::Ok:
      break;
    case pose::PoseStatus::TooFewPoints:
      now |= kTooFew;
      WARN_ONCE(self, st, kTooFew,
                ("Fewer than 4 model points are tracked: no pose until more come back."),
                "%d usable of %u tracks", e.n_points, n_tracks);
      break;
    case pose::PoseStatus::Coincident:
    case pose::PoseStatus::Collinear:
      now |= kDegenerate;
      WARN_ONCE(self, st, kDegenerate,
                ("The tracked model points lie on one line: the rotation about it cannot be "
                 "found, so there is no pose."),
                "%s, %d points", pose::pose_status_name(e.status), e.n_points);
      break;
    case pose::PoseStatus::BehindCamera:
      now |= kBehindCamera;
      WARN_ONCE(self, st, kBehindCamera,
                ("Every pose found puts a model point behind the camera: the tracks or the "
                 "model file are wrong, so there is no pose."),
                "min depth %.3f m, %d points", e.min_depth_m, e.n_points);
      break;
    case pose::PoseStatus::SolverFailed:
      now |= kSolverFailed;
      WARN_ONCE(self, st, kSolverFailed, ("No pose could be found from the tracked points."),
                "method %s, %d points (%s)", pose::pose_method_name(e.method_used), e.n_points,
                pose::point_geometry_name(e.geometry));
      break;
  }
  if (e.valid() && e.fallback) {
    now |= kFallback;
    const char *requested = pose::pose_method_name(st->estimator->options().method);
    WARN_ONCE(self, st, kFallback,
              ("The pose method chosen cannot handle these points; another one is used."),
              "method %s, used %s: points %s, POSIT %s", requested,
              pose::pose_method_name(e.method_used), pose::point_geometry_name(e.geometry),
              pose::posit_status_name(e.posit_status));
  }
  // Re-arm what did not happen this frame.
  st->warned &= ~((kTooFew | kDegenerate | kBehindCamera | kSolverFailed | kFallback) & ~now);
}

static GstFlowReturn gst_posit_pose_transform_ip(GstBaseTransform *trans, GstBuffer *buf) {
  GstPositPose *self = GST_POSIT_POSE(trans);
  PositPoseState *st = self->state;
  GST_OBJECT_LOCK(self);
  pose::PoseEstimatorOptions options;
  options.method = to_pose_method(self->method);
  options.refine = self->refine;
  pose::PoseVelocityOptions velocity_options = st->velocity.options();
  velocity_options.angular = self->angular_velocity == GST_POSIT_POSE_ANGULAR_EULER
                                 ? pose::AngularVelocityMode::EulerDifference
                                 : pose::AngularVelocityMode::RelativeRotation;
  GST_OBJECT_UNLOCK(self);

  if (!st->estimator) {  // no caps yet: cannot happen after negotiation
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("posit-pose received video before its caps."),
                      (nullptr));
    return GST_FLOW_NOT_NEGOTIATED;
  }
  const GstHapticTracksMeta *tracks = gst_buffer_get_haptic_tracks_meta(buf);
  if (!tracks) {
    WARN_ONCE(self, st, kNoTracks,
              ("No feature tracks on the video: put featuretrack model-file=... before "
               "posit-pose."),
              "buffer without GstHapticTracksMeta");
    return GST_FLOW_OK;
  }
  st->warned &= ~kNoTracks;

  // Time of this buffer, for Δt of eq. (32)/(34).
  bool time_ok = false;
  if (GST_BUFFER_PTS_IS_VALID(buf)) {
    st->time_ns = static_cast<int64_t>(GST_BUFFER_PTS(buf));
    time_ok = true;
  } else if (st->have_time && GST_CLOCK_TIME_IS_VALID(tracks->dt)) {
    st->time_ns += static_cast<int64_t>(tracks->dt);
    time_ok = true;
  } else if (!st->have_time) {
    st->time_ns = 0;  // the first buffer, without time: later ones add the tracks' Δt
    time_ok = true;
  }
  st->have_time = time_ok;

  pose::PoseEstimator &est = *st->estimator;
  est.set_options(options);
  st->velocity.set_options(velocity_options);
  est.begin_frame();
  guint unknown_ids = 0;
  for (guint i = 0; i < tracks->n_tracks; ++i) {
    const GstHapticTrack &t = tracks->tracks[i];
    if (t.status != GST_HAPTIC_TRACK_TRACKED && t.status != GST_HAPTIC_TRACK_NEW) continue;
    if (t.id >= est.model_size()) {
      ++unknown_ids;
      continue;
    }
    est.add_point(static_cast<int>(t.id), cv::Point2d(t.x, t.y));
  }
  if (unknown_ids > 0) {
    WARN_ONCE(self, st, kUnknownIds,
              ("Some tracks are not model points: run featuretrack with the same model-file "
               "as posit-pose."),
              "%u track ids ≥ %u model points", unknown_ids, static_cast<guint>(est.model_size()));
  } else {
    st->warned &= ~kUnknownIds;
  }

  const pose::PoseEstimate &e = est.estimate();
  warn_about_pose(self, e, tracks->n_tracks);

  pose::PoseVelocity velocity;  // invalid unless measured below
  if (e.valid()) {
    if (time_ok) {
      velocity = st->velocity.update(e.rotation, e.translation_m, st->time_ns);
      st->warned &= ~kNoTime;
    } else {
      WARN_ONCE(self, st, kNoTime, ("The video has no time stamps: no velocity can be measured."),
                "no PTS and no Δt in the tracks meta");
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
  mm->roi = tracks->roi;
  mm->dt = velocity.valid() ? static_cast<GstClockTime>(velocity.dt_ns) : GST_CLOCK_TIME_NONE;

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
  const double focal_px = self->focal_length;
  const double cx_px = self->principal_point_x, cy_px = self->principal_point_y;
  GST_OBJECT_UNLOCK(self);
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
  st->warned = 0;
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
                        gst_posit_pose_method_get_type(), DEFAULT_METHOD, playing));
  g_object_class_install_property(
      gobject_class, PROP_REFINE,
      g_param_spec_boolean("refine", "Refine",
                           "Polish the pose by Levenberg-Marquardt on the reprojection error "
                           "(cv::solvePnPRefineLM)",
                           DEFAULT_REFINE, playing));
  g_object_class_install_property(
      gobject_class, PROP_ANGULAR_VELOCITY,
      g_param_spec_enum("angular-velocity", "Angular velocity",
                        "How the angular velocity is found from two poses",
                        gst_posit_pose_angular_velocity_get_type(), DEFAULT_ANGULAR_VELOCITY,
                        playing));
  g_object_class_install_property(
      gobject_class, PROP_FOCAL_LENGTH,
      g_param_spec_double("focal-length", "Focal length",
                          "Camera focal length in px (fx = fy); 0: the model file's, else the "
                          "image width. Read when caps are set",
                          0.0, 1e6, DEFAULT_FOCAL_LENGTH, ready));
  g_object_class_install_property(
      gobject_class, PROP_PRINCIPAL_POINT_X,
      g_param_spec_double("principal-point-x", "Principal point x",
                          "Principal point x in px; negative: the model file's, else the image "
                          "centre (width − 1)/2. Read when caps are set",
                          -1.0, 1e6, DEFAULT_PRINCIPAL_POINT, ready));
  g_object_class_install_property(
      gobject_class, PROP_PRINCIPAL_POINT_Y,
      g_param_spec_double("principal-point-y", "Principal point y",
                          "Principal point y in px; negative: the model file's, else the image "
                          "centre (height − 1)/2. Read when caps are set",
                          -1.0, 1e6, DEFAULT_PRINCIPAL_POINT, ready));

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
  self->method = DEFAULT_METHOD;
  self->refine = DEFAULT_REFINE;
  self->angular_velocity = DEFAULT_ANGULAR_VELOCITY;
  self->focal_length = DEFAULT_FOCAL_LENGTH;
  self->principal_point_x = self->principal_point_y = DEFAULT_PRINCIPAL_POINT;
  self->state = new PositPoseState();
  gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
}
