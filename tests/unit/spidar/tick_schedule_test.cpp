// The servo's timing against time given as numbers: absolute deadlines that
// do not drift with late ticks, the period error, overruns, and the restart
// of the schedule when far behind. One real sleep checks sleep_until_ns().
#include "spidar/tick_schedule.h"

#include <gtest/gtest.h>

namespace haptic::spidar {
namespace {

constexpr int64_t kPeriod = 1'000'000;  // 1 kHz
constexpr int64_t kT0 = 7'000'000'000;

TEST(TickSchedule, DeadlinesAreAbsoluteAndDoNotDriftWithLateTicks) {
  TickSchedule s(kPeriod, kT0);
  EXPECT_EQ(s.next_deadline(), kT0 + kPeriod);
  s.woke(kT0 + kPeriod + 300'000);  // woke 0.3 ms late
  EXPECT_FALSE(s.finished(kT0 + kPeriod + 900'000));
  EXPECT_EQ(s.next_deadline(), kT0 + 2 * kPeriod);  // not 2.3 ms: no drift
  EXPECT_EQ(s.next_deadline(), kT0 + 3 * kPeriod);
}

TEST(TickSchedule, PeriodErrorIsTheDistanceFromTheNominalPeriod) {
  TickSchedule s(kPeriod, kT0);
  EXPECT_EQ(s.woke(kT0 + kPeriod), -1);  // first tick: no period yet
  EXPECT_EQ(s.woke(kT0 + 2 * kPeriod + 40'000), 40'000);
  EXPECT_EQ(s.woke(kT0 + 3 * kPeriod), 40'000);  // 0.96 ms period: early counts too
  EXPECT_EQ(s.woke(kT0 + 4 * kPeriod), 0);
  EXPECT_EQ(s.first_wake_ns(), kT0 + kPeriod);
  EXPECT_EQ(s.last_wake_ns(), kT0 + 4 * kPeriod);
}

TEST(TickSchedule, WorkPastTheNextDeadlineIsAnOverrun) {
  TickSchedule s(kPeriod, kT0);
  const int64_t d = s.next_deadline();
  EXPECT_FALSE(s.finished(d + kPeriod));      // ends right at the next deadline
  EXPECT_TRUE(s.finished(d + kPeriod + 1));   // past it
  EXPECT_EQ(s.next_deadline(), d + kPeriod);  // a single overrun keeps the schedule
}

TEST(TickSchedule, FarBehindRestartsFromNowInsteadOfRacing) {
  TickSchedule s(kPeriod, kT0);
  const int64_t d = s.next_deadline();
  const int64_t end = d + (TickSchedule::kRebasePeriods + 5) * kPeriod;  // suspended
  EXPECT_TRUE(s.finished(end));
  EXPECT_EQ(s.next_deadline(), end + kPeriod);  // not d + period, 15 ticks in a burst
}

TEST(TickSchedule, SleepUntilWakesAtTheDeadline) {
  const int64_t deadline = monotonic_now_ns() + 2'000'000;
  sleep_until_ns(deadline);
  const int64_t woke = monotonic_now_ns();
  EXPECT_GE(woke, deadline);
  sleep_until_ns(woke - 1'000'000);  // in the past: returns at once
  EXPECT_LT(monotonic_now_ns() - woke, 50'000'000);
}

}  // namespace
}  // namespace haptic::spidar
