// SPIDAR-G frame presets: where the eight motors and grip attachments are,
// and the per-frame electrical constants (src/spidar/README.md, "Frame geometry").
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace haptic::spidar {

// Eight strings, eight motors, eight encoders (README, "Frame geometry").
inline constexpr int kStrings = 8;

// Geometry and constants of one SPIDAR-G frame. Positions are in the device
// frame (origin at the frame centre, x right, y up, z far), metres.
struct FramePreset {
  std::string name;                          // "g6x3", "x5", "x4"
  std::array<cv::Vec3d, kStrings> motor_m;   // string exit at motor i, device frame
  std::array<cv::Vec3d, kStrings> attach_m;  // grip attachment i, grip frame
  cv::Vec3d half_size_m;                     // PX, PY, PZ before the -45° turn about y
  double grip_radius_m = 0;                  // GX = GY
  double volts_per_newton = 0;               // DA volts per newton of string tension
  // Signed string length per encoder pulse (m/pulse); negative for motors 2-5.
  std::array<double, kStrings> metres_per_pulse;
  double tension_min_n = 0;  // lowest tension that keeps a string taut
  double tension_max_n = 0;  // highest tension the motor is rated for here
};

// SPIDAR-G6X3, the default frame: PX = 0.06, PY = 0.076, PZ = 0.06 m,
// GX = GY = 0.0225 m, 0.365296803653 V/N, 1.66555e-5 m/pulse, 0.3-20 N.
FramePreset g6x3_frame();
// X5: 155x147x155 mm frame, 30 mm grip, 0.091 V/N, 2.25e-5 m/pulse, 0.3-6 N.
FramePreset x5_frame();
// X4: 138x190x138 mm frame, 45 mm grip, 0.08 V/N, 3.485e-5 m/pulse, 0.2-20 N.
FramePreset x4_frame();

// Looks a preset up by name, case-insensitive ("g6x3", "spidar-g6x3", "x5",
// "x4"). std::nullopt when the name is unknown.
std::optional<FramePreset> frame_preset_by_name(std::string_view name);
// The names frame_preset_by_name() accepts, canonical spelling first.
std::vector<std::string> frame_preset_names();

}  // namespace haptic::spidar
