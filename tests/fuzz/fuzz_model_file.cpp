// libFuzzer target: the 6DOF model file reader. Any bytes must give either a
// model that satisfies the documented contract (N ≥ 4 rows, shapes match,
// all finite) or false with a message, in well under a second: never a
// crash, never a hang. At exit it prints the slowest call it saw after the
// first (which pays the libraries' one-time set-up), since libFuzzer reports
// slow units only in whole seconds; run.sh shows the line.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "pose/model_file.h"

namespace {

struct SlowestCall {
  double first_ms = -1.0, ms = 0.0;
  size_t bytes = 0, calls = 0;
  void add(double call_ms, size_t call_bytes) {
    if (calls++ == 0) {
      first_ms = call_ms;
    } else if (call_ms > ms) {
      ms = call_ms;
      bytes = call_bytes;
    }
  }
  ~SlowestCall() {
    if (calls > 1)
      std::fprintf(stderr,
                   "slowest read_model_file: %.3f ms (%zu bytes) in %zu calls; the first, with "
                   "set-up: %.3f ms\n",
                   ms, bytes, calls, first_ms);
  }
} slowest;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static const std::string path = "/tmp/fuzz-model-" + std::to_string(getpid()) + ".yml";
  FILE *f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  haptic::pose::ModelFile model;
  std::string error;
  const auto t0 = std::chrono::steady_clock::now();
  const bool ok = haptic::pose::read_model_file(path, &model, &error);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  slowest.add(ms, size);
  if (ok) {
    if (model.model_points_m.size() < 4 ||
        model.model_points_m.size() != model.image_points_px.size())
      __builtin_trap();
    for (const auto &p : model.model_points_m)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) __builtin_trap();
    for (const auto &p : model.image_points_px)
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) __builtin_trap();
    if (model.focal_length_px &&
        !((*model.focal_length_px)[0] > 0.0 && (*model.focal_length_px)[1] > 0.0))
      __builtin_trap();
    if (model.image_size_px && (model.image_size_px->width < 1 || model.image_size_px->height < 1))
      __builtin_trap();
  } else if (error.empty() || !model.model_points_m.empty()) {
    __builtin_trap();  // a refusal must say why, and leave no half-read model
  }
  return 0;
}
