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
      has_upstream_(rows, 0) {
  from_.reserve(rows);
  to_.reserve(rows);
  from_rows_.reserve(rows);
}

void TrackReacquirer::reset() {
  std::fill(state_.begin(), state_.end(), RowState::Upstream);
  std::fill(own_ok_.begin(), own_ok_.end(), 0);
  std::fill(reprojected_ok_.begin(), reprojected_ok_.end(), 0);
  have_previous_luma_ = false;
  have_previous_pyramid_ = have_pyramid_ = false;
  lost_now_ = reacquired_now_ = 0;
  lost_total_ = reacquired_total_ = 0;
}

// One pyramid per frame for both LK calls (cv::buildOpticalFlowPyramid, the
// window and levels LK uses), and the previous frame's, kept from the last
// frame or built from its luma.
void TrackReacquirer::build_pyramid() {
  const cv::Size win(options_.window_px, options_.window_px);
  if (!have_pyramid_) {
    cv::buildOpticalFlowPyramid(luma_, pyramid_, win, options_.pyramid_levels);
    have_pyramid_ = true;
  }
  if (!have_previous_pyramid_) {
    cv::buildOpticalFlowPyramid(previous_luma_, previous_pyramid_, win, options_.pyramid_levels);
    have_previous_pyramid_ = true;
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
  std::fill(has_upstream_.begin(), has_upstream_.end(), 0);
  std::fill(own_ok_.begin(), own_ok_.end(), 0);
  const bool can_track = have_previous_luma_ && !luma.empty() && luma.type() == CV_8UC1 &&
                         luma.size() == previous_luma_.size();
  from_.clear();
  from_rows_.clear();
  for (size_t r = 0; r < state_.size(); ++r)
    if (state_[r] == RowState::Own) {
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
  cv::calcOpticalFlowPyrLK(previous_pyramid_, pyramid_, from_, to_, lk_status_, lk_error_,
                           cv::Size(options_.window_px, options_.window_px),
                           options_.pyramid_levels);
  for (size_t i = 0; i < from_rows_.size(); ++i) {
    const size_t r = size_t(from_rows_[i]);
    own_prev_px_[r] = own_px_[r];
    if (lk_status_[i] && inside(to_[i], luma_)) {
      own_px_[r] = cv::Point2d(to_[i]);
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
      *out_px = upstream_px;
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
  const bool can_track = e.valid() && have_previous_luma_ && !luma_.empty() &&
                         luma_.type() == CV_8UC1 && luma_.size() == previous_luma_.size();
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
      cv::calcOpticalFlowPyrLK(
          previous_luma_, luma_, from_, to_, lk_status_, lk_error_,
          cv::Size(options_.window_px, options_.window_px), options_.pyramid_levels,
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
  if (!luma_.empty() && luma_.type() == CV_8UC1) {
    // The next frame's "previous": this frame's pyramid when one was built,
    // else the luma (its pyramid is built only when a row needs LK then).
    if (have_pyramid_) {
      std::swap(previous_pyramid_, pyramid_);
      have_previous_pyramid_ = true;
    } else {
      have_previous_pyramid_ = false;
    }
    luma_.copyTo(previous_luma_);  // reuses previous_luma_'s buffer once grown
    have_previous_luma_ = true;
  } else {
    have_previous_luma_ = false;
    have_previous_pyramid_ = false;
  }
  luma_ = cv::Mat();
}

}  // namespace haptic::pose
