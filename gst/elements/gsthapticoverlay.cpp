/**
 * SECTION:element-hapticoverlay
 * @title: hapticoverlay
 *
 * Draws on the video what the haptic chain computed, read from the buffer's
 * metas, so it can stand anywhere downstream of them:
 *
 * - the feature tracks of #GstHapticTracksMeta as arrows whose head is the
 *   current position and whose tail is the previous one (thesis Figs. 9 and
 *   18: direction and magnitude of the flow; track-scale lengthens them),
 *   new features as dots; lost ones are not drawn;
 * - the region square (3.2.2) of the tracks or, without them, of the
 *   #GstHapticMotionMeta; a region that is the whole frame is not outlined;
 * - the felt force of #GstHapticForceMeta as an arrow from the region's (or
 *   the frame's) centre, force-scale px per newton, device +y drawn up on the
 *   screen; its z as a ring (⊙ toward the user, ⊗ away); and at the top left
 *   a gauge filled to gauge-max with the value, "F 1.23 N" (and the torque
 *   when the chain renders one).
 *
 * It draws straight into the frame (a READWRITE map, cv::Mat views of the
 * planes, no copy unless upstream still holds the buffer): GRAY8 in white
 * and black, planar and semi-planar YUV in colour at each plane's own
 * resolution, packed RGB in colour. With enabled=false (or nothing to draw
 * selected) it is in passthrough; a buffer without metas, or with nothing
 * selected to draw, passes without being mapped or copied.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball ! featuretrack ! flowvelocity \
 *     ! gaincontrol ! hapticoverlay track-scale=4 ! videoconvert ! autovideosink
 * ]|
 * A 3DOF region chain on a file, every frame as a picture:
 * |[
 * gst-launch-1.0 filesrc location=objects.webm ! decodebin \
 *     ! featuretrack roi-mode=fixed roi-x=0.3 roi-y=0.3 roi-size=0.4 \
 *     ! flowvelocity ! gaincontrol ! hapticoverlay track-scale=4 force-scale=80 \
 *     ! videoconvert ! pngenc ! multifilesink location=overlay-%03d.png
 * ]|
 */
#include "gsthapticoverlay.h"

#include <gst/haptic/hapticmeta.h>
#include <gst/haptic/hapticwarn-private.h>

#include "overlay/haptic_overlay.h"

GST_DEBUG_CATEGORY_STATIC(gst_haptic_overlay_debug);
#define GST_CAT_DEFAULT gst_haptic_overlay_debug

enum {
  PROP_0,
  PROP_ENABLED,
  PROP_DRAW_TRACKS,
  PROP_DRAW_ROI,
  PROP_DRAW_FORCE,
  PROP_FORCE_SCALE,
  PROP_TRACK_SCALE,
  PROP_LINE_WIDTH,
  PROP_GAUGE_MAX,
};

#define DEFAULT_ENABLED TRUE
#define DEFAULT_DRAW_TRACKS TRUE
#define DEFAULT_DRAW_ROI TRUE
#define DEFAULT_DRAW_FORCE TRUE
#define DEFAULT_FORCE_SCALE 60.0 /* px/N: gaincontrol's default fmax of 2 N is 120 px */
#define DEFAULT_TRACK_SCALE 1.0
#define DEFAULT_LINE_WIDTH 2  /* px */
#define DEFAULT_GAUGE_MAX 2.0 /* N, gaincontrol's default fmax */

/* Streaming thread only. What to draw is decided once per buffer in
 * prepare_output_buffer, before the buffer is made writable, so a buffer
 * with nothing to draw is neither copied nor mapped. */
struct HapticOverlayState {
  haptic::OverlayContent content;  // reused: no allocation in the steady state
  haptic::OverlayStyle style;
  bool draw = false;
  GstHapticWarnOnce warn_draw_failed;
};

struct _GstHapticOverlay {
  GstVideoFilter parent;

  /* properties, under the object lock */
  gboolean enabled;
  haptic::OverlayStyle style;

  HapticOverlayState *state;
};

#define VIDEO_FORMATS                                                                       \
  "{ GRAY8, I420, YV12, Y42B, Y444, NV12, NV21, BGRx, RGBx, xRGB, xBGR, BGRA, RGBA, ARGB, " \
  "ABGR, BGR, RGB }"

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(VIDEO_FORMATS)));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(VIDEO_FORMATS)));

G_DEFINE_TYPE(GstHapticOverlay, gst_haptic_overlay, GST_TYPE_VIDEO_FILTER)
GST_ELEMENT_REGISTER_DEFINE(hapticoverlay, "hapticoverlay", GST_RANK_NONE, GST_TYPE_HAPTIC_OVERLAY)

/* Passthrough when there is nothing this element could draw. Takes the
 * object lock itself, so call it without. */
static void update_passthrough(GstHapticOverlay *self) {
  GST_OBJECT_LOCK(self);
  const gboolean passthrough = !self->enabled || !(self->style.draw_tracks ||
                                                   self->style.draw_roi || self->style.draw_force);
  GST_OBJECT_UNLOCK(self);
  GST_DEBUG_OBJECT(self, "passthrough %d", passthrough);
  gst_base_transform_set_passthrough(GST_BASE_TRANSFORM(self), passthrough);
}

static void gst_haptic_overlay_set_property(GObject *object, guint prop_id, const GValue *value,
                                            GParamSpec *pspec) {
  GstHapticOverlay *self = GST_HAPTIC_OVERLAY(object);
  GST_OBJECT_LOCK(self);
  haptic::OverlayStyle &s = self->style;
  switch (prop_id) {
    case PROP_ENABLED:
      self->enabled = g_value_get_boolean(value);
      break;
    case PROP_DRAW_TRACKS:
      s.draw_tracks = g_value_get_boolean(value);
      break;
    case PROP_DRAW_ROI:
      s.draw_roi = g_value_get_boolean(value);
      break;
    case PROP_DRAW_FORCE:
      s.draw_force = g_value_get_boolean(value);
      break;
    case PROP_FORCE_SCALE:
      s.force_scale_px_per_n = g_value_get_double(value);
      break;
    case PROP_TRACK_SCALE:
      s.track_scale = g_value_get_double(value);
      break;
    case PROP_LINE_WIDTH:
      s.line_width_px = g_value_get_int(value);
      break;
    case PROP_GAUGE_MAX:
      s.gauge_max_n = g_value_get_double(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
  if (prop_id == PROP_ENABLED || prop_id == PROP_DRAW_TRACKS || prop_id == PROP_DRAW_ROI ||
      prop_id == PROP_DRAW_FORCE)
    update_passthrough(self);
}

static void gst_haptic_overlay_get_property(GObject *object, guint prop_id, GValue *value,
                                            GParamSpec *pspec) {
  GstHapticOverlay *self = GST_HAPTIC_OVERLAY(object);
  GST_OBJECT_LOCK(self);
  const haptic::OverlayStyle &s = self->style;
  switch (prop_id) {
    case PROP_ENABLED:
      g_value_set_boolean(value, self->enabled);
      break;
    case PROP_DRAW_TRACKS:
      g_value_set_boolean(value, s.draw_tracks);
      break;
    case PROP_DRAW_ROI:
      g_value_set_boolean(value, s.draw_roi);
      break;
    case PROP_DRAW_FORCE:
      g_value_set_boolean(value, s.draw_force);
      break;
    case PROP_FORCE_SCALE:
      g_value_set_double(value, s.force_scale_px_per_n);
      break;
    case PROP_TRACK_SCALE:
      g_value_set_double(value, s.track_scale);
      break;
    case PROP_LINE_WIDTH:
      g_value_set_int(value, s.line_width_px);
      break;
    case PROP_GAUGE_MAX:
      g_value_set_double(value, s.gauge_max_n);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

/* The metas of buf in plain types, into the reused content. */
static void read_metas(GstBuffer *buf, haptic::OverlayContent *c) {
  c->clear();
  if (const GstHapticTracksMeta *tm = gst_buffer_get_haptic_tracks_meta(buf)) {
    c->tracks.reserve(tm->n_tracks);
    for (guint i = 0; i < tm->n_tracks; ++i) {
      const GstHapticTrack &t = tm->tracks[i];
      haptic::OverlayTrack o;
      o.prev_px = cv::Point2f(t.prev_x, t.prev_y);
      o.cur_px = cv::Point2f(t.x, t.y);
      o.status = t.status == GST_HAPTIC_TRACK_NEW    ? haptic::OverlayTrackStatus::New
                 : t.status == GST_HAPTIC_TRACK_LOST ? haptic::OverlayTrackStatus::Lost
                                                     : haptic::OverlayTrackStatus::Tracked;
      c->tracks.push_back(o);
    }
    c->has_roi = true;
    c->roi_px = cv::Rect2f(tm->roi.x, tm->roi.y, tm->roi.width, tm->roi.height);
  }
  if (const GstHapticMotionMeta *mm = gst_buffer_get_haptic_motion_meta(buf); mm && !c->has_roi) {
    c->has_roi = true;
    c->roi_px = cv::Rect2f(mm->roi.x, mm->roi.y, mm->roi.width, mm->roi.height);
  }
  if (const GstHapticForceMeta *fm = gst_buffer_get_haptic_force_meta(buf)) {
    c->has_force = (fm->valid & GST_HAPTIC_DOF_LINEAR) != 0;
    c->has_torque = (fm->valid & GST_HAPTIC_DOF_ANGULAR) != 0;
    for (int i = 0; i < 3; ++i) {
      c->force_valid[i] = (fm->valid & (GST_HAPTIC_DOF_X << i)) != 0;
      c->force_n[i] = fm->force[i];
      c->torque_nm[i] = (fm->valid & (GST_HAPTIC_DOF_RX << i)) ? fm->torque[i] : 0.0;
    }
  }
}

/* cv::Mat views of the mapped frame's planes, each channel labelled with
 * the component it holds (from the format's plane and offset tables, so
 * planar, semi-planar and packed layouts come out of the same loop). */
static void target_of(GstVideoFrame *frame, haptic::OverlayTarget *t) {
  const GstVideoFormatInfo *finfo = frame->info.finfo;
  const bool rgb = GST_VIDEO_FORMAT_INFO_IS_RGB(finfo);
  const haptic::OverlayChannel yuv_channel[4] = {
      haptic::OverlayChannel::Y, haptic::OverlayChannel::U, haptic::OverlayChannel::V,
      haptic::OverlayChannel::Opaque};
  const haptic::OverlayChannel rgb_channel[4] = {
      haptic::OverlayChannel::R, haptic::OverlayChannel::G, haptic::OverlayChannel::B,
      haptic::OverlayChannel::Opaque};
  *t = haptic::OverlayTarget();
  t->frame_px = cv::Size(GST_VIDEO_FRAME_WIDTH(frame), GST_VIDEO_FRAME_HEIGHT(frame));
  t->full_range = frame->info.colorimetry.range != GST_VIDEO_COLOR_RANGE_16_235;
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(frame) && t->n_planes < 3; ++p) {
    haptic::OverlayPlane plane;
    plane.channels = {haptic::OverlayChannel::Opaque, haptic::OverlayChannel::Opaque,
                      haptic::OverlayChannel::Opaque, haptic::OverlayChannel::Opaque};
    int first = -1;
    for (guint c = 0; c < GST_VIDEO_FRAME_N_COMPONENTS(frame) && c < 4; ++c) {
      if (GST_VIDEO_FORMAT_INFO_PLANE(finfo, c) != p) continue;
      if (first < 0) first = static_cast<int>(c);
      const int offset = GST_VIDEO_FRAME_COMP_POFFSET(frame, c);
      if (offset >= 0 && offset < 4) plane.channels[offset] = rgb ? rgb_channel[c] : yuv_channel[c];
    }
    if (first < 0) continue;
    const int pstride = GST_VIDEO_FRAME_COMP_PSTRIDE(frame, first);
    plane.view =
        cv::Mat(GST_VIDEO_FRAME_COMP_HEIGHT(frame, first), GST_VIDEO_FRAME_COMP_WIDTH(frame, first),
                CV_8UC(pstride), GST_VIDEO_FRAME_PLANE_DATA(frame, p),
                GST_VIDEO_FRAME_PLANE_STRIDE(frame, p));
    plane.scale = cv::Vec2d(1.0 / (1 << GST_VIDEO_FORMAT_INFO_W_SUB(finfo, first)),
                            1.0 / (1 << GST_VIDEO_FORMAT_INFO_H_SUB(finfo, first)));
    t->add_plane(plane);
  }
}

static GstFlowReturn gst_haptic_overlay_prepare_output_buffer(GstBaseTransform *trans,
                                                              GstBuffer *inbuf,
                                                              GstBuffer **outbuf) {
  GstHapticOverlay *self = GST_HAPTIC_OVERLAY(trans);
  HapticOverlayState *st = self->state;
  st->draw = false;
  if (!gst_base_transform_is_passthrough(trans)) {
    GST_OBJECT_LOCK(self);
    const gboolean enabled = self->enabled;
    st->style = self->style;
    GST_OBJECT_UNLOCK(self);
    const GstVideoInfo *info = &GST_VIDEO_FILTER(trans)->in_info;
    if (enabled) {
      read_metas(inbuf, &st->content);
      st->draw = haptic::overlay_draws_anything(
          st->content, st->style,
          cv::Size(GST_VIDEO_INFO_WIDTH(info), GST_VIDEO_INFO_HEIGHT(info)));
    }
  }
  if (!st->draw) {
    // The buffer goes on as it came: not made writable, so not copied.
    *outbuf = inbuf;
    return GST_FLOW_OK;
  }
  return GST_BASE_TRANSFORM_CLASS(gst_haptic_overlay_parent_class)
      ->prepare_output_buffer(trans, inbuf, outbuf);
}

static GstFlowReturn gst_haptic_overlay_transform_ip(GstBaseTransform *trans, GstBuffer *buf) {
  GstHapticOverlay *self = GST_HAPTIC_OVERLAY(trans);
  HapticOverlayState *st = self->state;
  if (!st->draw) return GST_FLOW_OK;

  GstVideoFrame frame;
  // NO_REF: a second ref would make the buffer unwritable for the map.
  if (!gst_video_frame_map(
          &frame, &GST_VIDEO_FILTER(trans)->in_info, buf,
          static_cast<GstMapFlags>(GST_MAP_READWRITE | GST_VIDEO_FRAME_MAP_FLAG_NO_REF))) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Could not map the video frame to draw on it."),
                      ("gst_video_frame_map READWRITE failed"));
    return GST_FLOW_ERROR;
  }
  try {
    haptic::OverlayTarget target;
    target_of(&frame, &target);
    haptic::draw_overlay(target, st->content, st->style);
    GST_LOG_OBJECT(self, "drew %u tracks, roi %d, force %d", (guint)st->content.tracks.size(),
                   st->content.has_roi, st->content.has_force);
  } catch (const cv::Exception &e) {
    // The video itself is fine: pass it on undrawn, say so once.
    GST_HAPTIC_WARN_ONCE(st->warn_draw_failed, self, STREAM, FAILED,
                         ("Could not draw the haptic overlay."), ("OpenCV: %s", e.what()));
  }
  gst_video_frame_unmap(&frame);
  return GST_FLOW_OK;
}

static gboolean gst_haptic_overlay_start(GstBaseTransform *trans) {
  GstHapticOverlay *self = GST_HAPTIC_OVERLAY(trans);
  self->state->draw = false;
  self->state->warn_draw_failed.arm();
  return TRUE;
}

static void gst_haptic_overlay_finalize(GObject *object) {
  GstHapticOverlay *self = GST_HAPTIC_OVERLAY(object);
  delete self->state;
  self->state = nullptr;
  G_OBJECT_CLASS(gst_haptic_overlay_parent_class)->finalize(object);
}

static void gst_haptic_overlay_class_init(GstHapticOverlayClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS(klass);

  gobject_class->set_property = gst_haptic_overlay_set_property;
  gobject_class->get_property = gst_haptic_overlay_get_property;
  gobject_class->finalize = gst_haptic_overlay_finalize;

  const auto flags = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_PLAYING);
  g_object_class_install_property(
      gobject_class, PROP_ENABLED,
      g_param_spec_boolean("enabled", "Enabled",
                           "Draw the overlay (false: passthrough, the frames are not touched)",
                           DEFAULT_ENABLED, flags));
  g_object_class_install_property(
      gobject_class, PROP_DRAW_TRACKS,
      g_param_spec_boolean("draw-tracks", "Draw tracks",
                           "Feature tracks as arrows from the previous to the current position, "
                           "new features as dots",
                           DEFAULT_DRAW_TRACKS, flags));
  g_object_class_install_property(
      gobject_class, PROP_DRAW_ROI,
      g_param_spec_boolean("draw-roi", "Draw region",
                           "The region square features and motion were taken from",
                           DEFAULT_DRAW_ROI, flags));
  g_object_class_install_property(
      gobject_class, PROP_DRAW_FORCE,
      g_param_spec_boolean("draw-force", "Draw force",
                           "The felt force as an arrow (device +y up on the screen), a gauge and "
                           "its value in N",
                           DEFAULT_DRAW_FORCE, flags));
  g_object_class_install_property(
      gobject_class, PROP_FORCE_SCALE,
      g_param_spec_double("force-scale", "Force scale", "Force arrow length per newton (px/N)", 0.0,
                          10000.0, DEFAULT_FORCE_SCALE, flags));
  g_object_class_install_property(
      gobject_class, PROP_TRACK_SCALE,
      g_param_spec_double("track-scale", "Track scale",
                          "Track arrow length per px of displacement (1: true length)", 0.0, 100.0,
                          DEFAULT_TRACK_SCALE, flags));
  g_object_class_install_property(
      gobject_class, PROP_LINE_WIDTH,
      g_param_spec_int("line-width", "Line width", "Width of the lines drawn (px)", 1, 32,
                       DEFAULT_LINE_WIDTH, flags));
  g_object_class_install_property(
      gobject_class, PROP_GAUGE_MAX,
      g_param_spec_double("gauge-max", "Gauge max",
                          "Force that fills the gauge (N); set it to gaincontrol's fmax", 0.001,
                          100.0, DEFAULT_GAUGE_MAX, flags));

  gst_element_class_set_static_metadata(
      element_class, "Haptic overlay", "Filter/Effect/Video",
      "Draws feature tracks, the region and the felt force from the haptic metas on the video",
      "gst-haptic developers");
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);

  /* In place with a READWRITE map of our own, only when there is something
   * to draw (decided in prepare_output_buffer). */
  trans_class->prepare_output_buffer = gst_haptic_overlay_prepare_output_buffer;
  trans_class->transform_ip = gst_haptic_overlay_transform_ip;
  trans_class->transform_ip_on_passthrough = FALSE;
  trans_class->start = gst_haptic_overlay_start;

  GST_DEBUG_CATEGORY_INIT(gst_haptic_overlay_debug, "hapticoverlay", 0, "Haptic overlay");
}

static void gst_haptic_overlay_init(GstHapticOverlay *self) {
  self->enabled = DEFAULT_ENABLED;
  self->style.draw_tracks = DEFAULT_DRAW_TRACKS;
  self->style.draw_roi = DEFAULT_DRAW_ROI;
  self->style.draw_force = DEFAULT_DRAW_FORCE;
  self->style.force_scale_px_per_n = DEFAULT_FORCE_SCALE;
  self->style.track_scale = DEFAULT_TRACK_SCALE;
  self->style.line_width_px = DEFAULT_LINE_WIDTH;
  self->style.gauge_max_n = DEFAULT_GAUGE_MAX;
  self->state = new HapticOverlayState();
  gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
}
