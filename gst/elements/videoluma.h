/* The luma of a mapped GstVideoFrame as a CV_8UC1 Mat, for the elements that
 * track (featuretrack, posit-pose's re-acquisition). Planar and semi-planar
 * YUV and GRAY8 are viewed in place; formats without a luma plane (packed
 * 4:2:2, 16-bit grey, RGB in any channel order) go through one conversion
 * into `kept`, a buffer the element keeps between frames
 * (src/features/luma.h). */
#pragma once

#include <gst/video/video.h>

#include <opencv2/core.hpp>

#include "features/luma.h"

static inline cv::Mat gst_haptic_frame_luma(GstVideoFrame *frame, cv::Mat &kept) {
  const GstVideoFormatInfo *finfo = frame->info.finfo;
  const cv::Size size(GST_VIDEO_FRAME_COMP_WIDTH(frame, 0), GST_VIDEO_FRAME_COMP_HEIGHT(frame, 0));
  const int stride = GST_VIDEO_FRAME_COMP_STRIDE(frame, 0);
  const int pstride = GST_VIDEO_FRAME_COMP_PSTRIDE(frame, 0);
  auto comp = [frame](int c) {
    return static_cast<const guint8 *>(GST_VIDEO_FRAME_COMP_DATA(frame, c));
  };
  if (GST_VIDEO_FORMAT_INFO_IS_RGB(finfo)) {
    haptic::luma_from_rgb(comp(GST_VIDEO_COMP_R), comp(GST_VIDEO_COMP_G), comp(GST_VIDEO_COMP_B),
                          pstride, stride, size, kept);
    return kept;
  }
  if (GST_VIDEO_FORMAT_INFO_DEPTH(finfo, 0) == 16) {
    // GRAY16: the high byte, the first or second of each pixel by the byte order.
    haptic::luma_from_packed(comp(0) + (GST_VIDEO_FORMAT_INFO_IS_LE(finfo) ? 1 : 0), pstride,
                             stride, size, kept);
    return kept;
  }
  if (pstride == 1) return cv::Mat(size, CV_8UC1, const_cast<guint8 *>(comp(0)), stride);
  haptic::luma_from_packed(comp(0), pstride, stride, size, kept);
  return kept;
}
