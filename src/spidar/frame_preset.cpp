#include "spidar/frame_preset.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace haptic::spidar {
namespace {

// Builds a frame with the G6X3 string layout (src/spidar/README.md, "Frame
// geometry": motor exit i and its grip attachment), given half-sizes, grip
// radius and constants. The other frames are assumed to share the G6X3 layout
// and the -45° turn; Springhead gives only their sizes and constants.
FramePreset make_frame(std::string name, double px, double py, double pz, double g,
                       double volts_per_newton, double metres_per_pulse, double tmin, double tmax) {
  FramePreset f;
  f.name = std::move(name);
  f.half_size_m = cv::Vec3d(px, py, pz);
  f.grip_radius_m = g;
  f.volts_per_newton = volts_per_newton;
  f.tension_min_n = tmin;
  f.tension_max_n = tmax;
  const std::array<cv::Vec3d, kStrings> motor = {{
      {-px, -py, +pz},
      {+px, -py, +pz},
      {+px, -py, -pz},
      {-px, -py, -pz},
      {-px, +py, +pz},
      {+px, +py, +pz},
      {+px, +py, -pz},
      {-px, +py, -pz},
  }};
  const std::array<cv::Vec3d, kStrings> attach = {{
      {-g, 0, 0},
      {+g, 0, 0},
      {0, -g, 0},
      {0, -g, 0},
      {-g, 0, 0},
      {+g, 0, 0},
      {0, +g, 0},
      {0, +g, 0},
  }};
  // The whole layout, motors and attachments, turned -45° about y (README,
  // "Frame geometry").
  const double a = -M_PI / 4;
  const cv::Matx33d ry(std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a));
  for (int i = 0; i < kStrings; ++i) {
    f.motor_m[i] = ry * motor[i];
    f.attach_m[i] = ry * attach[i];
    // Length per pulse is negated for motors 2-5 (README, "Frame geometry").
    f.metres_per_pulse[i] = (i >= 2 && i <= 5) ? -metres_per_pulse : metres_per_pulse;
  }
  return f;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace

FramePreset g6x3_frame() {
  return make_frame("g6x3", 0.06, 0.076, 0.06, 0.0225, 0.365296803653, 1.66555e-5, 0.3, 20.0);
}

FramePreset x5_frame() {
  // 155 x 147 x 155 mm frame, 30 mm grip.
  return make_frame("x5", 0.0775, 0.0735, 0.0775, 0.015, 0.091, 2.25e-5, 0.3, 6.0);
}

FramePreset x4_frame() {
  // 138 x 190 x 138 mm frame, 45 mm grip.
  return make_frame("x4", 0.069, 0.095, 0.069, 0.0225, 0.08, 3.485e-5, 0.2, 20.0);
}

std::optional<FramePreset> frame_preset_by_name(std::string_view name) {
  std::string n = lower(name);
  for (const char *prefix : {"spidar-g", "spidar-", "spidar"}) {
    const std::string p(prefix);
    if (n.rfind(p, 0) == 0) {
      n = n.substr(p.size());
      break;
    }
  }
  if (n == "g6x3" || n == "6x3") return g6x3_frame();
  if (n == "x5" || n == "g6x5" || n == "6x5") return x5_frame();
  if (n == "x4" || n == "g6x4" || n == "6x4") return x4_frame();
  return std::nullopt;
}

std::vector<std::string> frame_preset_names() {
  return {"g6x3", "x5", "x4"};
}

}  // namespace haptic::spidar
