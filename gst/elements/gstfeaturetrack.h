#pragma once

#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_FEATURE_TRACK (gst_feature_track_get_type())
G_DECLARE_FINAL_TYPE(GstFeatureTrack, gst_feature_track, GST, FEATURE_TRACK, GstVideoFilter)

typedef enum {
  GST_FEATURE_TRACK_ROI_FULL = 0,       /* the whole frame (2DOF passive) */
  GST_FEATURE_TRACK_ROI_FIXED = 1,      /* the square of roi-x, roi-y, roi-size */
  GST_FEATURE_TRACK_ROI_POINTER = 2,    /* around the haptic pointer (3DOF active) */
  GST_FEATURE_TRACK_ROI_NAVIGATION = 3, /* around the mouse on the video window */
  GST_FEATURE_TRACK_ROI_LOCK = 4,       /* picked once, then follows the object */
} GstFeatureTrackRoiMode;

typedef enum {
  GST_FEATURE_TRACK_METHOD_LK = 0,  /* pyramidal Lucas-Kanade per feature */
  GST_FEATURE_TRACK_METHOD_DIS = 1, /* dense inverse search flow read at each feature */
} GstFeatureTrackMethod;

GST_ELEMENT_REGISTER_DECLARE(featuretrack);

G_END_DECLS
