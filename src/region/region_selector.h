// The region of interest of each frame (thesis 3.2.2) and how the user picks
// it (3.2.1, 5.2): the whole frame, a fixed square, a square around the
// haptic pointer (eq. (8a)/(8b), its side from the pointer's depth) or the
// mouse, or a square picked once and then locked on its object.
//
// featuretrack feeds it (settings, pointer and navigation events, lock
// requests, each frame's tracks) and asks it (this frame's region, whether
// the lock was lost on this frame, whether it is locked). The lock is one
// state machine (LockState), in place of flags for "engaged", "requested"
// and "released":
//
//   Picking    the next lock-mode frame picks: the start, request_lock()
//              (locked=TRUE, a click in lock mode) from any state, and
//              reset() from Following or Lost (after a flush the old centre
//              means nothing);
//   Following  picked; moves with the tracks followed inside it;
//   Lost       no track followed inside it for kLockPatienceFrames, or a
//              shot cut (the object was in the old shot);
//   Released   let_go() (locked=FALSE) from any state; reset() keeps it.
//
// Lost and Released keep the region where it was until Picking comes
// round again. Picking picks at the pointer when the user has pointed, else at
// roi-x/roi-y.
//
// Thread safety: events and settings arrive on other threads (the
// application's, the sink's) while the streaming thread asks for the region.
// Every method takes the selector's own mutex for a few assignments; it is
// never held across tracking (region_for_frame() returns before the tracker
// runs, follow() is called after it). Pointer events at 1 kHz are coalesced:
// the latest one is read once per frame.
#pragma once

#include <opencv2/core.hpp>

#include <mutex>
#include <optional>
#include <vector>

#include "features/feature_tracker.h"

namespace haptic {

enum class RegionMode {
  Full,        // the whole frame (2DOF passive, thesis 3.1)
  Fixed,       // the square of the settings (3.2)
  Pointer,     // around the haptic pointer (3DOF active, 3.2.1)
  Navigation,  // around the mouse on the video window
  Lock,        // picked once, then follows the object (5.2)
};

// featuretrack's roi-mode, roi-x, roi-y and roi-size, with their defaults.
struct RegionSettings {
  RegionMode mode = RegionMode::Full;
  double centre_x = 0.5;  // fraction of the width
  double centre_y = 0.5;  // fraction of the height
  double side = 0.3;      // fraction of the smaller dimension; the base of the pointer's side
};

enum class LockState { Picking, Following, Lost, Released };
const char *lock_state_name(LockState s);  // "picking", "following", ...

struct FrameRegion {
  cv::Rect roi_px;  // clipped to the frame
  // Nothing can be tracked in it: its side is 0 (roi-size=0) or it lies
  // wholly outside the frame. Not a textureless video.
  bool empty = false;
  // Lock mode: the lock engaged on this frame at centre_px; the old tracks
  // belong to something else and must restart.
  bool picked = false;
  cv::Point2d centre_px;
  // Pointer mode has run kPointerWaitFrames frames since start() without a
  // single haptic-pointer event: nothing downstream sends them.
  bool no_pointer_source = false;
};

class RegionSelector {
 public:
  // A locked region lets go when no track was followed inside it for this
  // many frames (a sixth of a second at 30 fps: an occlusion, not a blink).
  static constexpr int kLockPatienceFrames = 5;
  // A second at 30 fps: spidarsink sends a pointer event per rendered frame,
  // so even behind a few queued frames the first one is long in by then.
  static constexpr int kPointerWaitFrames = 30;

  // --- fed, from any thread ---------------------------------------------------
  void set_settings(const RegionSettings &s);
  RegionSettings settings() const;
  // The frame size of the caps, which pointer events are mapped onto; they
  // are ignored before the first caps.
  void set_frame_size(cv::Size image_px);
  // A haptic-pointer event, device position and workspace (m): centre by
  // eq. (8a)/(8b), side from its depth (pointer_region.h). Pointer and lock
  // modes only.
  void on_haptic_pointer(const cv::Vec3d &position_m, const cv::Vec3d &workspace_m);
  // Navigation events, already in px of the video: the mouse moves the
  // region (navigation mode), the wheel sizes it (navigation and lock: up,
  // dy > 0, narrows, like pushing the grip away), a click points (navigation
  // and lock; in lock mode it picks there).
  void on_mouse_move(cv::Point2d px);
  void on_scroll(double dy);
  void on_click(cv::Point2d px);
  void request_lock();  // locked=TRUE: pick again on the next lock-mode frame
  void let_go();        // locked=FALSE: stop following, the region stays
  bool locked() const;  // Picking or Following
  LockState lock_state() const;

  // --- the streaming thread -----------------------------------------------------
  // This frame's region; in lock mode it may pick (FrameRegion::picked).
  FrameRegion region_for_frame(cv::Size image_px);
  // After tracking in the region of this frame: a followed region moves by
  // the mean displacement of the tracks followed inside it, the object's own
  // motion. Returns true on the frame the object is lost (then Lost): no
  // track followed inside it for kLockPatienceFrames, or at once when
  // shot_cut (FeatureTracker::cut_last_frame()).
  bool follow(const std::vector<Track> &tracks, bool shot_cut = false);
  // Tracks start anew (flush, segment, discont, caps): a followed or lost
  // lock picks again.
  void reset();
  // A new stream (the element's start): the wait for a pointer source begins
  // again.
  void start();

 private:
  cv::Point2d pick_px(cv::Size image_px) const;

  mutable std::mutex mutex_;
  RegionSettings settings_;
  cv::Size frame_size_;
  // Where the user points: centre in px of the current caps, side fraction.
  std::optional<cv::Point2d> pointer_px_;
  double pointer_side_ = RegionSettings{}.side;
  bool pointer_event_seen_ = false;
  int frames_without_pointer_ = 0;
  // The lock.
  LockState lock_ = LockState::Picking;
  std::optional<cv::Point2d> lock_centre_px_;
  int frames_without_tracks_ = 0;
  // This frame's region, for follow().
  RegionMode frame_mode_ = RegionMode::Full;
  cv::Rect frame_roi_;
  cv::Size frame_image_;
};

}  // namespace haptic
