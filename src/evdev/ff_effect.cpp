#include "evdev/ff_effect.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace haptic::evdev {

uint16_t direction_word(double fx_n, double fy_n) {
  if (fx_n == 0 && fy_n == 0) return 0;
  // Angle from down (0, -1) toward left (-1, 0): atan2 of (-fx, -fy).
  double turns = std::atan2(-fx_n, -fy_n) / (2 * M_PI);
  if (turns < 0) turns += 1;
  return static_cast<uint16_t>(static_cast<long>(std::lround(turns * 65536.0)) & 0xFFFF);
}

double direction_degrees(uint16_t word) {
  return word * 360.0 / 65536.0;
}

double direction_difference_degrees(uint16_t a, uint16_t b) {
  const int d = std::abs(static_cast<int>(a) - static_cast<int>(b));
  return direction_degrees(static_cast<uint16_t>(std::min(d, 65536 - d)));
}

int16_t constant_level(double magnitude_n, double fmax_n) {
  const double f = fmax_n > 0 ? std::clamp(magnitude_n / fmax_n, -1.0, 1.0) : 0.0;
  return static_cast<int16_t>(std::lround(f * 32767.0));
}

uint16_t rumble_level(double fraction) {
  return static_cast<uint16_t>(std::lround(std::clamp(fraction, 0.0, 1.0) * 65535.0));
}

static ff_effect blank(uint16_t type) {
  ff_effect e{};
  e.type = type;
  e.id = -1;
  e.replay.length = 0;  // forever, until stopped
  e.replay.delay = 0;
  return e;
}

ff_effect constant_effect(double fx_n, double fy_n, double fmax_n) {
  ff_effect e = blank(FF_CONSTANT);
  e.direction = direction_word(fx_n, fy_n);
  e.u.constant.level = constant_level(std::hypot(fx_n, fy_n), fmax_n);
  return e;
}

ff_effect wheel_effect(double fx_n, double fmax_n) {
  ff_effect e = blank(FF_CONSTANT);
  e.direction = 0xC000;  // right: a positive level turns the wheel right
  e.u.constant.level = constant_level(fx_n, fmax_n);
  return e;
}

ff_effect rumble_effect(double magnitude_n, double fmax_n, double weak) {
  ff_effect e = blank(FF_RUMBLE);
  e.u.rumble.strong_magnitude = rumble_level(fmax_n > 0 ? magnitude_n / fmax_n : 0.0);
  e.u.rumble.weak_magnitude = rumble_level(weak);
  return e;
}

bool effect_is_zero(const ff_effect &e) {
  if (e.type == FF_RUMBLE)
    return e.u.rumble.strong_magnitude == 0 && e.u.rumble.weak_magnitude == 0;
  return e.u.constant.level == 0;
}

bool effect_differs(const ff_effect &next, const ff_effect &uploaded, int level_step) {
  if (next.type != uploaded.type) return true;
  if (next.type == FF_RUMBLE)
    return std::abs(next.u.rumble.strong_magnitude - uploaded.u.rumble.strong_magnitude) >
               level_step ||
           std::abs(next.u.rumble.weak_magnitude - uploaded.u.rumble.weak_magnitude) > level_step;
  if (std::abs(next.u.constant.level - uploaded.u.constant.level) > level_step) return true;
  return direction_difference_degrees(next.direction, uploaded.direction) > 0.5;
}

}  // namespace haptic::evdev
