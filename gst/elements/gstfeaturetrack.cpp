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
 * (GRAY8 and the planar and semi-planar YUV formats without any copy), maps
 * the frame READ only, and never needs a videoconvert in front of it.
 * Formats without a luma plane are made into luma in one kept buffer: packed
 * YUY2/UYVY/YVYU by their Y bytes, GRAY16_LE/BE by the high byte (16 → 8
 * bit), and RGB in any channel order (RGB, BGR, RGBx, BGRx, xRGB, xBGR,
 * RGBA, BGRA, ARGB, ABGR: what Cinepak, pngdec and jpegdec may output) by
 * the BT.601 weights Y = 0.299 R + 0.587 G + 0.114 B (src/features/luma.h). Corners are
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
 * before the tee so that both kinds of event reach it; without a single
 * haptic-pointer event in the first 30 frames of roi-mode=pointer it warns
 * once and says so. roi-mode=lock, the thesis's proposed fix for
 * object-rich scenes (5.2), picks the region once (roi-x/roi-y, a click, or
 * the pointer when locked is set) and then moves it with the object's own
 * tracked motion; it lets go when the object is lost (a warning) or when
 * locked is set FALSE, and the region then stays where it was. Until the
 * user points, the roi-x/roi-y square is used. A region with nothing in it
 * (roi-size=0, or wholly outside the frame) is warned about once as empty.
 * The region logic is haptic::RegionSelector (src/region/region_selector.h),
 * Δt haptic::FrameClock (src/motion/frame_clock.h): the PTS step, else the
 * buffer duration, else the caps frame rate; the first interval after a
 * flush or seek is the frame's duration when the PTS step is short (an
 * accurate seek clips the first frame's stamp). Frames with none of the
 * three (multifilesrc ! pngdec without a frame rate) give no velocity, and
 * a warning once that names the fix: give the source a frame rate.
 *
 * GST_DEBUG=featuretrack:6 tells the story frame by frame: a LOG line per
 * frame (time, tracks followed, new and lost, region, Δt and its source),
 * DEBUG lines for what changes state (detection, restarts, the lock, the
 * source of Δt).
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

#include <string>

#include "features/feature_tracker.h"
#include "features/luma.h"
#include "videoluma.h"
#include <gst/haptic/hapticwarn-private.h>
#include "motion/frame_clock.h"
#include "pose/model_file.h"
#include "region/region_selector.h"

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
  PROP_MIN_EIGEN,
  PROP_MAX_ERROR,
  PROP_FB_THRESHOLD,
  PROP_CUT_THRESHOLD,
  PROP_CUT_LOST_FRACTION,
  PROP_METHOD,
};

// The enum of roi-mode is haptic::RegionMode, value for value.
static_assert(GST_FEATURE_TRACK_ROI_FULL == static_cast<int>(haptic::RegionMode::Full) &&
              GST_FEATURE_TRACK_ROI_FIXED == static_cast<int>(haptic::RegionMode::Fixed) &&
              GST_FEATURE_TRACK_ROI_POINTER == static_cast<int>(haptic::RegionMode::Pointer) &&
              GST_FEATURE_TRACK_ROI_NAVIGATION ==
                  static_cast<int>(haptic::RegionMode::Navigation) &&
              GST_FEATURE_TRACK_ROI_LOCK == static_cast<int>(haptic::RegionMode::Lock));

/* Everything that outlives a frame lives in src/; the element keeps only
 * what maps buffers onto it. Streaming thread only. */
struct FeatureTrackState {
  haptic::FeatureTracker tracker;
  haptic::FrameClock clock;
  cv::Mat kept_luma;  // luma of formats without a luma plane, kept between frames
  GstHapticWarnOnce warn_no_features, warn_empty_region, warn_no_pointer, warn_lock_lost,
      warn_no_time;
};

struct _GstFeatureTrack {
  GstVideoFilter parent;
  haptic::TrackerParams params; /* under the object lock */
  gchar *model_file;            /* under the object lock */
  /* roi-mode, roi-x/y/size, locked and the pointer: its own mutex, as
   * pointer and navigation events arrive on other threads. */
  haptic::RegionSelector *region;
  FeatureTrackState *state;
};

#define VIDEO_FORMATS                                                                      \
  "{ GRAY8, I420, YV12, NV12, NV21, Y41B, Y42B, Y444, A420, YUY2, UYVY, YVYU, GRAY16_LE, " \
  "GRAY16_BE, RGB, BGR, RGBx, BGRx, xRGB, xBGR, RGBA, BGRA, ARGB, ABGR }"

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

static GType gst_feature_track_method_get_type(void) {
  static gsize id = 0;
  static const GEnumValue values[] = {
      {GST_FEATURE_TRACK_METHOD_LK,
       "Pyramidal Lucas-Kanade at each feature (thesis 3.1.2), with its checks", "lk"},
      {GST_FEATURE_TRACK_METHOD_DIS,
       "Dense inverse search flow (OpenCV DISOpticalFlow, ultrafast) read at each feature", "dis"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&id))
    g_once_init_leave(&id, g_enum_register_static("GstFeatureTrackMethod", values));
  return id;
}

static void reset_tracking(GstFeatureTrack *self, const char *why) {
  GST_DEBUG_OBJECT(self, "tracks start anew: %s", why);
  self->state->tracker.reset();
  self->state->clock.reset();
  self->region->reset();
}

static void gst_feature_track_set_property(GObject *object, guint prop_id, const GValue *value,
                                           GParamSpec *pspec) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(object);
  GST_OBJECT_LOCK(self);
  haptic::TrackerParams &p = self->params;
  haptic::RegionSettings r = self->region->settings();
  switch (prop_id) {
    case PROP_MAX_FEATURES:
      p.detect.max_corners = g_value_get_int(value);
      break;
    case PROP_QUALITY_LEVEL:
      p.detect.quality_level = g_value_get_double(value);
      break;
    case PROP_MIN_DISTANCE:
      p.detect.min_distance_px = g_value_get_double(value);
      break;
    case PROP_WIN_SIZE:
      p.win_size_px = g_value_get_int(value);
      break;
    case PROP_PYRAMID_LEVELS:
      p.pyramid_levels = g_value_get_int(value);
      break;
    case PROP_MIN_FEATURES:
      p.min_features = g_value_get_int(value);
      break;
    case PROP_ROI_MODE:
      r.mode = static_cast<haptic::RegionMode>(g_value_get_enum(value));
      break;
    case PROP_ROI_X:
      r.centre_x = g_value_get_double(value);
      break;
    case PROP_ROI_Y:
      r.centre_y = g_value_get_double(value);
      break;
    case PROP_ROI_SIZE:
      r.side = g_value_get_double(value);
      break;
    case PROP_MODEL_FILE:
      g_free(self->model_file);
      self->model_file = g_value_dup_string(value);
      break;
    case PROP_MIN_EIGEN:
      p.min_eigen = g_value_get_double(value);
      break;
    case PROP_MAX_ERROR:
      p.max_error = g_value_get_double(value);
      break;
    case PROP_FB_THRESHOLD:
      p.fb_threshold_px = g_value_get_double(value);
      break;
    case PROP_CUT_THRESHOLD:
      p.cut_histogram_distance = g_value_get_double(value);
      break;
    case PROP_CUT_LOST_FRACTION:
      p.cut_lost_fraction = g_value_get_double(value);
      break;
    case PROP_METHOD:
      p.method = g_value_get_enum(value) == GST_FEATURE_TRACK_METHOD_DIS ? haptic::TrackMethod::Dis
                                                                         : haptic::TrackMethod::Lk;
      break;
    case PROP_LOCKED:
      if (g_value_get_boolean(value))
        self->region->request_lock();
      else
        self->region->let_go();
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  self->region->set_settings(r);
  GST_OBJECT_UNLOCK(self);
}

static void gst_feature_track_get_property(GObject *object, guint prop_id, GValue *value,
                                           GParamSpec *pspec) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(object);
  GST_OBJECT_LOCK(self);
  const haptic::TrackerParams &p = self->params;
  const haptic::RegionSettings r = self->region->settings();
  switch (prop_id) {
    case PROP_MAX_FEATURES:
      g_value_set_int(value, p.detect.max_corners);
      break;
    case PROP_QUALITY_LEVEL:
      g_value_set_double(value, p.detect.quality_level);
      break;
    case PROP_MIN_DISTANCE:
      g_value_set_double(value, p.detect.min_distance_px);
      break;
    case PROP_WIN_SIZE:
      g_value_set_int(value, p.win_size_px);
      break;
    case PROP_PYRAMID_LEVELS:
      g_value_set_int(value, p.pyramid_levels);
      break;
    case PROP_MIN_FEATURES:
      g_value_set_int(value, p.min_features);
      break;
    case PROP_ROI_MODE:
      g_value_set_enum(value, static_cast<gint>(r.mode));
      break;
    case PROP_ROI_X:
      g_value_set_double(value, r.centre_x);
      break;
    case PROP_ROI_Y:
      g_value_set_double(value, r.centre_y);
      break;
    case PROP_ROI_SIZE:
      g_value_set_double(value, r.side);
      break;
    case PROP_MODEL_FILE:
      g_value_set_string(value, self->model_file);
      break;
    case PROP_LOCKED:
      g_value_set_boolean(value, self->region->locked());
      break;
    case PROP_MIN_EIGEN:
      g_value_set_double(value, p.min_eigen);
      break;
    case PROP_MAX_ERROR:
      g_value_set_double(value, p.max_error);
      break;
    case PROP_FB_THRESHOLD:
      g_value_set_double(value, p.fb_threshold_px);
      break;
    case PROP_CUT_THRESHOLD:
      g_value_set_double(value, p.cut_histogram_distance);
      break;
    case PROP_CUT_LOST_FRACTION:
      g_value_set_double(value, p.cut_lost_fraction);
      break;
    case PROP_METHOD:
      g_value_set_enum(value, p.method == haptic::TrackMethod::Dis ? GST_FEATURE_TRACK_METHOD_DIS
                                                                   : GST_FEATURE_TRACK_METHOD_LK);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

/* What the user should hear about this frame's region and tracks, once per
 * cause (gst/haptic/hapticwarn-private.h). */
static void warn_about_region(GstFeatureTrack *self, const haptic::FrameRegion &region,
                              size_t n_tracks) {
  FeatureTrackState *st = self->state;
  const cv::Rect &r = region.roi_px;
  if (region.no_pointer_source)
    GST_HAPTIC_WARN_ONCE(
        st->warn_no_pointer, self, STREAM, FAILED,
        ("roi-mode=pointer, but no haptic-pointer event has come in %d frames, so the region "
         "stays at roi-x/roi-y: put a haptic sink with pointer=true (spidarsink) downstream, "
         "and featuretrack before any tee so that the events reach it.",
         haptic::RegionSelector::kPointerWaitFrames),
        ("no haptic-pointer event since start"));
  if (region.empty) {
    GST_HAPTIC_WARN_ONCE(
        st->warn_empty_region, self, STREAM, FAILED,
        ("The region is empty (roi-size=0, or a region wholly outside the frame): nothing is "
         "tracked, so no motion can be felt. Give roi-size above 0 and a centre inside the "
         "frame."),
        ("region %dx%d at (%d,%d)", r.width, r.height, r.x, r.y));
    return;
  }
  st->warn_empty_region.arm();
  if (n_tracks > 0) {
    st->warn_no_features.arm();
  } else if (st->tracker.model_mode()) {
    GST_HAPTIC_WARN_ONCE(st->warn_no_features, self, STREAM, FAILED,
                         ("Every model point is lost: no pose, so no 6DOF force, until the "
                          "stream restarts."),
                         ("region %dx%d at (%d,%d)", r.width, r.height, r.x, r.y));
  } else {
    GST_HAPTIC_WARN_ONCE(st->warn_no_features, self, STREAM, FAILED,
                         ("No features to track: the video (or region) looks textureless, so "
                          "no motion can be felt until texture appears."),
                         ("region %dx%d at (%d,%d)", r.width, r.height, r.x, r.y));
  }
}

static GstFlowReturn gst_feature_track_transform_ip(GstBaseTransform *trans, GstBuffer *buf) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(trans);
  FeatureTrackState *st = self->state;
  GST_OBJECT_LOCK(self);
  const haptic::TrackerParams params = self->params;
  GST_OBJECT_UNLOCK(self);

  if (GST_BUFFER_FLAG_IS_SET(buf, GST_BUFFER_FLAG_DISCONT) && st->clock.has_previous())
    reset_tracking(self, "discontinuity");

  GstVideoFrame frame;
  // NO_REF: a mapped frame would otherwise hold a second ref on the buffer
  // and make it unwritable for the meta we add.
  if (!gst_video_frame_map(
          &frame, &GST_VIDEO_FILTER(trans)->in_info, buf,
          static_cast<GstMapFlags>(GST_MAP_READ | GST_VIDEO_FRAME_MAP_FLAG_NO_REF))) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Could not read the video frame."),
                      ("gst_video_frame_map failed"));
    return GST_FLOW_ERROR;
  }

  GstFlowReturn ret = GST_FLOW_OK;
  try {
    const cv::Mat luma = gst_haptic_frame_luma(&frame, self->state->kept_luma);
    const haptic::FrameRegion region = self->region->region_for_frame(luma.size());
    if (region.picked) {
      st->tracker.reset();  // features of the picked object only
      st->warn_lock_lost.arm();
      GST_DEBUG_OBJECT(self, "region locked at (%.0f, %.0f) px", region.centre_px.x,
                       region.centre_px.y);
    }
    const std::vector<haptic::Track> &tracks = st->tracker.process(luma, region.roi_px, params);
    const bool cut = st->tracker.cut_last_frame();
    if (cut)
      GST_DEBUG_OBJECT(self,
                       "shot cut at %" GST_TIME_FORMAT
                       " (luma histogram distance %.2f): tracks start anew",
                       GST_TIME_ARGS(GST_BUFFER_PTS(buf)), st->tracker.last_histogram_distance());
    if (self->region->follow(tracks, cut)) {
      GST_DEBUG_OBJECT(self, "lock lost: %s", cut ? "shot cut" : "no feature followed");
      if (cut)
        GST_HAPTIC_WARN_ONCE(
            st->warn_lock_lost, self, STREAM, FAILED,
            ("Lost the locked object at a shot cut: the region stays where it "
             "was; click or set locked=true to pick again."),
            ("shot cut, luma histogram distance %.2f", st->tracker.last_histogram_distance()));
      else
        GST_HAPTIC_WARN_ONCE(st->warn_lock_lost, self, STREAM, FAILED,
                             ("Lost the locked object: the region stays where it was; click or "
                              "set locked=true to pick again."),
                             ("no feature followed inside the region for %d frames",
                              haptic::RegionSelector::kLockPatienceFrames));
    }

    // Δt for eq. (1)/(9), by the one policy of the chain (frame_clock.h).
    const bool first_frame = !st->clock.has_previous();
    const int64_t pts_ns = GST_BUFFER_PTS_IS_VALID(buf) ? static_cast<int64_t>(GST_BUFFER_PTS(buf))
                                                        : haptic::kNoTimeNs;
    const haptic::FrameInterval dt = st->clock.tick(
        pts_ns, GST_BUFFER_DURATION_IS_VALID(buf) ? static_cast<int64_t>(GST_BUFFER_DURATION(buf))
                                                  : haptic::kNoTimeNs);
    if (!first_frame && dt.source == haptic::IntervalSource::None)
      GST_HAPTIC_WARN_ONCE(
          st->warn_no_time, self, STREAM, FAILED,
          ("The frames have no time stamps, no duration, and the caps no frame rate, so there "
           "is no time between frames: no velocity, no force. Give the source a frame rate, "
           "e.g. multifilesrc caps=\"image/png,framerate=30/1\" for an image sequence."),
          ("no PTS, no duration, framerate 0/1"));
    if (st->clock.source_changed())
      GST_DEBUG_OBJECT(self, "Δt now from the %s (PTS %" G_GINT64_FORMAT " ns)",
                       haptic::interval_source_name(dt.source), pts_ns);

    GstHapticTracksMeta *meta =
        gst_buffer_add_haptic_tracks_meta(buf, static_cast<guint>(tracks.size()));
    const cv::Rect &r = st->tracker.last_roi();
    meta->roi = GstHapticRect{static_cast<gfloat>(r.x), static_cast<gfloat>(r.y),
                              static_cast<gfloat>(r.width), static_cast<gfloat>(r.height)};
    meta->dt = dt.source == haptic::IntervalSource::None ? GST_CLOCK_TIME_NONE
                                                         : static_cast<GstClockTime>(dt.dt_ns);
    meta->flags = cut ? GST_HAPTIC_TRACKS_FLAG_CUT : GST_HAPTIC_TRACKS_FLAG_NONE;
    guint n_status[3] = {0, 0, 0};  // new, followed, lost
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
      ++n_status[m.status];
    }
    if (st->tracker.detected_last_frame() && n_status[0] > 0)  // a detection that found some
      GST_DEBUG_OBJECT(self, "detected corners: %u new, %u tracks now", n_status[0],
                       static_cast<guint>(tracks.size()));
    GST_LOG_OBJECT(self,
                   "frame %" GST_TIME_FORMAT
                   ": %u followed, %u new, %u lost (%d by LK error, %d forward-backward); "
                   "region %dx%d at (%d,%d); dt %" G_GINT64_FORMAT
                   " ns (%s); histogram distance %.3f%s",
                   GST_TIME_ARGS(GST_BUFFER_PTS(buf)), n_status[1], n_status[0], n_status[2],
                   st->tracker.rejected_error(), st->tracker.rejected_fb(), r.width, r.height, r.x,
                   r.y, dt.dt_ns, haptic::interval_source_name(dt.source),
                   st->tracker.last_histogram_distance(), cut ? " (shot cut)" : "");
    warn_about_region(self, region, tracks.size());
  } catch (const cv::Exception &e) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Feature tracking failed on this frame."),
                      ("OpenCV: %s", e.what()));
    ret = GST_FLOW_ERROR;
  }
  gst_video_frame_unmap(&frame);
  return ret;
}

static gboolean gst_feature_track_set_info(GstVideoFilter *filter, GstCaps *, GstVideoInfo *in,
                                           GstCaps *, GstVideoInfo *) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(filter);
  self->region->set_frame_size(cv::Size(GST_VIDEO_INFO_WIDTH(in), GST_VIDEO_INFO_HEIGHT(in)));
  self->state->clock.set_frame_period(
      in->fps_n > 0
          ? static_cast<int64_t>(gst_util_uint64_scale_int(GST_SECOND, in->fps_d, in->fps_n))
          : haptic::kNoTimeNs);
  reset_tracking(self, "caps changed");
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

/* The pointer arrives upstream: haptic-pointer events from spidarsink (ours:
 * they go no further), and navigation events from a video sink
 * (coordinates already in this element's video space). */
static gboolean gst_feature_track_src_event(GstBaseTransform *trans, GstEvent *event) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(trans);
  if (GST_EVENT_TYPE(event) == GST_EVENT_CUSTOM_UPSTREAM &&
      gst_event_has_name(event, GST_HAPTIC_POINTER_EVENT_NAME)) {
    GstHapticPointer p;
    if (gst_haptic_pointer_event_parse(event, &p))
      self->region->on_haptic_pointer(cv::Vec3d(p.position), cv::Vec3d(p.workspace));
    else
      GST_DEBUG_OBJECT(self, "haptic-pointer event with missing or non-finite fields: ignored");
    gst_event_unref(event);
    return TRUE;
  }
  if (GST_EVENT_TYPE(event) == GST_EVENT_NAVIGATION) {
    gdouble x = 0, y = 0, dx = 0, dy = 0;
    gint button = 0;
    switch (gst_navigation_event_get_type(event)) {
      case GST_NAVIGATION_EVENT_MOUSE_MOVE:
        if (gst_navigation_event_parse_mouse_move_event(event, &x, &y))
          self->region->on_mouse_move(cv::Point2d(x, y));
        break;
      case GST_NAVIGATION_EVENT_MOUSE_SCROLL:
        if (gst_navigation_event_parse_mouse_scroll_event(event, &x, &y, &dx, &dy))
          self->region->on_scroll(dy);
        break;
      case GST_NAVIGATION_EVENT_MOUSE_BUTTON_PRESS:
        if (gst_navigation_event_parse_mouse_button_event(event, &button, &x, &y))
          self->region->on_click(cv::Point2d(x, y));
        break;
      default:
        break;
    }
  }
  return GST_BASE_TRANSFORM_CLASS(gst_feature_track_parent_class)->src_event(trans, event);
}

static gboolean gst_feature_track_start(GstBaseTransform *trans) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(trans);
  FeatureTrackState *st = self->state;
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
  st->tracker.set_model_points(model_points);
  reset_tracking(self, "start");
  self->region->start();
  for (GstHapticWarnOnce *w : {&st->warn_no_features, &st->warn_empty_region, &st->warn_no_pointer,
                               &st->warn_lock_lost, &st->warn_no_time})
    w->arm();
  return TRUE;
}

static void gst_feature_track_finalize(GObject *object) {
  GstFeatureTrack *self = GST_FEATURE_TRACK(object);
  delete self->state;
  self->state = nullptr;
  delete self->region;
  self->region = nullptr;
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

  // Defaults are the src/ settings' own.
  const haptic::TrackerParams tracker;
  const haptic::RegionSettings region;
  const auto flags = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              GST_PARAM_MUTABLE_PLAYING);
  g_object_class_install_property(
      gobject_class, PROP_MAX_FEATURES,
      g_param_spec_int("max-features", "Max features", "Most features tracked at once", 1, 10000,
                       tracker.detect.max_corners, flags));
  g_object_class_install_property(
      gobject_class, PROP_QUALITY_LEVEL,
      g_param_spec_double("quality-level", "Quality level",
                          "Shi-Tomasi threshold, fraction of the strongest corner's eigenvalue",
                          1e-6, 1.0, tracker.detect.quality_level, flags));
  g_object_class_install_property(
      gobject_class, PROP_MIN_DISTANCE,
      g_param_spec_double("min-distance", "Min distance", "Least distance between features (px)",
                          0.0, 1000.0, tracker.detect.min_distance_px, flags));
  g_object_class_install_property(
      gobject_class, PROP_WIN_SIZE,
      g_param_spec_int("win-size", "Window size", "Lucas-Kanade window side (px, odd)", 5, 101,
                       tracker.win_size_px, flags));
  g_object_class_install_property(
      gobject_class, PROP_PYRAMID_LEVELS,
      g_param_spec_int("pyramid-levels", "Pyramid levels",
                       "Lucas-Kanade pyramid levels above the base (0: no pyramid)", 0, 8,
                       tracker.pyramid_levels, flags));
  g_object_class_install_property(
      gobject_class, PROP_MIN_FEATURES,
      g_param_spec_int("min-features", "Min features",
                       "Detect new features when fewer tracks than this are alive", 0, 10000,
                       tracker.min_features, flags));
  g_object_class_install_property(
      gobject_class, PROP_ROI_MODE,
      g_param_spec_enum("roi-mode", "Region mode", "Where features are taken from",
                        gst_feature_track_roi_mode_get_type(), static_cast<gint>(region.mode),
                        flags));
  g_object_class_install_property(
      gobject_class, PROP_ROI_X,
      g_param_spec_double("roi-x", "Region centre x", "Region centre, fraction of the width", 0.0,
                          1.0, region.centre_x, flags));
  g_object_class_install_property(
      gobject_class, PROP_ROI_Y,
      g_param_spec_double("roi-y", "Region centre y", "Region centre, fraction of the height", 0.0,
                          1.0, region.centre_y, flags));
  g_object_class_install_property(
      gobject_class, PROP_ROI_SIZE,
      g_param_spec_double("roi-size", "Region size",
                          "Side of the square region, fraction of the smaller dimension", 0.0, 1.0,
                          region.side, flags));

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
                           haptic::RegionSelector().locked(), flags));

  g_object_class_install_property(
      gobject_class, PROP_MIN_EIGEN,
      g_param_spec_double("min-eigen", "Min eigenvalue",
                          "A track is lost when its window's smallest gradient eigenvalue (per "
                          "px, cv::calcOpticalFlowPyrLK's minEigThreshold) is below this: no "
                          "texture to follow (0: off)",
                          0.0, 1.0, tracker.min_eigen, flags));
  g_object_class_install_property(
      gobject_class, PROP_MAX_ERROR,
      g_param_spec_double("max-error", "Max error",
                          "A track is lost when its Lucas-Kanade error (mean absolute intensity "
                          "difference over the window, 0..255) is above this (0: off)",
                          0.0, 255.0, tracker.max_error, flags));
  g_object_class_install_property(
      gobject_class, PROP_FB_THRESHOLD,
      g_param_spec_double("fb-threshold", "Forward-backward threshold",
                          "A track is lost when tracking it back into the previous frame lands "
                          "farther than this from where it started (px; 0: no check)",
                          0.0, 1000.0, tracker.fb_threshold_px, flags));
  g_object_class_install_property(
      gobject_class, PROP_CUT_THRESHOLD,
      g_param_spec_double("cut-threshold", "Cut threshold",
                          "A shot cut when the luma histogram of the whole frame changes by "
                          "this much from the previous frame (half the L1 distance of the "
                          "normalised histograms, 0..1; 0: off); no motion across it",
                          0.0, 1.0, tracker.cut_histogram_distance, flags));
  g_object_class_install_property(
      gobject_class, PROP_CUT_LOST_FRACTION,
      g_param_spec_double("cut-lost-fraction", "Cut lost fraction",
                          "A shot cut when at least this fraction of the tracks is lost at "
                          "once (of at least 10; 0: off)",
                          0.0, 1.0, tracker.cut_lost_fraction, flags));

  g_object_class_install_property(
      gobject_class, PROP_METHOD,
      g_param_spec_enum("method", "Method",
                        "How features are followed: lk (per feature, with min-eigen, max-error "
                        "and fb-threshold) or dis (a dense flow over the region, read at each "
                        "feature; a change restarts the tracks)",
                        gst_feature_track_method_get_type(), GST_FEATURE_TRACK_METHOD_LK, flags));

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
  gst_type_mark_as_plugin_api(gst_feature_track_method_get_type(),
                              static_cast<GstPluginAPIFlags>(0));
}

static void gst_feature_track_init(GstFeatureTrack *self) {
  self->params = haptic::TrackerParams();
  self->model_file = nullptr;
  self->region = new haptic::RegionSelector();
  self->state = new FeatureTrackState();
}
