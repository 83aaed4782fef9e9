// Each frame's region from settings, pointer and navigation events, and the
// lock's state machine (src/region/region_selector.h), without GStreamer.
#include "region/region_selector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

using haptic::FrameRegion;
using haptic::LockState;
using haptic::RegionMode;
using haptic::RegionSelector;
using haptic::RegionSettings;
using haptic::Track;
using haptic::TrackStatus;

namespace {

const cv::Size kImage(640, 480);
const cv::Vec3d kWorkspace_m(0.12, 0.152, 0.12);

// A selector in `mode` with roi-size `side` and roi-x/roi-y (x, y), fed kImage's caps.
struct Selector : RegionSelector {
  explicit Selector(RegionMode mode, double side = 0.2, double x = 0.5, double y = 0.5) {
    set_settings(RegionSettings{mode, x, y, side});
    set_frame_size(kImage);
  }
};

cv::Point2d centre_of(const cv::Rect &r) {
  return {r.x + r.width / 2.0, r.y + r.height / 2.0};
}

// Tracks followed from `from` by (dx, dy) px, one per point.
std::vector<Track> moved(const std::vector<cv::Point2f> &from, float dx, float dy) {
  std::vector<Track> out;
  for (size_t i = 0; i < from.size(); ++i) {
    Track t;
    t.id = static_cast<uint32_t>(i);
    t.prev_px = from[i];
    t.cur_px = from[i] + cv::Point2f(dx, dy);
    t.status = TrackStatus::Tracked;
    out.push_back(t);
  }
  return out;
}

// The inverse of eq. (8a)/(8b): the device position that points at px.
cv::Vec3d device_at(cv::Point2d px, double z = 0.0) {
  return {(px.x - kImage.width / 2.0) * kWorkspace_m[0] / kImage.width,
          -(px.y - kImage.height / 2.0) * kWorkspace_m[1] / kImage.height, z};
}

}  // namespace

TEST(RegionSelector, FullAndFixedRegions) {
  Selector full(RegionMode::Full);
  EXPECT_EQ(full.region_for_frame(kImage).roi_px, cv::Rect(0, 0, 640, 480));
  Selector fixed(RegionMode::Fixed, 0.4, 0.25, 0.5);
  const FrameRegion r = fixed.region_for_frame(kImage);
  EXPECT_EQ(r.roi_px, cv::Rect(64, 144, 192, 192));
  EXPECT_FALSE(r.empty);
}

TEST(RegionSelector, PointerJumpMovesTheRegionAtOnce) {
  Selector s(RegionMode::Pointer);
  // Before the user points: the roi-x/roi-y square.
  EXPECT_EQ(centre_of(s.region_for_frame(kImage).roi_px), cv::Point2d(320, 240));
  s.on_haptic_pointer(device_at({100, 100}), kWorkspace_m);
  EXPECT_NEAR(centre_of(s.region_for_frame(kImage).roi_px).x, 100, 1.0);
  // From one object to another between two frames: no gliding in between.
  s.on_haptic_pointer(device_at({500, 380}), kWorkspace_m);
  const cv::Point2d c = centre_of(s.region_for_frame(kImage).roi_px);
  EXPECT_NEAR(c.x, 500, 1.0);
  EXPECT_NEAR(c.y, 380, 1.0);
  // 1 kHz of events between two frames: the last one counts.
  for (int k = 0; k < 1000; ++k)
    s.on_haptic_pointer(device_at({200.0 + k * 0.1, 240}), kWorkspace_m);
  EXPECT_NEAR(centre_of(s.region_for_frame(kImage).roi_px).x, 299.9, 1.0);
}

TEST(RegionSelector, PointerDepthSizesTheRegion) {
  Selector s(RegionMode::Pointer, 0.2);
  s.on_haptic_pointer(device_at({320, 240}, 0.03), kWorkspace_m);
  EXPECT_NEAR(s.region_for_frame(kImage).roi_px.width, 0.2 * 1.5 * 480, 1.0);
  s.on_haptic_pointer(device_at({320, 240}, -0.03), kWorkspace_m);
  EXPECT_NEAR(s.region_for_frame(kImage).roi_px.width, 0.2 * 0.5 * 480, 1.0);
}

TEST(RegionSelector, PointerEventsOutsidePointerAndLockModesAreIgnored) {
  Selector s(RegionMode::Fixed);
  s.on_haptic_pointer(device_at({100, 100}), kWorkspace_m);
  EXPECT_EQ(centre_of(s.region_for_frame(kImage).roi_px), cv::Point2d(320, 240));
}

TEST(RegionSelector, ScrollSizesTheRegionWithinLimits) {
  Selector s(RegionMode::Navigation, 0.2);
  s.on_mouse_move({100, 400});
  FrameRegion r = s.region_for_frame(kImage);
  EXPECT_NEAR(centre_of(r.roi_px).x, 100, 1.0);
  EXPECT_NEAR(r.roi_px.width, 96, 1.0);
  s.on_scroll(2);  // wheel up narrows, like pushing the grip away
  EXPECT_NEAR(s.region_for_frame(kImage).roi_px.width, 0.2 / 1.21 * 480, 1.0);
  s.on_scroll(-4);  // down widens
  EXPECT_NEAR(s.region_for_frame(kImage).roi_px.width, 0.2 * 1.21 * 480, 1.0);
  for (int k = 0; k < 100; ++k) s.on_scroll(5);
  EXPECT_NEAR(s.region_for_frame(kImage).roi_px.width, 0.02 * 480, 1.0);  // the smallest
  for (int k = 0; k < 100; ++k) s.on_scroll(-5);
  s.on_mouse_move({320, 240});
  EXPECT_EQ(s.region_for_frame(kImage).roi_px.height, 480);  // the whole height
}

TEST(RegionSelector, LockFollowsTheObjectsOwnMotion) {
  Selector s(RegionMode::Lock, 0.2, 0.25, 0.25);
  FrameRegion r = s.region_for_frame(kImage);
  EXPECT_TRUE(r.picked) << "the first lock-mode frame picks";
  EXPECT_EQ(s.lock_state(), LockState::Following);
  EXPECT_TRUE(s.locked());
  cv::Point2d c = centre_of(r.roi_px);
  EXPECT_NEAR(c.x, 160, 1.0);
  // The object inside moves (4, 2) px a frame; a track outside moves the other way.
  for (int i = 0; i < 20; ++i) {
    std::vector<Track> tracks = moved({cv::Point2f(c.x, c.y), cv::Point2f(c.x + 5, c.y - 5)}, 4, 2);
    std::vector<Track> outside = moved({cv::Point2f(600, 400)}, -30, 0);
    tracks.insert(tracks.end(), outside.begin(), outside.end());
    EXPECT_FALSE(s.follow(tracks));
    r = s.region_for_frame(kImage);
    EXPECT_FALSE(r.picked);
    c = centre_of(r.roi_px);
  }
  EXPECT_NEAR(c.x, 160 + 80, 1.0);
  EXPECT_NEAR(c.y, 120 + 40, 1.0);
}

TEST(RegionSelector, LockIsLostAfterItsPatienceAndTheRegionStays) {
  Selector s(RegionMode::Lock);
  const cv::Rect picked = s.region_for_frame(kImage).roi_px;
  for (int i = 1; i < RegionSelector::kLockPatienceFrames; ++i) {
    EXPECT_FALSE(s.follow({})) << "frame " << i << " is within the patience";
    s.region_for_frame(kImage);
  }
  EXPECT_TRUE(s.follow({})) << "lost on the frame the patience runs out";
  EXPECT_EQ(s.lock_state(), LockState::Lost);
  EXPECT_FALSE(s.locked());
  EXPECT_FALSE(s.follow({})) << "said once";
  const FrameRegion r = s.region_for_frame(kImage);
  EXPECT_FALSE(r.picked);
  EXPECT_EQ(r.roi_px, picked) << "the region stays where it was";
  // A track moving inside no longer moves it.
  s.follow(moved({cv::Point2f(320, 240)}, 10, 0));
  EXPECT_EQ(s.region_for_frame(kImage).roi_px, picked);
}

TEST(RegionSelector, ReleaseAndRepickAtTheClick) {
  Selector s(RegionMode::Lock);
  s.region_for_frame(kImage);
  s.let_go();
  EXPECT_EQ(s.lock_state(), LockState::Released);
  EXPECT_FALSE(s.locked());
  s.follow(moved({cv::Point2f(320, 240)}, 10, 0));
  EXPECT_EQ(centre_of(s.region_for_frame(kImage).roi_px), cv::Point2d(320, 240))
      << "let go: it no longer follows";
  s.reset();  // a flush does not lock again what the user let go
  EXPECT_EQ(s.lock_state(), LockState::Released);
  s.on_click({500, 100});
  EXPECT_TRUE(s.locked());
  const FrameRegion r = s.region_for_frame(kImage);
  EXPECT_TRUE(r.picked);
  EXPECT_NEAR(centre_of(r.roi_px).x, 500, 1.0);
  EXPECT_NEAR(centre_of(r.roi_px).y, 100, 1.0);
  // locked=TRUE picks again at the last pointing.
  s.follow(moved({cv::Point2f(500, 100)}, 20, 0));
  s.request_lock();
  EXPECT_NEAR(centre_of(s.region_for_frame(kImage).roi_px).x, 500, 1.0);
}

TEST(RegionSelector, FlushPicksALostLockAgain) {
  Selector s(RegionMode::Lock);
  s.region_for_frame(kImage);
  for (int i = 0; i < RegionSelector::kLockPatienceFrames; ++i) s.follow({});
  ASSERT_EQ(s.lock_state(), LockState::Lost);
  s.reset();
  EXPECT_TRUE(s.region_for_frame(kImage).picked);
}

TEST(RegionSelector, ZeroSizeOrOutsideTheFrameIsEmpty) {
  Selector zero(RegionMode::Fixed, 0.0);
  EXPECT_TRUE(zero.region_for_frame(kImage).empty);
  Selector outside(RegionMode::Pointer);
  outside.on_haptic_pointer({5.0, -5.0, 0.0}, kWorkspace_m);
  const FrameRegion r = outside.region_for_frame(kImage);
  EXPECT_TRUE(r.empty);
  EXPECT_EQ(r.roi_px.area(), 0);
  Selector tiny(RegionMode::Fixed, 0.002);
  EXPECT_FALSE(tiny.region_for_frame(kImage).empty) << "small, not empty";
  EXPECT_FALSE(Selector(RegionMode::Full, 0.0).region_for_frame(kImage).empty);
}

TEST(RegionSelector, PointerModeWithoutEventsSaysSoAfterItsWait) {
  Selector s(RegionMode::Pointer);
  for (int i = 1; i < RegionSelector::kPointerWaitFrames; ++i)
    EXPECT_FALSE(s.region_for_frame(kImage).no_pointer_source) << "frame " << i;
  EXPECT_TRUE(s.region_for_frame(kImage).no_pointer_source);
  s.start();
  EXPECT_FALSE(s.region_for_frame(kImage).no_pointer_source) << "a new stream waits again";
  s.on_haptic_pointer(device_at({320, 240}), kWorkspace_m);
  for (int i = 0; i < 2 * RegionSelector::kPointerWaitFrames; ++i)
    EXPECT_FALSE(s.region_for_frame(kImage).no_pointer_source);
  // Other modes do not wait for a pointer.
  Selector fixed(RegionMode::Fixed);
  for (int i = 0; i < 2 * RegionSelector::kPointerWaitFrames; ++i)
    EXPECT_FALSE(fixed.region_for_frame(kImage).no_pointer_source);
}

// Events from other threads while the streaming thread asks: no torn state
// (run under TSan to see the mutex at work); every region stays in the frame.
TEST(RegionSelector, EventsFromOtherThreadsWhileStreaming) {
  Selector s(RegionMode::Lock);
  std::thread events([&] {
    for (int k = 0; k < 20000; ++k) {
      s.on_haptic_pointer(device_at({k % 640 * 1.0, 240}), kWorkspace_m);
      if (k % 100 == 0) s.request_lock();
      if (k % 333 == 0) s.let_go();
    }
  });
  for (int i = 0; i < 2000; ++i) {
    const FrameRegion r = s.region_for_frame(kImage);
    EXPECT_TRUE((r.roi_px & cv::Rect(0, 0, 640, 480)) == r.roi_px);
    s.follow(moved({cv::Point2f(r.centre_px)}, 1, 0));
  }
  events.join();
}

// A shot cut: the locked object belonged to the old shot. Lost at once,
// even with tracks followed inside the region; the region stays; other
// modes have nothing to lose.
TEST(RegionSelector, LockIsLostAtAShotCut) {
  Selector s(RegionMode::Lock);
  const cv::Rect picked = s.region_for_frame(kImage).roi_px;
  const cv::Point2f inside(picked.x + picked.width / 2.0f, picked.y + picked.height / 2.0f);
  EXPECT_FALSE(s.follow(moved({inside}, 2, 0)));
  EXPECT_EQ(s.lock_state(), LockState::Following);
  const cv::Rect before = s.region_for_frame(kImage).roi_px;
  EXPECT_TRUE(s.follow(moved({inside}, 2, 0), true)) << "lost on the cut";
  EXPECT_EQ(s.lock_state(), LockState::Lost);
  EXPECT_FALSE(s.follow({}, true)) << "said once";
  EXPECT_EQ(s.region_for_frame(kImage).roi_px, before) << "the region stays where it was";
  s.request_lock();
  EXPECT_TRUE(s.region_for_frame(kImage).picked) << "and can be picked again";

  Selector fixed(RegionMode::Fixed);
  fixed.region_for_frame(kImage);
  EXPECT_FALSE(fixed.follow({}, true));
}
