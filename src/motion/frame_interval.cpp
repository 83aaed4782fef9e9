#include "motion/frame_interval.h"

namespace haptic {

FrameInterval frame_interval(int64_t prev_pts_ns, int64_t pts_ns, int64_t duration_ns,
                             int64_t frame_period_ns, int64_t max_gap_ns, int64_t min_dt_ns) {
  if (prev_pts_ns >= 0 && pts_ns >= 0) {
    const int64_t dt_ns = pts_ns - prev_pts_ns;
    if (dt_ns > 0 && dt_ns >= min_dt_ns && (max_gap_ns <= 0 || dt_ns <= max_gap_ns))
      return {dt_ns, IntervalSource::Pts};
  }
  if (duration_ns > 0) return {duration_ns, IntervalSource::Duration};
  if (frame_period_ns > 0) return {frame_period_ns, IntervalSource::Framerate};
  return {0, IntervalSource::None};
}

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

}  // namespace haptic
