/**
 * SECTION:element-featuretrack
 * @title: featuretrack
 *
 * Finds Shi-Tomasi corners (thesis 3.1.1) and follows them from frame to
 * frame with pyramidal Lucas-Kanade (3.1.2), inside the whole frame or a
 * square region (3.2.2). Each output buffer carries a #GstHapticTracksMeta:
 * per feature its id, previous and current position in px, status and age,
 * the region, and Δt from the buffer time stamps.
 *
 * Video passes through untouched: the element reads the luma plane in place
 * (GRAY8 and the planar and semi-planar YUV formats without any copy; packed
 * YUY2/UYVY/YVYU through one luma extraction into a kept buffer), maps the
 * frame READ only, and never needs a videoconvert in front of it. Corners are
 * re-detected only when fewer than min-features tracks are alive, away from
 * the live ones, so ids are stable. Flush, seek, discont and caps changes
 * start the tracks anew.
 *
 * The active 3DOF mode (thesis 3.2) takes the region from the user:
 * roi-mode=pointer from the haptic-pointer events spidarsink sends upstream
 * (centre by eq. (8a)/(8b) with the device workspace; side = roi-size ·
 * (1 + 2z/Z), Z the workspace depth, clamped to [0.02, 1]: pulling the grip
 * toward you widens it, pushing it away narrows it); roi-mode=navigation
 * from the mouse on the video window (wheel for size). Put featuretrack
 * before the tee so that both kinds of event reach it. roi-mode=lock, the
 * thesis's proposed fix for object-rich scenes (5.2), picks the region once
 * (roi-x/roi-y, a click, or the pointer when locked is set) and then moves
 * it with the object's own tracked motion; it lets go when the object is
 * lost (a warning) or when locked is set FALSE. Until the user points, the
 * roi-x/roi-y square is used.
 *
 * With model-file set (6DOF, thesis 3.3), it follows exactly the file's
 * image_points, the model points as seen in the first frame, with track id =
 * row of the file, and detects nothing; points that cannot be followed are
 * reported LOST once and stay lost. After a flush or seek the file's points
 * are taken again for the first frame that follows, so seek only to the start.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball ! featuretrack ! flowvelocity \
 *     ! gaincontrol ! spidarsink device=sim
 * ]|
 */
#include "gstfeaturetrack.h"

#include <gst/haptic/hapticmeta.h>
#include <gst/video/navigation.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "features/feature_tracker.h"
#include "motion/frame_interval.h"
#include "region/pointer_region.h"
#include "pose/model_file.h"

GST_DEBUG_CATEGORY_STATIC(gst_feature_track_debug);
#define GST_CAT_DEFAULT gst_feature_track_debug

enum {
  PROP_0,
  PROP_MAX_FEATURES,
  PROP_QUALITY_LEVEL,
  PROP_MIN_DISTANCE,
  PROP_WIN_SIZE,
  PROP_PYRAMID_LEVELS,
  PROP_MIN_FEATURES,
  PROP_ROI_MODE,
  PROP_ROI_X,
  PROP_ROI_Y,
  PROP_ROI_SIZE,
  PROP_MODEL_FILE,
  PROP_LOCKED,
};

#define DEFAULT_MAX_FEATURES 200
#define DEFAULT_QUALITY_LEVEL 0.01
#define DEFAULT_MIN_DISTANCE 10.0
#define DEFAULT_WIN_SIZE 21
#define DEFAULT_PYRAMID_LEVELS 3
#define DEFAULT_MIN_FEATURES 100
#define DEFAULT_ROI_MODE GST_FEATURE_TRACK_ROI_FULL
#define DEFAULT_ROI_X 0.5
#define DEFAULT_ROI_Y 0.5
#define DEFAULT_ROI_SIZE 0.3

/* Everything that outlives a frame lives in src/ (haptic::FeatureTracker);
 * the element keeps only what maps buffers onto it. */
struct FeatureTrackState {
  haptic::FeatureTracker tracker;
  haptic::RegionLock lock;
  cv::Mat packed_luma;                        // luma of packed 4:2:2 formats, kept between frames
  int64_t prev_pts_ns = haptic::kNoTimeNs;    // time of the previous frame, for Δt
  int64_t prev_stamp_ns = haptic::kNoTimeNs;  // its PTS as it came
  bool have_prev = false;                     // a previous frame exists for Δt
  bool lock_released = false;  // lock mode: let go (lost or asked), wait for a new pick
  bool warned_no_features = false;
  haptic::IntervalSource last_source = haptic::IntervalSource::Pts;
};

struct _GstFeatureTrack {
  GstVideoFilter parent;

  /* properties, under the object lock */
  gint max_features;
  gdouble quality_level;
  gdouble min_distance;
  gint win_size;
  gint pyramid_levels;
  gint min_features;
  GstFeatureTrackRoiMode roi_mode;
  gdouble roi_x, roi_y, roi_size;
  gchar *model_file;

  /* Where the user points (pointer and navigation events arrive on other
   * threads): centre in px of the current caps, side as a fraction. Under
   * the object lock. */
  gboolean have_pointer;
  gdouble pointer_x_px, pointer_y_px, pointer_side;
  gboolean lock_requested; /* lock mode: (re-)engage at the pick on the next frame */
  gboolean locked;         /* lock mode: the region follows its object */

  FeatureTrackState *state; /* streaming thread only */
};

#define VIDEO_FORMATS "{ GRAY8, I420, YV12, NV12, NV21, Y41B, Y42B, Y444, A420, YUY2, UYVY, YVYU }"

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(VIDEO_FORMATS)));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(VIDEO_FORMATS)));

G_DEFINE_TYPE(GstFeatureTrack, gst_feature_track, GST_TYPE_VIDEO_FILTER)
GST_ELEMENT_REGISTER_DEFINE(featuretrack, "featuretrack", GST_RANK_NONE, GST_TYPE_FEATURE_TRACK)

static GType gst_feature_track_roi_mode_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_FEATURE_TRACK_ROI_FULL, "Whole frame (2DOF passive, thesis 3.1)", "full"},
      {GST_FEATURE_TRACK_ROI_FIXED, "Fixed square from roi-x, roi-y, roi-size (thesis 3.2)",
       "fixed"},
      {GST_FEATURE_TRACK_ROI_POINTER,
       "Square around the haptic pointer (haptic-pointer events from spidarsink), its size from "
       "the pointer's depth (thesis 3.2.1, eq. (8a)/(8b))",
       "pointer"},
      {GST_FEATURE_TRACK_ROI_NAVIGATION,
       "Square around the mouse on the video window (navigation events), wheel for size",
       "navigation"},
      {GST_FEATURE_TRACK_ROI_LOCK,
       "Picked once (roi-x/roi-y, a click or the pointer), then follows the object (thesis 5.2)",
       "lock"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstFeatureTrackRoiMode", values));
  return id;
}

static void reset_tracking(GstFeatureTrack *self, const char *why) {
  GST_DEBUG_OBJECT(self, "tracks start anew: %s", why);
  self->state->tracker.reset();
  self->state->lock.release();
  self->state->lock_released = false;
  self->state->prev_pts_ns = haptic::kNoTimeNs;
  self->state->prev_stamp_ns = haptic::kNoTimeNs;
  self->state->have_prev = false;
}

static void gst_feature_track_set_property(GObject *object, guint prop_id, const GValue *value,
                                           GParamSpec *pspec) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_MAX_FEATURES:
      self->max_features = g_value_get_int(value);
      break;
    case PROP_QUALITY_LEVEL:
      self->quality_level = g_value_get_double(value);
      break;
    case PROP_MIN_DISTANCE:
      self->min_distance = g_value_get_double(value);
      break;
    case PROP_WIN_SIZE:
      self->win_size = g_value_get_int(value);
      break;
    case PROP_PYRAMID_LEVELS:
      self->pyramid_levels = g_value_get_int(value);
      break;
    case PROP_MIN_FEATURES:
      self->min_features = g_value_get_int(value);
      break;
    case PROP_ROI_MODE:
      self->roi_mode = static_cast<GstFeatureTrackRoiMode>(g_value_get_enum(value));
      break;
    case PROP_ROI_X:
      self->roi_x = g_value_get_double(value);
      break;
    case PROP_ROI_Y:
      self->roi_y = g_value_get_double(value);
      break;
    case PROP_ROI_SIZE:
      self->roi_size = g_value_get_double(value);
      break;
    case PROP_MODEL_FILE:
      g_free(self->model_file);
      self->model_file = g_value_dup_string(value);
      break;
    case PROP_LOCKED:
      self->locked = g_value_get_boolean(value);
      self->lock_requested = self->locked;
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_feature_track_get_property(GObject *object, guint prop_id, GValue *value,
                                           GParamSpec *pspec) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
    case PROP_MAX_FEATURES:
      g_value_set_int(value, self->max_features);
      break;
    case PROP_QUALITY_LEVEL:
      g_value_set_double(value, self->quality_level);
      break;
    case PROP_MIN_DISTANCE:
      g_value_set_double(value, self->min_distance);
      break;
    case PROP_WIN_SIZE:
      g_value_set_int(value, self->win_size);
      break;
    case PROP_PYRAMID_LEVELS:
      g_value_set_int(value, self->pyramid_levels);
      break;
    case PROP_MIN_FEATURES:
      g_value_set_int(value, self->min_features);
      break;
    case PROP_ROI_MODE:
      g_value_set_enum(value, self->roi_mode);
      break;
    case PROP_ROI_X:
      g_value_set_double(value, self->roi_x);
      break;
    case PROP_ROI_Y:
      g_value_set_double(value, self->roi_y);
      break;
    case PROP_ROI_SIZE:
      g_value_set_double(value, self->roi_size);
      break;
    case PROP_MODEL_FILE:
      g_value_set_string(value, self->model_file);
      break;
    case PROP_LOCKED:
      g_value_set_boolean(value, self->locked);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

/* A CV_8UC1 view of the luma plane; packed formats go through one kept
 * buffer, everything else is viewed in place. */
static cv::Mat luma_of(GstFeatureTrack *self, GstVideoFrame *frame) {
  const int w = GST_VIDEO_FRAME_COMP_WIDTH(frame, 0);
  const int h = GST_VIDEO_FRAME_COMP_HEIGHT(frame, 0);
  auto *data = static_cast<guint8 *>(GST_VIDEO_FRAME_COMP_DATA(frame, 0));
  const int stride = GST_VIDEO_FRAME_COMP_STRIDE(frame, 0);
  const int pstride = GST_VIDEO_FRAME_COMP_PSTRIDE(frame, 0);
  if (pstride == 1) return cv::Mat(h, w, CV_8UC1, data, stride);
  cv::Mat &luma = self->state->packed_luma;
  luma.create(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const guint8 *s = data + static_cast<size_t>(y) * stride;
    guint8 *d = luma.ptr<guint8>(y);
    for (int x = 0; x < w; ++x) d[x] = s[x * pstride];
  }
  return luma;
}

static GstFlowReturn gst_feature_track_transform_ip(GstBaseTransform *trans, GstBuffer *buf) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(trans);
  GstVideoFilter *filter = GST_VIDEO_FILTER(trans);
  FeatureTrackState *st = self->state;

  haptic::TrackerParams params;
  GstFeatureTrackRoiMode roi_mode;
  double roi_x, roi_y, roi_size;
  GST_OBJECT_LOCK(self);
  params.detect.max_corners = self->max_features;
  params.detect.quality_level = self->quality_level;
  params.detect.min_distance_px = self->min_distance;
  params.win_size_px = self->win_size;
  params.pyramid_levels = self->pyramid_levels;
  params.min_features = self->min_features;
  roi_mode = self->roi_mode;
  roi_x = self->roi_x;
  roi_y = self->roi_y;
  roi_size = self->roi_size;
  const bool have_pointer = self->have_pointer;
  const cv::Point2d pointer_px(self->pointer_x_px, self->pointer_y_px);
  const double pointer_side = self->pointer_side;
  const bool lock_requested = self->lock_requested;
  self->lock_requested = FALSE;
  GST_OBJECT_UNLOCK(self);

  if (GST_BUFFER_FLAG_IS_SET(buf, GST_BUFFER_FLAG_DISCONT) && st->have_prev)
    reset_tracking(self, "discontinuity");

  GstVideoFrame frame;
  // NO_REF: a mapped frame would otherwise hold a second ref on the buffer
  // and make it unwritable for the meta we add.
  if (!gst_video_frame_map(
          &frame, &filter->in_info, buf,
          static_cast<GstMapFlags>(GST_MAP_READ | GST_VIDEO_FRAME_MAP_FLAG_NO_REF))) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Could not read the video frame."),
                      ("gst_video_frame_map failed"));
    return GST_FLOW_ERROR;
  }

  const int64_t pts_ns =
      GST_BUFFER_PTS_IS_VALID(buf) ? static_cast<int64_t>(GST_BUFFER_PTS(buf)) : haptic::kNoTimeNs;
  const int64_t duration_ns = GST_BUFFER_DURATION_IS_VALID(buf)
                                  ? static_cast<int64_t>(GST_BUFFER_DURATION(buf))
                                  : haptic::kNoTimeNs;
  const GstVideoInfo *info = &filter->in_info;
  const int64_t period_ns =
      info->fps_n > 0
          ? static_cast<int64_t>(gst_util_uint64_scale_int(GST_SECOND, info->fps_d, info->fps_n))
          : haptic::kNoTimeNs;
  // A PTS step of more than ten frames (or 2 s at unknown rate) is a jump in
  // the time line, not the time between two neighbouring frames.
  const int64_t max_gap_ns = period_ns > 0 ? 10 * period_ns : 2 * static_cast<int64_t>(GST_SECOND);
  // A step of less than a tenth of a frame (or 1 ms at unknown rate) is a
  // broken stamp, not the time between two frames.
  const int64_t min_dt_ns = period_ns > 0 ? period_ns / 10 : static_cast<int64_t>(GST_MSECOND);

  GstFlowReturn ret = GST_FLOW_OK;
  try {
    cv::Mat luma = luma_of(self, &frame);
    const cv::Size size = luma.size();
    cv::Rect roi(0, 0, size.width, size.height);
    const cv::Point2d pick_px =
        have_pointer ? pointer_px : cv::Point2d(roi_x * size.width, roi_y * size.height);
    switch (roi_mode) {
      case GST_FEATURE_TRACK_ROI_FULL:
        break;
      case GST_FEATURE_TRACK_ROI_FIXED:
        roi = haptic::square_roi(size, roi_x, roi_y, roi_size);
        break;
      case GST_FEATURE_TRACK_ROI_POINTER:
      case GST_FEATURE_TRACK_ROI_NAVIGATION:
        // Until the user points, the roi-x/roi-y square.
        roi = haptic::square_roi(size, pick_px.x / size.width, pick_px.y / size.height,
                                 have_pointer ? pointer_side : roi_size);
        break;
      case GST_FEATURE_TRACK_ROI_LOCK:
        if (lock_requested || (!st->lock.engaged() && !st->lock_released)) {
          st->lock.engage(pick_px);
          st->lock_released = false;
          st->tracker.reset();  // features of the picked object only
          GST_DEBUG_OBJECT(self, "region locked at (%.0f, %.0f) px", pick_px.x, pick_px.y);
        }
        roi = haptic::square_roi(size, st->lock.centre_px().x / size.width,
                                 st->lock.centre_px().y / size.height, roi_size);
        break;
    }
    const std::vector<haptic::Track> &tracks = st->tracker.process(luma, roi, params);
    if (roi_mode == GST_FEATURE_TRACK_ROI_LOCK && st->lock.engaged() &&
        !st->lock.follow(tracks, roi, size)) {
      st->lock_released = true;
      GST_OBJECT_LOCK(self);
      self->locked = FALSE;
      GST_OBJECT_UNLOCK(self);
      GST_ELEMENT_WARNING(self, STREAM, FAILED,
                          ("Lost the locked object: the region stays where it was; click or set "
                           "locked=true to pick again."),
                          ("no feature followed inside the region for 5 frames"));
    }

    // Δt for eq. (1)/(9): from the PTS, with the fallbacks of frame_interval().
    haptic::FrameInterval dt{0, haptic::IntervalSource::None};
    if (st->have_prev) {
      dt = haptic::frame_interval(st->prev_pts_ns, pts_ns, duration_ns, period_ns, max_gap_ns,
                                  min_dt_ns);
      if (dt.source != haptic::IntervalSource::Pts && dt.source != st->last_source)
        GST_WARNING_OBJECT(self,
                           "time stamps unusable for Δt (previous %" G_GINT64_FORMAT
                           " ns, this %" G_GINT64_FORMAT " ns): using the %s",
                           st->prev_pts_ns, pts_ns, haptic::interval_source_name(dt.source));
      st->last_source = dt.source;
    }
    // A duplicated or missing stamp: this frame's time is the previous one
    // plus the Δt used, so the next good stamp measures one interval, not
    // all the frames since the last good one. A stamp going backwards or
    // jumping starts a new time line from itself.
    const bool stamp_unusable = pts_ns < 0 || pts_ns == st->prev_stamp_ns;
    st->prev_pts_ns = st->have_prev && stamp_unusable && st->prev_pts_ns >= 0
                          ? st->prev_pts_ns + dt.dt_ns
                          : pts_ns;
    st->prev_stamp_ns = pts_ns;
    st->have_prev = true;

    GstHapticTracksMeta *meta =
        gst_buffer_add_haptic_tracks_meta(buf, static_cast<guint>(tracks.size()));
    const cv::Rect &r = st->tracker.last_roi();
    meta->roi = GstHapticRect{static_cast<gfloat>(r.x), static_cast<gfloat>(r.y),
                              static_cast<gfloat>(r.width), static_cast<gfloat>(r.height)};
    meta->dt = dt.source == haptic::IntervalSource::None ? GST_CLOCK_TIME_NONE
                                                         : static_cast<GstClockTime>(dt.dt_ns);
    for (size_t i = 0; i < tracks.size(); ++i) {
      const haptic::Track &t = tracks[i];
      GstHapticTrack &m = meta->tracks[i];
      m.id = t.id;
      m.age = t.age;
      m.prev_x = t.prev_px.x;
      m.prev_y = t.prev_px.y;
      m.x = t.cur_px.x;
      m.y = t.cur_px.y;
      m.status = static_cast<guint8>(t.status);
    }
    if (st->tracker.detected_last_frame())
      GST_DEBUG_OBJECT(self, "detected corners: %u tracks now", static_cast<guint>(tracks.size()));
    GST_LOG_OBJECT(self, "%u tracks, dt %" G_GINT64_FORMAT " ns (%s)",
                   static_cast<guint>(tracks.size()), dt.dt_ns,
                   haptic::interval_source_name(dt.source));

    if (tracks.empty() && !st->warned_no_features) {
      st->warned_no_features = true;
      if (st->tracker.model_mode())
        GST_ELEMENT_WARNING(self, STREAM, FAILED,
                            ("Every model point is lost: no pose, so no 6DOF force, until the "
                             "stream restarts."),
                            ("region %dx%d at (%d,%d)", r.width, r.height, r.x, r.y));
      else
        GST_ELEMENT_WARNING(self, STREAM, FAILED,
                            ("No features to track: the video (or region) looks textureless, so "
                             "no motion can be felt until texture appears."),
                            ("region %dx%d at (%d,%d)", r.width, r.height, r.x, r.y));
    } else if (!tracks.empty()) {
      st->warned_no_features = false;
    }
  } catch (const cv::Exception &e) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Feature tracking failed on this frame."),
                      ("OpenCV: %s", e.what()));
    ret = GST_FLOW_ERROR;
  }
  gst_video_frame_unmap(&frame);
  return ret;
}

static gboolean gst_feature_track_set_info(GstVideoFilter *filter, GstCaps *, GstVideoInfo *,
                                           GstCaps *, GstVideoInfo *) {
  reset_tracking(GST_FEATURE_TRACK(filter), "caps changed");
  return TRUE;
}

static gboolean gst_feature_track_sink_event(GstBaseTransform *trans, GstEvent *event) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(trans);
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_FLUSH_STOP:
      reset_tracking(self, "flush");
      break;
    case GST_EVENT_SEGMENT:
      reset_tracking(self, "new segment");
      break;
    default:
      break;
  }
  return GST_BASE_TRANSFORM_CLASS(gst_feature_track_parent_class)->sink_event(trans, event);
}

/* The pointer arrives upstream: haptic-pointer events from spidarsink, and
 * navigation events from a video sink (coordinates already in this
 * element's video space). Events at 1 kHz are coalesced: only the latest
 * position is kept, and read once per frame. */
static gboolean gst_feature_track_src_event(GstBaseTransform *trans, GstEvent *event) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(trans);
  GstVideoFilter *filter = GST_VIDEO_FILTER(trans);
  const int w = GST_VIDEO_INFO_WIDTH(&filter->in_info), h = GST_VIDEO_INFO_HEIGHT(&filter->in_info);
  GST_OBJECT_LOCK(self);
  const GstFeatureTrackRoiMode mode = self->roi_mode;
  const double base = self->roi_size;
  GST_OBJECT_UNLOCK(self);
  GstHapticPointer p;
  if (GST_EVENT_TYPE(event) == GST_EVENT_CUSTOM_UPSTREAM &&
      gst_event_has_name(event, GST_HAPTIC_POINTER_EVENT_NAME)) {
    if (!gst_haptic_pointer_event_parse(event, &p)) {
      GST_DEBUG_OBJECT(self, "haptic-pointer event with missing or non-finite fields: ignored");
    } else if ((mode == GST_FEATURE_TRACK_ROI_POINTER || mode == GST_FEATURE_TRACK_ROI_LOCK) &&
               w > 0 && h > 0) {
      const cv::Point2d c = haptic::pointer_to_image(cv::Vec3d(p.position), cv::Vec3d(p.workspace),
                                                     cv::Size(w, h));  // eq. (8a)/(8b)
      GST_OBJECT_LOCK(self);
      self->have_pointer = TRUE;
      self->pointer_x_px = c.x;
      self->pointer_y_px = c.y;
      self->pointer_side = haptic::pointer_side_fraction(p.position[2], p.workspace[2], base);
      GST_OBJECT_UNLOCK(self);
    }
    gst_event_unref(event);  // ours: it goes no further upstream
    return TRUE;
  }
  if (GST_EVENT_TYPE(event) == GST_EVENT_NAVIGATION &&
      (mode == GST_FEATURE_TRACK_ROI_NAVIGATION || mode == GST_FEATURE_TRACK_ROI_LOCK)) {
    gdouble x = 0, y = 0, dx = 0, dy = 0;
    gint button = 0;
    switch (gst_navigation_event_get_type(event)) {
      case GST_NAVIGATION_EVENT_MOUSE_MOVE:
        if (gst_navigation_event_parse_mouse_move_event(event, &x, &y) &&
            mode == GST_FEATURE_TRACK_ROI_NAVIGATION) {
          GST_OBJECT_LOCK(self);
          if (!self->have_pointer) self->pointer_side = base;
          self->have_pointer = TRUE;
          self->pointer_x_px = x;
          self->pointer_y_px = y;
          GST_OBJECT_UNLOCK(self);
        }
        break;
      case GST_NAVIGATION_EVENT_MOUSE_SCROLL:
        if (gst_navigation_event_parse_mouse_scroll_event(event, &x, &y, &dx, &dy)) {
          GST_OBJECT_LOCK(self);
          if (!self->have_pointer) self->pointer_side = base;
          // Wheel up (away from the user) narrows, like pushing the grip to −z.
          self->pointer_side = std::clamp(self->pointer_side * std::pow(1.1, -dy), 0.02, 1.0);
          GST_OBJECT_UNLOCK(self);
        }
        break;
      case GST_NAVIGATION_EVENT_MOUSE_BUTTON_PRESS:
        if (gst_navigation_event_parse_mouse_button_event(event, &button, &x, &y)) {
          GST_OBJECT_LOCK(self);
          self->have_pointer = TRUE;
          self->pointer_x_px = x;
          self->pointer_y_px = y;
          if (!self->pointer_side) self->pointer_side = base;
          if (mode == GST_FEATURE_TRACK_ROI_LOCK) self->lock_requested = self->locked = TRUE;
          GST_OBJECT_UNLOCK(self);
        }
        break;
      default:
        break;
    }
  }
  return GST_BASE_TRANSFORM_CLASS(gst_feature_track_parent_class)->src_event(trans, event);
}

static gboolean gst_feature_track_start(GstBaseTransform *trans) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(trans);
  GST_OBJECT_LOCK(self);
  const std::string model_file = self->model_file ? self->model_file : "";
  GST_OBJECT_UNLOCK(self);
  std::vector<cv::Point2f> model_points;
  if (!model_file.empty()) {
    // 6DOF: follow the model file's image points instead of detecting.
    haptic::pose::ModelFile model;
    std::string error;
    if (!haptic::pose::read_model_file(model_file, &model, &error)) {
      GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("%s", error.c_str()),
                        ("model-file=%s", model_file.c_str()));
      return FALSE;
    }
    for (const cv::Point2d &q : model.image_points_px)
      model_points.emplace_back(static_cast<float>(q.x), static_cast<float>(q.y));
    GST_INFO_OBJECT(self, "following the %zu image points of %s", model_points.size(),
                    model_file.c_str());
  }
  self->state->tracker.set_model_points(model_points);
  reset_tracking(self, "start");
  self->state->warned_no_features = false;
  return TRUE;
}

static void gst_feature_track_finalize(GObject *object) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(object);
  delete self->state;
  self->state = nullptr;
  g_free(self->model_file);
  G_OBJECT_CLASS(gst_feature_track_parent_class)->finalize(object);
}

static void gst_feature_track_class_init(GstFeatureTrackClass *klass) {
  GObjectClass *gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS(klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS(klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS(klass);

  gobject_class->set_property = gst_feature_track_set_property;
  gobject_class->get_property = gst_feature_track_get_property;
  gobject_class->finalize = gst_feature_track_finalize;

  const auto flags = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_PLAYING);
  g_object_class_install_property(
      gobject_class, PROP_MAX_FEATURES,
      g_param_spec_int("max-features", "Max features", "Most features tracked at once", 1, 10000,
                       DEFAULT_MAX_FEATURES, flags));
  g_object_class_install_property(
      gobject_class, PROP_QUALITY_LEVEL,
      g_param_spec_double("quality-level", "Quality level",
                          "Shi-Tomasi threshold, fraction of the strongest corner's eigenvalue",
                          1e-6, 1.0, DEFAULT_QUALITY_LEVEL, flags));
  g_object_class_install_property(
      gobject_class, PROP_MIN_DISTANCE,
      g_param_spec_double("min-distance", "Min distance", "Least distance between features (px)",
                          0.0, 1000.0, DEFAULT_MIN_DISTANCE, flags));
  g_object_class_install_property(
      gobject_class, PROP_WIN_SIZE,
      g_param_spec_int("win-size", "Window size", "Lucas-Kanade window side (px, odd)", 5, 101,
                       DEFAULT_WIN_SIZE, flags));
  g_object_class_install_property(
      gobject_class, PROP_PYRAMID_LEVELS,
      g_param_spec_int("pyramid-levels", "Pyramid levels",
                       "Lucas-Kanade pyramid levels above the base (0: no pyramid)", 0, 8,
                       DEFAULT_PYRAMID_LEVELS, flags));
  g_object_class_install_property(
      gobject_class, PROP_MIN_FEATURES,
      g_param_spec_int("min-features", "Min features",
                       "Detect new features when fewer tracks than this are alive", 0, 10000,
                       DEFAULT_MIN_FEATURES, flags));
  g_object_class_install_property(
      gobject_class, PROP_ROI_MODE,
      g_param_spec_enum("roi-mode", "Region mode", "Where features are taken from",
                        gst_feature_track_roi_mode_get_type(), DEFAULT_ROI_MODE, flags));
  g_object_class_install_property(
      gobject_class, PROP_ROI_X,
      g_param_spec_double("roi-x", "Region centre x", "Region centre, fraction of the width", 0.0,
                          1.0, DEFAULT_ROI_X, flags));
  g_object_class_install_property(
      gobject_class, PROP_ROI_Y,
      g_param_spec_double("roi-y", "Region centre y", "Region centre, fraction of the height", 0.0,
                          1.0, DEFAULT_ROI_Y, flags));
  g_object_class_install_property(
      gobject_class, PROP_ROI_SIZE,
      g_param_spec_double("roi-size", "Region size",
                          "Side of the square region, fraction of the smaller dimension", 0.0, 1.0,
                          DEFAULT_ROI_SIZE, flags));

  g_object_class_install_property(
      gobject_class, PROP_MODEL_FILE,
      g_param_spec_string(
          "model-file", "Model file",
          "6DOF: follow exactly the image_points of this model file (YAML/JSON, see posit-pose), "
          "id = row, instead of detecting features; they are the points of the first frame",
          nullptr,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                   GST_PARAM_MUTABLE_READY)));

  g_object_class_install_property(
      gobject_class, PROP_LOCKED,
      g_param_spec_boolean("locked", "Locked",
                           "roi-mode=lock: TRUE while the region follows its object; set TRUE to "
                           "pick again at the pointer (or roi-x/roi-y), FALSE to let go",
                           TRUE, flags));

  gst_element_class_set_static_metadata(
      element_class, "Feature tracker", "Filter/Analyzer/Video",
      "Shi-Tomasi features tracked by pyramidal Lucas-Kanade; attaches GstHapticTracksMeta",
      "gst-haptic developers");
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);

  /* In place, READ map of our own: the pixels are never written nor copied. */
  trans_class->transform_ip = gst_feature_track_transform_ip;
  trans_class->transform_ip_on_passthrough = FALSE;
  trans_class->sink_event = gst_feature_track_sink_event;
  trans_class->src_event = gst_feature_track_src_event;
  trans_class->start = gst_feature_track_start;
  filter_class->set_info = gst_feature_track_set_info;

  GST_DEBUG_CATEGORY_INIT(gst_feature_track_debug, "featuretrack", 0, "Feature tracker");
  gst_type_mark_as_plugin_api(gst_feature_track_roi_mode_get_type(),
                              static_cast<GstPluginAPIFlags>(0));
}

static void gst_feature_track_init(GstFeatureTrack *self) {
  self->max_features = DEFAULT_MAX_FEATURES;
  self->quality_level = DEFAULT_QUALITY_LEVEL;
  self->min_distance = DEFAULT_MIN_DISTANCE;
  self->win_size = DEFAULT_WIN_SIZE;
  self->pyramid_levels = DEFAULT_PYRAMID_LEVELS;
  self->min_features = DEFAULT_MIN_FEATURES;
  self->roi_mode = DEFAULT_ROI_MODE;
  self->roi_x = DEFAULT_ROI_X;
  self->roi_y = DEFAULT_ROI_Y;
  self->roi_size = DEFAULT_ROI_SIZE;
  self->model_file = nullptr;
  self->have_pointer = FALSE;
  self->pointer_x_px = self->pointer_y_px = 0.0;
  self->pointer_side = DEFAULT_ROI_SIZE;
  self->lock_requested = FALSE;
  self->locked = TRUE;
  self->state = new FeatureTrackState();
}
