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
// within agree_px of its reprojection returns to Upstream, and so does an Own
// row whose upstream track is within agree_px of it, or (within 3·agree_px)
// has moved as it did, to follow_px, for follow_frames frames in a row
// (keeping the difference as its offset): its upstream track follows it
// again, and LK here would repeat upstream's work.
//
// Anchoring (enable_anchoring; src/pose/README.md, "Anchoring"): the first
// frame with a pose after reset() is kept with every fed row's position in
// it; from then on each row that feeds the pose is refined on that frame's
// appearance (TrackAnchor) every anchor_period_frames frames, round robin,
// and on the next frame whenever its reprojection residual exceeded
// anchor_residual_px. An Upstream row keeps the correction as an offset to
// its upstream track (the track itself is upstream's). With the anchoring on,
// an Own row is followed by the match every frame (from where its last motion
// takes it) and a Lost row is re-acquired by the match near its reprojection;
// LK does it for the rows the match refuses.
//
// Per frame: begin_frame(luma) (follows the Own rows), position() per row to
// know what feeds the pose, then end_frame() with the estimator after its
// estimate. Without luma (an empty Mat) nothing is re-acquired and Own rows
// become Lost. No state but the last luma and pyramid, the seed frame and the
// per-row arrays; no heap allocation of its own once they are sized (the
// OpenCV pyramid and LK calls allocate inside, src/pose/README.md, "Cost").
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include <memory>

#include "features/lk_pyramid.h"
#include "pose/pose_estimator.h"
#include "pose/track_anchor.h"

namespace haptic::pose {

struct ReacquireOptions {
  double agree_px = 3.0;  // LK vs. reprojection, to re-acquire (px)
  int window_px = 11;     // LK window, as featuretrack's (win-size)
  int pyramid_levels = 3;
  double follow_px = 0.3;  // an Own row's upstream track moving as it did, within this (px) ...
  int follow_frames = 5;   // ... for this many frames in a row: Upstream again
  int anchor_period_frames = 8;      // each fed row anchored every this many frames (0: never)
  double anchor_residual_px = 1.5;   // ... and on the frame after its residual exceeded this
  double anchor_deadband_px = 0.25;  // a smaller correction is not made
  int anchor_max_rows = 48;          // at most this many rows anchored in one frame
};

enum class RowState : uint8_t { Upstream, Lost, Own };

class TrackReacquirer {
 public:
  explicit TrackReacquirer(size_t rows, const ReacquireOptions &options = ReacquireOptions());

  void set_options(const ReacquireOptions &o) { options_ = o; }
  const ReacquireOptions &options() const { return options_; }
  void reset();  // every row Upstream, no previous frame, no seed frame

  // Re-anchors fed rows on the seed frame from now on (see above).
  void enable_anchoring(const std::vector<cv::Point3d> &model_m,
                        const AnchorOptions &options = AnchorOptions());
  bool anchoring() const { return anchor_ != nullptr; }
  const TrackAnchor *anchor() const { return anchor_.get(); }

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
  // Upstream rows: the anchoring's correction to the upstream track (px).
  const cv::Point2d &offset_px(int row) const { return offset_px_[size_t(row)]; }
  size_t rows() const { return state_.size(); }

  // Counts: this frame, and since reset().
  int lost_this_frame() const { return lost_now_; }
  int reacquired_this_frame() const { return reacquired_now_; }
  int anchored_this_frame() const { return anchored_now_; }  // refined on the seed frame
  int anchor_refused_this_frame() const { return anchor_refused_now_; }  // tried, no match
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
  void refine(size_t r, cv::Point2d *px);

  std::unique_ptr<TrackAnchor> anchor_;
  std::vector<cv::Point2d> offset_px_;             // Upstream rows: anchored − upstream
  std::vector<cv::Point2d> previous_upstream_px_;  // the last frame's upstream positions
  std::vector<unsigned char> had_upstream_;
  std::vector<uint8_t> follow_frames_;    // Own rows: frames their upstream moved with them
  std::vector<unsigned char> due_;        // rows to anchor this frame
  std::vector<double> last_residual_px_;  // the last frame's, per row
  int64_t frame_index_ = 0;               // frames since reset()
  bool seeding_ = false;                  // this frame is the seed frame's candidate
  bool have_pose_ = false;                // the last frame's pose, for the warp
  cv::Matx33d pose_r_ = cv::Matx33d::eye();
  cv::Vec3d pose_t_m_;
  CameraIntrinsics camera_;
  int anchored_now_ = 0, anchor_refused_now_ = 0;

  cv::Mat previous_luma_, luma_;
  bool have_previous_luma_ = false;
  cv::Size
      previous_size_;  // of the previous frame (previous_luma_ is not copied when its pyramid is kept)
  // Derivatives only where LK tracks from (src/features/lk_pyramid.h).
  LkPyramid pyramid_, previous_pyramid_;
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
