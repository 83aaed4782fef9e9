// Feature tracks from frame to frame (thesis 3.1.1, 3.1.2, 3.2.2): Shi-Tomasi
// corners inside a region, followed by pyramidal Lucas-Kanade.
//
// Re-detects only when the live tracks fall below min_features, and then only
// away from the live ones, so a track keeps its id for as long as it lives.
//
// A track LK claims to have followed is still rejected (reported Lost) when
// it cannot be trusted as motion (src/features/README.md, "Tracks you can
// trust"): its window's minimum eigenvalue is below min_eigen (no texture to
// lock onto, cv::calcOpticalFlowPyrLK's minEigThreshold), its LK error (mean
// absolute intensity difference over the window, 0..255) is above
// max_error, or tracking it back from this frame to the previous one lands
// more than fb_threshold_px from where it started (the forward-backward
// check of Kalal, Mikolajczyk and Matas 2010).
//
// A shot cut (a hard cut in a film) is when the frame's luma histogram
// jumps (cut_histogram_distance) or most followed tracks are lost at once
// (cut_lost_fraction): every track of the old shot is reported Lost, none
// Tracked, and the new shot is detected anew (cut_last_frame()).
// Model mode (6DOF) follows its points with LK's status alone and never cuts:
// a model point lost is lost for good.
// The pyramid covers the region plus a margin of one LK window, not the whole
// frame: a small region costs less. Every buffer is kept between frames; in
// steady state process() allocates nothing.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>
#include <cstdint>
#include <vector>

#include "features/lk_pyramid.h"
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

// How a live track is followed into the next frame.
enum class TrackMethod {
  Lk,   // pyramidal Lucas-Kanade at each feature (3.1.2), with the checks above
  Dis,  // dense inverse search flow (cv::DISOpticalFlow, ultrafast preset) over
        // the crop, read at each feature (bilinear); no forward-backward or LK
        // error (a dense flow has neither per feature), the cut tests stay
};

struct TrackerParams {
  TrackMethod method = TrackMethod::Lk;
  ShiTomasiParams detect;   // max_corners doubles as max-features
  int min_features = 100;   // re-detect when fewer live tracks remain
  int win_size_px = 11;     // LK window side (the report, section 6, on the choice)
  int pyramid_levels = 3;   // LK pyramid levels above the base
  int max_iterations = 20;  // LK termination
  double epsilon_px = 0.03;
  // Rejection of tracks LK followed (header comment). 0 turns each off.
  double min_eigen = 1e-4;       // minEigThreshold of cv::calcOpticalFlowPyrLK (its default)
  double max_error = 40.0;       // LK error, mean |ΔI| over the window (0..255 levels)
  double fb_threshold_px = 1.0;  // forward-backward distance (px)
  // Shot cuts. 0 turns each off.
  double cut_histogram_distance = 0.08;  // half the L1 distance of two luma histograms, 0..1
  double cut_lost_fraction = 0.8;        // of at least kCutMinTracks followed tracks
};

// Fewer tracks followed than this never make a cut by cut_lost_fraction.
constexpr int kCutMinTracks = 10;
// Bins of the luma histogram of the cut detector (256 levels / 8).
constexpr int kCutHistogramBins = 32;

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
  // A shot cut between the previous frame and this one (header comment).
  bool cut_last_frame() const { return cut_last_; }
  // The luma-histogram distance to the previous frame (0..1; 0 on the first).
  double last_histogram_distance() const { return hist_distance_; }
  // Tracks rejected on this frame by each test (LK's own status, which
  // min_eigen is part of, is not counted).
  int rejected_error() const { return rejected_error_; }
  int rejected_fb() const { return rejected_fb_; }
  uint64_t detections() const { return detections_; }
  const cv::Rect &last_roi() const { return roi_; }

 private:
  void detect(const cv::Mat &gray, const TrackerParams &p);
  void seed_model_points();
  // Histogram of this frame into cur_hist_, its distance to prev_hist_.
  double histogram_distance(const cv::Mat &gray);
  // Every live track ends, reported Lost; the Tracked ones of out_ too.
  void end_shot();

  // LK pyramids with derivatives only where tracks start (lk_pyramid.h).
  LkPyramid prev_lk_, cur_lk_;
  // Dis: the crops of the previous and this frame, the flow between them.
  cv::Mat prev_gray_, cur_gray_, flow_;
  cv::Ptr<cv::DISOpticalFlow> dis_;
  TrackMethod prev_method_ = TrackMethod::Lk;
  cv::Rect prev_crop_;   // frame px covered by prev_lk_
  int prev_win_px_ = 0;  // LK window prev_lk_ was padded for
  int prev_levels_ = 0;  // levels asked of prev_lk_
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
  std::vector<uchar> status_, back_status_;
  std::vector<float> err_;
  std::vector<cv::Point2f> back_pts_, deriv_pts_;
  float prev_hist_[kCutHistogramBins] = {}, cur_hist_[kCutHistogramBins] = {};
  bool have_hist_ = false;
  bool cut_last_ = false;
  double hist_distance_ = 0.0;
  int rejected_error_ = 0, rejected_fb_ = 0;
  ShiTomasiDetector detector_;
};

// The square region of the thesis (3.2.1, Fig. 15): centre (cx, cy) as a
// fraction of width and height, side as a fraction of the smaller dimension,
// clipped to the frame. May be empty when it lies wholly outside.
cv::Rect square_roi(cv::Size frame_px, double cx, double cy, double side_fraction);

}  // namespace haptic
