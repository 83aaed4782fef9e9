#include "features/feature_tracker.h"

#include <algorithm>
#include <cmath>
#include <opencv2/video/tracking.hpp>

namespace haptic {

namespace {

// The forward-backward pass's largest LK window (px, odd), and its
// termination: it decides only whether a track comes back within
// fb_threshold_px (1 px by default), so steps of 0.1 px end it.
constexpr int kFbWindowPx = 11;
constexpr int kFbMaxIterations = 10;
constexpr double kFbEpsilonPx = 0.1;

bool inside(const cv::Rect &r, const cv::Point2f &p) {
  return p.x >= r.x && p.y >= r.y && p.x < r.x + r.width && p.y < r.y + r.height;
}

// The flow (CV_32FC2) at a sub-pixel point, bilinear, clamped to the field.
cv::Point2f flow_at(const cv::Mat &flow, cv::Point2f p) {
  const float x = std::clamp(p.x, 0.0f, static_cast<float>(flow.cols - 1));
  const float y = std::clamp(p.y, 0.0f, static_cast<float>(flow.rows - 1));
  const int x0 = std::min(static_cast<int>(x), flow.cols - 2 < 0 ? 0 : flow.cols - 2);
  const int y0 = std::min(static_cast<int>(y), flow.rows - 2 < 0 ? 0 : flow.rows - 2);
  const int x1 = std::min(x0 + 1, flow.cols - 1), y1 = std::min(y0 + 1, flow.rows - 1);
  const float ax = x - x0, ay = y - y0;
  const cv::Vec2f &f00 = flow.at<cv::Vec2f>(y0, x0), &f01 = flow.at<cv::Vec2f>(y0, x1);
  const cv::Vec2f &f10 = flow.at<cv::Vec2f>(y1, x0), &f11 = flow.at<cv::Vec2f>(y1, x1);
  const cv::Vec2f f = (1 - ay) * ((1 - ax) * f00 + ax * f01) + ay * ((1 - ax) * f10 + ax * f11);
  return {f[0], f[1]};
}

}  // namespace

cv::Rect square_roi(cv::Size frame, double cx, double cy, double side_fraction) {
  const double side = std::clamp(side_fraction, 0.0, 1.0) * std::min(frame.width, frame.height);
  const double x0 = cx * frame.width - 0.5 * side, y0 = cy * frame.height - 0.5 * side;
  const int ix = static_cast<int>(std::floor(x0)), iy = static_cast<int>(std::floor(y0));
  const int s = std::max(1, static_cast<int>(std::lround(side)));
  return cv::Rect(ix, iy, s, s) & cv::Rect(0, 0, frame.width, frame.height);
}

void FeatureTracker::set_model_points(const std::vector<cv::Point2f> &points_px) {
  model_points_ = points_px;
  reset();
}

void FeatureTracker::reset() {
  have_prev_ = false;
  have_hist_ = false;
  live_.clear();
  out_.clear();
  detected_last_ = false;
  cut_last_ = false;
  hist_distance_ = 0.0;
  rejected_error_ = rejected_fb_ = 0;
}

// Every 4th pixel of every 4th row: 1/16 of the frame, enough for a
// histogram of 32 bins (57600 samples at 1280×720).
double FeatureTracker::histogram_distance(const cv::Mat &gray) {
  constexpr int kStep = 4;
  int count[kCutHistogramBins] = {};
  int n = 0;
  for (int y = kStep / 2; y < gray.rows; y += kStep) {
    const uchar *row = gray.ptr<uchar>(y);
    for (int x = kStep / 2; x < gray.cols; x += kStep) ++count[row[x] * kCutHistogramBins / 256];
    n += (gray.cols - kStep / 2 + kStep - 1) / kStep;
  }
  double d = 0.0;
  for (int b = 0; b < kCutHistogramBins; ++b) {
    cur_hist_[b] = n > 0 ? static_cast<float>(count[b]) / n : 0.0f;
    d += std::abs(cur_hist_[b] - prev_hist_[b]);
  }
  return have_hist_ ? 0.5 * d : 0.0;
}

// Called before tracking (out_ empty: every live track is reported here) or
// after it (every live track is already in out_, as Tracked).
void FeatureTracker::end_shot() {
  const bool reported = !out_.empty();
  for (Track &t : out_)
    if (t.status == TrackStatus::Tracked) t.status = TrackStatus::Lost;
  for (const Track &t : live_) {
    if (reported) break;
    Track lost = t;
    lost.prev_px = t.cur_px;
    lost.status = TrackStatus::Lost;
    out_.push_back(lost);
  }
  live_.clear();
  cut_last_ = true;
}

const std::vector<Track> &FeatureTracker::process(const cv::Mat &gray, const cv::Rect &roi_in,
                                                  const TrackerParams &p) {
  CV_Assert(gray.type() == CV_8UC1);
  const cv::Rect frame(0, 0, gray.cols, gray.rows);
  roi_ = roi_in & frame;
  out_.clear();
  detected_last_ = false;
  cut_last_ = false;
  rejected_error_ = rejected_fb_ = 0;
  const int win = std::max(5, p.win_size_px | 1);
  // The pyramid covers the region plus one window, so features near its edge
  // can still be followed out of it. Its size is rounded up to a step and it
  // is shifted (not clipped) to stay inside the frame: a region that moves,
  // or changes size a little, keeps the same pyramid size and its tracks (LK
  // gets the offset between the two crops as its initial flow).
  constexpr int kCropStep = 32;  // px
  auto fit = [](int want, int limit) {
    return std::min(limit, (want + kCropStep - 1) / kCropStep * kCropStep);
  };
  const cv::Size crop_size(fit(roi_.width + 2 * win, frame.width),
                           fit(roi_.height + 2 * win, frame.height));
  const int x0 =
      std::clamp(roi_.x + roi_.width / 2 - crop_size.width / 2, 0, frame.width - crop_size.width);
  const int y0 = std::clamp(roi_.y + roi_.height / 2 - crop_size.height / 2, 0,
                            frame.height - crop_size.height);
  const cv::Rect cur_crop(x0, y0, crop_size.width, crop_size.height);
  if (roi_.width < win || roi_.height < win || cur_crop.width < 2 * win ||
      cur_crop.height < 2 * win) {
    reset();  // too small to track anything: no tracks, start over when it grows
    return out_;
  }
  if (gray.size() != frame_size_ || (have_prev_ && cur_crop.size() != prev_crop_.size())) {
    reset();
    frame_size_ = gray.size();
  }
  // The kept pyramid was built for one window and number of levels:
  // cv::buildOpticalFlowPyramid pads it by the window, and
  // cv::calcOpticalFlowPyrLK asserts the padding is at least the window it
  // tracks with (OpenCV's lkpyramid.cpp, "ofs.x >= winSize.width"). A pyramid from the old frame cannot be rebuilt, so a change of
  // either restarts the tracks: this frame detects anew.
  const int levels_wanted = std::max(0, p.pyramid_levels);
  const bool dis = p.method == TrackMethod::Dis && !model_mode();
  const TrackMethod method = dis ? TrackMethod::Dis : TrackMethod::Lk;
  if (have_prev_ &&
      (win != prev_win_px_ || levels_wanted != prev_levels_ || method != prev_method_))
    reset();

  int levels = levels_wanted;
  if (dis)
    gray(cur_crop).copyTo(cur_gray_);  // the frame is not ours to keep
  else
    levels = cur_lk_.build(gray(cur_crop), win, levels_wanted);  // a copy: the frame is not ours
  bool derivs_at_followed = false;  // cur_lk_ has derivatives at next_pts_

  // A shot cut by the histogram: nothing is followed across it.
  const bool checks = !model_mode();
  hist_distance_ = 0.0;
  if (checks && p.cut_histogram_distance > 0) {
    hist_distance_ = histogram_distance(gray);
    if (have_prev_ && hist_distance_ >= p.cut_histogram_distance) end_shot();
    std::copy(std::begin(cur_hist_), std::end(cur_hist_), std::begin(prev_hist_));
    have_hist_ = true;
  }

  if (have_prev_ && !live_.empty()) {
    // eq. (1)/(9) need p_i(t) and p_i(t+Δt): follow each live track by LK.
    // The crops may sit at different places; the initial guess carries the
    // offset between them.
    // A track the new crop does not hold (the region jumped away from it)
    // cannot be followed: its LK guess would lie outside the image. It ends
    // here, reported lost.
    const cv::Rect followable(cur_crop.x + win / 2, cur_crop.y + win / 2, cur_crop.width - win,
                              cur_crop.height - win);
    size_t n_follow = 0;
    for (const Track &t : live_) {
      if (inside(followable, t.cur_px)) {
        live_[n_follow++] = t;
      } else {
        Track lost = t;
        lost.prev_px = t.cur_px;
        lost.status = TrackStatus::Lost;
        out_.push_back(lost);
      }
    }
    live_.resize(n_follow);
    prev_pts_.clear();
    next_pts_.clear();
    for (const Track &t : live_) {
      prev_pts_.emplace_back(t.cur_px.x - prev_crop_.x, t.cur_px.y - prev_crop_.y);
      next_pts_.emplace_back(t.cur_px.x - cur_crop.x, t.cur_px.y - cur_crop.y);
    }
    if (!live_.empty() && dis) {
      // The crops are compared pixel for pixel, so the flow carries the
      // offset between them: prev crop at x is this crop at x + flow(x).
      if (!dis_) dis_ = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_ULTRAFAST);
      dis_->calc(prev_gray_, cur_gray_, flow_);
      status_.assign(live_.size(), 1);
      err_.assign(live_.size(), 0.0f);
      for (size_t i = 0; i < live_.size(); ++i) {
        const cv::Point2f f = flow_at(flow_, prev_pts_[i]);
        next_pts_[i] = prev_pts_[i] + f;
      }
    } else if (!live_.empty())
      cv::calcOpticalFlowPyrLK(prev_lk_.with_derivatives(), cur_lk_.images(), prev_pts_, next_pts_,
                               status_, err_, cv::Size(win, win), levels,
                               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                                p.max_iterations, p.epsilon_px),
                               cv::OPTFLOW_USE_INITIAL_FLOW, p.min_eigen > 0 ? p.min_eigen : 0.0);
    // Forward-backward: from where each track landed back into the
    // previous frame, with no guess of where it came from (the guess is
    // "no motion", as forward), so a track that only found its way by the
    // guess does not pass.
    const bool fb = checks && !dis && p.fb_threshold_px > 0 && !live_.empty();
    if (fb) {
      back_pts_.clear();
      for (const cv::Point2f &q : next_pts_)
        back_pts_.emplace_back(q.x + cur_crop.x - prev_crop_.x, q.y + cur_crop.y - prev_crop_.y);
      // A window of at most kFbWindowPx: the check asks only whether the
      // track comes home, and LK's cost grows with the window's area.
      const int fb_win = std::min(win, kFbWindowPx);
      cur_lk_.add_derivatives(next_pts_);  // also what the next frame tracks from
      derivs_at_followed = true;
      cv::calcOpticalFlowPyrLK(cur_lk_.with_derivatives(), prev_lk_.images(), next_pts_, back_pts_,
                               back_status_, cv::noArray(), cv::Size(fb_win, fb_win), levels,
                               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                                std::min(p.max_iterations, kFbMaxIterations),
                                                std::max(p.epsilon_px, kFbEpsilonPx)),
                               cv::OPTFLOW_USE_INITIAL_FLOW, p.min_eigen > 0 ? p.min_eigen : 0.0);
    }
    const double fb2 = p.fb_threshold_px * p.fb_threshold_px;
    size_t kept = 0, followed = 0;
    for (size_t i = 0; i < live_.size(); ++i) {
      Track t = live_[i];
      t.prev_px = t.cur_px;
      const cv::Point2f next(next_pts_[i].x + cur_crop.x, next_pts_[i].y + cur_crop.y);
      bool ok =
          status_[i] && std::isfinite(next.x) && std::isfinite(next.y) && inside(cur_crop, next);
      if (ok && checks && p.max_error > 0 && !(err_[i] <= p.max_error)) {
        ok = false;
        ++rejected_error_;
      }
      if (ok && fb) {
        const double ex = back_pts_[i].x - prev_pts_[i].x, ey = back_pts_[i].y - prev_pts_[i].y;
        if (!back_status_[i] || !(ex * ex + ey * ey <= fb2)) {
          ok = false;
          ++rejected_fb_;
        }
      }
      ++followed;
      if (!ok) {
        t.status = TrackStatus::Lost;
        out_.push_back(t);
        continue;
      }
      t.cur_px = next;
      t.status = TrackStatus::Tracked;
      ++t.age;
      out_.push_back(t);
      if (inside(roi_, next)) live_[kept++] = t;  // a track that left the region ends here
    }
    live_.resize(kept);
    // A shot cut by the tracks: most of them lost at once.
    if (checks && p.cut_lost_fraction > 0 && static_cast<int>(followed) >= kCutMinTracks) {
      size_t lost = 0;
      for (const Track &t : out_) lost += t.status == TrackStatus::Lost;
      if (static_cast<double>(lost) >= p.cut_lost_fraction * static_cast<double>(out_.size()))
        end_shot();
    }
  } else {
    live_.clear();
  }

  if (model_mode()) {
    if (!have_prev_) seed_model_points();
  } else if (static_cast<int>(live_.size()) < p.min_features || live_.empty()) {
    detect(gray, p);
  }

  // The next frame tracks from these positions in this pyramid: its
  // derivatives there (the followed ones have them when the backward pass ran).
  if (!dis) {
    deriv_pts_.clear();
    for (const Track &t : live_)
      if (!derivs_at_followed || t.status == TrackStatus::New)
        deriv_pts_.emplace_back(t.cur_px.x - cur_crop.x, t.cur_px.y - cur_crop.y);
    cur_lk_.add_derivatives(deriv_pts_);
  }
  std::swap(prev_lk_, cur_lk_);
  std::swap(prev_gray_, cur_gray_);
  prev_method_ = method;
  prev_crop_ = cur_crop;
  prev_win_px_ = win;
  prev_levels_ = levels_wanted;
  have_prev_ = true;
  return out_;
}

void FeatureTracker::seed_model_points() {
  for (size_t i = 0; i < model_points_.size(); ++i) {
    Track t;
    t.id = static_cast<uint32_t>(i);
    t.prev_px = t.cur_px = model_points_[i];
    t.status = TrackStatus::New;
    out_.push_back(t);
    if (inside(roi_, t.cur_px)) live_.push_back(t);
  }
}

void FeatureTracker::detect(const cv::Mat &gray, const TrackerParams &p) {
  const int room = p.detect.max_corners - static_cast<int>(live_.size());
  if (room <= 0) return;
  live_pts_.clear();
  for (const Track &t : live_) live_pts_.push_back(t.cur_px);
  new_pts_.clear();
  ShiTomasiParams dp = p.detect;
  dp.max_corners = room;
  detector_.detect(gray, roi_, dp, live_pts_, new_pts_);
  detected_last_ = true;
  ++detections_;
  for (const cv::Point2f &q : new_pts_) {
    Track t;
    t.id = next_id_++;
    t.prev_px = t.cur_px = q;
    t.status = TrackStatus::New;
    t.age = 0;
    live_.push_back(t);
    out_.push_back(t);
  }
}

}  // namespace haptic
