#include "spidar/tick_schedule.h"

#include <time.h>

#include <cerrno>
#include <cstdlib>

namespace haptic::spidar {

int64_t monotonic_now_ns() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until_ns(int64_t deadline_ns) noexcept {
  const timespec ts{static_cast<time_t>(deadline_ns / 1'000'000'000),
                    static_cast<long>(deadline_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

TickSchedule::TickSchedule(int64_t period_ns, int64_t start_ns) noexcept
    : period_ns_(period_ns), deadline_ns_(start_ns) {}

int64_t TickSchedule::next_deadline() noexcept {
  deadline_ns_ += period_ns_;
  return deadline_ns_;
}

int64_t TickSchedule::woke(int64_t wake_ns) noexcept {
  int64_t error = -1;
  if (woke_before_)
    error = std::llabs((wake_ns - last_wake_ns_) - period_ns_);
  else
    first_wake_ns_ = wake_ns;
  woke_before_ = true;
  last_wake_ns_ = wake_ns;
  return error;
}

bool TickSchedule::finished(int64_t end_ns) noexcept {
  const bool overran = end_ns > deadline_ns_ + period_ns_;
  if (end_ns - deadline_ns_ > kRebasePeriods * period_ns_) deadline_ns_ = end_ns;
  return overran;
}

}  // namespace haptic::spidar
