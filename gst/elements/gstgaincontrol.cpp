/**
 * SECTION:element-gaincontrol
 * @title: gaincontrol
 *
 * Renders the #GstHapticMotionMeta of flowvelocity (or posit-pose) as force
 * and torque, a #GstHapticForceMeta in the device frame (x right, y up, z
 * toward the user; image y becomes device −y, camera z becomes device −z).
 *
 * - method=linear: eq. (3)–(5) and (36)–(41), F = (Fmax / Vmax(T))·V with
 *   Vmax(T) the largest |V| seen since start, flush or seek; torque likewise
 *   with its own running maximum of |ω| and tau-max.
 * - method=arctan (default): eq. (7)/(12) and (44)/(45),
 *   F = (2·Fmax/π)·atan(α·V), τ = (2·τmax/π)·atan(β·ω). The thesis states it
 *   for a scalar; it is applied here to the magnitude of the vector with its
 *   direction kept, so |F| < fmax always. per-axis=true applies it to each
 *   component instead (then clamped to fmax by scaling, direction kept).
 *
 * Pose motion from posit-pose (camera frame, m/s and rad/s) is fed to the
 * laws in mm/s and deg/s, the units the thesis's α = β = 0.01 were chosen
 * in; torque follows eq. (37)/(39) (linear, own running maximum of |ω|) or
 * eq. (45) (arctan, beta and tau-max). Camera to device: (x, y, z) →
 * (x, −y, −z), a half turn about x, for force and torque alike.
 *
 * Image motion reaches the laws in px/s of a frame reference-height lines
 * tall (default 480): V·reference-height / frame height, the frame height
 * read from the negotiated caps (video/x-raw height) at gaincontrol, which is
 * the truth even behind a videoscale (videoscale rescales the metas). The same
 * scene moves twice as many px/s in a frame twice as tall; on raw px/s the
 * arctan law made a copy four times as tall feel three times as strong
 * (OpenCV's street-scene sample at 288 and 1152 lines: median |F| 0.14 N
 * against 0.41 N). At 480 lines the factor is 1 and α = 0.01 s/px keeps the
 * thesis's meaning (3.1.4). reference-height=0 feeds raw px/s of the frame at
 * hand (the behaviour before the property). The motion metas keep raw px/s;
 * only the force changes. Pose motion (metres) is never scaled. The linear
 * law is scale-free: the factor cancels in V / Vmax(T) (a change of frame
 * height restarts Vmax(T), which was seen in the old px/s).
 *
 * The motion meta's confidence (0..1; flowvelocity estimator=robust fills it
 * from its inliers, 0 at a shot cut) scales the felt force and torque:
 * F = c·f(V), the running maximum of the linear law fed c·|V|
 * (src/gain/gain_law.h). A producer that says nothing leaves it at 1: the
 * thesis's laws unchanged.
 *
 * Changing method (or any property) while playing takes effect on the next
 * buffer: that is how a user swaps controllers. Only what the motion carries
 * is rendered: image motion gives force in x and y and no torque.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball ! featuretrack ! flowvelocity \
 *     ! gaincontrol method=linear fmax=1.5 ! spidarsink device=sim
 * ]|
 */
#include "gstgaincontrol.h"

#include <gst/haptic/hapticmeta.h>
#include <gst/haptic/hapticwarn-private.h>

#include <cmath>

#include "gain/gain_law.h"

GST_DEBUG_CATEGORY_STATIC(gst_gain_control_debug);
#define GST_CAT_DEFAULT gst_gain_control_debug

enum {
  PROP_0,
  PROP_METHOD,
  PROP_PER_AXIS,
  PROP_FMAX,
  PROP_ALPHA,
  PROP_TAU_MAX,
  PROP_BETA,
  PROP_REFERENCE_HEIGHT
};

// The property defaults are haptic::GainSettings{}'s (src/gain/gain_law.h),
// the one place they live.
static GstHapticLaw law_enum(haptic::GainLaw law) {
  return law == haptic::GainLaw::Linear ? GST_HAPTIC_LAW_LINEAR : GST_HAPTIC_LAW_ARCTAN;
}

struct _GstGainControl {
  GstBaseTransform parent;
  haptic::GainSettings settings;      /* under the object lock */
  haptic::GainController *controller; /* streaming thread */
  int frame_height_px;                /* streaming thread: from the caps, 0 = unknown */
  GstHapticWarnOnce warn_no_motion;   /* GObject memory is zeroed: armed */
};

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));

G_DEFINE_TYPE(GstGainControl, gst_gain_control, GST_TYPE_BASE_TRANSFORM)
GST_ELEMENT_REGISTER_DEFINE(gaincontrol, "gaincontrol", GST_RANK_NONE, GST_TYPE_GAIN_CONTROL)

static void gst_gain_control_set_property(GObject *object, guint prop_id, const GValue *value,
                                          GParamSpec *pspec) {
  GstGainControl *self = GST_GAIN_CONTROL(object);
  GST_OBJECT_LOCK(self);
  haptic::GainSettings &s = self->settings;
  switch (prop_id) {
    case PROP_METHOD:
      s.law = g_value_get_enum(value) == GST_HAPTIC_LAW_LINEAR ? haptic::GainLaw::Linear
                                                               : haptic::GainLaw::Arctan;
      break;
    case PROP_PER_AXIS:
      s.per_axis = g_value_get_boolean(value);
      break;
    case PROP_FMAX:
      s.fmax_n = g_value_get_double(value);
      break;
    case PROP_ALPHA:
      s.alpha = g_value_get_double(value);
      break;
    case PROP_TAU_MAX:
      s.tau_max_nm = g_value_get_double(value);
      break;
    case PROP_BETA:
      s.beta = g_value_get_double(value);
      break;
    case PROP_REFERENCE_HEIGHT:
      s.reference_height_px = static_cast<int>(g_value_get_uint(value));
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_gain_control_get_property(GObject *object, guint prop_id, GValue *value,
                                          GParamSpec *pspec) {
  GstGainControl *self = GST_GAIN_CONTROL(object);
  GST_OBJECT_LOCK(self);
  const haptic::GainSettings &s = self->settings;
  switch (prop_id) {
    case PROP_METHOD:
      g_value_set_enum(value, law_enum(s.law));
      break;
    case PROP_PER_AXIS:
      g_value_set_boolean(value, s.per_axis);
      break;
    case PROP_FMAX:
      g_value_set_double(value, s.fmax_n);
      break;
    case PROP_ALPHA:
      g_value_set_double(value, s.alpha);
      break;
    case PROP_TAU_MAX:
      g_value_set_double(value, s.tau_max_nm);
      break;
    case PROP_BETA:
      g_value_set_double(value, s.beta);
      break;
    case PROP_REFERENCE_HEIGHT:
      g_value_set_uint(value, static_cast<guint>(s.reference_height_px));
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static GstFlowReturn gst_gain_control_transform_ip(GstBaseTransform *trans, GstBuffer *buf) {
  GstGainControl *self = GST_GAIN_CONTROL(trans);
  GST_OBJECT_LOCK(self);
  const haptic::GainSettings settings = self->settings;
  GST_OBJECT_UNLOCK(self);

  const GstHapticMotionMeta *motion = gst_buffer_get_haptic_motion_meta(buf);
  if (!motion) {
    GST_HAPTIC_WARN_ONCE(self->warn_no_motion, self, STREAM, FAILED,
                         ("No motion on the video: put flowvelocity or posit-pose before "
                          "gaincontrol."),
                         ("buffer without GstHapticMotionMeta"));
    return GST_FLOW_OK;
  }

  // Only the components the motion carries; the rest stay zero. Pose
  // motion (m/s, rad/s) reaches the laws in mm/s and deg/s, image motion in
  // px/s of a frame reference-height lines tall (see gain_law.h).
  const bool pose = motion->units == GST_HAPTIC_UNITS_METRES;
  const double linear_scale =
      pose ? haptic::kPoseLinearToLaw
           : haptic::image_motion_to_law(settings.reference_height_px, self->frame_height_px);
  cv::Vec3d v(0, 0, 0), w(0, 0, 0);
  for (int i = 0; i < 3; ++i) {
    if (motion->valid & (GST_HAPTIC_DOF_X << i)) v[i] = motion->linear[i] * linear_scale;
    if (motion->valid & (GST_HAPTIC_DOF_RX << i))
      w[i] = motion->angular[i] * haptic::kPoseAngularToLaw;
  }
  GstHapticForceMeta *f = gst_buffer_add_haptic_force_meta(buf);
  f->law = law_enum(settings.law);
  // The motion's confidence scales what is felt (src/gain/gain_law.h).
  const double confidence = motion->confidence;
  const cv::Vec3d force =
      self->controller->force(haptic::camera_to_device(v), settings, confidence);
  f->valid = motion->valid & GST_HAPTIC_DOF_LINEAR;
  for (int i = 0; i < 3; ++i) f->force[i] = force[i];
  if (motion->valid & GST_HAPTIC_DOF_ANGULAR) {
    const cv::Vec3d torque =
        self->controller->torque(haptic::camera_to_device(w), settings, confidence);
    f->valid |= motion->valid & GST_HAPTIC_DOF_ANGULAR;
    for (int i = 0; i < 3; ++i) f->torque[i] = torque[i];
  }
  GST_LOG_OBJECT(self, "F = (%.3f, %.3f, %.3f) N, confidence %.2f, Vmax(T) %.1f", force[0],
                 force[1], force[2], confidence, self->controller->vmax());
  return GST_FLOW_OK;
}

// The frame height image motion is measured in (video/x-raw height). A new
// height restarts the running maxima: Vmax(T) of eq. (5) was seen in other
// px/s (src/README.md, Conventions, State).
static gboolean gst_gain_control_set_caps(GstBaseTransform *trans, GstCaps *incaps,
                                          GstCaps * /*outcaps*/) {
  GstGainControl *self = GST_GAIN_CONTROL(trans);
  gint height = 0;
  if (gst_caps_get_size(incaps) == 0 ||
      !gst_structure_get_int(gst_caps_get_structure(incaps, 0), "height", &height) || height <= 0)
    height = 0;
  if (height != self->frame_height_px) {
    GST_DEBUG_OBJECT(self, "frame height %d lines: running maxima start anew", height);
    self->controller->reset();
  }
  self->frame_height_px = height;
  return TRUE;
}

static gboolean gst_gain_control_sink_event(GstBaseTransform *trans, GstEvent *event) {
  GstGainControl *self = GST_GAIN_CONTROL(trans);
  if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_STOP) {
    GST_DEBUG_OBJECT(self, "flush: running maxima start anew");
    self->controller->reset();
  }
  return GST_BASE_TRANSFORM_CLASS(gst_gain_control_parent_class)->sink_event(trans, event);
}

static gboolean gst_gain_control_start(GstBaseTransform *trans) {
  GstGainControl *self = GST_GAIN_CONTROL(trans);
  self->controller->reset();
  self->warn_no_motion.arm();
  return TRUE;
}

static void gst_gain_control_finalize(GObject *object) {
  GstGainControl *self = GST_GAIN_CONTROL(object);
  delete self->controller;
  self->controller = nullptr;
  G_OBJECT_CLASS(gst_gain_control_parent_class)->finalize(object);
}

static void gst_gain_control_class_init(GstGainControlClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS(klass);

  gobject_class->set_property = gst_gain_control_set_property;
  gobject_class->get_property = gst_gain_control_get_property;
  gobject_class->finalize = gst_gain_control_finalize;

  const auto flags = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_PLAYING);
  const haptic::GainSettings defaults{};
  g_object_class_install_property(
      gobject_class, PROP_METHOD,
      g_param_spec_enum("method", "Method", "Gain law from motion to force", GST_TYPE_HAPTIC_LAW,
                        law_enum(defaults.law), flags));
  g_object_class_install_property(
      gobject_class, PROP_PER_AXIS,
      g_param_spec_boolean("per-axis", "Per axis",
                           "Arctan law on each component instead of on the magnitude "
                           "(direction then not kept exactly)",
                           defaults.per_axis, flags));
  g_object_class_install_property(gobject_class, PROP_FMAX,
                                  g_param_spec_double("fmax", "Fmax", "Largest force rendered (N)",
                                                      0.0, 100.0, defaults.fmax_n, flags));
  g_object_class_install_property(
      gobject_class, PROP_ALPHA,
      g_param_spec_double("alpha", "Alpha",
                          "Arctan law slope α for force (s/px for image motion, s/mm for pose "
                          "motion)",
                          0.0, 1e6, defaults.alpha, flags));
  g_object_class_install_property(
      gobject_class, PROP_TAU_MAX,
      g_param_spec_double("tau-max", "Tau max", "Largest torque rendered (N·m)", 0.0, 10.0,
                          defaults.tau_max_nm, flags));
  g_object_class_install_property(
      gobject_class, PROP_BETA,
      g_param_spec_double("beta", "Beta", "Arctan law slope β for torque (s/deg, pose motion)", 0.0,
                          1e6, defaults.beta, flags));
  g_object_class_install_property(
      gobject_class, PROP_REFERENCE_HEIGHT,
      g_param_spec_uint("reference-height", "Reference height",
                        "Image motion reaches the laws in px/s of a frame this many lines tall, "
                        "so a clip feels the same at any resolution (lines; 0 = px/s of the "
                        "frame at hand)",
                        0, 65535, static_cast<guint>(defaults.reference_height_px), flags));

  gst_element_class_set_static_metadata(
      element_class, "Haptic gain control", "Filter/Analyzer/Video",
      "Motion to force and torque by the linear or arctan gain law; attaches GstHapticForceMeta",
      "gst-haptic developers");
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);

  trans_class->transform_ip = gst_gain_control_transform_ip;
  trans_class->transform_ip_on_passthrough = FALSE;
  trans_class->sink_event = gst_gain_control_sink_event;
  trans_class->set_caps = gst_gain_control_set_caps;
  trans_class->start = gst_gain_control_start;

  GST_DEBUG_CATEGORY_INIT(gst_gain_control_debug, "gaincontrol", 0, "Haptic gain control");
}

static void gst_gain_control_init(GstGainControl *self) {
  self->settings = haptic::GainSettings{};
  self->controller = new haptic::GainController();
  self->frame_height_px = 0;
  self->warn_no_motion.arm();
  gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
}
