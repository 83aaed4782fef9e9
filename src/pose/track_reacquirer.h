// Which tracked model points feed the pose, and getting back the ones that
// slid off the object (src/pose/README.md, "Outliers, continuity").
//
// Every model row is in one of three states:
//   Upstream  its track (featuretrack's, id = row) feeds the pose;
//   Lost      the pose's outlier gate rejected it (residual over
//             max_residual_px): the upstream track is ignored from then on,
//             it slid onto something else;
//   Own       re-acquired: followed here by pyramidal Lucas-Kanade
//             (cv::calcOpticalFlowPyrLK) from frame to frame, and fed to the
//             pose again (and gated by it like any other point).
// Re-acquisition, every frame with a pose, for each Lost row: where the last
// pose put it in the last frame is followed by LK into this frame, starting at
// where this frame's pose puts it; when LK lands within agree_px of that
// reprojection (the image moved there the way the model says), the row is
// Own from this position on. A Lost row whose upstream track comes back
// within agree_px of its reprojection returns to Upstream.
//
// Per frame: begin_frame(luma) (follows the Own rows), position() per row to
// know what feeds the pose, then end_frame() with the estimator after its
// estimate. Without luma (an empty Mat) nothing is re-acquired and Own rows
// become Lost. No state but the last luma and the per-row arrays.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pose/pose_estimator.h"

namespace haptic::pose {

struct ReacquireOptions {
  double agree_px = 3.0;  // LK vs. reprojection, to re-acquire (px)
  int window_px = 21;     // LK window, as featuretrack's
  int pyramid_levels = 3;
};

enum class RowState : uint8_t { Upstream, Lost, Own };

class TrackReacquirer {
 public:
  explicit TrackReacquirer(size_t rows, const ReacquireOptions &options = ReacquireOptions());

  void set_options(const ReacquireOptions &o) { options_ = o; }
  const ReacquireOptions &options() const { return options_; }
  void reset();  // every row Upstream, no previous frame

  // luma: this frame, CV_8UC1 (kept by reference only until end_frame; copied then).
  void begin_frame(const cv::Mat &luma);
  // What feeds the pose for `row` this frame, given its upstream track (if
  // any): false when nothing does (Lost, or Own and LK failed).
  bool position(int row, bool has_upstream, cv::Point2d upstream_px, cv::Point2d *out_px);
  // After est.estimate() on the positions above.
  void end_frame(const PoseEstimator &est);

  RowState state(int row) const { return state_[size_t(row)]; }
  const cv::Point2d &own_position_px(int row) const { return own_px_[size_t(row)]; }
  const cv::Point2d &previous_own_position_px(int row) const { return own_prev_px_[size_t(row)]; }
  size_t rows() const { return state_.size(); }

  // Counts: this frame, and since reset().
  int lost_this_frame() const { return lost_now_; }
  int reacquired_this_frame() const { return reacquired_now_; }
  int64_t lost_total() const { return lost_total_; }
  int64_t reacquired_total() const { return reacquired_total_; }
  int n_lost() const;  // rows Lost now

 private:
  ReacquireOptions options_;
  std::vector<RowState> state_;
  std::vector<cv::Point2d> own_px_, own_prev_px_;  // Own rows: this and last frame
  std::vector<unsigned char> own_ok_;              // Own rows: LK followed it this frame
  std::vector<cv::Point2d> reprojected_px_;        // Lost rows: under the last pose
  std::vector<unsigned char> reprojected_ok_;
  std::vector<unsigned char> upstream_agrees_;  // Lost rows: upstream is back
  std::vector<cv::Point2d> upstream_px_;
  std::vector<unsigned char> has_upstream_;

  void build_pyramid();

  cv::Mat previous_luma_, luma_;
  bool have_previous_luma_ = false;
  std::vector<cv::Mat> pyramid_, previous_pyramid_;
  bool have_pyramid_ = false, have_previous_pyramid_ = false;
  // LK buffers, reused.
  std::vector<cv::Point2f> from_, to_;
  std::vector<int> from_rows_;
  std::vector<unsigned char> lk_status_;
  std::vector<float> lk_error_;

  int lost_now_ = 0, reacquired_now_ = 0;
  int64_t lost_total_ = 0, reacquired_total_ = 0;
};

}  // namespace haptic::pose
