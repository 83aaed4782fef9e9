// Force (N, device frame x right, y up) to a Linux force-feedback effect:
// the direction word of ff.rst, the 16-bit levels, and when a new effect
// differs enough from the uploaded one to be sent. src/evdev/README.md.
#pragma once

#include <linux/input.h>

#include <cstdint>

namespace haptic::evdev {

enum class FfMode {
  kConstant,  // the 2D force as one FF_CONSTANT: direction and level
  kWheel,     // x only, on the wheel's axis: FF_CONSTANT at 0xC000 (right), signed level
  kRumble,    // |F| on the strong motor, its fast changes on the weak one
};

// ff.rst's direction word for a force (fx, fy) in the device frame (x right,
// y up): 0x0000 down, 0x4000 left, 0x8000 up, 0xC000 right, i.e. the angle
// turning from "down" toward "left", in 1/65536 turns; the word d points
// along (-sin d, -cos d).
uint16_t direction_word(double fx_n, double fy_n);
// The angle of a direction word in degrees (0 down, 90 left, 180 up, 270 right).
double direction_degrees(uint16_t word);
// The smallest angle between two direction words, in degrees (0..180).
double direction_difference_degrees(uint16_t a, uint16_t b);

// |F| / fmax as a level 0..32767 (FF_CONSTANT) or 0..65535 (FF_RUMBLE),
// rounded; the force beyond fmax saturates.
int16_t constant_level(double magnitude_n, double fmax_n);
uint16_t rumble_level(double fraction);

// The effects the modes upload: no envelope, replay forever (length 0) from
// the moment they are played, no trigger.
ff_effect constant_effect(double fx_n, double fy_n, double fmax_n);
ff_effect wheel_effect(double fx_n, double fmax_n);
// strong = |F|/fmax, weak a 0..1 fraction (FfRenderer computes it).
ff_effect rumble_effect(double magnitude_n, double fmax_n, double weak);

// The effect's felt strength is nothing: stop it rather than upload it.
bool effect_is_zero(const ff_effect &e);
// `next` is worth an upload over `uploaded`: a level changed by more than
// `level_step` (16-bit units), or the direction by more than half a degree.
bool effect_differs(const ff_effect &next, const ff_effect &uploaded, int level_step);

}  // namespace haptic::evdev
