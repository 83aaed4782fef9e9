// libFuzzer target: the 6DOF model file reader. Any bytes must give either a
// model that satisfies the documented contract (N ≥ 4 rows, shapes match,
// all finite) or false with a message, in well under a second: never a
// crash, never a hang. libFuzzer reports slow units only in whole seconds,
// so the target times each call itself, in wall time and in this thread's
// CPU time (which a loaded machine's scheduling does not inflate), and at
// exit prints the slowest of each and leaves its input in the working
// directory (slowest-wall-unit, slowest-cpu-unit) to replay; run.sh shows
// the line.
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "pose/model_file.h"

namespace {

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

struct Slowest {
  const char *file;
  double ms = 0.0;
  std::string input;
  void add(double call_ms, const uint8_t *data, size_t size) {
    if (call_ms <= ms) return;
    ms = call_ms;
    input.assign(reinterpret_cast<const char *>(data), size);
  }
  void save() const {
    if (FILE *f = std::fopen(file, "wb")) {
      std::fwrite(input.data(), 1, input.size(), f);
      std::fclose(f);
    }
  }
};

struct Timing {
  Slowest wall{"slowest-wall-unit"}, cpu{"slowest-cpu-unit"};
  size_t calls = 0;
  ~Timing() {
    if (calls == 0) return;
    wall.save();
    cpu.save();
    std::fprintf(stderr,
                 "slowest read_model_file in %zu calls: %.3f ms wall (%zu bytes), %.3f ms CPU "
                 "(%zu bytes)\n",
                 calls, wall.ms, wall.input.size(), cpu.ms, cpu.input.size());
  }
} timing;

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
  const double cpu0 = thread_cpu_ms();
  const bool ok = haptic::pose::read_model_file(path, &model, &error);
  const double cpu_ms = thread_cpu_ms() - cpu0;
  const double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++timing.calls;
  timing.wall.add(wall_ms, data, size);
  timing.cpu.add(cpu_ms, data, size);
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
