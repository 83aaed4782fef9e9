/* GstHapticSink: what every force-device sink shares; the contract of the
 * vfuncs is in gsthapticsink.h, the design in README.md beside this file
 * ("Writing a sink for your device"). */
#include "gsthapticsink.h"

#include <gst/video/video.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>

/* The elements' one warn-once latch (header-only, not installed). */
#include "hapticwarn-private.h"

GST_DEBUG_CATEGORY_STATIC(gst_haptic_sink_debug);
#define GST_CAT_DEFAULT gst_haptic_sink_debug

enum {
  PROP_0,
  PROP_LOCATION,
  PROP_FMAX,
  PROP_TAU_MAX,
  PROP_POINTER,
  PROP_STATS_INTERVAL,
  PROP_STATS,
};

/* A device that has not said its limits renders gently and no torque (a
 * 3DOF device has none); a subclass sets its device's in instance init. */
#define DEFAULT_FMAX 1.0            /* N */
#define DEFAULT_TAU_MAX 0.0         /* N·m */
#define DEFAULT_STATS_INTERVAL 1000 /* ms, 0 = never */
#define FMAX_MIN 0.001              /* N: 0 would render nothing at all */

/* Under the object lock. */
struct HapticSinkSettings {
  std::string location;
  double fmax_n = DEFAULT_FMAX;
  double tau_max_nm = DEFAULT_TAU_MAX;
  bool pointer = true;
  guint stats_interval_ms = DEFAULT_STATS_INTERVAL;
};

/* The statistics snapshot, under stats_lock; that lock also orders the
 * device's lifetime against add_stats() and zero() from other threads. */
struct HapticSinkStats {
  double force_n[3] = {0, 0, 0}, torque_nm[3] = {0, 0, 0};
  guint64 rendered = 0, zeroed = 0, pointer_events = 0, clamped = 0;
  std::string device = "none";
  bool device_open = false;
  GstStructure *final_stats = nullptr; /* from the last close(), shown after stop */
};

struct HapticSinkPrivateState {
  HapticSinkSettings settings;
  /* Recursive: set_target() runs under it for a zero target and may post an
   * error, whose synchronous bus handler may read the `stats` property. */
  std::recursive_mutex stats_lock;
  HapticSinkStats stats;
  /* Between start and stop, touched only by start/stop and the streaming
   * thread, which GstBaseSink never runs at once. */
  FILE *csv = nullptr;
  bool device_named = false; /* open() called gst_haptic_sink_set_device() */
  bool no_device = false;    /* ...with NULL */
  std::string opened_device;
  gint64 last_stats_ns = 0; /* monotonic */
  GstHapticWarnOnce no_force;
  /* The stream time the last rendered frame ends (its PTS + duration, or +
   * the interval since the one before), held until then at EOS; NONE after a
   * flush or start. Streaming thread only. */
  GstClockTime last_pts = GST_CLOCK_TIME_NONE, last_end = GST_CLOCK_TIME_NONE;
};

typedef struct {
  HapticSinkPrivateState *state;
} GstHapticSinkPrivate;

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY); haptics/x-hjif"));

G_DEFINE_ABSTRACT_TYPE_WITH_PRIVATE(GstHapticSink, gst_haptic_sink, GST_TYPE_BASE_SINK)

static HapticSinkPrivateState *state_of(GstHapticSink *self) {
  return static_cast<GstHapticSinkPrivate *>(gst_haptic_sink_get_instance_private(self))->state;
}

void gst_haptic_sink_set_device(GstHapticSink *sink, const gchar *description) {
  g_return_if_fail(GST_IS_HAPTIC_SINK(sink));
  HapticSinkPrivateState *st = state_of(sink);
  st->device_named = true;
  st->no_device = description == nullptr;
  st->opened_device = description ? description : "none";
}

/* Scales v down to norm at most max, direction kept (CHAI3D's and HAPI's
 * clamp: clipping each component would turn the force). True if it did. */
static bool clamp_norm(double v[3], double max) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (n <= max) return false;
  for (int i = 0; i < 3; ++i) v[i] = max > 0 ? v[i] * (max / n) : 0.0;
  return true;
}

static const gchar *stats_name(GstHapticSink *self) {
  GstElementFactory *f = gst_element_get_factory(GST_ELEMENT(self));
  return f ? GST_OBJECT_NAME(f) : G_OBJECT_TYPE_NAME(self);
}

/* The base's fields; stats_lock held. */
static GstStructure *common_stats(GstHapticSink *self, const HapticSinkStats &s) {
  const std::string name = std::string(stats_name(self)) + "-stats";
  return gst_structure_new(name.c_str(), "device", G_TYPE_STRING, s.device.c_str(), "rendered",
                           G_TYPE_UINT64, s.rendered, "zeroed", G_TYPE_UINT64, s.zeroed,
                           "pointer-events", G_TYPE_UINT64, s.pointer_events, "clamped-targets",
                           G_TYPE_UINT64, s.clamped, "fx", G_TYPE_DOUBLE, s.force_n[0], "fy",
                           G_TYPE_DOUBLE, s.force_n[1], "fz", G_TYPE_DOUBLE, s.force_n[2], "tx",
                           G_TYPE_DOUBLE, s.torque_nm[0], "ty", G_TYPE_DOUBLE, s.torque_nm[1], "tz",
                           G_TYPE_DOUBLE, s.torque_nm[2], nullptr);
}

static GstStructure *make_stats(GstHapticSink *self) {
  HapticSinkPrivateState *st = state_of(self);
  GstHapticSinkClass *klass = GST_HAPTIC_SINK_GET_CLASS(self);
  std::lock_guard<std::recursive_mutex> g(st->stats_lock);
  GstStructure *s = common_stats(self, st->stats);
  if (st->stats.device_open) {
    if (klass->add_stats) klass->add_stats(self, s);
  } else if (st->stats.final_stats) {
    /* After stop: the device's fields as close() left them. */
    const GstStructure *f = st->stats.final_stats;
    for (gint i = 0; i < gst_structure_n_fields(f); ++i) {
      const gchar *field = gst_structure_nth_field_name(f, i);
      if (!gst_structure_has_field(s, field))
        gst_structure_set_value(s, field, gst_structure_get_value(f, field));
    }
  }
  return s;
}

static void post_stats(GstHapticSink *self) {
  gst_element_post_message(GST_ELEMENT(self),
                           gst_message_new_element(GST_OBJECT(self), make_stats(self)));
}

/* Zero force (EOS, pause, flush, stop): the device ramps there its own way. */
static void zero(GstHapticSink *self, const char *why) {
  static const double none[3] = {0, 0, 0};
  HapticSinkPrivateState *st = state_of(self);
  GST_DEBUG_OBJECT(self, "force to zero: %s", why);
  std::lock_guard<std::recursive_mutex> g(st->stats_lock);
  /* set_target() does not block (its contract), so holding the lock is
   * short; the lock keeps close() from running under it. */
  if (st->stats.device_open)
    GST_HAPTIC_SINK_GET_CLASS(self)->set_target(self, none, none, GST_CLOCK_TIME_NONE);
  for (int i = 0; i < 3; ++i) st->stats.force_n[i] = st->stats.torque_nm[i] = 0.0;
  ++st->stats.zeroed;
}

static void gst_haptic_sink_set_property(GObject *object, guint prop_id, const GValue *value,
                                         GParamSpec *pspec) {
  GstHapticSink *self = GST_HAPTIC_SINK(object);
  HapticSinkSettings &s = state_of(self)->settings;
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_LOCATION: {
      const gchar *v = g_value_get_string(value);
      s.location = v ? v : "";
      break;
    }
    case PROP_FMAX:
      s.fmax_n = g_value_get_double(value);
      break;
    case PROP_TAU_MAX:
      s.tau_max_nm = g_value_get_double(value);
      break;
    case PROP_POINTER:
      s.pointer = g_value_get_boolean(value);
      break;
    case PROP_STATS_INTERVAL:
      s.stats_interval_ms = g_value_get_uint(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_haptic_sink_get_property(GObject *object, guint prop_id, GValue *value,
                                         GParamSpec *pspec) {
  GstHapticSink *self = GST_HAPTIC_SINK(object);
  if (prop_id == PROP_STATS) {
    g_value_take_boxed(value, make_stats(self));
    return;
  }
  const HapticSinkSettings &s = state_of(self)->settings;
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_LOCATION:
      g_value_set_string(value, s.location.empty() ? nullptr : s.location.c_str());
      break;
    case PROP_FMAX:
      g_value_set_double(value, s.fmax_n);
      break;
    case PROP_TAU_MAX:
      g_value_set_double(value, s.tau_max_nm);
      break;
    case PROP_POINTER:
      g_value_set_boolean(value, s.pointer);
      break;
    case PROP_STATS_INTERVAL:
      g_value_set_uint(value, s.stats_interval_ms);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static gboolean close_device(GstHapticSink *self) {
  HapticSinkPrivateState *st = state_of(self);
  GstStructure *final_stats;
  {
    std::lock_guard<std::recursive_mutex> g(st->stats_lock);
    if (!st->stats.device_open) return TRUE;
    st->stats.device_open = false; /* no add_stats() or zero() from here on */
    final_stats = common_stats(self, st->stats);
  }
  const gboolean ok = GST_HAPTIC_SINK_GET_CLASS(self)->close(self, final_stats);
  std::lock_guard<std::recursive_mutex> g(st->stats_lock);
  if (st->stats.final_stats) gst_structure_free(st->stats.final_stats);
  st->stats.final_stats = final_stats;
  return ok;
}

static gboolean gst_haptic_sink_start(GstBaseSink *sink) {
  GstHapticSink *self = GST_HAPTIC_SINK(sink);
  HapticSinkPrivateState *st = state_of(self);
  GstHapticSinkClass *klass = GST_HAPTIC_SINK_GET_CLASS(self);
  GST_OBJECT_LOCK(self);
  const std::string location = st->settings.location;
  GST_OBJECT_UNLOCK(self);
  {
    std::lock_guard<std::recursive_mutex> g(st->stats_lock);
    HapticSinkStats &s = st->stats;
    s.rendered = s.zeroed = s.pointer_events = s.clamped = 0;
    for (int i = 0; i < 3; ++i) s.force_n[i] = s.torque_nm[i] = 0.0;
    if (s.final_stats) gst_structure_free(s.final_stats);
    s.final_stats = nullptr;
  }
  st->no_force.arm();
  st->last_stats_ns = 0;
  st->last_pts = st->last_end = GST_CLOCK_TIME_NONE;
  st->device_named = st->no_device = false;
  st->opened_device.clear();

  g_return_val_if_fail(klass->open && klass->set_target && klass->close, FALSE);
  if (!klass->open(self)) return FALSE; /* the subclass said why */
  if (!st->device_named) st->opened_device = G_OBJECT_TYPE_NAME(self);
  {
    std::lock_guard<std::recursive_mutex> g(st->stats_lock);
    st->stats.device = st->opened_device;
    st->stats.device_open = !st->no_device;
  }

  if (st->no_device && location.empty()) {
    GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND,
                      ("With no device to render on, the forces can only be recorded: set "
                       "location=FILE.csv."),
                      ("%s opened no device", GST_ELEMENT_NAME(self)));
    return FALSE;
  }
  if (!location.empty()) {
    st->csv = fopen(location.c_str(), "w");
    if (!st->csv) {
      GST_ELEMENT_ERROR(self, RESOURCE, OPEN_WRITE,
                        ("Could not open \"%s\" for writing the forces: %s.", location.c_str(),
                         g_strerror(errno)),
                        (nullptr));
      close_device(self);
      return FALSE;
    }
    /* pts_ns is -1 for a buffer without a PTS: never an empty field, and
     * never a time of another clock passed off as the buffer's. */
    fputs("pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n", st->csv);
  }
  GST_INFO_OBJECT(self, "rendering on %s%s%s", st->opened_device.c_str(),
                  st->csv ? ", recording to " : "", st->csv ? location.c_str() : "");
  return TRUE;
}

static gboolean gst_haptic_sink_stop(GstBaseSink *sink) {
  GstHapticSink *self = GST_HAPTIC_SINK(sink);
  HapticSinkPrivateState *st = state_of(self);
  zero(self, "stop");
  gboolean ok = close_device(self);
  if (st->csv && fclose(st->csv) != 0) {
    GST_ELEMENT_ERROR(self, RESOURCE, WRITE,
                      ("Could not finish writing the forces: %s.", g_strerror(errno)), (nullptr));
    ok = FALSE;
  }
  st->csv = nullptr;
  return ok;
}

/* The force meta's valid components, non-finite ones as 0; false when the
 * buffer carries none. */
static bool read_force(GstBuffer *buf, double force_n[3], double torque_nm[3]) {
  for (int i = 0; i < 3; ++i) force_n[i] = torque_nm[i] = 0.0;
  const GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(buf);
  if (!f) return false;
  for (int i = 0; i < 3; ++i) {
    if ((f->valid & (GST_HAPTIC_DOF_X << i)) && std::isfinite(f->force[i]))
      force_n[i] = f->force[i];
    if ((f->valid & (GST_HAPTIC_DOF_RX << i)) && std::isfinite(f->torque[i]))
      torque_nm[i] = f->torque[i];
  }
  return true;
}

static GstFlowReturn gst_haptic_sink_render(GstBaseSink *sink, GstBuffer *buf) {
  GstHapticSink *self = GST_HAPTIC_SINK(sink);
  HapticSinkPrivateState *st = state_of(self);
  GstHapticSinkClass *klass = GST_HAPTIC_SINK_GET_CLASS(self);
  GST_OBJECT_LOCK(self);
  const double fmax_n = st->settings.fmax_n, tau_max_nm = st->settings.tau_max_nm;
  const bool pointer = st->settings.pointer;
  const guint stats_interval_ms = st->settings.stats_interval_ms;
  GST_OBJECT_UNLOCK(self);

  double force_n[3], torque_nm[3];
  if (!read_force(buf, force_n, torque_nm))
    GST_HAPTIC_WARN_ONCE(st->no_force, self, STREAM, FORMAT,
                         ("The video carries no haptic force, so zero force is rendered: put "
                          "gaincontrol upstream of %s.",
                          GST_ELEMENT_NAME(self)),
                         ("buffer without GstHapticForceMeta"));
  const bool clamped_f = clamp_norm(force_n, fmax_n);
  const bool clamped_t = clamp_norm(torque_nm, tau_max_nm);
  const GstClockTime pts = GST_BUFFER_PTS(buf);
  if (GST_CLOCK_TIME_IS_VALID(pts)) {
    const GstClockTime dur = GST_BUFFER_DURATION(buf);
    if (GST_CLOCK_TIME_IS_VALID(dur))
      st->last_end = pts + dur;
    else if (GST_CLOCK_TIME_IS_VALID(st->last_pts) && pts > st->last_pts)
      st->last_end = pts + (pts - st->last_pts);
    else
      st->last_end = GST_CLOCK_TIME_NONE;
    st->last_pts = pts;
  }

  /* Start and stop never run beside render, so device_open is stable here. */
  const bool device = !st->no_device;
  if (device) {
    const GstFlowReturn ret = klass->set_target(self, force_n, torque_nm, pts);
    if (ret != GST_FLOW_OK) return ret; /* the subclass posted its error */
  }

  /* The grip pose upstream, once per rendered frame (3DOF active mode). */
  bool pointed = false;
  if (device && pointer && klass->get_pointer) {
    GstHapticPointer p = {};
    if (klass->get_pointer(self, &p)) {
      p.timestamp = gst_element_get_current_running_time(GST_ELEMENT(self));
      /* FALSE only means nobody upstream uses the pointer: not an error. */
      gst_pad_push_event(GST_BASE_SINK_PAD(self), gst_haptic_pointer_event_new(&p));
      pointed = true;
    }
  }

  {
    std::lock_guard<std::recursive_mutex> g(st->stats_lock);
    HapticSinkStats &s = st->stats;
    for (int i = 0; i < 3; ++i) {
      s.force_n[i] = force_n[i];
      s.torque_nm[i] = torque_nm[i];
    }
    ++s.rendered;
    if (pointed) ++s.pointer_events;
    if (clamped_f || clamped_t) ++s.clamped;
  }

  if (st->csv) {
    const gint64 pts_ns = GST_CLOCK_TIME_IS_VALID(pts) ? static_cast<gint64>(pts) : -1;
    fprintf(st->csv, "%" G_GINT64_FORMAT ",%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", pts_ns, force_n[0],
            force_n[1], force_n[2], torque_nm[0], torque_nm[1], torque_nm[2]);
    if (ferror(st->csv)) {
      GST_ELEMENT_ERROR(self, RESOURCE, WRITE,
                        ("Could not write the forces: %s.", g_strerror(errno)), (nullptr));
      return GST_FLOW_ERROR;
    }
  }
  if (stats_interval_ms > 0) {
    const gint64 now_ns = g_get_monotonic_time() * 1000;
    if (now_ns - st->last_stats_ns >= static_cast<gint64>(stats_interval_ms) * 1000000) {
      st->last_stats_ns = now_ns;
      post_stats(self);
    }
  }
  GST_LOG_OBJECT(self, "F = (%.3f, %.3f, %.3f) N at %" GST_TIME_FORMAT, force_n[0], force_n[1],
                 force_n[2], GST_TIME_ARGS(pts));
  return GST_FLOW_OK;
}

/* At EOS the last frame's force is still the picture's until that frame
 * ends: wait for its end on the clock (GstBaseSink's own EOS wait comes only
 * after this handler) before zeroing. gst_base_sink_wait() is the base
 * class's wait for a subclass's ::event at EOS (its documentation); a flush
 * or a state change to READY ends it early. Without sync, at once. */
static void hold_last_frame(GstHapticSink *self) {
  HapticSinkPrivateState *st = state_of(self);
  GstBaseSink *base = GST_BASE_SINK(self);
  if (!GST_CLOCK_TIME_IS_VALID(st->last_end) || !gst_base_sink_get_sync(base)) return;
  const GstClockTime end =
      gst_segment_to_running_time(&base->segment, GST_FORMAT_TIME, st->last_end);
  if (!GST_CLOCK_TIME_IS_VALID(end)) return;
  GST_DEBUG_OBJECT(self, "holding the last frame's force until %" GST_TIME_FORMAT,
                   GST_TIME_ARGS(st->last_end));
  gst_base_sink_wait(base, end, nullptr);
}

static gboolean gst_haptic_sink_event(GstBaseSink *sink, GstEvent *event) {
  GstHapticSink *self = GST_HAPTIC_SINK(sink);
  HapticSinkPrivateState *st = state_of(self);
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_EOS: {
      hold_last_frame(self);
      zero(self, "end of stream");
      if (st->csv) fflush(st->csv);
      GST_OBJECT_LOCK(self);
      const bool post = st->settings.stats_interval_ms > 0;
      GST_OBJECT_UNLOCK(self);
      if (post) post_stats(self);
      break;
    }
    case GST_EVENT_FLUSH_START:
      zero(self, "flush");
      st->last_pts = st->last_end = GST_CLOCK_TIME_NONE;
      break;
    case GST_EVENT_FLUSH_STOP:
      st->no_force.arm(); /* a new stream segment: say it again if it still lacks force */
      break;
    default:
      break;
  }
  return GST_BASE_SINK_CLASS(gst_haptic_sink_parent_class)->event(sink, event);
}

static gboolean gst_haptic_sink_propose_allocation(GstBaseSink *, GstQuery *query) {
  /* No pixel is ever read, so any layout will do: say so, and a tee in
   * front keeps video meta for the branches that need it. */
  gst_query_add_allocation_meta(query, GST_VIDEO_META_API_TYPE, nullptr);
  return TRUE;
}

static GstStateChangeReturn gst_haptic_sink_change_state(GstElement *element,
                                                         GstStateChange transition) {
  if (transition == GST_STATE_CHANGE_PLAYING_TO_PAUSED) zero(GST_HAPTIC_SINK(element), "pause");
  return GST_ELEMENT_CLASS(gst_haptic_sink_parent_class)->change_state(element, transition);
}

static void gst_haptic_sink_finalize(GObject *object) {
  HapticSinkPrivateState *st = state_of(GST_HAPTIC_SINK(object));
  if (st->csv) fclose(st->csv);
  if (st->stats.final_stats) gst_structure_free(st->stats.final_stats);
  delete st;
  G_OBJECT_CLASS(gst_haptic_sink_parent_class)->finalize(object);
}

static void gst_haptic_sink_class_init(GstHapticSinkClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseSinkClass *sink_class = GST_BASE_SINK_CLASS(klass);

  gobject_class->set_property = gst_haptic_sink_set_property;
  gobject_class->get_property = gst_haptic_sink_get_property;
  gobject_class->finalize = gst_haptic_sink_finalize;

  const auto ready = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_READY);
  const auto playing = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                                GST_PARAM_MUTABLE_PLAYING);
  g_object_class_install_property(
      gobject_class, PROP_LOCATION,
      g_param_spec_string("location", "Location",
                          "CSV file to record the rendered forces to, one row per buffer: "
                          "pts_ns (-1: no PTS),fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm",
                          nullptr, ready));
  g_object_class_install_property(
      gobject_class, PROP_FMAX,
      g_param_spec_double("fmax", "Fmax",
                          "Largest force the device renders (N); larger targets are scaled "
                          "down, direction kept",
                          FMAX_MIN, 100.0, DEFAULT_FMAX, ready));
  g_object_class_install_property(
      gobject_class, PROP_TAU_MAX,
      g_param_spec_double("tau-max", "Tau max",
                          "Largest torque the device renders (N·m); larger targets are scaled "
                          "down, direction kept; 0: no torque",
                          0.0, 10.0, DEFAULT_TAU_MAX, ready));
  g_object_class_install_property(
      gobject_class, PROP_POINTER,
      g_param_spec_boolean("pointer", "Pointer",
                           "Send the device's grip pose upstream as a haptic-pointer event each "
                           "frame (when the device reads one)",
                           TRUE, playing));
  g_object_class_install_property(
      gobject_class, PROP_STATS_INTERVAL,
      g_param_spec_uint("stats-interval", "Stats interval",
                        "Post the stats as an element message \"<element>-stats\" this often "
                        "(ms, 0: never)",
                        0, 600000, DEFAULT_STATS_INTERVAL, playing));
  g_object_class_install_property(
      gobject_class, PROP_STATS,
      g_param_spec_boxed("stats", "Statistics",
                         "Frames rendered and zeroed, pointer events, clamped targets, the "
                         "current force (fx..tz in N, N·m), the device, and the device's own",
                         GST_TYPE_STRUCTURE,
                         static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));

  gst_element_class_add_static_pad_template(element_class, &sink_template);
  element_class->change_state = gst_haptic_sink_change_state;

  sink_class->start = gst_haptic_sink_start;
  sink_class->stop = gst_haptic_sink_stop;
  sink_class->render = gst_haptic_sink_render;
  sink_class->event = gst_haptic_sink_event;
  sink_class->propose_allocation = gst_haptic_sink_propose_allocation;

  GST_DEBUG_CATEGORY_INIT(gst_haptic_sink_debug, "hapticsink", 0, "haptic sink base class");
}

static void gst_haptic_sink_init(GstHapticSink *self) {
  static_cast<GstHapticSinkPrivate *>(gst_haptic_sink_get_instance_private(self))->state =
      new HapticSinkPrivateState();
  /* The hand should feel the motion when the eye sees it. */
  gst_base_sink_set_sync(GST_BASE_SINK(self), TRUE);
}
