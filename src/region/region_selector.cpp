#include "region/region_selector.h"

#include <algorithm>
#include <cmath>

#include "region/pointer_region.h"

namespace haptic {

namespace {

constexpr double kMinSideFraction = 0.02;  // the smallest region the wheel or the grip gives

}  // namespace

const char *lock_state_name(LockState s) {
  switch (s) {
    case LockState::Picking:
      return "picking";
    case LockState::Following:
      return "following";
    case LockState::Lost:
      return "lost";
    case LockState::Released:
      return "released";
  }
  return "?";
}

void RegionSelector::set_settings(const RegionSettings &s) {
  std::lock_guard<std::mutex> lock(mutex_);
  settings_ = s;
}

RegionSettings RegionSelector::settings() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return settings_;
}

void RegionSelector::set_frame_size(cv::Size image_px) {
  std::lock_guard<std::mutex> lock(mutex_);
  frame_size_ = image_px;
}

void RegionSelector::on_haptic_pointer(const cv::Vec3d &position_m, const cv::Vec3d &workspace_m) {
  std::lock_guard<std::mutex> lock(mutex_);
  pointer_event_seen_ = true;
  if (settings_.mode != RegionMode::Pointer && settings_.mode != RegionMode::Lock) return;
  if (frame_size_.width <= 0 || frame_size_.height <= 0) return;
  pointer_px_ = pointer_to_image(position_m, workspace_m, frame_size_);  // eq. (8a)/(8b)
  pointer_side_ = pointer_side_fraction(position_m[2], workspace_m[2], settings_.side);
}

void RegionSelector::on_mouse_move(cv::Point2d px) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (settings_.mode != RegionMode::Navigation) return;
  if (!pointer_px_) pointer_side_ = settings_.side;
  pointer_px_ = px;
}

void RegionSelector::on_scroll(double dy) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (settings_.mode != RegionMode::Navigation && settings_.mode != RegionMode::Lock) return;
  if (!pointer_px_) pointer_side_ = settings_.side;
  pointer_side_ = std::clamp(pointer_side_ * std::pow(1.1, -dy), kMinSideFraction, 1.0);
}

void RegionSelector::on_click(cv::Point2d px) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (settings_.mode != RegionMode::Navigation && settings_.mode != RegionMode::Lock) return;
  pointer_px_ = px;
  if (settings_.mode == RegionMode::Lock) lock_ = LockState::Picking;
}

void RegionSelector::request_lock() {
  std::lock_guard<std::mutex> lock(mutex_);
  lock_ = LockState::Picking;
}

void RegionSelector::let_go() {
  std::lock_guard<std::mutex> lock(mutex_);
  lock_ = LockState::Released;
}

bool RegionSelector::locked() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lock_ == LockState::Picking || lock_ == LockState::Following;
}

LockState RegionSelector::lock_state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lock_;
}

cv::Point2d RegionSelector::pick_px(cv::Size image_px) const {
  if (pointer_px_) return *pointer_px_;
  return {settings_.centre_x * image_px.width, settings_.centre_y * image_px.height};
}

FrameRegion RegionSelector::region_for_frame(cv::Size image_px) {
  std::lock_guard<std::mutex> lock(mutex_);
  FrameRegion r;
  const double w = image_px.width, h = image_px.height;
  double side = settings_.side;
  switch (settings_.mode) {
    case RegionMode::Full:
      r.roi_px = cv::Rect(0, 0, image_px.width, image_px.height);
      r.centre_px = {w / 2, h / 2};
      side = 1.0;
      break;
    case RegionMode::Fixed:
      r.centre_px = {settings_.centre_x * w, settings_.centre_y * h};
      break;
    case RegionMode::Pointer:
    case RegionMode::Navigation:
      // Until the user points, the roi-x/roi-y square.
      r.centre_px = pick_px(image_px);
      if (pointer_px_) side = pointer_side_;
      break;
    case RegionMode::Lock:
      if (lock_ == LockState::Picking) {
        lock_centre_px_ = pick_px(image_px);
        lock_ = LockState::Following;
        frames_without_tracks_ = 0;
        r.picked = true;
      }
      if (!lock_centre_px_) lock_centre_px_ = pick_px(image_px);  // let go before any pick
      r.centre_px = *lock_centre_px_;
      break;
  }
  if (settings_.mode != RegionMode::Full && w > 0 && h > 0)
    r.roi_px = square_roi(image_px, r.centre_px.x / w, r.centre_px.y / h, side);
  r.empty = r.roi_px.area() == 0 || !(side > 0);
  if (settings_.mode == RegionMode::Pointer && !pointer_event_seen_) ++frames_without_pointer_;
  r.no_pointer_source = settings_.mode == RegionMode::Pointer && !pointer_event_seen_ &&
                        frames_without_pointer_ >= kPointerWaitFrames;
  frame_mode_ = settings_.mode;
  frame_roi_ = r.roi_px;
  frame_image_ = image_px;
  return r;
}

bool RegionSelector::follow(const std::vector<Track> &tracks, bool shot_cut) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (frame_mode_ != RegionMode::Lock || lock_ != LockState::Following || !lock_centre_px_)
    return false;
  if (shot_cut) {  // the object belongs to the old shot
    lock_ = LockState::Lost;
    frames_without_tracks_ = 0;
    return true;
  }
  double dx = 0, dy = 0;
  int n = 0;
  for (const Track &t : tracks) {
    if (t.status != TrackStatus::Tracked) continue;
    if (!frame_roi_.contains(cv::Point(cvFloor(t.prev_px.x), cvFloor(t.prev_px.y)))) continue;
    dx += t.cur_px.x - t.prev_px.x;
    dy += t.cur_px.y - t.prev_px.y;
    ++n;
  }
  if (n == 0) {
    if (++frames_without_tracks_ < kLockPatienceFrames) return false;
    lock_ = LockState::Lost;
    return true;
  }
  frames_without_tracks_ = 0;
  cv::Point2d &c = *lock_centre_px_;
  c.x = std::clamp(c.x + dx / n, 0.0, static_cast<double>(frame_image_.width));
  c.y = std::clamp(c.y + dy / n, 0.0, static_cast<double>(frame_image_.height));
  return false;
}

void RegionSelector::reset() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (lock_ == LockState::Following || lock_ == LockState::Lost) lock_ = LockState::Picking;
  frames_without_tracks_ = 0;
}

void RegionSelector::start() {
  std::lock_guard<std::mutex> lock(mutex_);
  pointer_event_seen_ = false;
  frames_without_pointer_ = 0;
}

}  // namespace haptic
