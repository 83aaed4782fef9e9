// Δt between two video frames, for the velocity of eq. (1)/(9) and of the
// pose, eq. (32)/(34): the one time-stamp policy of the chain. featuretrack
// and posit-pose each run a FrameClock on the same buffers and get the same
// Δt; flowvelocity reads featuretrack's from the tracks meta.
//
// The thesis divides displacement by Δt; we take Δt from presentation time
// stamps, never from an assumed frame rate, and fall back in a stated order
// when the stamps cannot be used:
//   1. the difference of the two PTS, when both are known and the step is a
//      frame interval: at least a tenth of a frame (1 ms at an unknown rate)
//      and at most ten frames (2 s at an unknown rate);
//   2. the buffer's duration;
//   3. the caps frame period;
//   4. none: no velocity for this frame.
// A step under the floor (stamps 1 ns apart, say) is a broken stamp: dividing
// a few px by it would claim billions of px/s and lift the linear law's
// running Vmax for good. A step over the ceiling is a jump in the time line
// (a seek without flush, a source restarting its clock), not the time
// between two neighbouring frames.
//
// The first interval after reset() (a flush, a seek, a new segment) is not
// trusted when it is short: an accurate seek clips the first frame's PTS up
// to the seek point, so the PTS step to the next frame is only part of a
// frame while the image moved by a whole one (a seek into a 30 fps stream
// can give 6 ms for 33 ms of motion, and five times the force). A first
// interval under three quarters of the frame's expected interval, its
// duration or else the caps frame period, is replaced by that expected
// interval (source Duration or Framerate). Later intervals are taken as
// they come: frame rates do vary.
//
// A duplicated or missing stamp gives the frame the previous frame's time
// plus the Δt used, so that the next good stamp measures one interval, not
// all the frames since the last good one. A stamp going backwards or jumping
// starts a new time line from itself.
#pragma once

#include <cstdint>

namespace haptic {

constexpr int64_t kNoTimeNs = -1;  // a time stamp that is not known

enum class IntervalSource {
  Pts,        // difference of the two PTS
  Duration,   // the buffer's duration (stamps unusable)
  Framerate,  // the caps frame period (stamps and duration unusable)
  None,       // nothing usable, or the first frame: no velocity for this frame
};

const char *interval_source_name(IntervalSource s);  // "pts", "buffer duration", ...

struct FrameInterval {
  int64_t dt_ns = 0;  // > 0 unless source == None
  IntervalSource source = IntervalSource::None;
};

// Not thread-safe: one streaming thread ticks it.
class FrameClock {
 public:
  // The caps frame period (ns; kNoTimeNs or ≤ 0 when the caps give no frame
  // rate), which also sets the floor and ceiling of a PTS step. Starts the
  // time line anew: new caps are a new stream.
  void set_frame_period(int64_t period_ns);
  // Flush, segment, discont, start: the next frame is a first frame.
  void reset();

  // One frame, its PTS and duration (kNoTimeNs when unset). Returns Δt since
  // the previous frame; source None on the first frame after reset().
  FrameInterval tick(int64_t pts_ns, int64_t duration_ns);

  // What the last tick() used, and whether that differs from the tick before
  // (the first interval after reset() is compared with Pts, the source
  // expected): a line in the debug log when the stream's stamps go bad or
  // come back.
  IntervalSource source() const { return last_.source; }
  bool has_previous() const { return have_prev_; }  // a frame was ticked since reset()
  bool source_changed() const { return source_changed_; }
  // This frame's time on the clock's time line (ns): its PTS, or the
  // previous time plus Δt when the stamp was duplicated or missing;
  // kNoTimeNs while no stamp has been seen.
  int64_t time_ns() const { return time_ns_; }
  // Sum of the Δt returned since reset() (ns): a time line without gaps or
  // steps back, for differencing poses a few frames apart.
  int64_t elapsed_ns() const { return elapsed_ns_; }
  int64_t frame_period_ns() const { return period_ns_; }
  int64_t min_step_ns() const { return min_step_ns_; }
  int64_t max_step_ns() const { return max_step_ns_; }

 private:
  int64_t period_ns_ = kNoTimeNs;
  int64_t min_step_ns_ = 1'000'000;      // 1 ms at an unknown rate
  int64_t max_step_ns_ = 2'000'000'000;  // 2 s at an unknown rate
  bool have_prev_ = false;
  bool first_interval_ = false;   // the next tick is the first interval since reset()
  int64_t time_ns_ = kNoTimeNs;   // previous frame's time on the time line
  int64_t stamp_ns_ = kNoTimeNs;  // previous frame's PTS as it came
  int64_t elapsed_ns_ = 0;
  FrameInterval last_;
  IntervalSource baseline_ = IntervalSource::Pts;
  bool source_changed_ = false;
};

}  // namespace haptic
