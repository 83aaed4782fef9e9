/* hjifsink: a GstHapticSink whose "device" is an MPEG-I Haptics file.
 *
 * The base takes each buffer's force meta, applies fmax and tau-max and hands
 * the target to set_target(); this sink keeps (stream time, force, torque)
 * and writes the track at stop (src/hjif, from_track), so nothing is lost at
 * EOS. fmax and tau-max are also the track's full scales (the amplitudes are
 * force / fmax). `location` overrides the base's CSV location: here it names
 * the track, .hjif (JSON) or .hmpg (binary). sync=false by default: a file
 * needs no clock.
 *
 *   gst-launch-1.0 ... ! gaincontrol ! hjifsink location=clip.hjif fmax=4
 */
#include "gsthjifsink.h"

#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "hjif/hjif.h"

GST_DEBUG_CATEGORY_STATIC(gst_hjif_sink_debug);
#define GST_CAT_DEFAULT gst_hjif_sink_debug

enum { PROP_0, PROP_LOCATION, PROP_CURVE };

struct _GstHjifSink {
  GstHapticSink parent;
  /* Settings (object lock). */
  gchar *location;
  gint curve; /* haptic::hjif::CurveType */
  /* The track (lock: track_lock; set_target may run beside a zeroing call). */
  std::mutex *track_lock;
  std::vector<haptic::hjif::Sample> *samples;
};

G_DEFINE_TYPE(GstHjifSink, gst_hjif_sink, GST_TYPE_HAPTIC_SINK)
GST_ELEMENT_REGISTER_DEFINE(hjifsink, "hjifsink", GST_RANK_NONE, GST_TYPE_HJIF_SINK)

static bool extension_ok(const char *loc) {
  std::string s(loc);
  if (s.size() < 5) return false;
  std::string e = s.substr(s.size() - 5);
  for (char &c : e) c = char(g_ascii_tolower(c));
  return e == ".hjif" || e == ".hmpg";
}

static gboolean gst_hjif_sink_open(GstHapticSink *sink) {
  GstHjifSink *self = GST_HJIF_SINK(sink);
  GST_OBJECT_LOCK(self);
  std::string loc = self->location ? self->location : "";
  GST_OBJECT_UNLOCK(self);
  if (loc.empty()) {
    GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND,
                      ("No track to write: set location to a .hjif or .hmpg file."), (nullptr));
    return FALSE;
  }
  if (!extension_ok(loc.c_str())) {
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS,
                      ("location \"%s\" must end in .hjif (JSON) or .hmpg (binary).", loc.c_str()),
                      (nullptr));
    return FALSE;
  }
  /* Fail now, not after the whole video, when the file cannot be written. */
  FILE *f = std::fopen(loc.c_str(), "wb");
  if (!f) {
    GST_ELEMENT_ERROR(self, RESOURCE, OPEN_WRITE,
                      ("Could not open \"%s\" for writing: %s.", loc.c_str(), g_strerror(errno)),
                      (nullptr));
    return FALSE;
  }
  std::fclose(f);
  {
    std::lock_guard<std::mutex> g(*self->track_lock);
    self->samples->clear();
    self->samples->reserve(1 << 16);
  }
  gchar *desc = g_strdup_printf("MPEG-I Haptics track %s", loc.c_str());
  gst_haptic_sink_set_device(sink, desc);
  g_free(desc);
  return TRUE;
}

static GstFlowReturn gst_hjif_sink_set_target(GstHapticSink *sink, const gdouble force_n[3],
                                              const gdouble torque_nm[3], GstClockTime pts) {
  GstHjifSink *self = GST_HJIF_SINK(sink);
  if (!GST_CLOCK_TIME_IS_VALID(pts)) return GST_FLOW_OK; /* a zeroing call, or no time */
  /* Stream time: ms from the stream's start, as the track's positions are. */
  GstBaseSink *bs = GST_BASE_SINK(sink);
  guint64 st = gst_segment_to_stream_time(&bs->segment, GST_FORMAT_TIME, pts);
  if (!GST_CLOCK_TIME_IS_VALID(st)) st = pts;
  haptic::hjif::Sample s;
  s.t_ms = int64_t((st + GST_MSECOND / 2) / GST_MSECOND);
  for (int i = 0; i < 3; ++i) {
    s.force_n[size_t(i)] = force_n[i];
    s.torque_nm[size_t(i)] = torque_nm[i];
  }
  std::lock_guard<std::mutex> g(*self->track_lock);
  self->samples->push_back(s);
  return GST_FLOW_OK;
}

static void gst_hjif_sink_add_stats(GstHapticSink *sink, GstStructure *stats) {
  GstHjifSink *self = GST_HJIF_SINK(sink);
  std::lock_guard<std::mutex> g(*self->track_lock);
  gst_structure_set(stats, "samples", G_TYPE_UINT64, guint64(self->samples->size()), nullptr);
}

static gboolean gst_hjif_sink_close(GstHapticSink *sink, GstStructure *final_stats) {
  GstHjifSink *self = GST_HJIF_SINK(sink);
  gdouble fmax = 1.0, tau_max = 0.0;
  g_object_get(self, "fmax", &fmax, "tau-max", &tau_max, nullptr);
  GST_OBJECT_LOCK(self);
  std::string loc = self->location ? self->location : "";
  const gint curve = self->curve;
  GST_OBJECT_UNLOCK(self);
  std::vector<haptic::hjif::Sample> samples;
  {
    std::lock_guard<std::mutex> g(*self->track_lock);
    samples.swap(*self->samples);
  }
  haptic::hjif::TrackOptions o;
  o.fmax_n = fmax;
  o.tau_max_nm = tau_max;
  o.torque = tau_max > 0.0;
  o.curve = haptic::hjif::CurveType(curve);
  GDateTime *now = g_date_time_new_now_utc();
  gchar *date = g_date_time_format(now, "%Y-%m-%d");
  o.date = date;
  g_free(date);
  g_date_time_unref(now);
  const haptic::hjif::Experience e = haptic::hjif::from_track(samples, o);
  std::string err;
  const bool ok = haptic::hjif::write_file(loc, e, &err);
  gst_structure_set(final_stats, "samples", G_TYPE_UINT64, guint64(samples.size()), nullptr);
  if (!ok) {
    GST_ELEMENT_ERROR(self, RESOURCE, WRITE, ("Could not write the track: %s.", err.c_str()),
                      (nullptr));
    return FALSE;
  }
  GST_INFO_OBJECT(self, "wrote %zu samples to %s", samples.size(), loc.c_str());
  return TRUE;
}

static GType gst_hjif_curve_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {int(haptic::hjif::CurveType::Linear), "Linear between keyframes", "linear"},
      {int(haptic::hjif::CurveType::Cubic), "Cubic through the keyframes", "cubic"},
      {int(haptic::hjif::CurveType::Unknown), "Hold each keyframe (curve_type Unknown)", "hold"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstHjifCurve", values));
  return GType(id);
}

static void gst_hjif_sink_set_property(GObject *object, guint prop_id, const GValue *value,
                                       GParamSpec *pspec) {
  GstHjifSink *self = GST_HJIF_SINK(object);
  switch (prop_id) {
    case PROP_LOCATION:
      GST_OBJECT_LOCK(self);
      g_free(self->location);
      self->location = g_value_dup_string(value);
      GST_OBJECT_UNLOCK(self);
      break;
    case PROP_CURVE:
      GST_OBJECT_LOCK(self);
      self->curve = g_value_get_enum(value);
      GST_OBJECT_UNLOCK(self);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
  }
}

static void gst_hjif_sink_get_property(GObject *object, guint prop_id, GValue *value,
                                       GParamSpec *pspec) {
  GstHjifSink *self = GST_HJIF_SINK(object);
  switch (prop_id) {
    case PROP_LOCATION:
      GST_OBJECT_LOCK(self);
      g_value_set_string(value, self->location);
      GST_OBJECT_UNLOCK(self);
      break;
    case PROP_CURVE:
      GST_OBJECT_LOCK(self);
      g_value_set_enum(value, self->curve);
      GST_OBJECT_UNLOCK(self);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
  }
}

static void gst_hjif_sink_finalize(GObject *object) {
  GstHjifSink *self = GST_HJIF_SINK(object);
  g_free(self->location);
  delete self->samples;
  delete self->track_lock;
  G_OBJECT_CLASS(gst_hjif_sink_parent_class)->finalize(object);
}

static void gst_hjif_sink_class_init(GstHjifSinkClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstHapticSinkClass *haptic_class = GST_HAPTIC_SINK_CLASS(klass);
  gobject_class->set_property = gst_hjif_sink_set_property;
  gobject_class->get_property = gst_hjif_sink_get_property;
  gobject_class->finalize = gst_hjif_sink_finalize;
  /* The base's CSV location, overridden: here it names the track. */
  g_object_class_override_property(gobject_class, PROP_LOCATION, "location");
  g_object_class_install_property(
      gobject_class, PROP_CURVE,
      g_param_spec_enum(
          "curve", "Curve", "The band's curve_type, how players interpolate",
          gst_hjif_curve_get_type(), int(haptic::hjif::CurveType::Linear),
          GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  haptic_class->open = gst_hjif_sink_open;
  haptic_class->set_target = gst_hjif_sink_set_target;
  haptic_class->add_stats = gst_hjif_sink_add_stats;
  haptic_class->close = gst_hjif_sink_close;
  gst_element_class_set_static_metadata(
      element_class, "MPEG-I Haptics track sink", "Sink/Video/Haptic",
      "Writes haptic force metadata as an MPEG-I Haptics track (.hjif or .hmpg)",
      "gst-haptic developers");
  GST_DEBUG_CATEGORY_INIT(gst_hjif_sink_debug, "hjifsink", 0, "MPEG-I Haptics track sink");
}

static void gst_hjif_sink_init(GstHjifSink *self) {
  self->location = nullptr;
  self->curve = int(haptic::hjif::CurveType::Linear);
  self->track_lock = new std::mutex;
  self->samples = new std::vector<haptic::hjif::Sample>;
  g_object_set(self, "sync", FALSE, nullptr);
}
