/**
 * SECTION:element-spidarsink
 * @title: spidarsink
 *
 * Renders the #GstHapticForceMeta of each video buffer on a SPIDAR-G, at the
 * buffer's time on the pipeline clock (sync=true), so the hand feels the
 * motion when the eye sees it. Components not marked valid are zero; a buffer
 * without force renders zero force.
 *
 * The device runs its own 1 kHz servo thread (src/spidar/servo): it shapes
 * each new target over `smoothing` ms so frame-rate steps are not felt,
 * distributes force and torque over the eight strings, and reads the grip
 * pose every tick. Streaming never waits on it and it never waits on
 * streaming. A watchdog ramps the force to zero when no frame arrives for
 * `watchdog` ms. Force goes to zero on EOS, pause and flush, and the strings
 * to minimum tension on stop and on error.
 *
 * device=auto (default) uses a SPIDAR-G on USB (0x0CEC:0x0205) when one is
 * attached, else the simulated one with a warning; device=usb insists on the
 * hardware; device=sim drives a simulated controller that speaks the same USB
 * packets; device=record drives none. With location set, one CSV row per
 * rendered buffer is written: `pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm`.
 *
 * Once per rendered frame the grip pose goes upstream as a custom
 * "haptic-pointer" event (gst_haptic_pointer_event_new()), for the elements
 * that let the user point (featuretrack roi-mode=pointer). Every
 * `stats-interval` ms an element message "spidarsink-stats" reports the servo
 * rate, jitter, overruns, QP residual and saturated strings; the `stats`
 * property reads the same at any time.
 *
 * qp-weights=accurate (default) distributes force and torque so that every
 * feasible wrench comes back exactly; qp-weights=spec uses the weights of
 * Springhead's SPIDAR code (s = 0.3), measured here to render 4.05 N of a
 * 5 N push and no torque at all at the centre of a G6X3 (stats report the
 * residual either way).
 *
 * The sink answers the allocation query with GstVideoMeta, so a tee in front
 * of it keeps offering video meta to the other branch.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball num-buffers=90 ! featuretrack \
 *     ! flowvelocity ! gaincontrol ! spidarsink device=sim location=force.csv
 * ]|
 */
#include "gstspidarsink.h"

#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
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
  PROP_LOCATION,
  PROP_FRAME,
  PROP_TENSION_MIN,
  PROP_TENSION_MAX,
  PROP_FMAX,
  PROP_TAUMAX,
  PROP_SMOOTHING,
  PROP_WATCHDOG,
  PROP_STATS_INTERVAL,
  PROP_USB_BUS,
  PROP_USB_ADDRESS,
  PROP_USB_SERIAL,
  PROP_SIM_HAND,
  PROP_POINTER,
  PROP_QP_WEIGHTS,
  PROP_STATS,
};

typedef enum {
  GST_SPIDAR_QP_ACCURATE = 0, /* every feasible wrench reproduced */
  GST_SPIDAR_QP_SPEC = 1,     /* s = 0.3: smoother tensions, weaker force, no torque */
} GstSpidarQpWeights;

#define DEFAULT_DEVICE GST_SPIDAR_DEVICE_AUTO
#define DEFAULT_FRAME GST_SPIDAR_FRAME_G6X3
#define DEFAULT_FMAX 10.0           /* N, device limit on |F| */
#define DEFAULT_TAUMAX 0.3          /* N·m, device limit on |τ| */
#define DEFAULT_SMOOTHING 33.0      /* ms: about one frame at 30 fps */
#define DEFAULT_WATCHDOG 250.0      /* ms */
#define DEFAULT_STATS_INTERVAL 1000 /* ms, 0 = none */

/* Settings, under the object lock; copied at start(). */
struct SpidarSettings {
  GstSpidarDevice device = DEFAULT_DEVICE;
  std::string location;
  GstSpidarFrame frame = DEFAULT_FRAME;
  double tension_min_n = 0.0; /* 0: the frame's */
  double tension_max_n = 0.0;
  double fmax_n = DEFAULT_FMAX;
  double taumax_nm = DEFAULT_TAUMAX;
  double smoothing_ms = DEFAULT_SMOOTHING;
  double watchdog_ms = DEFAULT_WATCHDOG;
  guint stats_interval_ms = DEFAULT_STATS_INTERVAL;
  int usb_bus = -1, usb_address = -1;
  std::string usb_serial;
  std::string sim_hand;
  bool pointer = true;
  GstSpidarQpWeights qp_weights = GST_SPIDAR_QP_ACCURATE;
};

/* What lives between start() and stop(). The servo thread owns the device;
 * this side only hands targets in and reads state out, lock-free. */
struct SpidarRun {
  std::unique_ptr<spidar::Servo> servo;
  spidar::SimController *sim = nullptr; /* owned by servo, when simulated */
  FILE *csv = nullptr;
  double workspace_m[3] = {0, 0, 0};
  gint64 last_stats_ns = 0;
  std::string device_name = "none";
};

struct SpidarSinkState {
  SpidarSettings settings; /* under the object lock */
  std::mutex run_lock;     /* guards `run` being replaced (start/stop vs property reads) */
  std::unique_ptr<SpidarRun> run;
  /* last rendered target and counters, for the stats property */
  std::mutex last_lock;
  double force_n[3] = {0, 0, 0}, torque_nm[3] = {0, 0, 0};
  guint64 rendered = 0, zeroed = 0, pointer_events = 0;
  spidar::ServoStats final_stats; /* kept from the last run after stop */
  bool have_final_stats = false;
  std::string final_device = "none";
  bool warned_no_force = false;
};

struct _GstSpidarSink {
  GstBaseSink parent;
  SpidarSinkState *state;
};

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));

G_DEFINE_TYPE(GstSpidarSink, gst_spidar_sink, GST_TYPE_BASE_SINK)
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

static void remember_target(GstSpidarSink *self, const double f[3], const double t[3]) {
  std::lock_guard<std::mutex> g(self->state->last_lock);
  for (int i = 0; i < 3; ++i) {
    self->state->force_n[i] = f[i];
    self->state->torque_nm[i] = t[i];
  }
}

/* Zero force (EOS, pause, flush): the servo ramps there over `smoothing`. */
static void set_zero(GstSpidarSink *self, const char *why) {
  static const double zero[3] = {0, 0, 0};
  GST_DEBUG_OBJECT(self, "force to zero: %s", why);
  {
    std::lock_guard<std::mutex> g(self->state->run_lock);
    if (self->state->run && self->state->run->servo) self->state->run->servo->set_zero();
  }
  remember_target(self, zero, zero);
  std::lock_guard<std::mutex> g(self->state->last_lock);
  ++self->state->zeroed;
}

static void add_servo_stats(GstStructure *s, const spidar::ServoStats &st) {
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
      static_cast<guint64>(st.rejected_targets), "clamped-targets", G_TYPE_UINT64,
      static_cast<guint64>(st.clamped_targets), "transport-errors", G_TYPE_UINT64,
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
}

static GstStructure *make_stats(GstSpidarSink *self) {
  SpidarSinkState *st = self->state;
  GstStructure *s;
  {
    std::lock_guard<std::mutex> g(st->last_lock);
    s = gst_structure_new("spidarsink-stats", "rendered", G_TYPE_UINT64, st->rendered, "zeroed",
                          G_TYPE_UINT64, st->zeroed, "pointer-events", G_TYPE_UINT64,
                          st->pointer_events, "fx", G_TYPE_DOUBLE, st->force_n[0], "fy",
                          G_TYPE_DOUBLE, st->force_n[1], "fz", G_TYPE_DOUBLE, st->force_n[2], "tx",
                          G_TYPE_DOUBLE, st->torque_nm[0], "ty", G_TYPE_DOUBLE, st->torque_nm[1],
                          "tz", G_TYPE_DOUBLE, st->torque_nm[2], nullptr);
  }
  std::lock_guard<std::mutex> g(st->run_lock);
  if (st->run && st->run->servo) {
    gst_structure_set(s, "device", G_TYPE_STRING, st->run->device_name.c_str(), nullptr);
    add_servo_stats(s, st->run->servo->stats());
    if (st->run->sim) {
      /* What the simulated hand feels: the strings' force on the grip. */
      const spidar::SimSnapshot snap = st->run->sim->snapshot();
      gst_structure_set(s, "sim-fx", G_TYPE_DOUBLE, snap.string_force_n[0], "sim-fy", G_TYPE_DOUBLE,
                        snap.string_force_n[1], "sim-fz", G_TYPE_DOUBLE, snap.string_force_n[2],
                        "grip-x", G_TYPE_DOUBLE, snap.grip.position_m[0], "grip-y", G_TYPE_DOUBLE,
                        snap.grip.position_m[1], "grip-z", G_TYPE_DOUBLE, snap.grip.position_m[2],
                        nullptr);
    }
  } else {
    gst_structure_set(s, "device", G_TYPE_STRING, st->final_device.c_str(), nullptr);
    if (st->have_final_stats) add_servo_stats(s, st->final_stats);
  }
  return s;
}

static void gst_spidar_sink_set_property(GObject *object, guint prop_id, const GValue *value,
                                         GParamSpec *pspec) {
  GstSpidarSink *self = GST_SPIDAR_SINK(object);
  GST_OBJECT_LOCK(self);
  SpidarSettings &s = self->state->settings;
  auto str = [&](std::string &dst) {
    const gchar *v = g_value_get_string(value);
    dst = v ? v : "";
  };
  switch (prop_id) {
    case PROP_DEVICE:
      s.device = static_cast<GstSpidarDevice>(g_value_get_enum(value));
      break;
    case PROP_LOCATION:
      str(s.location);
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
    case PROP_FMAX:
      s.fmax_n = g_value_get_double(value);
      break;
    case PROP_TAUMAX:
      s.taumax_nm = g_value_get_double(value);
      break;
    case PROP_SMOOTHING:
      s.smoothing_ms = g_value_get_double(value);
      break;
    case PROP_WATCHDOG:
      s.watchdog_ms = g_value_get_double(value);
      break;
    case PROP_STATS_INTERVAL:
      s.stats_interval_ms = g_value_get_uint(value);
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
    case PROP_POINTER:
      s.pointer = g_value_get_boolean(value);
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
  if (prop_id == PROP_STATS) {
    g_value_take_boxed(value, make_stats(self));
    return;
  }
  GST_OBJECT_LOCK(self);
  const SpidarSettings &s = self->state->settings;
  auto str = [&](const std::string &v) {
    g_value_set_string(value, v.empty() ? nullptr : v.c_str());
  };
  switch (prop_id) {
    case PROP_DEVICE:
      g_value_set_enum(value, s.device);
      break;
    case PROP_LOCATION:
      str(s.location);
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
    case PROP_FMAX:
      g_value_set_double(value, s.fmax_n);
      break;
    case PROP_TAUMAX:
      g_value_set_double(value, s.taumax_nm);
      break;
    case PROP_SMOOTHING:
      g_value_set_double(value, s.smoothing_ms);
      break;
    case PROP_WATCHDOG:
      g_value_set_double(value, s.watchdog_ms);
      break;
    case PROP_STATS_INTERVAL:
      g_value_set_uint(value, s.stats_interval_ms);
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
    case PROP_POINTER:
      g_value_set_boolean(value, s.pointer);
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

/* Opens the device the settings ask for; nullptr (with an element error
 * posted) when it cannot. The choice itself is src/spidar/device. */
static std::unique_ptr<SpidarRun> open_run(GstSpidarSink *self, const SpidarSettings &s) {
  auto run = std::make_unique<SpidarRun>();
  const spidar::FramePreset frame = preset_of(s.frame);
  for (int i = 0; i < 3; ++i) run->workspace_m[i] = 2.0 * frame.half_size_m[i];
  if (s.device == GST_SPIDAR_DEVICE_RECORD) return run;

  spidar::DeviceRequest req;
  req.kind = s.device == GST_SPIDAR_DEVICE_USB   ? spidar::DeviceKind::kUsb
             : s.device == GST_SPIDAR_DEVICE_SIM ? spidar::DeviceKind::kSim
                                                 : spidar::DeviceKind::kAuto;
  req.usb.bus = s.usb_bus;
  req.usb.address = s.usb_address;
  req.usb.serial = s.usb_serial;
  req.sim.frame = frame;
  req.sim_hand_path = s.sim_hand;
  spidar::OpenedDevice dev;
  std::string error;
  if (!spidar::open_device(req, &dev, &error)) {
    GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ_WRITE, ("%s", error.c_str()),
                      ("device=%s", spidar::device_kind_name(req.kind)));
    return nullptr;
  }
  if (!dev.warning.empty())
    GST_ELEMENT_WARNING(self, RESOURCE, NOT_FOUND, ("%s", dev.warning.c_str()),
                        ("set device=sim to silence this, device=usb to require the hardware"));
  run->sim = dev.sim;
  run->device_name = dev.transport->description();

  spidar::ServoConfig cfg = spidar::ServoConfig::for_frame(frame);
  if (s.tension_min_n > 0) cfg.tension_min_n = s.tension_min_n;
  if (s.tension_max_n > 0) cfg.tension_max_n = s.tension_max_n;
  cfg.fmax_n = s.fmax_n;
  cfg.taumax_nm = s.taumax_nm;
  cfg.smoothing_ms = s.smoothing_ms;
  cfg.watchdog_ms = s.watchdog_ms;
  cfg.weights = s.qp_weights == GST_SPIDAR_QP_SPEC ? spidar::TensionWeights::spec()
                                                   : spidar::TensionWeights::accurate();
  run->servo = std::make_unique<spidar::Servo>(std::move(dev.transport), cfg);
  if (!run->servo->start(&error)) {
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("%s", error.c_str()),
                      ("%s", run->device_name.c_str()));
    return nullptr;
  }
  const spidar::ServoStats st = run->servo->stats();
  if (!st.realtime)
    GST_INFO_OBJECT(self, "servo runs without real-time priority (%s); jitter may be higher",
                    g_strerror(st.realtime_errno));
  GST_INFO_OBJECT(self, "rendering on %s", run->device_name.c_str());
  return run;
}

static gboolean gst_spidar_sink_start(GstBaseSink *sink) {
  GstSpidarSink *self = GST_SPIDAR_SINK(sink);
  SpidarSinkState *st = self->state;
  GST_OBJECT_LOCK(self);
  const SpidarSettings s = st->settings;
  GST_OBJECT_UNLOCK(self);
  {
    std::lock_guard<std::mutex> g(st->last_lock);
    st->rendered = st->zeroed = st->pointer_events = 0;
    st->warned_no_force = false;
  }
  if (s.device == GST_SPIDAR_DEVICE_RECORD && s.location.empty()) {
    GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND,
                      ("device=record needs a file to write: set location=FILE.csv."), (nullptr));
    return FALSE;
  }
  std::unique_ptr<SpidarRun> run = open_run(self, s);
  if (!run) return FALSE;
  if (!s.location.empty()) {
    run->csv = fopen(s.location.c_str(), "w");
    if (!run->csv) {
      GST_ELEMENT_ERROR(self, RESOURCE, OPEN_WRITE,
                        ("Could not open \"%s\" for writing the forces: %s.", s.location.c_str(),
                         g_strerror(errno)),
                        (nullptr));
      if (run->servo) run->servo->stop();
      return FALSE;
    }
    fputs("pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n", run->csv);
  }
  std::lock_guard<std::mutex> g(st->run_lock);
  st->run = std::move(run);
  return TRUE;
}

static gboolean gst_spidar_sink_stop(GstBaseSink *sink) {
  GstSpidarSink *self = GST_SPIDAR_SINK(sink);
  SpidarSinkState *st = self->state;
  std::unique_ptr<SpidarRun> run;
  {
    std::lock_guard<std::mutex> g(st->run_lock);
    run = std::move(st->run);
  }
  set_zero(self, "stop");
  if (!run) return TRUE;
  gboolean ok = TRUE;
  if (run->servo) {
    run->servo->stop(); /* ramps to minimum tension, sends it, joins */
    st->final_stats = run->servo->stats();
    st->have_final_stats = true;
  }
  st->final_device = run->device_name;
  if (run->csv && fclose(run->csv) != 0) {
    GST_ELEMENT_ERROR(self, RESOURCE, WRITE,
                      ("Could not finish writing the forces: %s.", g_strerror(errno)), (nullptr));
    ok = FALSE;
  }
  return ok;
}

static void post_stats(GstSpidarSink *self) {
  GstStructure *s = make_stats(self);
  gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), s));
}

static GstFlowReturn gst_spidar_sink_render(GstBaseSink *sink, GstBuffer *buf) {
  GstSpidarSink *self = GST_SPIDAR_SINK(sink);
  SpidarSinkState *st = self->state;
  SpidarRun *run = st->run.get(); /* streaming thread: start/stop are not concurrent with it */
  if (!run) return GST_FLOW_FLUSHING;

  double force_n[3] = {0, 0, 0}, torque_nm[3] = {0, 0, 0};
  const GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(buf);
  if (f) {
    for (int i = 0; i < 3; ++i) {
      if (f->valid & (GST_HAPTIC_DOF_X << i)) force_n[i] = f->force[i];
      if (f->valid & (GST_HAPTIC_DOF_RX << i)) torque_nm[i] = f->torque[i];
    }
  } else if (!st->warned_no_force) {
    st->warned_no_force = true;
    GST_WARNING_OBJECT(self,
                       "buffer without GstHapticForceMeta: zero force (is gaincontrol "
                       "upstream?)");
  }
  for (int i = 0; i < 3; ++i) {
    /* Nothing non-finite ever reaches the device or the file. */
    if (!std::isfinite(force_n[i])) force_n[i] = 0.0;
    if (!std::isfinite(torque_nm[i])) torque_nm[i] = 0.0;
  }

  if (run->servo) {
    if (const auto failure = run->servo->failure()) {
      GST_ELEMENT_ERROR(self, RESOURCE, FAILED, ("%s", failure->c_str()),
                        ("%s", run->device_name.c_str()));
      return GST_FLOW_ERROR;
    }
    const GstClockTime pts = GST_BUFFER_PTS(buf);
    run->servo->set_target(cv::Vec3d(force_n), cv::Vec3d(torque_nm),
                           GST_CLOCK_TIME_IS_VALID(pts) ? static_cast<int64_t>(pts) : -1);
  }
  remember_target(self, force_n, torque_nm);

  GST_OBJECT_LOCK(self);
  const bool pointer = st->settings.pointer;
  const guint stats_interval_ms = st->settings.stats_interval_ms;
  GST_OBJECT_UNLOCK(self);

  /* The grip pose upstream, once per rendered frame (3DOF active mode). */
  if (pointer && run->servo) {
    const spidar::GripState grip = run->servo->grip();
    if (grip.valid) {
      const cv::Vec4d q = haptic::quaternion_from_matrix(grip.orientation);
      GstHapticPointer p;
      for (int i = 0; i < 3; ++i) {
        p.position[i] = grip.position_m[i];
        p.workspace[i] = run->workspace_m[i];
      }
      for (int i = 0; i < 4; ++i) p.orientation[i] = q[i];
      p.timestamp = gst_element_get_current_running_time(GST_ELEMENT(self));
      /* FALSE only means nobody upstream uses the pointer: not an error. */
      gst_pad_push_event(GST_BASE_SINK_PAD(self), gst_haptic_pointer_event_new(&p));
      std::lock_guard<std::mutex> g(st->last_lock);
      ++st->pointer_events;
    }
  }

  {
    std::lock_guard<std::mutex> g(st->last_lock);
    ++st->rendered;
  }
  if (run->csv) {
    if (GST_BUFFER_PTS_IS_VALID(buf))
      fprintf(run->csv, "%" G_GUINT64_FORMAT, static_cast<guint64>(GST_BUFFER_PTS(buf)));
    fprintf(run->csv, ",%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", force_n[0], force_n[1], force_n[2],
            torque_nm[0], torque_nm[1], torque_nm[2]);
    if (ferror(run->csv)) {
      GST_ELEMENT_ERROR(self, RESOURCE, WRITE,
                        ("Could not write the forces: %s.", g_strerror(errno)), (nullptr));
      return GST_FLOW_ERROR;
    }
  }
  if (stats_interval_ms > 0 && run->servo) {
    const gint64 now = g_get_monotonic_time() * 1000;
    if (now - run->last_stats_ns >= static_cast<gint64>(stats_interval_ms) * 1000000) {
      run->last_stats_ns = now;
      post_stats(self);
    }
  }
  GST_LOG_OBJECT(self, "F = (%.3f, %.3f, %.3f) N at %" GST_TIME_FORMAT, force_n[0], force_n[1],
                 force_n[2], GST_TIME_ARGS(GST_BUFFER_PTS(buf)));
  return GST_FLOW_OK;
}

static gboolean gst_spidar_sink_event(GstBaseSink *sink, GstEvent *event) {
  GstSpidarSink *self = GST_SPIDAR_SINK(sink);
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_EOS:
      set_zero(self, "end of stream");
      if (self->state->run && self->state->run->csv) fflush(self->state->run->csv);
      if (self->state->run && self->state->run->servo) post_stats(self);
      break;
    case GST_EVENT_FLUSH_START:
      set_zero(self, "flush");
      break;
    default:
      break;
  }
  return GST_BASE_SINK_CLASS(gst_spidar_sink_parent_class)->event(sink, event);
}

static gboolean gst_spidar_sink_propose_allocation(GstBaseSink *, GstQuery *query) {
  /* We never touch pixels, so any layout will do: say so, and a tee in
   * front keeps video meta for the branches that need it. */
  gst_query_add_allocation_meta(query, GST_VIDEO_META_API_TYPE, nullptr);
  return TRUE;
}

static GstStateChangeReturn gst_spidar_sink_change_state(GstElement *element,
                                                         GstStateChange transition) {
  GstSpidarSink *self = GST_SPIDAR_SINK(element);
  if (transition == GST_STATE_CHANGE_PLAYING_TO_PAUSED) set_zero(self, "pause");
  return GST_ELEMENT_CLASS(gst_spidar_sink_parent_class)->change_state(element, transition);
}

static void gst_spidar_sink_finalize(GObject *object) {
  GstSpidarSink *self = GST_SPIDAR_SINK(object);
  if (self->state->run) {
    if (self->state->run->servo) self->state->run->servo->stop();
    if (self->state->run->csv) fclose(self->state->run->csv);
  }
  delete self->state;
  G_OBJECT_CLASS(gst_spidar_sink_parent_class)->finalize(object);
}

static void gst_spidar_sink_class_init(GstSpidarSinkClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseSinkClass *sink_class = GST_BASE_SINK_CLASS(klass);

  gobject_class->set_property = gst_spidar_sink_set_property;
  gobject_class->get_property = gst_spidar_sink_get_property;
  gobject_class->finalize = gst_spidar_sink_finalize;

  const auto ready = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_READY);
  const auto playing = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                                GST_PARAM_MUTABLE_PLAYING);
  g_object_class_install_property(
      gobject_class, PROP_DEVICE,
      g_param_spec_enum("device", "Device", "Which device renders the force",
                        gst_spidar_device_get_type(), DEFAULT_DEVICE, ready));
  g_object_class_install_property(
      gobject_class, PROP_LOCATION,
      g_param_spec_string("location", "Location",
                          "CSV file to record the rendered forces to (needed by device=record)",
                          nullptr, ready));
  g_object_class_install_property(
      gobject_class, PROP_FRAME,
      g_param_spec_enum("frame", "Frame", "SPIDAR-G frame preset (geometry, constants, limits)",
                        gst_spidar_frame_get_type(), DEFAULT_FRAME, ready));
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
      gobject_class, PROP_FMAX,
      g_param_spec_double("fmax", "Fmax",
                          "Largest force the device renders (N); larger targets "
                          "are scaled down, direction kept",
                          0.0, 100.0, DEFAULT_FMAX, ready));
  g_object_class_install_property(
      gobject_class, PROP_TAUMAX,
      g_param_spec_double("taumax", "Tau max", "Largest torque the device renders (N·m)", 0.0, 10.0,
                          DEFAULT_TAUMAX, ready));
  g_object_class_install_property(
      gobject_class, PROP_SMOOTHING,
      g_param_spec_double("smoothing", "Smoothing",
                          "Time over which the servo ramps to each new target (ms)", 0.0, 1000.0,
                          DEFAULT_SMOOTHING, ready));
  g_object_class_install_property(
      gobject_class, PROP_WATCHDOG,
      g_param_spec_double("watchdog", "Watchdog",
                          "No new frame for this long: force ramps to zero (ms)", 1.0, 60000.0,
                          DEFAULT_WATCHDOG, ready));
  g_object_class_install_property(
      gobject_class, PROP_STATS_INTERVAL,
      g_param_spec_uint("stats-interval", "Stats interval",
                        "Post a spidarsink-stats element message this often (ms, 0: never)", 0,
                        600000, DEFAULT_STATS_INTERVAL, playing));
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
      gobject_class, PROP_POINTER,
      g_param_spec_boolean("pointer", "Pointer",
                           "Send the grip pose upstream as a haptic-pointer event each frame", TRUE,
                           playing));
  g_object_class_install_property(
      gobject_class, PROP_QP_WEIGHTS,
      g_param_spec_enum("qp-weights", "QP weights",
                        "Weights of the tension distribution (force and torque to string "
                        "tensions)",
                        gst_spidar_qp_weights_get_type(), GST_SPIDAR_QP_ACCURATE, ready));
  g_object_class_install_property(
      gobject_class, PROP_STATS,
      g_param_spec_boxed("stats", "Statistics",
                         "Frames rendered, current target (fx..tz in N, N·m), servo rate, "
                         "jitter, overruns, QP residual, saturated strings, tensions",
                         GST_TYPE_STRUCTURE,
                         static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));

  gst_element_class_set_static_metadata(element_class, "SPIDAR-G sink", "Sink/Video/Haptic",
                                        "Renders haptic force metadata on a SPIDAR-G",
                                        "gst-haptic developers");
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  element_class->change_state = gst_spidar_sink_change_state;

  sink_class->start = gst_spidar_sink_start;
  sink_class->stop = gst_spidar_sink_stop;
  sink_class->render = gst_spidar_sink_render;
  sink_class->event = gst_spidar_sink_event;
  sink_class->propose_allocation = gst_spidar_sink_propose_allocation;

  GST_DEBUG_CATEGORY_INIT(gst_spidar_sink_debug, "spidarsink", 0, "SPIDAR-G sink");
  gst_type_mark_as_plugin_api(gst_spidar_device_get_type(), static_cast<GstPluginAPIFlags>(0));
  gst_type_mark_as_plugin_api(gst_spidar_frame_get_type(), static_cast<GstPluginAPIFlags>(0));
  gst_type_mark_as_plugin_api(gst_spidar_qp_weights_get_type(), static_cast<GstPluginAPIFlags>(0));
}

static void gst_spidar_sink_init(GstSpidarSink *self) {
  self->state = new SpidarSinkState();
  gst_base_sink_set_sync(GST_BASE_SINK(self), TRUE);
}
