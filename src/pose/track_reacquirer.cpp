#include "pose/track_reacquirer.h"

#include <algorithm>

#include <opencv2/video/tracking.hpp>

namespace haptic::pose {

TrackReacquirer::TrackReacquirer(size_t rows, const ReacquireOptions &options)
    : options_(options),
      state_(rows, RowState::Upstream),
      own_px_(rows),
      own_prev_px_(rows),
      own_ok_(rows, 0),
      reprojected_px_(rows),
      reprojected_ok_(rows, 0),
      upstream_agrees_(rows, 0),
      upstream_px_(rows),
      has_upstream_(rows, 0),
      offset_px_(rows),
      previous_upstream_px_(rows),
      had_upstream_(rows, 0),
      follow_frames_(rows, 0),
      due_(rows, 0),
      last_residual_px_(rows, 0.0) {
  from_.reserve(rows);
  to_.reserve(rows);
  from_rows_.reserve(rows);
  lk_status_.reserve(rows);
  lk_error_.reserve(rows);
}

void TrackReacquirer::enable_anchoring(const std::vector<cv::Point3d> &model_m,
                                       const AnchorOptions &options) {
  anchor_ =
      model_m.size() == state_.size() ? std::make_unique<TrackAnchor>(model_m, options) : nullptr;
}

void TrackReacquirer::reset() {
  std::fill(state_.begin(), state_.end(), RowState::Upstream);
  std::fill(own_ok_.begin(), own_ok_.end(), 0);
  std::fill(reprojected_ok_.begin(), reprojected_ok_.end(), 0);
  have_previous_luma_ = false;
  have_previous_pyramid_ = have_pyramid_ = false;
  lost_now_ = reacquired_now_ = 0;
  lost_total_ = reacquired_total_ = 0;
  std::fill(offset_px_.begin(), offset_px_.end(), cv::Point2d(0, 0));
  std::fill(had_upstream_.begin(), had_upstream_.end(), 0);
  std::fill(follow_frames_.begin(), follow_frames_.end(), 0);
  std::fill(last_residual_px_.begin(), last_residual_px_.end(), 0.0);
  std::fill(due_.begin(), due_.end(), 0);
  if (anchor_) anchor_->reset();
  frame_index_ = 0;
  seeding_ = have_pose_ = false;
  anchored_now_ = anchor_refused_now_ = 0;
}

// One pyramid per frame for both LK calls (the window and levels LK uses),
// and the previous frame's, kept from the last frame or built from its luma.
// Their derivatives are written only where LK tracks from, before each call
// (LkPyramid, src/features/lk_pyramid.h: each block once per frame), not
// over every level of the whole frame; a frame's pyramid is the next
// frame's previous one.
void TrackReacquirer::build_pyramid() {
  if (!have_pyramid_) {
    pyramid_.build(luma_, options_.window_px, options_.pyramid_levels);
    have_pyramid_ = true;
  }
  if (!have_previous_pyramid_) {
    previous_pyramid_.build(previous_luma_, options_.window_px, options_.pyramid_levels);
    have_previous_pyramid_ = true;
  }
}

// Anchors row r on the seed frame, from *px (its position this frame).
void TrackReacquirer::refine(size_t r, cv::Point2d *px) {
  cv::Point2d a;
  const AnchorResult res = anchor_->refine(int(r), luma_, pose_r_, pose_t_m_, camera_, *px, &a);
  if (res == AnchorResult::Anchored) {
    // Within the match's own precision the track is kept: LK from frame to
    // frame is the finer of the two locally; drift is what is corrected.
    if (cv::norm(a - *px) > options_.anchor_deadband_px) *px = a;
    ++anchored_now_;
  } else {
    ++anchor_refused_now_;
  }
}

int TrackReacquirer::n_lost() const {
  return int(std::count(state_.begin(), state_.end(), RowState::Lost));
}

static bool inside(const cv::Point2f &p, const cv::Mat &m) {
  return p.x >= 0 && p.y >= 0 && p.x <= float(m.cols - 1) && p.y <= float(m.rows - 1);
}

void TrackReacquirer::begin_frame(const cv::Mat &luma) {
  luma_ = luma;
  have_pyramid_ = false;
  lost_now_ = reacquired_now_ = 0;
  anchored_now_ = anchor_refused_now_ = 0;
  std::fill(has_upstream_.begin(), has_upstream_.end(), 0);
  std::fill(own_ok_.begin(), own_ok_.end(), 0);
  std::fill(due_.begin(), due_.end(), 0);
  const bool luma_ok = !luma.empty() && luma.type() == CV_8UC1;
  if (anchor_ && luma_ok) {
    if (!anchor_->has_seed_image()) {
      anchor_->set_seed_image(luma);  // confirmed by a pose in end_frame
      seeding_ = true;
    } else if (anchor_->seeded() && have_pose_ && options_.anchor_period_frames > 0) {
      // Round robin, and the rows that were off their reprojection.
      int n = 0;
      const int64_t period = options_.anchor_period_frames;
      for (size_t r = 0; r < state_.size() && n < options_.anchor_max_rows; ++r)
        if (anchor_->has_plane(int(r)) && anchor_->has_seed_position(int(r)) &&
            ((int64_t(r) + frame_index_) % period == 0 ||
             last_residual_px_[r] > options_.anchor_residual_px))
          due_[r] = 1, ++n;
    }
  }
  const bool can_track = have_previous_luma_ && !luma.empty() && luma.type() == CV_8UC1 &&
                         luma.size() == previous_size_;
  // Own rows that can be anchored are followed by the match on the seed
  // frame from where their last motion takes them (no drift, no pyramid);
  // LK from the last frame follows the others and those the match refuses.
  const bool anchor_ready =
      anchor_ && luma_ok && anchor_->seeded() && have_pose_ && options_.anchor_period_frames > 0;
  from_.clear();
  from_rows_.clear();
  for (size_t r = 0; r < state_.size(); ++r)
    if (state_[r] == RowState::Own) {
      if (anchor_ready && anchor_->has_plane(int(r)) && anchor_->has_seed_position(int(r))) {
        const cv::Point2d guess = 2.0 * own_px_[r] - own_prev_px_[r];
        cv::Point2d a;
        if (anchor_->refine(int(r), luma, pose_r_, pose_t_m_, camera_, guess, &a) ==
            AnchorResult::Anchored) {
          own_prev_px_[r] = own_px_[r];
          own_px_[r] = a;
          own_ok_[r] = 1;
          ++anchored_now_;
          continue;
        }
      }
      if (can_track) {
        from_.emplace_back(own_px_[r]);
        from_rows_.push_back(int(r));
      } else {
        state_[r] = RowState::Lost;  // nothing to follow it with
        reprojected_ok_[r] = 0;
      }
    }
  if (from_.empty()) return;
  to_ = from_;
  build_pyramid();
  previous_pyramid_.add_derivatives(from_);
  cv::calcOpticalFlowPyrLK(previous_pyramid_.with_derivatives(), pyramid_.images(), from_, to_,
                           lk_status_, lk_error_, cv::Size(options_.window_px, options_.window_px),
                           options_.pyramid_levels);
  for (size_t i = 0; i < from_rows_.size(); ++i) {
    const size_t r = size_t(from_rows_[i]);
    own_prev_px_[r] = own_px_[r];
    if (lk_status_[i] && inside(to_[i], luma_)) {
      own_px_[r] = cv::Point2d(to_[i]);
      if (due_[r]) refine(r, &own_px_[r]);
      own_ok_[r] = 1;
    } else {
      state_[r] = RowState::Lost;
      reprojected_ok_[r] = 0;
      ++lost_now_;
      ++lost_total_;
    }
  }
}

bool TrackReacquirer::position(int row, bool has_upstream, cv::Point2d upstream_px,
                               cv::Point2d *out_px) {
  if (row < 0 || size_t(row) >= state_.size()) return false;
  const size_t r = size_t(row);
  has_upstream_[r] = has_upstream;  // for end_frame: a Lost row's track may come back
  upstream_px_[r] = upstream_px;
  switch (state_[r]) {
    case RowState::Upstream:
      if (!has_upstream) return false;
      if (seeding_) {
        anchor_->set_seed_position(row, upstream_px);
        offset_px_[r] = cv::Point2d(0, 0);
      }
      *out_px = upstream_px + offset_px_[r];
      if (due_[r]) {
        refine(r, out_px);
        offset_px_[r] = *out_px - upstream_px;
      }
      return true;
    case RowState::Own:
      if (!own_ok_[r]) return false;
      *out_px = own_px_[r];
      return true;
    case RowState::Lost:
      return false;
  }
  return false;
}

void TrackReacquirer::end_frame(const PoseEstimator &est) {
  const PoseEstimate &e = est.last();
  // The gate's verdicts: rejected rows are lost.
  for (size_t r = 0; r < state_.size(); ++r)
    if (est.rejected(int(r)) && state_[r] != RowState::Lost) {
      state_[r] = RowState::Lost;
      reprojected_ok_[r] = 0;
      ++lost_now_;
      ++lost_total_;
    }
  // Own rows whose upstream track is with them again, or has moved as they
  // did for follow_frames frames in a row (near them), go back to it.
  for (size_t r = 0; r < state_.size(); ++r) {
    if (state_[r] != RowState::Own || !own_ok_[r] || !has_upstream_[r]) {
      follow_frames_[r] = 0;
      continue;
    }
    const double apart = cv::norm(upstream_px_[r] - own_px_[r]);
    bool back = apart <= options_.agree_px;
    if (!back && had_upstream_[r] && apart <= 3.0 * options_.agree_px) {
      const cv::Point2d moved_up = upstream_px_[r] - previous_upstream_px_[r];
      const cv::Point2d moved_own = own_px_[r] - own_prev_px_[r];
      follow_frames_[r] = cv::norm(moved_up - moved_own) <= options_.follow_px
                              ? uint8_t(std::min(255, follow_frames_[r] + 1))
                              : uint8_t(0);
      back = follow_frames_[r] >= options_.follow_frames;
    }
    if (back) {
      state_[r] = RowState::Upstream;
      offset_px_[r] = own_px_[r] - upstream_px_[r];
      follow_frames_[r] = 0;
    }
  }
  std::copy(upstream_px_.begin(), upstream_px_.end(), previous_upstream_px_.begin());
  std::copy(has_upstream_.begin(), has_upstream_.end(), had_upstream_.begin());
  const bool can_track = e.valid() && have_previous_luma_ && !luma_.empty() &&
                         luma_.type() == CV_8UC1 && luma_.size() == previous_size_;
  const bool anchor_ready = anchor_ && e.valid() && anchor_->seeded() && !luma_.empty() &&
                            luma_.type() == CV_8UC1 && options_.anchor_period_frames > 0;
  if (e.valid()) {
    from_.clear();
    to_.clear();
    from_rows_.clear();
    for (size_t r = 0; r < state_.size(); ++r) {
      if (state_[r] != RowState::Lost) continue;
      cv::Point2d now;
      if (!est.project(int(r), e.rotation, e.translation_m, &now)) {
        reprojected_ok_[r] = 0;
        continue;
      }
      if (has_upstream_[r] && cv::norm(upstream_px_[r] - now) <= options_.agree_px) {
        state_[r] = RowState::Upstream;  // its own track is back on the object
        offset_px_[r] = cv::Point2d(0, 0);
        ++reacquired_now_;
        ++reacquired_total_;
        continue;
      }
      cv::Point2d a;
      // Lost since the last frame at least (reprojected then), as for LK:
      // a row rejected this frame is LOST in this frame's tracks.
      if (anchor_ready && reprojected_ok_[r] && anchor_->has_plane(int(r)) &&
          anchor_->has_seed_position(int(r)) &&
          anchor_->refine(int(r), luma_, e.rotation, e.translation_m, est.camera(), now, &a) ==
              AnchorResult::Anchored &&
          cv::norm(a - now) <= options_.agree_px) {
        // Found on its seed appearance near where the pose puts it.
        state_[r] = RowState::Own;
        own_prev_px_[r] = reprojected_px_[r];
        own_px_[r] = a;
        reprojected_px_[r] = now;
        ++reacquired_now_;
        ++reacquired_total_;
        continue;
      }
      if (can_track && reprojected_ok_[r]) {
        from_.emplace_back(reprojected_px_[r]);
        to_.emplace_back(now);
        from_rows_.push_back(int(r));
      }
      reprojected_px_[r] = now;
      reprojected_ok_[r] = inside(cv::Point2f(now), luma_.empty() ? previous_luma_ : luma_);
    }
    if (!from_.empty()) {
      build_pyramid();
      previous_pyramid_.add_derivatives(from_);
      cv::calcOpticalFlowPyrLK(
          previous_pyramid_.with_derivatives(), pyramid_.images(), from_, to_, lk_status_,
          lk_error_, cv::Size(options_.window_px, options_.window_px), options_.pyramid_levels,
          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01),
          cv::OPTFLOW_USE_INITIAL_FLOW);
      for (size_t i = 0; i < from_rows_.size(); ++i) {
        const size_t r = size_t(from_rows_[i]);
        if (!lk_status_[i] || !inside(to_[i], luma_)) continue;
        if (cv::norm(cv::Point2d(to_[i]) - reprojected_px_[r]) > options_.agree_px) continue;
        state_[r] = RowState::Own;
        own_prev_px_[r] = cv::Point2d(from_[i]);
        own_px_[r] = cv::Point2d(to_[i]);
        ++reacquired_now_;
        ++reacquired_total_;
      }
    }
  } else {
    std::fill(reprojected_ok_.begin(), reprojected_ok_.end(), 0);
  }
  // The anchoring's view of this frame: the pose (the next frame's warp) and
  // each row's residual (which rows to anchor next frame).
  have_pose_ = e.valid();
  if (e.valid()) {
    pose_r_ = e.rotation;
    pose_t_m_ = e.translation_m;
    camera_ = est.camera();
  }
  for (size_t r = 0; r < state_.size(); ++r)
    last_residual_px_[r] = state_[r] == RowState::Lost ? 0.0 : est.residual_px(int(r));
  if (anchor_ && seeding_) {
    if (e.valid())
      anchor_->set_seed_pose(e.rotation, e.translation_m);
    else
      anchor_->reset();  // no pose on it: the next frame is the seed frame's candidate
  }
  seeding_ = false;
  ++frame_index_;
  if (!luma_.empty() && luma_.type() == CV_8UC1) {
    // The next frame's "previous": this frame's pyramid when one was built,
    // else the luma (its pyramid is built only when a row needs LK then).
    if (have_pyramid_) {
      std::swap(previous_pyramid_, pyramid_);
      have_previous_pyramid_ = true;
    } else {
      have_previous_pyramid_ = false;
      luma_.copyTo(previous_luma_);  // reuses previous_luma_'s buffer once grown
    }
    previous_size_ = luma_.size();
    have_previous_luma_ = true;
  } else {
    have_previous_luma_ = false;
    have_previous_pyramid_ = false;
  }
  luma_ = cv::Mat();
}

}  // namespace haptic::pose
