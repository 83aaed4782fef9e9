/**
 * SECTION:element-flowvelocity
 * @title: flowvelocity
 *
 * Turns the #GstHapticTracksMeta of featuretrack into image motion: the
 * velocity of each feature, eq. (1)/(9), v_i = (p_i(t+Δt) − p_i(t)) / Δt with
 * Δt from the buffer time stamps, and the frame (2) or region (10) velocity as
 * the mean over the features that moved at least min-displacement px. The
 * result is a #GstHapticMotionMeta in px/s (image frame: x right, y down)
 * with x and y valid. estimator=robust (the default) fits a similarity model
 * (rotation, scale, translation) to the moving features by RANSAC and takes
 * the mean velocity of its inliers (features within inlier-threshold px of
 * the model), leaving out tracks that slid onto something else; it fills
 * the meta's confidence from the inliers, their count against
 * confident-inliers and their spread against inlier-threshold
 * (src/motion/flow_velocity.h), which gaincontrol scales the felt force by,
 * so a handful of surviving tracks cannot drive the device hard.
 * estimator=mean is the thesis's eq. (2)/(10), estimator=median the
 * per-component median; both leave the confidence at 1. At a shot cut
 * (featuretrack's GST_HAPTIC_TRACKS_FLAG_CUT) no track crosses the cut: the
 * motion is marked valid with V = 0 and confidence 0, so nothing is felt.
 * The video is not touched, not even mapped.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball ! featuretrack \
 *     ! flowvelocity estimator=mean ! fakesink
 * ]|
 */
#include "gstflowvelocity.h"

#include <gst/haptic/hapticmeta.h>

#include <gst/haptic/hapticwarn-private.h>
#include "motion/flow_velocity.h"

GST_DEBUG_CATEGORY_STATIC(gst_flow_velocity_debug);
#define GST_CAT_DEFAULT gst_flow_velocity_debug

enum {
  PROP_0,
  PROP_MIN_DISPLACEMENT,
  PROP_ESTIMATOR,
  PROP_INLIER_THRESHOLD,
  PROP_CONFIDENT_INLIERS
};

struct FlowVelocityState {
  haptic::FlowVelocity estimator;
  std::vector<haptic::MotionSample> samples;  // kept between frames
  GstHapticWarnOnce no_tracks;
};

struct _GstFlowVelocity {
  GstBaseTransform parent;
  haptic::FlowVelocitySettings settings; /* under the object lock */
  FlowVelocityState *state;              /* streaming thread */
};

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));

G_DEFINE_TYPE(GstFlowVelocity, gst_flow_velocity, GST_TYPE_BASE_TRANSFORM)
GST_ELEMENT_REGISTER_DEFINE(flowvelocity, "flowvelocity", GST_RANK_NONE, GST_TYPE_FLOW_VELOCITY)

static GType gst_flow_velocity_estimator_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_FLOW_VELOCITY_MEAN, "Mean of the moving features, eq. (2)/(10)", "mean"},
      {GST_FLOW_VELOCITY_MEDIAN, "Per-component median of the moving features", "median"},
      {GST_FLOW_VELOCITY_ROBUST,
       "Mean of the inliers of a similarity model fitted by RANSAC, with a confidence", "robust"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstFlowVelocityEstimator", values));
  return id;
}

static GstFlowVelocityEstimator to_gst_estimator(haptic::VelocityEstimator e) {
  switch (e) {
    case haptic::VelocityEstimator::Median:
      return GST_FLOW_VELOCITY_MEDIAN;
    case haptic::VelocityEstimator::Robust:
      return GST_FLOW_VELOCITY_ROBUST;
    default:
      return GST_FLOW_VELOCITY_MEAN;
  }
}

static haptic::VelocityEstimator from_gst_estimator(gint e) {
  switch (e) {
    case GST_FLOW_VELOCITY_MEDIAN:
      return haptic::VelocityEstimator::Median;
    case GST_FLOW_VELOCITY_ROBUST:
      return haptic::VelocityEstimator::Robust;
    default:
      return haptic::VelocityEstimator::Mean;
  }
}

static void gst_flow_velocity_set_property(GObject *object, guint prop_id, const GValue *value,
                                           GParamSpec *pspec) {
  GstFlowVelocity *self = GST_FLOW_VELOCITY(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_MIN_DISPLACEMENT:
      self->settings.min_displacement_px = g_value_get_double(value);
      break;
    case PROP_ESTIMATOR:
      self->settings.estimator = from_gst_estimator(g_value_get_enum(value));
      break;
    case PROP_INLIER_THRESHOLD:
      self->settings.inlier_threshold_px = g_value_get_double(value);
      break;
    case PROP_CONFIDENT_INLIERS:
      self->settings.confident_inliers = g_value_get_int(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_flow_velocity_get_property(GObject *object, guint prop_id, GValue *value,
                                           GParamSpec *pspec) {
  GstFlowVelocity *self = GST_FLOW_VELOCITY(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_MIN_DISPLACEMENT:
      g_value_set_double(value, self->settings.min_displacement_px);
      break;
    case PROP_ESTIMATOR:
      g_value_set_enum(value, to_gst_estimator(self->settings.estimator));
      break;
    case PROP_INLIER_THRESHOLD:
      g_value_set_double(value, self->settings.inlier_threshold_px);
      break;
    case PROP_CONFIDENT_INLIERS:
      g_value_set_int(value, self->settings.confident_inliers);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static GstFlowReturn gst_flow_velocity_transform_ip(GstBaseTransform *trans, GstBuffer *buf) {
  GstFlowVelocity *self = GST_FLOW_VELOCITY(trans);
  FlowVelocityState *st = self->state;
  GST_OBJECT_LOCK(self);
  const haptic::FlowVelocitySettings settings = self->settings;
  GST_OBJECT_UNLOCK(self);

  const GstHapticTracksMeta *tracks = gst_buffer_get_haptic_tracks_meta(buf);
  if (!tracks) {
    GST_HAPTIC_WARN_ONCE(st->no_tracks, self, STREAM, FAILED,
                         ("No feature tracks on the video: put featuretrack before flowvelocity."),
                         ("buffer without GstHapticTracksMeta"));
    return GST_FLOW_OK;
  }
  st->samples.clear();
  for (guint i = 0; i < tracks->n_tracks; ++i) {
    const GstHapticTrack &t = tracks->tracks[i];
    if (t.status == GST_HAPTIC_TRACK_TRACKED)
      st->samples.push_back({cv::Point2f(t.prev_x, t.prev_y), cv::Point2f(t.x, t.y)});
  }
  const int64_t dt_ns = GST_CLOCK_TIME_IS_VALID(tracks->dt) ? static_cast<int64_t>(tracks->dt) : 0;
  const bool cut = (tracks->flags & GST_HAPTIC_TRACKS_FLAG_CUT) != 0;
  haptic::FlowVelocityResult r = st->estimator.estimate(st->samples, dt_ns, settings);
  if (cut) {
    // Nothing crosses a cut: measured, nothing to feel (hapticmeta.h).
    r.velocity_px_s = {0.0, 0.0};
    r.valid = true;
    r.confidence = 0.0;
  }

  GstHapticMotionMeta *m = gst_buffer_add_haptic_motion_meta(buf);
  m->linear[0] = r.velocity_px_s[0];
  m->linear[1] = r.velocity_px_s[1];
  m->valid = r.valid ? (GST_HAPTIC_DOF_X | GST_HAPTIC_DOF_Y) : GST_HAPTIC_DOF_NONE;
  m->units = GST_HAPTIC_UNITS_PIXELS;
  m->n_samples = static_cast<guint>(r.n_moved);
  m->roi = tracks->roi;
  m->dt = tracks->dt;
  m->confidence = r.confidence;
  GST_LOG_OBJECT(self,
                 "frame %" GST_TIME_FORMAT
                 ": V = (%.2f, %.2f) px/s from %d of %d features (%d inliers, RMS %.2f px), "
                 "confidence %.2f, dt %" G_GINT64_FORMAT " ns%s%s",
                 GST_TIME_ARGS(GST_BUFFER_PTS(buf)), r.velocity_px_s[0], r.velocity_px_s[1],
                 r.n_moved, r.n_samples, r.n_inliers, r.residual_rms_px, r.confidence, dt_ns,
                 r.valid ? "" : " (no velocity)", cut ? " (shot cut)" : "");
  return GST_FLOW_OK;
}

static gboolean gst_flow_velocity_start(GstBaseTransform *trans) {
  GST_FLOW_VELOCITY(trans)->state->no_tracks.arm();
  return TRUE;
}

static void gst_flow_velocity_finalize(GObject *object) {
  GstFlowVelocity *self = GST_FLOW_VELOCITY(object);
  delete self->state;
  self->state = nullptr;
  G_OBJECT_CLASS(gst_flow_velocity_parent_class)->finalize(object);
}

static void gst_flow_velocity_class_init(GstFlowVelocityClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS(klass);

  gobject_class->set_property = gst_flow_velocity_set_property;
  gobject_class->get_property = gst_flow_velocity_get_property;
  gobject_class->finalize = gst_flow_velocity_finalize;

  const auto flags = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_PLAYING);
  const haptic::FlowVelocitySettings defaults;
  g_object_class_install_property(
      gobject_class, PROP_MIN_DISPLACEMENT,
      g_param_spec_double("min-displacement", "Min displacement",
                          "A feature counts as moving when it moved at least this far between "
                          "two frames (px)",
                          0.0, 1000.0, defaults.min_displacement_px, flags));
  g_object_class_install_property(
      gobject_class, PROP_ESTIMATOR,
      g_param_spec_enum("estimator", "Estimator", "How feature velocities are combined",
                        gst_flow_velocity_estimator_get_type(),
                        to_gst_estimator(defaults.estimator), flags));
  g_object_class_install_property(
      gobject_class, PROP_INLIER_THRESHOLD,
      g_param_spec_double("inlier-threshold", "Inlier threshold",
                          "estimator=robust: a feature is an inlier when the motion model "
                          "predicts its displacement to within this (px)",
                          0.01, 100.0, defaults.inlier_threshold_px, flags));
  g_object_class_install_property(
      gobject_class, PROP_CONFIDENT_INLIERS,
      g_param_spec_int("confident-inliers", "Confident inliers",
                       "estimator=robust: this many inliers give full confidence, fewer "
                       "scale the felt force down",
                       3, 10000, defaults.confident_inliers, flags));

  gst_element_class_set_static_metadata(
      element_class, "Flow velocity", "Filter/Analyzer/Video",
      "Frame or region velocity (px/s) from feature tracks; attaches GstHapticMotionMeta",
      "gst-haptic developers");
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);

  trans_class->transform_ip = gst_flow_velocity_transform_ip;
  trans_class->transform_ip_on_passthrough = FALSE;
  trans_class->start = gst_flow_velocity_start;

  GST_DEBUG_CATEGORY_INIT(gst_flow_velocity_debug, "flowvelocity", 0, "Flow velocity");
  gst_type_mark_as_plugin_api(gst_flow_velocity_estimator_get_type(),
                              static_cast<GstPluginAPIFlags>(0));
}

static void gst_flow_velocity_init(GstFlowVelocity *self) {
  self->settings = haptic::FlowVelocitySettings();
  self->state = new FlowVelocityState();
  gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
}
