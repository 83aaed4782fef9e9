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

void TargetShaper::ramp_to(const Wrench &goal, int64_t now_ns, int64_t ramp_ns) noexcept {
  start_ = shaped_;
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
  const double a = ramp_fraction(now_ns - ramp_start_ns_, ramp_ns_);
  shaped_.force_n = start_.force_n + a * (goal_.force_n - start_.force_n);
  shaped_.torque_nm = start_.torque_nm + a * (goal_.torque_nm - start_.torque_nm);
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
  for (int i = 0; i < kStrings; ++i) t[i] = from_[i] + f * (tension_min_n_ - from_[i]);
  if (done) *done = f >= 1.0;
  return t;
}

}  // namespace haptic::spidar
