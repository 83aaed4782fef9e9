// The servo's timing (src/spidar/README.md, "Servo loop"): ticks on absolute
// deadlines, deadline_k = start + k·period, so a late tick does not push the
// ones after it (a relative sleep would drift by every tick's work). The
// arithmetic takes time as numbers and is tested without a clock; the servo
// thread sleeps with sleep_until_ns().
#pragma once

#include <cstdint>

namespace haptic::spidar {

// CLOCK_MONOTONIC, ns.
int64_t monotonic_now_ns() noexcept;
// Sleeps until CLOCK_MONOTONIC reaches deadline_ns (clock_nanosleep with
// TIMER_ABSTIME, resumed after signals).
void sleep_until_ns(int64_t deadline_ns) noexcept;

class TickSchedule {
 public:
  // More than this many periods behind (suspended, stopped in a debugger),
  // the schedule restarts from now instead of racing to catch up.
  static constexpr int kRebasePeriods = 10;

  TickSchedule(int64_t period_ns, int64_t start_ns) noexcept;

  int64_t period_ns() const noexcept { return period_ns_; }
  // Advances to the next deadline and returns it (the time to sleep until).
  int64_t next_deadline() noexcept;
  // The tick woke at wake_ns: returns |wake − previous wake − period| (ns),
  // the period error, or -1 for the first tick (no period yet).
  int64_t woke(int64_t wake_ns) noexcept;
  // The tick's work ended at end_ns: true when it overran (ran past the next
  // deadline, so that tick starts late). Rebases when far behind.
  bool finished(int64_t end_ns) noexcept;

  int64_t first_wake_ns() const noexcept { return first_wake_ns_; }
  int64_t last_wake_ns() const noexcept { return last_wake_ns_; }

 private:
  int64_t period_ns_;
  int64_t deadline_ns_;
  int64_t first_wake_ns_ = 0;
  int64_t last_wake_ns_ = 0;
  bool woke_before_ = false;
};

}  // namespace haptic::spidar
