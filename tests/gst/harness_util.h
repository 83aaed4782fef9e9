// Shared helpers for the element tests: buffers from synthetic frames.
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

namespace test_util {

// A GRAY8/I420/NV12/YUY2 buffer with the luma of `gray` and grey chroma,
// stamped pts/duration (GST_CLOCK_TIME_NONE to leave unset). Strides are
// GStreamer's defaults for the format (padded for odd widths).
inline GstBuffer *buffer_from_gray(const cv::Mat &gray, GstVideoFormat format, GstClockTime pts,
                                   GstClockTime duration) {
  GstVideoInfo info;
  gst_video_info_set_format(&info, format, gray.cols, gray.rows);
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
  GstVideoFrame frame;
  gst_video_frame_map(&frame, &info, buf, GST_MAP_WRITE);
  for (guint c = 0; c < GST_VIDEO_INFO_N_COMPONENTS(&info); ++c) {
    auto *data = static_cast<guint8 *>(GST_VIDEO_FRAME_COMP_DATA(&frame, c));
    const int stride = GST_VIDEO_FRAME_COMP_STRIDE(&frame, c);
    const int pstride = GST_VIDEO_FRAME_COMP_PSTRIDE(&frame, c);
    const int w = GST_VIDEO_FRAME_COMP_WIDTH(&frame, c), h = GST_VIDEO_FRAME_COMP_HEIGHT(&frame, c);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        data[y * stride + x * pstride] = c == 0 ? gray.at<guint8>(y, x) : 128;
  }
  gst_video_frame_unmap(&frame);
  GST_BUFFER_PTS(buf) = pts;
  GST_BUFFER_DURATION(buf) = duration;
  return buf;
}

inline std::string caps_string(GstVideoFormat format, int w, int h, int fps_n = 30) {
  return std::string("video/x-raw,format=") + gst_video_format_to_string(format) +
         ",width=" + std::to_string(w) + ",height=" + std::to_string(h) +
         ",framerate=" + std::to_string(fps_n) + "/1";
}

}  // namespace test_util
