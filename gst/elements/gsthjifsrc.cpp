/* hjifsrc: reads an MPEG-I Haptics track at start and pushes one empty
 * buffer per output time, each with a GstHapticForceMeta (force, and torque
 * when the track has it), on caps `haptics/x-hjif`. The output times are the
 * track's keyframe times (rate=0, the default) or a fixed rate; the value at
 * each is the track's curve evaluated there (src/hjif, AxisCurve::at).
 * PTS = the time in the track, DURATION to the next one; the sink syncs each
 * buffer to the pipeline clock, so beside `filesrc ! decodebin ! videosink`
 * the force is felt when the frame of the same time is shown. Seekable in
 * TIME: a seek starts at the first output time ≥ the segment's start.
 *
 *   gst-launch-1.0 filesrc location=clip.mp4 ! decodebin ! autovideosink \
 *       hjifsrc location=clip.hjif ! spidarsink
 */
#include "gsthjifsrc.h"

#include <gst/haptic/hapticmeta.h>

#include <algorithm>
#include <mutex>
#include <string>

#include "hjif/hjif.h"

GST_DEBUG_CATEGORY_STATIC(gst_hjif_src_debug);
#define GST_CAT_DEFAULT gst_hjif_src_debug

enum { PROP_0, PROP_LOCATION, PROP_RATE };

struct _GstHjifSrc {
  GstBaseSrc parent;
  gchar *location; /* object lock */
  guint rate_hz;   /* object lock; 0: the keyframe times */
  /* Streaming state (the stream lock, start/stop). */
  haptic::hjif::Playback *track;
  guint64 next; /* index of the next output time */
  guint rate_now;
};

G_DEFINE_TYPE(GstHjifSrc, gst_hjif_src, GST_TYPE_BASE_SRC)
GST_ELEMENT_REGISTER_DEFINE(hjifsrc, "hjifsrc", GST_RANK_NONE, GST_TYPE_HJIF_SRC)

static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS("haptics/x-hjif"));

/* Output time i, in ms; false past the end. */
static bool output_time(GstHjifSrc *self, guint64 i, int64_t *t_ms) {
  const haptic::hjif::Playback &p = *self->track;
  if (p.times_ms.empty()) return false;
  if (self->rate_now == 0) {
    if (i >= p.times_ms.size()) return false;
    *t_ms = p.times_ms[i];
    return true;
  }
  const int64_t t = int64_t(i * 1000 / self->rate_now);
  if (t > p.duration_ms()) return false;
  *t_ms = t;
  return true;
}

static guint64 first_index_at(GstHjifSrc *self, GstClockTime start) {
  const int64_t ms = int64_t((start + GST_MSECOND - 1) / GST_MSECOND);
  const haptic::hjif::Playback &p = *self->track;
  if (self->rate_now == 0)
    return guint64(std::lower_bound(p.times_ms.begin(), p.times_ms.end(), ms) - p.times_ms.begin());
  return guint64((ms * int64_t(self->rate_now) + 999) / 1000);
}

static gboolean gst_hjif_src_start(GstBaseSrc *src) {
  GstHjifSrc *self = GST_HJIF_SRC(src);
  GST_OBJECT_LOCK(self);
  std::string loc = self->location ? self->location : "";
  self->rate_now = self->rate_hz;
  GST_OBJECT_UNLOCK(self);
  if (loc.empty()) {
    GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND,
                      ("No track to play: set location to a .hjif or .hmpg file."), (nullptr));
    return FALSE;
  }
  haptic::hjif::Experience e;
  std::string err;
  if (!haptic::hjif::read_file(loc, &e, &err) || !haptic::hjif::to_playback(e, self->track, &err)) {
    GST_ELEMENT_ERROR(self, RESOURCE, READ, ("Could not play the track: %s.", err.c_str()),
                      (nullptr));
    return FALSE;
  }
  self->next = 0;
  GST_INFO_OBJECT(self, "%s: %zu output times over %" G_GINT64_FORMAT " ms", loc.c_str(),
                  self->track->times_ms.size(), self->track->duration_ms());
  return TRUE;
}

static gboolean gst_hjif_src_stop(GstBaseSrc *src) {
  GstHjifSrc *self = GST_HJIF_SRC(src);
  *self->track = haptic::hjif::Playback();
  self->next = 0;
  return TRUE;
}

static gboolean gst_hjif_src_is_seekable(GstBaseSrc *) {
  return TRUE;
}

static gboolean gst_hjif_src_do_seek(GstBaseSrc *src, GstSegment *segment) {
  GstHjifSrc *self = GST_HJIF_SRC(src);
  if (segment->format != GST_FORMAT_TIME) return FALSE;
  self->next = first_index_at(self, segment->start);
  segment->time = segment->start;
  segment->position = segment->start;
  return TRUE;
}

static gboolean gst_hjif_src_query(GstBaseSrc *src, GstQuery *query) {
  GstHjifSrc *self = GST_HJIF_SRC(src);
  if (GST_QUERY_TYPE(query) == GST_QUERY_DURATION) {
    GstFormat fmt;
    gst_query_parse_duration(query, &fmt, nullptr);
    if (fmt == GST_FORMAT_TIME && !self->track->times_ms.empty()) {
      gst_query_set_duration(query, fmt, GstClockTime(self->track->duration_ms()) * GST_MSECOND);
      return TRUE;
    }
  }
  return GST_BASE_SRC_CLASS(gst_hjif_src_parent_class)->query(src, query);
}

static GstFlowReturn gst_hjif_src_create(GstBaseSrc *src, guint64, guint, GstBuffer **out) {
  GstHjifSrc *self = GST_HJIF_SRC(src);
  int64_t t_ms = 0, t_next = 0;
  if (!output_time(self, self->next, &t_ms)) return GST_FLOW_EOS;
  const GstClockTime stop = src->segment.stop;
  if (GST_CLOCK_TIME_IS_VALID(stop) && GstClockTime(t_ms) * GST_MSECOND >= stop && t_ms > 0)
    return GST_FLOW_EOS;
  const haptic::hjif::Playback &p = *self->track;
  GstBuffer *buf = gst_buffer_new();
  GST_BUFFER_PTS(buf) = GstClockTime(t_ms) * GST_MSECOND;
  if (output_time(self, self->next + 1, &t_next))
    GST_BUFFER_DURATION(buf) = GstClockTime(t_next - t_ms) * GST_MSECOND;
  GST_BUFFER_OFFSET(buf) = self->next;
  GstHapticForceMeta *m = gst_buffer_add_haptic_force_meta(buf);
  for (int i = 0; i < 3; ++i) {
    m->force[i] = p.force[size_t(i)].at(t_ms);
    m->torque[i] = p.has_torque ? p.torque[size_t(i)].at(t_ms) : 0.0;
  }
  m->valid = GST_HAPTIC_DOF_LINEAR | (p.has_torque ? GST_HAPTIC_DOF_ANGULAR : 0);
  m->law = GST_HAPTIC_LAW_LINEAR;
  ++self->next;
  *out = buf;
  return GST_FLOW_OK;
}

static void gst_hjif_src_set_property(GObject *object, guint prop_id, const GValue *value,
                                      GParamSpec *pspec) {
  GstHjifSrc *self = GST_HJIF_SRC(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_LOCATION:
      g_free(self->location);
      self->location = g_value_dup_string(value);
      break;
    case PROP_RATE:
      self->rate_hz = g_value_get_uint(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_hjif_src_get_property(GObject *object, guint prop_id, GValue *value,
                                      GParamSpec *pspec) {
  GstHjifSrc *self = GST_HJIF_SRC(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_LOCATION:
      g_value_set_string(value, self->location);
      break;
    case PROP_RATE:
      g_value_set_uint(value, self->rate_hz);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_hjif_src_finalize(GObject *object) {
  GstHjifSrc *self = GST_HJIF_SRC(object);
  g_free(self->location);
  delete self->track;
  G_OBJECT_CLASS(gst_hjif_src_parent_class)->finalize(object);
}

static void gst_hjif_src_class_init(GstHjifSrcClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseSrcClass *base_class = GST_BASE_SRC_CLASS(klass);
  gobject_class->set_property = gst_hjif_src_set_property;
  gobject_class->get_property = gst_hjif_src_get_property;
  gobject_class->finalize = gst_hjif_src_finalize;
  g_object_class_install_property(
      gobject_class, PROP_LOCATION,
      g_param_spec_string(
          "location", "Location", "The track: a .hjif (JSON) or .hmpg file", nullptr,
          GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_RATE,
      g_param_spec_uint(
          "rate", "Rate",
          "Output buffers per second (Hz), the curve evaluated at each; 0: one "
          "buffer per keyframe time",
          0, 10000, 0,
          GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_set_static_metadata(
      element_class, "MPEG-I Haptics track source", "Source/Haptic",
      "Plays an MPEG-I Haptics track (.hjif or .hmpg) as buffers with haptic force metadata",
      "gst-haptic developers");
  base_class->start = gst_hjif_src_start;
  base_class->stop = gst_hjif_src_stop;
  base_class->is_seekable = gst_hjif_src_is_seekable;
  base_class->do_seek = gst_hjif_src_do_seek;
  base_class->query = gst_hjif_src_query;
  base_class->create = gst_hjif_src_create;
  GST_DEBUG_CATEGORY_INIT(gst_hjif_src_debug, "hjifsrc", 0, "MPEG-I Haptics track source");
}

static void gst_hjif_src_init(GstHjifSrc *self) {
  self->location = nullptr;
  self->rate_hz = 0;
  self->track = new haptic::hjif::Playback;
  self->next = 0;
  self->rate_now = 0;
  gst_base_src_set_format(GST_BASE_SRC(self), GST_FORMAT_TIME);
}
