// Feature tracks from frame to frame (thesis 3.1.1, 3.1.2, 3.2.2): Shi-Tomasi
// corners inside a region, followed by pyramidal Lucas-Kanade.
//
// Re-detects only when the live tracks fall below min_features, and then only
// away from the live ones, so a track keeps its id for as long as it lives.
// The pyramid covers the region plus a margin of one LK window, not the whole
// frame: a small region costs less. Every buffer is kept between frames; in
// steady state process() allocates nothing.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <vector>

#include "features/shi_tomasi.h"

namespace haptic {

enum class TrackStatus : uint8_t {
  New = 0,      // detected in this frame: no previous position yet
  Tracked = 1,  // followed from the previous frame: prev_px → cur_px is a motion sample
  Lost = 2,     // could not be followed into this frame (reported once, then dropped)
};

struct Track {
  uint32_t id = 0;
  cv::Point2f prev_px, cur_px;  // image frame: x right, y down, px
  TrackStatus status = TrackStatus::New;
  uint32_t age = 0;  // frames this feature has been followed
};

struct TrackerParams {
  ShiTomasiParams detect;   // max_corners doubles as max-features
  int min_features = 100;   // re-detect when fewer live tracks remain
  int win_size_px = 21;     // LK window side
  int pyramid_levels = 3;   // LK pyramid levels above the base
  int max_iterations = 20;  // LK termination
  double epsilon_px = 0.03;
};

class FeatureTracker {
 public:
  // Tracks into `gray` (CV_8UC1 view of the luma plane; not retained) inside
  // `roi` (px; clipped to the frame). Returns this frame's tracks: tracked,
  // new and lost ones. Tracks that leave the region are reported this frame
  // and dropped after. A change of frame size or region size restarts, and so
  // does a change of win_size_px or pyramid_levels (the kept pyramid was
  // built for the old window and levels): the tracks end unreported and
  // this frame detects anew, as after reset().
  const std::vector<Track> &process(const cv::Mat &gray, const cv::Rect &roi,
                                    const TrackerParams &p);
  void reset();

  // Model mode (6DOF, thesis 3.3.1): follow exactly these points, seen in
  // the first frame after a (re)start, with id = index, and never detect new
  // ones; a lost point stays lost until the next restart. Empty: detection.
  void set_model_points(const std::vector<cv::Point2f> &points_px);
  bool model_mode() const { return !model_points_.empty(); }

  bool detected_last_frame() const { return detected_last_; }
  uint64_t detections() const { return detections_; }
  const cv::Rect &last_roi() const { return roi_; }

 private:
  void detect(const cv::Mat &gray, const TrackerParams &p);
  void seed_model_points();

  std::vector<cv::Mat> prev_pyr_, cur_pyr_;
  cv::Rect prev_crop_;   // frame px covered by prev_pyr_
  int prev_win_px_ = 0;  // LK window prev_pyr_ was padded for
  int prev_levels_ = 0;  // levels asked of prev_pyr_
  cv::Size frame_size_;
  cv::Rect roi_;
  bool have_prev_ = false;
  bool detected_last_ = false;
  uint32_t next_id_ = 0;
  uint64_t detections_ = 0;

  std::vector<Track> live_;  // tracks alive after this frame
  std::vector<Track> out_;   // what process() returns
  std::vector<cv::Point2f> model_points_;
  std::vector<cv::Point2f> prev_pts_, next_pts_, live_pts_, new_pts_;
  std::vector<uchar> status_;
  std::vector<float> err_;
  ShiTomasiDetector detector_;
};

// The square region of the thesis (3.2.1, Fig. 15): centre (cx, cy) as a
// fraction of width and height, side as a fraction of the smaller dimension,
// clipped to the frame. May be empty when it lies wholly outside.
cv::Rect square_roi(cv::Size frame_px, double cx, double cy, double side_fraction);

}  // namespace haptic
