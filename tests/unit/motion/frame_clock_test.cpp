// The one Δt policy of the chain (src/motion/frame_clock.h) on stamped,
// duplicated, missing, backwards and jumping time stamps.
#include "motion/frame_clock.h"

#include <gtest/gtest.h>

using haptic::FrameClock;
using haptic::IntervalSource;
using haptic::kNoTimeNs;

namespace {
constexpr int64_t k30fps_ns = 33'333'333;
constexpr int64_t k20fps_ns = 50'000'000;  // the caps frame rate of these cases
constexpr int64_t kDuration_ns = 40'000'000;

// A clock at `period_ns` that has seen one frame at `prev_pts_ns`.
FrameClock after(int64_t prev_pts_ns, int64_t period_ns = k20fps_ns) {
  FrameClock c;
  c.set_frame_period(period_ns);
  const haptic::FrameInterval first = c.tick(prev_pts_ns, kDuration_ns);
  EXPECT_EQ(first.source, IntervalSource::None) << "the first frame has no interval";
  return c;
}
}  // namespace

TEST(FrameClock, PtsFirstThenFallbacksInOrder) {
  FrameClock c = after(0);
  auto r = c.tick(k30fps_ns, kDuration_ns);
  EXPECT_EQ(r.source, IntervalSource::Pts);
  EXPECT_EQ(r.dt_ns, k30fps_ns);
  // Duplicate PTS: the buffer duration.
  r = c.tick(k30fps_ns, kDuration_ns);
  EXPECT_EQ(r.source, IntervalSource::Duration);
  EXPECT_EQ(r.dt_ns, 40'000'000);
  // Missing PTS and no duration: the caps frame rate.
  c = after(kNoTimeNs);
  r = c.tick(k30fps_ns, kNoTimeNs);
  EXPECT_EQ(r.source, IntervalSource::Framerate);
  // Backwards.
  c = after(2 * k30fps_ns);
  r = c.tick(k30fps_ns, kNoTimeNs);
  EXPECT_EQ(r.source, IntervalSource::Framerate);
  // A jump by an hour is not the time between two neighbouring frames.
  c = after(0, kNoTimeNs);
  r = c.tick(3'600'000'000'000, 40'000'000);
  EXPECT_EQ(r.source, IntervalSource::Duration);
  // Stamps 1 ns apart are broken, not a frame interval.
  c = after(k30fps_ns);
  r = c.tick(k30fps_ns + 1, 40'000'000);
  EXPECT_EQ(r.source, IntervalSource::Duration);
  EXPECT_EQ(r.dt_ns, 40'000'000);
  c = after(0);
  r = c.tick(k30fps_ns, 40'000'000);
  EXPECT_EQ(r.source, IntervalSource::Pts);
  // Nothing usable.
  c.set_frame_period(kNoTimeNs);
  c.tick(kNoTimeNs, kNoTimeNs);
  r = c.tick(kNoTimeNs, kNoTimeNs);
  EXPECT_EQ(r.source, IntervalSource::None);
  EXPECT_EQ(r.dt_ns, 0);
}

TEST(FrameClock, StepLimitsFollowTheFrameRate) {
  FrameClock c;
  c.set_frame_period(k30fps_ns);
  EXPECT_EQ(c.min_step_ns(), k30fps_ns / 10);  // a tenth of a frame
  EXPECT_EQ(c.max_step_ns(), 10 * k30fps_ns);  // ten frames
  c.set_frame_period(kNoTimeNs);
  EXPECT_EQ(c.min_step_ns(), 1'000'000);      // 1 ms at an unknown rate
  EXPECT_EQ(c.max_step_ns(), 2'000'000'000);  // 2 s
  // Ten frames is still an interval (frames dropped upstream), eleven is a jump.
  c.set_frame_period(k30fps_ns);
  c.tick(0, kNoTimeNs);
  EXPECT_EQ(c.tick(10 * k30fps_ns, kNoTimeNs).source, IntervalSource::Pts);
  EXPECT_EQ(c.tick(21 * k30fps_ns, kNoTimeNs).source, IntervalSource::Framerate);
}

// A duplicated or missing stamp advances the time line by the Δt used, so
// the next good stamp measures one interval, not all since the last good one.
TEST(FrameClock, DuplicatesAndMissingStampsAdvanceByTheIntervalUsed) {
  FrameClock c;
  c.set_frame_period(k30fps_ns);
  const int64_t pts[] = {0, k30fps_ns, k30fps_ns, kNoTimeNs, 4 * k30fps_ns};
  const IntervalSource want[] = {IntervalSource::None, IntervalSource::Pts,
                                 IntervalSource::Duration, IntervalSource::Duration,
                                 IntervalSource::Pts};
  for (int i = 0; i < 5; ++i) {
    const auto r = c.tick(pts[i], k30fps_ns);
    EXPECT_EQ(r.source, want[i]) << "frame " << i;
    if (i > 0) {
      EXPECT_EQ(r.dt_ns, k30fps_ns) << "frame " << i;
    }
    EXPECT_EQ(c.time_ns(), i * k30fps_ns) << "frame " << i;
  }
  EXPECT_EQ(c.elapsed_ns(), 4 * k30fps_ns);
}

TEST(FrameClock, BackwardsStartsANewTimeLineFromItself) {
  FrameClock c;
  c.set_frame_period(k30fps_ns);
  c.tick(10 * k30fps_ns, kNoTimeNs);
  EXPECT_EQ(c.tick(2 * k30fps_ns, kNoTimeNs).source, IntervalSource::Framerate);
  EXPECT_EQ(c.time_ns(), 2 * k30fps_ns);
  const auto r = c.tick(3 * k30fps_ns, kNoTimeNs);
  EXPECT_EQ(r.source, IntervalSource::Pts);
  EXPECT_EQ(r.dt_ns, k30fps_ns);
  EXPECT_EQ(c.elapsed_ns(), 2 * k30fps_ns) << "the time line never steps back";
}

TEST(FrameClock, SaysWhenItChangesSourceAndStartsAnewOnReset) {
  FrameClock c;
  c.set_frame_period(k30fps_ns);
  c.tick(0, k30fps_ns);
  EXPECT_FALSE(c.source_changed());
  c.tick(k30fps_ns, k30fps_ns);
  EXPECT_EQ(c.source(), IntervalSource::Pts);
  EXPECT_FALSE(c.source_changed());
  c.tick(kNoTimeNs, k30fps_ns);
  EXPECT_EQ(c.source(), IntervalSource::Duration);
  EXPECT_TRUE(c.source_changed());
  c.tick(kNoTimeNs, k30fps_ns);
  EXPECT_FALSE(c.source_changed()) << "said once, not every frame";
  c.tick(4 * k30fps_ns, k30fps_ns);
  EXPECT_EQ(c.source(), IntervalSource::Pts);
  EXPECT_TRUE(c.source_changed()) << "and when the stamps come back";
  c.reset();
  EXPECT_FALSE(c.has_previous());
  EXPECT_EQ(c.tick(5 * k30fps_ns, k30fps_ns).source, IntervalSource::None);
  EXPECT_EQ(c.elapsed_ns(), 0);
  // The first interval after a reset that is not from the PTS is a change.
  c.tick(5 * k30fps_ns, k30fps_ns);
  EXPECT_TRUE(c.source_changed());
}

TEST(FrameClock, NewCapsStartTheTimeLineAnew) {
  FrameClock c;
  c.set_frame_period(k30fps_ns);
  c.tick(0, kNoTimeNs);
  c.tick(k30fps_ns, kNoTimeNs);
  c.set_frame_period(40'000'000);
  EXPECT_EQ(c.tick(2 * k30fps_ns, kNoTimeNs).source, IntervalSource::None);
  EXPECT_EQ(c.tick(2 * k30fps_ns, kNoTimeNs).dt_ns, 40'000'000);
}

// An accurate seek clips the first frame's PTS up to the seek point: the step
// to the next frame is a fraction of a frame while the picture moved by a
// whole one. The first interval after reset() is then the frame's duration,
// or the caps period; a full first interval and later short ones stand.
TEST(FrameClock, ShortFirstIntervalAfterResetIsTheFrameDuration) {
  FrameClock c;
  c.set_frame_period(k30fps_ns);
  const int64_t seek_ns = 1'000'000'000;
  const int64_t next_ns = seek_ns + 6'000'000;  // 6 ms after the clipped first frame
  c.tick(0, k30fps_ns);
  c.tick(k30fps_ns, k30fps_ns);
  c.reset();  // the flush of the seek
  EXPECT_EQ(c.tick(seek_ns, next_ns - seek_ns).source, IntervalSource::None);
  auto r = c.tick(next_ns, k30fps_ns);
  EXPECT_EQ(r.source, IntervalSource::Duration);
  EXPECT_EQ(r.dt_ns, k30fps_ns);
  // Then the stamps again.
  r = c.tick(next_ns + k30fps_ns, k30fps_ns);
  EXPECT_EQ(r.source, IntervalSource::Pts);
  EXPECT_EQ(r.dt_ns, k30fps_ns);
  // A later short interval is taken as it comes (frame rates vary).
  r = c.tick(next_ns + k30fps_ns + 20'000'000, k30fps_ns);
  EXPECT_EQ(r.source, IntervalSource::Pts);
  EXPECT_EQ(r.dt_ns, 20'000'000);

  // Without durations: the caps period.
  c.reset();
  c.tick(seek_ns, kNoTimeNs);
  r = c.tick(next_ns, kNoTimeNs);
  EXPECT_EQ(r.source, IntervalSource::Framerate);
  EXPECT_EQ(r.dt_ns, k30fps_ns);
  // A whole first interval is the PTS step.
  c.reset();
  c.tick(seek_ns, k30fps_ns);
  r = c.tick(seek_ns + k30fps_ns, k30fps_ns);
  EXPECT_EQ(r.source, IntervalSource::Pts);
  // Nothing to compare with (no duration, no rate): the step stands.
  c.set_frame_period(kNoTimeNs);
  c.tick(seek_ns, kNoTimeNs);
  r = c.tick(next_ns, kNoTimeNs);
  EXPECT_EQ(r.source, IntervalSource::Pts);
  EXPECT_EQ(r.dt_ns, 6'000'000);
}
