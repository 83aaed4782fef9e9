// Shared helpers for the element and stability tests: buffers from synthetic
// frames or with given tracks, harnesses, the thesis's law written out.
#pragma once

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/haptic/hapticmeta.h>
#include <gst/video/video.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth/scene.h"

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

// gst_init() once per test program.
struct GstOnce {
  GstOnce() { gst_init(nullptr, nullptr); }
};
inline GstOnce gst_once;

constexpr GstClockTime kFrame = GST_SECOND / 30;

// A harness around `launch` with raw video caps of format, w x h at 30/1.
inline GstHarness *harness(const char *launch, GstVideoFormat format, int w, int h) {
  GstHarness *hh = gst_harness_new_parse(launch);
  gst_harness_set_src_caps_str(hh, caps_string(format, w, h).c_str());
  return hh;
}

// Pushes frame i of the scene through the harness, returns the output buffer
// (owned by the caller).
inline GstBuffer *push_frame(GstHarness *hh, const haptic::synth::SceneRenderer &scene, int i,
                             GstVideoFormat format = GST_VIDEO_FORMAT_GRAY8) {
  cv::Mat gray;
  scene.render_gray(i, gray);
  GstBuffer *in = buffer_from_gray(gray, format, static_cast<GstClockTime>(scene.pts_ns(i)),
                                   static_cast<GstClockTime>(scene.frame_duration_ns()));
  EXPECT_EQ(gst_harness_push(hh, in), GST_FLOW_OK);
  return gst_harness_pull(hh);
}

// A 16-byte buffer carrying a tracks meta: one tracked feature per move
// {prev_x, prev_y, x, y} (px), Δt = dt.
inline GstBuffer *buffer_with_tracks(const std::vector<std::array<float, 4>> &moves,
                                     GstClockTime dt) {
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, 16, nullptr);
  GstHapticTracksMeta *m = gst_buffer_add_haptic_tracks_meta(buf, moves.size());
  m->dt = dt;
  m->roi = GstHapticRect{0, 0, 4, 4};
  for (size_t i = 0; i < moves.size(); ++i) {
    m->tracks[i].id = i;
    m->tracks[i].status = GST_HAPTIC_TRACK_TRACKED;
    m->tracks[i].prev_x = moves[i][0];
    m->tracks[i].prev_y = moves[i][1];
    m->tracks[i].x = moves[i][2];
    m->tracks[i].y = moves[i][3];
  }
  return buf;
}

// eq. (7), written out here independently of src/.
inline double arctan_law(double v, double fmax, double alpha) {
  return 2.0 * fmax / M_PI * std::atan(alpha * v);
}

}  // namespace test_util
