/**
 * SECTION:element-spidarsink
 * @title: spidarsink
 *
 * Renders the #GstHapticForceMeta of each video buffer on a SPIDAR-G, at the
 * buffer's time on the pipeline clock (sync=true), so the hand feels the
 * motion when the eye sees it. Components not marked valid are zero; a buffer
 * without force renders zero force.
 *
 * device=sim drives a simulated SPIDAR-G; device=record drives none and writes
 * one CSV row per rendered buffer to location, with the header
 * `pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm`. With device=sim, location
 * records as well. Force goes to zero on EOS, pause, flush and stop.
 *
 * The sink answers the allocation query with GstVideoMeta, so a tee in front
 * of it keeps offering video meta to the other branch.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball num-buffers=90 ! featuretrack \
 *     ! flowvelocity ! gaincontrol ! spidarsink device=record location=force.csv
 * ]|
 */
#include "gstspidarsink.h"

#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>

GST_DEBUG_CATEGORY_STATIC(gst_spidar_sink_debug);
#define GST_CAT_DEFAULT gst_spidar_sink_debug

enum { PROP_0, PROP_DEVICE, PROP_LOCATION, PROP_STATS };

#define DEFAULT_DEVICE GST_SPIDAR_DEVICE_SIM

struct SpidarSinkState {
  std::mutex lock;  // guards target and counters against property reads
  double force_n[3] = {0, 0, 0};
  double torque_nm[3] = {0, 0, 0};
  guint64 rendered = 0;
  guint64 zeroed = 0;
  FILE *csv = nullptr;
};

struct _GstSpidarSink {
  GstBaseSink parent;
  GstSpidarDevice device; /* under the object lock */
  gchar *location;
  SpidarSinkState *state;
};

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));

G_DEFINE_TYPE(GstSpidarSink, gst_spidar_sink, GST_TYPE_BASE_SINK)
GST_ELEMENT_REGISTER_DEFINE(spidarsink, "spidarsink", GST_RANK_NONE, GST_TYPE_SPIDAR_SINK)

static GType gst_spidar_device_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_SPIDAR_DEVICE_SIM, "Simulated SPIDAR-G", "sim"},
      {GST_SPIDAR_DEVICE_RECORD, "No device: record the forces to location (CSV)", "record"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstSpidarDevice", values));
  return id;
}

/* The device target: what the strings are asked to render now. */
static void set_target(GstSpidarSink *self, const double force_n[3], const double torque_nm[3]) {
  std::lock_guard<std::mutex> g(self->state->lock);
  for (int i = 0; i < 3; ++i) {
    self->state->force_n[i] = force_n[i];
    self->state->torque_nm[i] = torque_nm[i];
  }
}

static void set_zero(GstSpidarSink *self, const char *why) {
  static const double zero[3] = {0, 0, 0};
  GST_DEBUG_OBJECT(self, "force to zero: %s", why);
  set_target(self, zero, zero);
  std::lock_guard<std::mutex> g(self->state->lock);
  ++self->state->zeroed;
}

static GstStructure *make_stats(GstSpidarSink *self) {
  std::lock_guard<std::mutex> g(self->state->lock);
  const SpidarSinkState *st = self->state;
  return gst_structure_new("spidarsink-stats", "rendered", G_TYPE_UINT64, st->rendered, "zeroed",
                           G_TYPE_UINT64, st->zeroed, "fx", G_TYPE_DOUBLE, st->force_n[0], "fy",
                           G_TYPE_DOUBLE, st->force_n[1], "fz", G_TYPE_DOUBLE, st->force_n[2], "tx",
                           G_TYPE_DOUBLE, st->torque_nm[0], "ty", G_TYPE_DOUBLE, st->torque_nm[1],
                           "tz", G_TYPE_DOUBLE, st->torque_nm[2], nullptr);
}

static void gst_spidar_sink_set_property(GObject *object, guint prop_id, const GValue *value,
                                         GParamSpec *pspec) {
  GstSpidarSink *self = GST_SPIDAR_SINK(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_DEVICE:
      self->device = static_cast<GstSpidarDevice>(g_value_get_enum(value));
      break;
    case PROP_LOCATION:
      g_free(self->location);
      self->location = g_value_dup_string(value);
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
  switch (prop_id) {
    case PROP_DEVICE:
      GST_OBJECT_LOCK(self);
      g_value_set_enum(value, self->device);
      GST_OBJECT_UNLOCK(self);
      break;
    case PROP_LOCATION:
      GST_OBJECT_LOCK(self);
      g_value_set_string(value, self->location);
      GST_OBJECT_UNLOCK(self);
      break;
    case PROP_STATS:
      g_value_take_boxed(value, make_stats(self));
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
}

static gboolean gst_spidar_sink_start(GstBaseSink *sink) {
  GstSpidarSink *self = GST_SPIDAR_SINK(sink);
  GST_OBJECT_LOCK(self);
  const GstSpidarDevice device = self->device;
  gchar *location = g_strdup(self->location);
  GST_OBJECT_UNLOCK(self);

  {
    std::lock_guard<std::mutex> g(self->state->lock);
    self->state->rendered = 0;
    self->state->zeroed = 0;
  }
  gboolean ok = TRUE;
  if (device == GST_SPIDAR_DEVICE_RECORD && (!location || !*location)) {
    GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND,
                      ("device=record needs a file to write: set location=FILE.csv."), (nullptr));
    ok = FALSE;
  } else if (location && *location) {
    self->state->csv = fopen(location, "w");
    if (!self->state->csv) {
      GST_ELEMENT_ERROR(
          self, RESOURCE, OPEN_WRITE,
          ("Could not open \"%s\" for writing the forces: %s.", location, g_strerror(errno)),
          (nullptr));
      ok = FALSE;
    } else {
      fputs("pts_ns,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n", self->state->csv);
    }
  }
  g_free(location);
  set_zero(self, "start");
  return ok;
}

static gboolean gst_spidar_sink_stop(GstBaseSink *sink) {
  GstSpidarSink *self = GST_SPIDAR_SINK(sink);
  set_zero(self, "stop");
  gboolean ok = TRUE;
  if (self->state->csv) {
    if (fclose(self->state->csv) != 0) {
      GST_ELEMENT_ERROR(self, RESOURCE, WRITE,
                        ("Could not finish writing the forces: %s.", g_strerror(errno)), (nullptr));
      ok = FALSE;
    }
    self->state->csv = nullptr;
  }
  return ok;
}

static GstFlowReturn gst_spidar_sink_render(GstBaseSink *sink, GstBuffer *buf) {
  GstSpidarSink *self = GST_SPIDAR_SINK(sink);
  double force_n[3] = {0, 0, 0}, torque_nm[3] = {0, 0, 0};
  const GstHapticForceMeta *f = gst_buffer_get_haptic_force_meta(buf);
  if (f) {
    for (int i = 0; i < 3; ++i) {
      if (f->valid & (GST_HAPTIC_DOF_X << i)) force_n[i] = f->force[i];
      if (f->valid & (GST_HAPTIC_DOF_RX << i)) torque_nm[i] = f->torque[i];
    }
  }
  for (int i = 0; i < 3; ++i) {
    /* Nothing non-finite ever reaches the device. */
    if (!std::isfinite(force_n[i])) force_n[i] = 0.0;
    if (!std::isfinite(torque_nm[i])) torque_nm[i] = 0.0;
  }
  set_target(self, force_n, torque_nm);
  {
    std::lock_guard<std::mutex> g(self->state->lock);
    ++self->state->rendered;
  }
  if (self->state->csv) {
    if (GST_BUFFER_PTS_IS_VALID(buf))
      fprintf(self->state->csv, "%" G_GUINT64_FORMAT, static_cast<guint64>(GST_BUFFER_PTS(buf)));
    fprintf(self->state->csv, ",%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", force_n[0], force_n[1],
            force_n[2], torque_nm[0], torque_nm[1], torque_nm[2]);
    if (ferror(self->state->csv)) {
      GST_ELEMENT_ERROR(self, RESOURCE, WRITE,
                        ("Could not write the forces: %s.", g_strerror(errno)), (nullptr));
      return GST_FLOW_ERROR;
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
      if (self->state->csv) fflush(self->state->csv);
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
  if (self->state->csv) fclose(self->state->csv);
  delete self->state;
  g_free(self->location);
  G_OBJECT_CLASS(gst_spidar_sink_parent_class)->finalize(object);
}

static void gst_spidar_sink_class_init(GstSpidarSinkClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseSinkClass *sink_class = GST_BASE_SINK_CLASS(klass);

  gobject_class->set_property = gst_spidar_sink_set_property;
  gobject_class->get_property = gst_spidar_sink_get_property;
  gobject_class->finalize = gst_spidar_sink_finalize;

  g_object_class_install_property(
      gobject_class, PROP_DEVICE,
      g_param_spec_enum("device", "Device", "Which device renders the force",
                        gst_spidar_device_get_type(), DEFAULT_DEVICE,
                        static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                                 GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_LOCATION,
      g_param_spec_string("location", "Location",
                          "CSV file to record the rendered forces to (needed by device=record)",
                          nullptr,
                          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                                   GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_STATS,
      g_param_spec_boxed("stats", "Statistics",
                         "Buffers rendered, times zeroed, and the current target: fx, fy, fz "
                         "(N), tx, ty, tz (N·m)",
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
}

static void gst_spidar_sink_init(GstSpidarSink *self) {
  self->device = DEFAULT_DEVICE;
  self->location = nullptr;
  self->state = new SpidarSinkState();
  gst_base_sink_set_sync(GST_BASE_SINK(self), TRUE);
}
