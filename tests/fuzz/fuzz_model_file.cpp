// libFuzzer target: the 6DOF model file reader. Any bytes must give either a
// model that satisfies the documented contract (N ≥ 4 rows, shapes match,
// all finite) or false with a message — never a crash.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "pose/pose_estimator.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static const std::string path = "/tmp/fuzz-model-" + std::to_string(getpid()) + ".yml";
  FILE *f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  haptic::pose::ModelFile model;
  std::string error;
  if (haptic::pose::read_model_file(path, &model, &error)) {
    if (model.model_points_m.size() < 4 ||
        model.model_points_m.size() != model.image_points_px.size())
      __builtin_trap();
    for (const auto &p : model.model_points_m)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) __builtin_trap();
    for (const auto &p : model.image_points_px)
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) __builtin_trap();
  } else if (error.empty()) {
    __builtin_trap();  // a refusal must say why
  }
  return 0;
}
