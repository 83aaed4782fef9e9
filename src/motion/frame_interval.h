// Δt between two video frames, for the velocity of eq. (1)/(9).
//
// The thesis divides displacement by Δt; we take Δt from presentation time
// stamps, never from an assumed frame rate, and fall back in a stated order
// when the stamps cannot be used (missing, duplicated, going backwards or
// jumping far beyond one frame).
#pragma once

#include <cstdint>

namespace haptic {

constexpr int64_t kNoTimeNs = -1;  // a time stamp that is not known

enum class IntervalSource {
  Pts,        // difference of the two PTS
  Duration,   // the buffer's duration (stamps unusable)
  Framerate,  // 1 / caps frame rate (stamps and duration unusable)
  None,       // nothing usable: no velocity for this frame
};

struct FrameInterval {
  int64_t dt_ns = 0;  // > 0 unless source == None
  IntervalSource source = IntervalSource::None;
};

// prev_pts_ns, pts_ns: stamps of the previous and current frame (kNoTimeNs if
// missing). duration_ns, frame_period_ns: fallbacks (kNoTimeNs or <= 0 if
// unknown). max_gap_ns: a PTS difference larger than this is a jump in the
// time line, not the time between two neighbouring frames, and falls back too.
// min_dt_ns: a difference smaller than this (stamps 1 ns apart, say) is a
// broken stamp, not a frame interval: dividing a few px by it would claim
// billions of px/s (and lift the linear law's running Vmax for good).
FrameInterval frame_interval(int64_t prev_pts_ns, int64_t pts_ns, int64_t duration_ns,
                             int64_t frame_period_ns, int64_t max_gap_ns, int64_t min_dt_ns = 0);

const char *interval_source_name(IntervalSource s);

}  // namespace haptic
