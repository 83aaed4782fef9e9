#include "spidar/shaping.h"

#include <algorithm>
#include <cmath>

namespace haptic::spidar {

namespace {

int64_t ms_to_ns(double ms) noexcept {
  return static_cast<int64_t>(std::llround(ms * 1e6));
}

// Fraction of a ramp of ramp_ns done `elapsed_ns` after it began, in [0, 1];
// a ramp of no length is done at once.
double ramp_fraction(int64_t elapsed_ns, int64_t ramp_ns) noexcept {
  if (ramp_ns <= 0) return 1.0;
  return std::clamp(static_cast<double>(elapsed_ns) / static_cast<double>(ramp_ns), 0.0, 1.0);
}

// a + f·(b − a), exactly b once f reaches 1 (rounding must not leave a
// string a hair above minimum tension, or a target a hair off).
template <typename T>
T lerp(const T &a, const T &b, double f) noexcept {
  return f >= 1.0 ? b : T(a + f * (b - a));
}

}  // namespace

TargetShaper::TargetShaper(double smoothing_ms, double watchdog_ms) noexcept
    : smoothing_ns_(ms_to_ns(smoothing_ms)), watchdog_ns_(ms_to_ns(watchdog_ms)) {}

void TargetShaper::reset(int64_t now_ns) noexcept {
  start_ = goal_ = shaped_ = Wrench{};
  ramp_start_ns_ = now_ns;
  ramp_ns_ = smoothing_ns_;
  last_fresh_ns_ = now_ns;
  watchdog_ = false;
  trips_ = 0;
}

Wrench TargetShaper::ramp_value(int64_t now_ns) const noexcept {
  const double a = ramp_fraction(now_ns - ramp_start_ns_, ramp_ns_);
  return Wrench{lerp(start_.force_n, goal_.force_n, a), lerp(start_.torque_nm, goal_.torque_nm, a)};
}

void TargetShaper::ramp_to(const Wrench &goal, int64_t now_ns, int64_t ramp_ns) noexcept {
  // From where the wrench stands at now_ns, so there is never a jump
  // whatever the call cadence.
  start_ = ramp_value(now_ns);
  goal_ = goal;
  ramp_start_ns_ = now_ns;
  ramp_ns_ = ramp_ns;
}

void TargetShaper::take(const Wrench &goal, int64_t now_ns) noexcept {
  ramp_to(goal, now_ns, smoothing_ns_);
  last_fresh_ns_ = now_ns;
  watchdog_ = false;
}

const Wrench &TargetShaper::at(int64_t now_ns) noexcept {
  if (!watchdog_ && now_ns - last_fresh_ns_ > watchdog_ns_) {
    watchdog_ = true;
    if (cv::norm(goal_.force_n) > 0 || cv::norm(goal_.torque_nm) > 0) ++trips_;
    ramp_to(Wrench{}, now_ns, std::max(smoothing_ns_, kWatchdogRampMinNs));
  }
  shaped_ = ramp_value(now_ns);
  return shaped_;
}

StopRamp::StopRamp(double stop_ramp_ms, double tension_min_n) noexcept
    : ramp_ns_(ms_to_ns(stop_ramp_ms)), tension_min_n_(tension_min_n) {}

void StopRamp::begin(const Tensions &from, int64_t now_ns) noexcept {
  from_ = from;
  start_ns_ = now_ns;
  active_ = true;
}

Tensions StopRamp::at(int64_t now_ns, bool *done) const noexcept {
  const double f = ramp_fraction(now_ns - start_ns_, ramp_ns_);
  Tensions t;
  for (int i = 0; i < kStrings; ++i) t[i] = lerp(from_[i], tension_min_n_, f);
  if (done) *done = f >= 1.0;
  return t;
}

}  // namespace haptic::spidar
