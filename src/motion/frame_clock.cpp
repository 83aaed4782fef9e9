#include "motion/frame_clock.h"

namespace haptic {

const char *interval_source_name(IntervalSource s) {
  switch (s) {
    case IntervalSource::Pts:
      return "pts";
    case IntervalSource::Duration:
      return "buffer duration";
    case IntervalSource::Framerate:
      return "caps frame rate";
    case IntervalSource::None:
      break;
  }
  return "none";
}

void FrameClock::set_frame_period(int64_t period_ns) {
  period_ns_ = period_ns > 0 ? period_ns : kNoTimeNs;
  min_step_ns_ = period_ns_ > 0 ? period_ns_ / 10 : 1'000'000;
  max_step_ns_ = period_ns_ > 0 ? 10 * period_ns_ : 2'000'000'000;
  reset();
}

void FrameClock::reset() {
  have_prev_ = false;
  first_interval_ = false;
  time_ns_ = stamp_ns_ = kNoTimeNs;
  elapsed_ns_ = 0;
  last_ = FrameInterval{};
  baseline_ = IntervalSource::Pts;
  source_changed_ = false;
}

FrameInterval FrameClock::tick(int64_t pts_ns, int64_t duration_ns) {
  if (pts_ns < 0) pts_ns = kNoTimeNs;
  FrameInterval dt;
  if (have_prev_) {
    const int64_t step_ns = time_ns_ >= 0 && pts_ns >= 0 ? pts_ns - time_ns_ : 0;
    // The expected interval of this frame, for the first one after reset().
    const int64_t expected_ns = duration_ns > 0 ? duration_ns : period_ns_;
    const bool clipped = first_interval_ && expected_ns > 0 && 4 * step_ns < 3 * expected_ns;
    if (step_ns > 0 && step_ns >= min_step_ns_ && step_ns <= max_step_ns_ && !clipped)
      dt = {step_ns, IntervalSource::Pts};
    else if (duration_ns > 0)
      dt = {duration_ns, IntervalSource::Duration};
    else if (period_ns_ > 0)
      dt = {period_ns_, IntervalSource::Framerate};
    source_changed_ = dt.source != baseline_;
    baseline_ = dt.source;
  }
  const bool stamp_unusable = pts_ns < 0 || pts_ns == stamp_ns_;
  time_ns_ = have_prev_ && stamp_unusable && time_ns_ >= 0 ? time_ns_ + dt.dt_ns : pts_ns;
  stamp_ns_ = pts_ns;
  elapsed_ns_ += dt.dt_ns;
  first_interval_ = !have_prev_;
  have_prev_ = true;
  last_ = dt;
  return dt;
}

}  // namespace haptic
