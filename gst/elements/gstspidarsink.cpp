/**
 * SECTION:element-spidarsink
 * @title: spidarsink
 *
 * Renders the #GstHapticForceMeta of each video buffer on a SPIDAR-G. A
 * #GstHapticSink: the base takes the force at the buffer's time (sync=true),
 * applies fmax and tau-max, zeroes on EOS, pause and flush, records to
 * `location`, posts the stats and sends the pointer upstream
 * (gst/libs/gst/haptic/README.md, "Writing a sink for your device"); this
 * element opens the SPIDAR-G and runs its servo.
 *
 * The device runs its own 1 kHz servo thread (src/spidar/servo): it shapes
 * each new target over `smoothing` ms so frame-rate steps are not felt,
 * distributes force and torque over the eight strings, and reads the grip
 * pose every tick. Streaming never waits on it and it never waits on
 * streaming. A watchdog ramps the force to zero when no frame arrives for
 * `watchdog` ms. The strings go to minimum tension on stop and on error.
 *
 * device=auto (default) uses a SPIDAR-G on USB (0x0CEC:0x0205) when one is
 * attached, else the simulated one with a warning; device=usb insists on the
 * hardware; device=sim drives a simulated controller that speaks the same USB
 * packets; device=record opens none and only records to location (the base
 * class's CSV: `pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm`).
 *
 * Once per rendered frame the grip pose goes upstream as a custom
 * "haptic-pointer" event (gst_haptic_pointer_event_new()), for the elements
 * that let the user point (featuretrack roi-mode=pointer). The stats
 * ("spidarsink-stats" message, `stats` property) add to the base's the servo
 * rate, jitter, overruns, QP residual, saturated strings and tensions, and on
 * device=sim what the simulated hand feels.
 *
 * Every default (fmax, tau-max, smoothing, watchdog, qp-weights) is the
 * servo's, haptic::spidar::ServoConfig{} (src/spidar/servo.h).
 * qp-weights=accurate distributes force and torque so that every feasible
 * wrench comes back exactly; qp-weights=spec uses the weights of
 * Springhead's SPIDAR code (s = 0.3), measured here to render 4.05 N of a
 * 5 N push and no torque at all at the centre of a G6X3 (stats report the
 * residual either way).
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball num-buffers=90 ! featuretrack \
 *     ! flowvelocity ! gaincontrol ! spidarsink device=sim location=force.csv
 * ]|
 */
#include "gstspidarsink.h"

#include <gst/haptic/hapticmeta.h>

#include <memory>
#include <string>

#include "geometry/quaternion.h"
#include "spidar/device.h"
#include "spidar/servo.h"

GST_DEBUG_CATEGORY_STATIC(gst_spidar_sink_debug);
#define GST_CAT_DEFAULT gst_spidar_sink_debug

namespace spidar = haptic::spidar;

enum {
  PROP_0,
  PROP_DEVICE,
  PROP_FRAME,
  PROP_TENSION_MIN,
  PROP_TENSION_MAX,
  PROP_SMOOTHING,
  PROP_WATCHDOG,
  PROP_USB_BUS,
  PROP_USB_ADDRESS,
  PROP_USB_SERIAL,
  PROP_SIM_HAND,
  PROP_QP_WEIGHTS,
};

typedef enum {
  GST_SPIDAR_QP_ACCURATE = 0, /* every feasible wrench reproduced */
  GST_SPIDAR_QP_SPEC = 1,     /* s = 0.3: smoother tensions, weaker force, no torque */
} GstSpidarQpWeights;

static spidar::TensionWeights weights_of(GstSpidarQpWeights w) {
  return w == GST_SPIDAR_QP_SPEC ? spidar::TensionWeights::spec()
                                 : spidar::TensionWeights::accurate();
}

/* The preset that equals the servo's default weights, so that the servo's
 * config stays the one source of the default. */
static GstSpidarQpWeights default_qp_weights() {
  const spidar::TensionWeights d = spidar::ServoConfig{}.weights;
  const spidar::TensionWeights spec = spidar::TensionWeights::spec();
  const bool is_spec = d.lambda_t == spec.lambda_t && d.lambda_r == spec.lambda_r && d.s == spec.s;
  return is_spec ? GST_SPIDAR_QP_SPEC : GST_SPIDAR_QP_ACCURATE;
}

/* Settings, under the object lock; copied at open(). The servo's own
 * defaults, haptic::spidar::ServoConfig{}, are the element's. */
struct SpidarSettings {
  GstSpidarDevice device = GST_SPIDAR_DEVICE_AUTO;
  GstSpidarFrame frame = GST_SPIDAR_FRAME_G6X3;
  double tension_min_n = 0.0; /* 0: the frame's */
  double tension_max_n = 0.0;
  double smoothing_ms = spidar::ServoConfig{}.smoothing_ms;
  double watchdog_ms = spidar::ServoConfig{}.watchdog_ms;
  int usb_bus = -1, usb_address = -1;
  std::string usb_serial;
  std::string sim_hand;
  GstSpidarQpWeights qp_weights = default_qp_weights();
};

/* The opened SPIDAR-G, from open() to close(). The servo thread owns the
 * device; this side only hands targets in and reads state out, lock-free.
 * The base calls set_target, get_pointer and add_stats only while it is
 * open, so none of them asks whether there is one. */
struct SpidarDevice {
  std::unique_ptr<spidar::Servo> servo;
  spidar::SimController *sim = nullptr; /* owned by servo, when simulated */
  double workspace_m[3] = {0, 0, 0};
  std::string name;
};

struct _GstSpidarSink {
  GstHapticSink parent;
  SpidarSettings *settings;
  std::unique_ptr<SpidarDevice> *device;
};

G_DEFINE_TYPE(GstSpidarSink, gst_spidar_sink, GST_TYPE_HAPTIC_SINK)
GST_ELEMENT_REGISTER_DEFINE(spidarsink, "spidarsink", GST_RANK_NONE, GST_TYPE_SPIDAR_SINK)

static GType gst_spidar_device_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_SPIDAR_DEVICE_AUTO, "SPIDAR-G on USB when attached, else the simulated one", "auto"},
      {GST_SPIDAR_DEVICE_USB, "SPIDAR-G on USB (0x0CEC:0x0205), or an error", "usb"},
      {GST_SPIDAR_DEVICE_SIM, "Simulated SPIDAR-G (same USB packets)", "sim"},
      {GST_SPIDAR_DEVICE_RECORD, "No device: record the forces to location (CSV)", "record"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstSpidarDevice", values));
  return id;
}

static GType gst_spidar_frame_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_SPIDAR_FRAME_G6X3, "SPIDAR-G6X3 (0.3-20 N per string)", "g6x3"},
      {GST_SPIDAR_FRAME_X5, "X5 frame, 155x147x155 mm (0.3-6 N)", "x5"},
      {GST_SPIDAR_FRAME_X4, "X4 frame, 138x190x138 mm (0.2-20 N)", "x4"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstSpidarFrame", values));
  return id;
}

static GType gst_spidar_qp_weights_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_SPIDAR_QP_ACCURATE,
       "λt = 1, λr = 6, s = 1e-6: every feasible force and torque is reproduced", "accurate"},
      {GST_SPIDAR_QP_SPEC,
       "λt = 1, λr = 6, s = 0.3 (Springhead's): lower tensions, but 5 N comes out as 4 N and "
       "torque as none",
       "spec"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstSpidarQpWeights", values));
  return id;
}

static spidar::FramePreset preset_of(GstSpidarFrame f) {
  switch (f) {
    case GST_SPIDAR_FRAME_X5:
      return spidar::x5_frame();
    case GST_SPIDAR_FRAME_X4:
      return spidar::x4_frame();
    case GST_SPIDAR_FRAME_G6X3:
      break;
  }
  return spidar::g6x3_frame();
}

static void gst_spidar_sink_set_property(GObject *object, guint prop_id, const GValue *value,
                                         GParamSpec *pspec) {
  GstSpidarSink *self = GST_SPIDAR_SINK(object);
  GST_OBJECT_LOCK(self);
  SpidarSettings &s = *self->settings;
  auto str = [&](std::string &dst) {
    const gchar *v = g_value_get_string(value);
    dst = v ? v : "";
  };
  switch (prop_id) {
    case PROP_DEVICE:
      s.device = static_cast<GstSpidarDevice>(g_value_get_enum(value));
      break;
    case PROP_FRAME:
      s.frame = static_cast<GstSpidarFrame>(g_value_get_enum(value));
      break;
    case PROP_TENSION_MIN:
      s.tension_min_n = g_value_get_double(value);
      break;
    case PROP_TENSION_MAX:
      s.tension_max_n = g_value_get_double(value);
      break;
    case PROP_SMOOTHING:
      s.smoothing_ms = g_value_get_double(value);
      break;
    case PROP_WATCHDOG:
      s.watchdog_ms = g_value_get_double(value);
      break;
    case PROP_USB_BUS:
      s.usb_bus = g_value_get_int(value);
      break;
    case PROP_USB_ADDRESS:
      s.usb_address = g_value_get_int(value);
      break;
    case PROP_USB_SERIAL:
      str(s.usb_serial);
      break;
    case PROP_SIM_HAND:
      str(s.sim_hand);
      break;
    case PROP_QP_WEIGHTS:
      s.qp_weights = static_cast<GstSpidarQpWeights>(g_value_get_enum(value));
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_spidar_sink_get_property(GObject *object, guint prop_id, GValue *value,
                                         GParamSpec *pspec) {
  GstSpidarSink *self = GST_SPIDAR_SINK(object);
  GST_OBJECT_LOCK(self);
  const SpidarSettings &s = *self->settings;
  auto str = [&](const std::string &v) {
    g_value_set_string(value, v.empty() ? nullptr : v.c_str());
  };
  switch (prop_id) {
    case PROP_DEVICE:
      g_value_set_enum(value, s.device);
      break;
    case PROP_FRAME:
      g_value_set_enum(value, s.frame);
      break;
    case PROP_TENSION_MIN:
      g_value_set_double(value, s.tension_min_n);
      break;
    case PROP_TENSION_MAX:
      g_value_set_double(value, s.tension_max_n);
      break;
    case PROP_SMOOTHING:
      g_value_set_double(value, s.smoothing_ms);
      break;
    case PROP_WATCHDOG:
      g_value_set_double(value, s.watchdog_ms);
      break;
    case PROP_USB_BUS:
      g_value_set_int(value, s.usb_bus);
      break;
    case PROP_USB_ADDRESS:
      g_value_set_int(value, s.usb_address);
      break;
    case PROP_USB_SERIAL:
      str(s.usb_serial);
      break;
    case PROP_SIM_HAND:
      str(s.sim_hand);
      break;
    case PROP_QP_WEIGHTS:
      g_value_set_enum(value, s.qp_weights);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

/* GstHapticSink.open: the device the settings ask for, its servo running.
 * The choice itself is src/spidar/device. */
static gboolean gst_spidar_sink_open(GstHapticSink *sink) {
  GstSpidarSink *self = GST_SPIDAR_SINK(sink);
  GST_OBJECT_LOCK(self);
  const SpidarSettings s = *self->settings;
  GST_OBJECT_UNLOCK(self);
  if (s.device == GST_SPIDAR_DEVICE_RECORD) {
    gst_haptic_sink_set_device(sink, nullptr); /* the base records to location */
    return TRUE;
  }
  double fmax_n = 0, taumax_nm = 0;
  g_object_get(self, "fmax", &fmax_n, "tau-max", &taumax_nm, nullptr);

  auto dev = std::make_unique<SpidarDevice>();
  const spidar::FramePreset frame = preset_of(s.frame);
  for (int i = 0; i < 3; ++i) dev->workspace_m[i] = 2.0 * frame.half_size_m[i];
  spidar::DeviceRequest req;
  req.kind = s.device == GST_SPIDAR_DEVICE_USB   ? spidar::DeviceKind::kUsb
             : s.device == GST_SPIDAR_DEVICE_SIM ? spidar::DeviceKind::kSim
                                                 : spidar::DeviceKind::kAuto;
  req.usb.bus = s.usb_bus;
  req.usb.address = s.usb_address;
  req.usb.serial = s.usb_serial;
  req.sim.frame = frame;
  req.sim_hand_path = s.sim_hand;
  spidar::OpenedDevice opened;
  std::string error;
  if (!spidar::open_device(req, &opened, &error)) {
    GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ_WRITE, ("%s", error.c_str()),
                      ("device=%s", spidar::device_kind_name(req.kind)));
    return FALSE;
  }
  if (!opened.warning.empty())
    GST_ELEMENT_WARNING(self, RESOURCE, NOT_FOUND, ("%s", opened.warning.c_str()),
                        ("set device=sim to silence this, device=usb to require the hardware"));
  dev->sim = opened.sim;
  dev->name = opened.transport->description();

  spidar::ServoConfig cfg = spidar::ServoConfig::for_frame(frame);
  if (s.tension_min_n > 0) cfg.tension_min_n = s.tension_min_n;
  if (s.tension_max_n > 0) cfg.tension_max_n = s.tension_max_n;
  cfg.fmax_n = fmax_n;
  cfg.taumax_nm = taumax_nm;
  cfg.smoothing_ms = s.smoothing_ms;
  cfg.watchdog_ms = s.watchdog_ms;
  cfg.weights = weights_of(s.qp_weights);
  dev->servo = std::make_unique<spidar::Servo>(std::move(opened.transport), cfg);
  if (!dev->servo->start(&error)) {
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("%s", error.c_str()), ("%s", dev->name.c_str()));
    return FALSE;
  }
  const spidar::ServoStats st = dev->servo->stats();
  if (!st.realtime)
    GST_INFO_OBJECT(self, "servo runs without real-time priority (%s); jitter may be higher",
                    g_strerror(st.realtime_errno));
  gst_haptic_sink_set_device(sink, dev->name.c_str());
  *self->device = std::move(dev);
  return TRUE;
}

/* GstHapticSink.set_target: a hand-off to the servo thread, never a wait. */
static GstFlowReturn gst_spidar_sink_set_target(GstHapticSink *sink, const gdouble force_n[3],
                                                const gdouble torque_nm[3], GstClockTime pts) {
  GstSpidarSink *self = GST_SPIDAR_SINK(sink);
  const SpidarDevice &dev = **self->device;
  if (const auto failure = dev.servo->failure()) {
    GST_ELEMENT_ERROR(self, RESOURCE, FAILED, ("%s", failure->c_str()), ("%s", dev.name.c_str()));
    return GST_FLOW_ERROR;
  }
  dev.servo->set_target(cv::Vec3d(force_n), cv::Vec3d(torque_nm),
                        GST_CLOCK_TIME_IS_VALID(pts) ? static_cast<int64_t>(pts) : -1);
  return GST_FLOW_OK;
}

/* GstHapticSink.get_pointer: the grip pose of the servo's last tick. */
static gboolean gst_spidar_sink_get_pointer(GstHapticSink *sink, GstHapticPointer *p) {
  const SpidarDevice &dev = **GST_SPIDAR_SINK(sink)->device;
  const spidar::GripState grip = dev.servo->grip();
  if (!grip.valid) return FALSE;
  const cv::Vec4d q = haptic::quaternion_from_matrix(grip.orientation);
  for (int i = 0; i < 3; ++i) {
    p->position[i] = grip.position_m[i];
    p->workspace[i] = dev.workspace_m[i];
  }
  for (int i = 0; i < 4; ++i) p->orientation[i] = q[i];
  return TRUE;
}

/* The servo's fields (src/spidar/servo.h, ServoStats), and on the simulated
 * device what the simulated hand feels. Targets are clamped by the base
 * before the servo sees them, so the base's clamped-targets is the count. */
static void add_device_stats(GstStructure *s, const SpidarDevice &dev) {
  const spidar::ServoStats st = dev.servo->stats();
  double tmax = 0, tmin = 1e9;
  for (double t : st.tension_n) {
    tmax = std::max(tmax, t);
    tmin = std::min(tmin, t);
  }
  gst_structure_set(
      s, "servo-running", G_TYPE_BOOLEAN, st.running, "realtime", G_TYPE_BOOLEAN, st.realtime,
      "ticks", G_TYPE_UINT64, static_cast<guint64>(st.ticks), "rate-hz", G_TYPE_DOUBLE, st.rate_hz,
      "period-error-p50-ns", G_TYPE_INT64, static_cast<gint64>(st.period_error_p50_ns),
      "period-error-p99-ns", G_TYPE_INT64, static_cast<gint64>(st.period_error_p99_ns),
      "period-error-max-ns", G_TYPE_INT64, static_cast<gint64>(st.period_error_max_ns), "overruns",
      G_TYPE_UINT64, static_cast<guint64>(st.overruns), "rejected-targets", G_TYPE_UINT64,
      static_cast<guint64>(st.rejected_targets), "transport-errors", G_TYPE_UINT64,
      static_cast<guint64>(st.transport_errors), "qp-force-residual-n", G_TYPE_DOUBLE,
      st.qp_force_residual_n, "qp-torque-residual-nm", G_TYPE_DOUBLE, st.qp_torque_residual_nm,
      "saturated-strings", G_TYPE_INT, st.saturated_strings, "saturated-ticks", G_TYPE_UINT64,
      static_cast<guint64>(st.saturated_ticks), "latency-p50-ns", G_TYPE_INT64,
      static_cast<gint64>(st.latency_p50_ns), "latency-max-ns", G_TYPE_INT64,
      static_cast<gint64>(st.latency_max_ns), "watchdog-trips", G_TYPE_UINT64,
      static_cast<guint64>(st.watchdog_trips), "applied-fx", G_TYPE_DOUBLE, st.applied_force_n[0],
      "applied-fy", G_TYPE_DOUBLE, st.applied_force_n[1], "applied-fz", G_TYPE_DOUBLE,
      st.applied_force_n[2], "tension-max-n", G_TYPE_DOUBLE, tmax, "tension-min-n", G_TYPE_DOUBLE,
      tmin, nullptr);
  if (dev.sim) {
    /* What the simulated hand feels: the strings' force on the grip. */
    const spidar::SimSnapshot snap = dev.sim->snapshot();
    gst_structure_set(s, "sim-fx", G_TYPE_DOUBLE, snap.string_force_n[0], "sim-fy", G_TYPE_DOUBLE,
                      snap.string_force_n[1], "sim-fz", G_TYPE_DOUBLE, snap.string_force_n[2],
                      "grip-x", G_TYPE_DOUBLE, snap.grip.position_m[0], "grip-y", G_TYPE_DOUBLE,
                      snap.grip.position_m[1], "grip-z", G_TYPE_DOUBLE, snap.grip.position_m[2],
                      nullptr);
  }
}

static void gst_spidar_sink_add_stats(GstHapticSink *sink, GstStructure *stats) {
  add_device_stats(stats, **GST_SPIDAR_SINK(sink)->device);
}

/* GstHapticSink.close: ramp to minimum tension, send it, join; the stats as
 * the servo left them, then the USB handle goes. */
static gboolean gst_spidar_sink_close(GstHapticSink *sink, GstStructure *final_stats) {
  std::unique_ptr<SpidarDevice> dev = std::move(*GST_SPIDAR_SINK(sink)->device);
  dev->servo->stop();
  add_device_stats(final_stats, *dev);
  return TRUE;
}

static void gst_spidar_sink_finalize(GObject *object) {
  GstSpidarSink *self = GST_SPIDAR_SINK(object);
  delete self->device; /* a servo still running stops in its destructor */
  delete self->settings;
  G_OBJECT_CLASS(gst_spidar_sink_parent_class)->finalize(object);
}

static void gst_spidar_sink_class_init(GstSpidarSinkClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstHapticSinkClass *haptic_class = GST_HAPTIC_SINK_CLASS(klass);

  gobject_class->set_property = gst_spidar_sink_set_property;
  gobject_class->get_property = gst_spidar_sink_get_property;
  gobject_class->finalize = gst_spidar_sink_finalize;

  const spidar::ServoConfig defaults{};
  const auto ready = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_READY);
  g_object_class_install_property(
      gobject_class, PROP_DEVICE,
      g_param_spec_enum("device", "Device", "Which device renders the force",
                        gst_spidar_device_get_type(), GST_SPIDAR_DEVICE_AUTO, ready));
  g_object_class_install_property(
      gobject_class, PROP_FRAME,
      g_param_spec_enum("frame", "Frame", "SPIDAR-G frame preset (geometry, constants, limits)",
                        gst_spidar_frame_get_type(), GST_SPIDAR_FRAME_G6X3, ready));
  g_object_class_install_property(
      gobject_class, PROP_TENSION_MIN,
      g_param_spec_double("tension-min", "Tension min",
                          "Least string tension (N), keeps strings taut; 0: the frame's", 0.0, 50.0,
                          0.0, ready));
  g_object_class_install_property(
      gobject_class, PROP_TENSION_MAX,
      g_param_spec_double("tension-max", "Tension max",
                          "Largest string tension (N); 0: the frame's", 0.0, 50.0, 0.0, ready));
  g_object_class_install_property(
      gobject_class, PROP_SMOOTHING,
      g_param_spec_double("smoothing", "Smoothing",
                          "Time over which the servo ramps to each new target (ms)", 0.0, 1000.0,
                          defaults.smoothing_ms, ready));
  g_object_class_install_property(
      gobject_class, PROP_WATCHDOG,
      g_param_spec_double("watchdog", "Watchdog",
                          "No new frame for this long: force ramps to zero (ms)", 1.0, 60000.0,
                          defaults.watchdog_ms, ready));
  g_object_class_install_property(
      gobject_class, PROP_USB_BUS,
      g_param_spec_int("usb-bus", "USB bus", "USB bus of the SPIDAR-G to use (-1: any)", -1, 255,
                       -1, ready));
  g_object_class_install_property(
      gobject_class, PROP_USB_ADDRESS,
      g_param_spec_int("usb-address", "USB address",
                       "USB device address of the SPIDAR-G to use (-1: any)", -1, 255, -1, ready));
  g_object_class_install_property(
      gobject_class, PROP_USB_SERIAL,
      g_param_spec_string("usb-serial", "USB serial",
                          "Serial number of the SPIDAR-G to use (empty: any)", nullptr, ready));
  g_object_class_install_property(
      gobject_class, PROP_SIM_HAND,
      g_param_spec_string("sim-hand", "Simulated hand",
                          "CSV of t_s,x_m,y_m,z_m: where the simulated hand moves the grip "
                          "(device=sim; empty: the hand rests at the centre)",
                          nullptr, ready));
  g_object_class_install_property(
      gobject_class, PROP_QP_WEIGHTS,
      g_param_spec_enum("qp-weights", "QP weights",
                        "Weights of the tension distribution (force and torque to string "
                        "tensions)",
                        gst_spidar_qp_weights_get_type(), default_qp_weights(), ready));

  gst_element_class_set_static_metadata(element_class, "SPIDAR-G sink", "Sink/Video/Haptic",
                                        "Renders haptic force metadata on a SPIDAR-G",
                                        "gst-haptic developers");

  haptic_class->open = gst_spidar_sink_open;
  haptic_class->set_target = gst_spidar_sink_set_target;
  haptic_class->get_pointer = gst_spidar_sink_get_pointer;
  haptic_class->add_stats = gst_spidar_sink_add_stats;
  haptic_class->close = gst_spidar_sink_close;

  GST_DEBUG_CATEGORY_INIT(gst_spidar_sink_debug, "spidarsink", 0, "SPIDAR-G sink");
  gst_type_mark_as_plugin_api(gst_spidar_device_get_type(), static_cast<GstPluginAPIFlags>(0));
  gst_type_mark_as_plugin_api(gst_spidar_frame_get_type(), static_cast<GstPluginAPIFlags>(0));
  gst_type_mark_as_plugin_api(gst_spidar_qp_weights_get_type(), static_cast<GstPluginAPIFlags>(0));
}

static void gst_spidar_sink_init(GstSpidarSink *self) {
  self->settings = new SpidarSettings();
  self->device = new std::unique_ptr<SpidarDevice>();
  /* The device's limits are the servo's defaults (the base's are generic). */
  const spidar::ServoConfig defaults{};
  g_object_set(self, "fmax", defaults.fmax_n, "tau-max", defaults.taumax_nm, nullptr);
}
