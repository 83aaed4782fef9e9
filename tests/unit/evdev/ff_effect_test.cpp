// The force-to-effect mapping of src/evdev/ff_effect.h: ff.rst's direction
// word for the four cardinal directions of the device frame and every 1°
// between, levels, and when an effect is worth an upload.
#include "evdev/ff_effect.h"

#include <gtest/gtest.h>

#include <cmath>

namespace evdev = haptic::evdev;

TEST(FfEffect, CardinalDirectionsAreFfRstWords) {
  // Device frame x right, y up; ff.rst: 0 down, 0x4000 left, 0x8000 up, 0xC000 right.
  EXPECT_EQ(evdev::direction_word(0, -1), 0x0000);
  EXPECT_EQ(evdev::direction_word(-1, 0), 0x4000);
  EXPECT_EQ(evdev::direction_word(0, 1), 0x8000);
  EXPECT_EQ(evdev::direction_word(1, 0), 0xC000);
}

TEST(FfEffect, EveryDegreeWithinOneWordStep) {
  for (int deg = 0; deg < 360; ++deg) {
    // A force at `deg` counter-clockwise from down: down = (0, -1), left = (-1, 0).
    const double a = deg * M_PI / 180;
    const double fx = -std::sin(a), fy = -std::cos(a);
    const uint16_t w = evdev::direction_word(2.5 * fx, 2.5 * fy);
    const double back = evdev::direction_degrees(w);
    double err = std::fabs(back - deg);
    err = std::min(err, 360 - err);
    EXPECT_LT(err, 360.0 / 65536 + 1e-9) << deg;
  }
}

TEST(FfEffect, LevelsRoundAndSaturate) {
  EXPECT_EQ(evdev::constant_level(0.5, 1.0), 16384);  // 16383.5 rounds up
  EXPECT_EQ(evdev::constant_level(1.0, 1.0), 32767);
  EXPECT_EQ(evdev::constant_level(3.0, 1.0), 32767);
  EXPECT_EQ(evdev::constant_level(-0.25, 1.0), -8192);
  EXPECT_EQ(evdev::rumble_level(0.5), 32768);
  EXPECT_EQ(evdev::rumble_level(2.0), 65535);
  const ff_effect c = evdev::constant_effect(0.3, 0.4, 1.0);
  EXPECT_EQ(c.type, FF_CONSTANT);
  EXPECT_EQ(c.id, -1);
  EXPECT_EQ(c.replay.length, 0);
  EXPECT_EQ(c.u.constant.level, std::lround(0.5 * 32767));
  const ff_effect w = evdev::wheel_effect(-0.5, 2.0);
  EXPECT_EQ(w.direction, 0xC000);
  EXPECT_EQ(w.u.constant.level, std::lround(-0.25 * 32767));
  const ff_effect r = evdev::rumble_effect(0.75, 1.0, 0.2);
  EXPECT_EQ(r.type, FF_RUMBLE);
  EXPECT_EQ(r.u.rumble.strong_magnitude, std::lround(0.75 * 65535));
  EXPECT_EQ(r.u.rumble.weak_magnitude, std::lround(0.2 * 65535));
}

TEST(FfEffect, ZeroAndDifference) {
  EXPECT_TRUE(evdev::effect_is_zero(evdev::constant_effect(0, 0, 1)));
  EXPECT_TRUE(evdev::effect_is_zero(evdev::constant_effect(1e-6, 0, 1)));
  EXPECT_FALSE(evdev::effect_is_zero(evdev::constant_effect(0.01, 0, 1)));
  EXPECT_TRUE(evdev::effect_is_zero(evdev::rumble_effect(0, 1, 0)));
  const ff_effect a = evdev::constant_effect(0.5, 0, 1);
  ff_effect b = a;
  b.u.constant.level = static_cast<int16_t>(a.u.constant.level + 1);
  EXPECT_FALSE(evdev::effect_differs(b, a, 1));
  b.u.constant.level = static_cast<int16_t>(a.u.constant.level + 2);
  EXPECT_TRUE(evdev::effect_differs(b, a, 1));
  EXPECT_FALSE(evdev::effect_differs(b, a, 2));
  ff_effect c = a;
  c.direction = static_cast<uint16_t>(a.direction + 60);  // 0.33°
  EXPECT_FALSE(evdev::effect_differs(c, a, 1));
  c.direction = static_cast<uint16_t>(a.direction + 120);  // 0.66°
  EXPECT_TRUE(evdev::effect_differs(c, a, 1));
  EXPECT_NEAR(evdev::direction_difference_degrees(0xFFF0, 0x0010), 32 * 360.0 / 65536, 1e-9);
}
