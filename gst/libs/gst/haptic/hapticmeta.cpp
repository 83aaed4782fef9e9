/* gst-haptic metadata: registration, transforms and the pointer event. */
#include "hapticmeta.h"

#include <gst/video/video.h>

#include <cmath>
#include <cstring>

namespace {

const gchar *meta_tags[] = {GST_META_TAG_VIDEO_STR, GST_META_TAG_VIDEO_SIZE_STR, nullptr};

/* Scale factors of a videoscale transform, or FALSE if it is another kind. */
gboolean scale_factors(GQuark type, gpointer data, gdouble *sx, gdouble *sy) {
  if (!GST_VIDEO_META_TRANSFORM_IS_SCALE(type)) return FALSE;
  auto *trans = static_cast<GstVideoMetaTransform *>(data);
  const gint in_w = GST_VIDEO_INFO_WIDTH(trans->in_info);
  const gint in_h = GST_VIDEO_INFO_HEIGHT(trans->in_info);
  *sx = in_w > 0 ? static_cast<gdouble>(GST_VIDEO_INFO_WIDTH(trans->out_info)) / in_w : 1.0;
  *sy = in_h > 0 ? static_cast<gdouble>(GST_VIDEO_INFO_HEIGHT(trans->out_info)) / in_h : 1.0;
  return TRUE;
}

void scale_rect(GstHapticRect *r, gdouble sx, gdouble sy) {
  r->x = static_cast<gfloat>(r->x * sx);
  r->y = static_cast<gfloat>(r->y * sy);
  r->width = static_cast<gfloat>(r->width * sx);
  r->height = static_cast<gfloat>(r->height * sy);
}

/* A transform we can carry: a copy, or a scale (pixel quantities rescaled). */
gboolean transform_kind(GQuark type, gpointer data, gdouble *sx, gdouble *sy) {
  *sx = *sy = 1.0;
  if (GST_META_TRANSFORM_IS_COPY(type)) return TRUE;
  return scale_factors(type, data, sx, sy);
}

/* --- tracks --- */

gboolean tracks_init(GstMeta *meta, gpointer, GstBuffer *) {
  auto *m = reinterpret_cast<GstHapticTracksMeta *>(meta);
  m->roi = GstHapticRect{0, 0, 0, 0};
  m->dt = GST_CLOCK_TIME_NONE;
  m->n_tracks = 0;
  m->tracks = nullptr;
  m->flags = GST_HAPTIC_TRACKS_FLAG_NONE;
  return TRUE;
}

void tracks_free(GstMeta *meta, GstBuffer *) {
  auto *m = reinterpret_cast<GstHapticTracksMeta *>(meta);
  g_free(m->tracks);
  m->tracks = nullptr;
  m->n_tracks = 0;
}

gboolean tracks_transform(GstBuffer *dest, GstMeta *meta, GstBuffer *, GQuark type, gpointer data) {
  gdouble sx, sy;
  if (!transform_kind(type, data, &sx, &sy)) return FALSE;
  auto *src = reinterpret_cast<GstHapticTracksMeta *>(meta);
  GstHapticTracksMeta *dst = gst_buffer_add_haptic_tracks_meta(dest, src->n_tracks);
  if (!dst) return FALSE;
  dst->roi = src->roi;
  dst->dt = src->dt;
  dst->flags = src->flags;
  if (src->n_tracks) memcpy(dst->tracks, src->tracks, src->n_tracks * sizeof(GstHapticTrack));
  scale_rect(&dst->roi, sx, sy);
  for (guint i = 0; i < dst->n_tracks; ++i) {
    GstHapticTrack *t = &dst->tracks[i];
    t->prev_x = static_cast<gfloat>(t->prev_x * sx);
    t->prev_y = static_cast<gfloat>(t->prev_y * sy);
    t->x = static_cast<gfloat>(t->x * sx);
    t->y = static_cast<gfloat>(t->y * sy);
  }
  return TRUE;
}

/* --- motion --- */

gboolean motion_init(GstMeta *meta, gpointer, GstBuffer *) {
  auto *m = reinterpret_cast<GstHapticMotionMeta *>(meta);
  for (int i = 0; i < 3; ++i) m->linear[i] = m->angular[i] = 0.0;
  m->valid = GST_HAPTIC_DOF_NONE;
  m->units = GST_HAPTIC_UNITS_PIXELS;
  m->n_samples = 0;
  m->roi = GstHapticRect{0, 0, 0, 0};
  m->dt = GST_CLOCK_TIME_NONE;
  m->confidence = 1.0;
  return TRUE;
}

gboolean motion_transform(GstBuffer *dest, GstMeta *meta, GstBuffer *, GQuark type, gpointer data) {
  gdouble sx, sy;
  if (!transform_kind(type, data, &sx, &sy)) return FALSE;
  auto *src = reinterpret_cast<GstHapticMotionMeta *>(meta);
  GstHapticMotionMeta *dst = gst_buffer_add_haptic_motion_meta(dest);
  if (!dst) return FALSE;
  memcpy(reinterpret_cast<guint8 *>(dst) + sizeof(GstMeta),
         reinterpret_cast<const guint8 *>(src) + sizeof(GstMeta),
         sizeof(GstHapticMotionMeta) - sizeof(GstMeta));
  scale_rect(&dst->roi, sx, sy);
  if (dst->units == GST_HAPTIC_UNITS_PIXELS) {
    /* Image velocity is in px/s of the image it was measured on. */
    dst->linear[0] *= sx;
    dst->linear[1] *= sy;
  }
  return TRUE;
}

/* --- pose --- */

gboolean pose_init(GstMeta *meta, gpointer, GstBuffer *) {
  auto *m = reinterpret_cast<GstHapticPoseMeta *>(meta);
  for (int i = 0; i < 9; ++i) m->rotation[i] = (i % 4 == 0) ? 1.0 : 0.0;
  for (int i = 0; i < 3; ++i) m->translation[i] = m->euler[i] = 0.0;
  m->n_points = 0;
  m->reprojection_error_px = 0.0;
  m->valid = FALSE;
  return TRUE;
}

gboolean pose_transform(GstBuffer *dest, GstMeta *meta, GstBuffer *, GQuark type, gpointer data) {
  gdouble sx, sy;
  /* A pose is in metres; a scale only changes the reprojection error's px. */
  if (!transform_kind(type, data, &sx, &sy)) return FALSE;
  auto *src = reinterpret_cast<GstHapticPoseMeta *>(meta);
  GstHapticPoseMeta *dst = gst_buffer_add_haptic_pose_meta(dest);
  if (!dst) return FALSE;
  memcpy(reinterpret_cast<guint8 *>(dst) + sizeof(GstMeta),
         reinterpret_cast<const guint8 *>(src) + sizeof(GstMeta),
         sizeof(GstHapticPoseMeta) - sizeof(GstMeta));
  dst->reprojection_error_px *= 0.5 * (sx + sy);
  return TRUE;
}

/* --- force --- */

gboolean force_init(GstMeta *meta, gpointer, GstBuffer *) {
  auto *m = reinterpret_cast<GstHapticForceMeta *>(meta);
  for (int i = 0; i < 3; ++i) m->force[i] = m->torque[i] = 0.0;
  m->valid = GST_HAPTIC_DOF_NONE;
  m->law = GST_HAPTIC_LAW_ARCTAN;
  return TRUE;
}

gboolean force_transform(GstBuffer *dest, GstMeta *meta, GstBuffer *, GQuark type, gpointer data) {
  gdouble sx, sy;
  /* Force is in newtons: a scale changes nothing in it. */
  if (!transform_kind(type, data, &sx, &sy)) return FALSE;
  auto *src = reinterpret_cast<GstHapticForceMeta *>(meta);
  GstHapticForceMeta *dst = gst_buffer_add_haptic_force_meta(dest);
  if (!dst) return FALSE;
  memcpy(reinterpret_cast<guint8 *>(dst) + sizeof(GstMeta),
         reinterpret_cast<const guint8 *>(src) + sizeof(GstMeta),
         sizeof(GstHapticForceMeta) - sizeof(GstMeta));
  return TRUE;
}

GType register_api(const gchar *name) {
  return gst_meta_api_type_register(name, meta_tags);
}

}  // namespace

extern "C" {

GType gst_haptic_dof_get_type(void) {
  static gsize id = 0;
  static const GFlagsValue values[] = {{GST_HAPTIC_DOF_X, "Linear x / force x", "x"},
                                       {GST_HAPTIC_DOF_Y, "Linear y / force y", "y"},
                                       {GST_HAPTIC_DOF_Z, "Linear z / force z", "z"},
                                       {GST_HAPTIC_DOF_RX, "Angular x / torque x", "rx"},
                                       {GST_HAPTIC_DOF_RY, "Angular y / torque y", "ry"},
                                       {GST_HAPTIC_DOF_RZ, "Angular z / torque z", "rz"},
                                       {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_flags_register_static("GstHapticDof", values));
  return id;
}

GType gst_haptic_units_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {{GST_HAPTIC_UNITS_PIXELS, "Image motion, px/s", "pixels"},
                                      {GST_HAPTIC_UNITS_METRES, "Object motion, m/s", "metres"},
                                      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstHapticUnits", values));
  return id;
}

GType gst_haptic_law_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_HAPTIC_LAW_LINEAR, "Linear gain, F = (Fmax/Vmax(T))·V, eq. (3)-(5)", "linear"},
      {GST_HAPTIC_LAW_ARCTAN, "Arctan gain, F = (2·Fmax/π)·atan(α·V), eq. (7)", "arctan"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstHapticLaw", values));
  return id;
}

GType gst_haptic_tracks_meta_api_get_type(void) {
  static gsize type = 0;
  if (g_once_init_enter(&type)) g_once_init_leave(&type, register_api("GstHapticTracksMetaAPI"));
  return type;
}

const GstMetaInfo *gst_haptic_tracks_meta_get_info(void) {
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo *mi =
        gst_meta_register(GST_HAPTIC_TRACKS_META_API_TYPE, "GstHapticTracksMeta",
                          sizeof(GstHapticTracksMeta), tracks_init, tracks_free, tracks_transform);
    g_once_init_leave(&info, mi);
  }
  return info;
}

GstHapticTracksMeta *gst_buffer_add_haptic_tracks_meta(GstBuffer *buffer, guint n_tracks) {
  g_return_val_if_fail(GST_IS_BUFFER(buffer), nullptr);
  auto *m = reinterpret_cast<GstHapticTracksMeta *>(
      gst_buffer_add_meta(buffer, GST_HAPTIC_TRACKS_META_INFO, nullptr));
  if (!m) return nullptr;
  m->n_tracks = n_tracks;
  m->tracks = n_tracks ? g_new0(GstHapticTrack, n_tracks) : nullptr;
  return m;
}

GType gst_haptic_motion_meta_api_get_type(void) {
  static gsize type = 0;
  if (g_once_init_enter(&type)) g_once_init_leave(&type, register_api("GstHapticMotionMetaAPI"));
  return type;
}

const GstMetaInfo *gst_haptic_motion_meta_get_info(void) {
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo *mi =
        gst_meta_register(GST_HAPTIC_MOTION_META_API_TYPE, "GstHapticMotionMeta",
                          sizeof(GstHapticMotionMeta), motion_init, nullptr, motion_transform);
    g_once_init_leave(&info, mi);
  }
  return info;
}

GstHapticMotionMeta *gst_buffer_add_haptic_motion_meta(GstBuffer *buffer) {
  g_return_val_if_fail(GST_IS_BUFFER(buffer), nullptr);
  return reinterpret_cast<GstHapticMotionMeta *>(
      gst_buffer_add_meta(buffer, GST_HAPTIC_MOTION_META_INFO, nullptr));
}

GType gst_haptic_pose_meta_api_get_type(void) {
  static gsize type = 0;
  if (g_once_init_enter(&type)) g_once_init_leave(&type, register_api("GstHapticPoseMetaAPI"));
  return type;
}

const GstMetaInfo *gst_haptic_pose_meta_get_info(void) {
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo *mi =
        gst_meta_register(GST_HAPTIC_POSE_META_API_TYPE, "GstHapticPoseMeta",
                          sizeof(GstHapticPoseMeta), pose_init, nullptr, pose_transform);
    g_once_init_leave(&info, mi);
  }
  return info;
}

GstHapticPoseMeta *gst_buffer_add_haptic_pose_meta(GstBuffer *buffer) {
  g_return_val_if_fail(GST_IS_BUFFER(buffer), nullptr);
  return reinterpret_cast<GstHapticPoseMeta *>(
      gst_buffer_add_meta(buffer, GST_HAPTIC_POSE_META_INFO, nullptr));
}

GType gst_haptic_force_meta_api_get_type(void) {
  static gsize type = 0;
  if (g_once_init_enter(&type)) g_once_init_leave(&type, register_api("GstHapticForceMetaAPI"));
  return type;
}

const GstMetaInfo *gst_haptic_force_meta_get_info(void) {
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo *mi =
        gst_meta_register(GST_HAPTIC_FORCE_META_API_TYPE, "GstHapticForceMeta",
                          sizeof(GstHapticForceMeta), force_init, nullptr, force_transform);
    g_once_init_leave(&info, mi);
  }
  return info;
}

GstHapticForceMeta *gst_buffer_add_haptic_force_meta(GstBuffer *buffer) {
  g_return_val_if_fail(GST_IS_BUFFER(buffer), nullptr);
  return reinterpret_cast<GstHapticForceMeta *>(
      gst_buffer_add_meta(buffer, GST_HAPTIC_FORCE_META_INFO, nullptr));
}

GstEvent *gst_haptic_pointer_event_new(const GstHapticPointer *p) {
  g_return_val_if_fail(p != nullptr, nullptr);
  GstStructure *s = gst_structure_new(
      GST_HAPTIC_POINTER_EVENT_NAME, "x", G_TYPE_DOUBLE, p->position[0], "y", G_TYPE_DOUBLE,
      p->position[1], "z", G_TYPE_DOUBLE, p->position[2], "qw", G_TYPE_DOUBLE, p->orientation[0],
      "qx", G_TYPE_DOUBLE, p->orientation[1], "qy", G_TYPE_DOUBLE, p->orientation[2], "qz",
      G_TYPE_DOUBLE, p->orientation[3], "workspace-x", G_TYPE_DOUBLE, p->workspace[0],
      "workspace-y", G_TYPE_DOUBLE, p->workspace[1], "workspace-z", G_TYPE_DOUBLE, p->workspace[2],
      "timestamp", G_TYPE_UINT64, static_cast<guint64>(p->timestamp), nullptr);
  return gst_event_new_custom(GST_EVENT_CUSTOM_UPSTREAM, s);
}

gboolean gst_haptic_pointer_event_parse(GstEvent *event, GstHapticPointer *p) {
  g_return_val_if_fail(p != nullptr, FALSE);
  if (!event || GST_EVENT_TYPE(event) != GST_EVENT_CUSTOM_UPSTREAM) return FALSE;
  const GstStructure *s = gst_event_get_structure(event);
  if (!s || !gst_structure_has_name(s, GST_HAPTIC_POINTER_EVENT_NAME)) return FALSE;
  static const char *const names[] = {"x",  "y",  "z",           "qw",          "qx",
                                      "qy", "qz", "workspace-x", "workspace-y", "workspace-z"};
  gdouble v[10];
  for (int i = 0; i < 10; ++i)
    if (!gst_structure_get_double(s, names[i], &v[i]) || !std::isfinite(v[i])) return FALSE;
  guint64 ts = GST_CLOCK_TIME_NONE;
  gst_structure_get_uint64(s, "timestamp", &ts);
  for (int i = 0; i < 3; ++i) {
    p->position[i] = v[i];
    p->workspace[i] = v[7 + i];
  }
  for (int i = 0; i < 4; ++i) p->orientation[i] = v[3 + i];
  p->timestamp = ts;
  return TRUE;
}

}  // extern "C"
