// libFuzzer target: the MPEG-I Haptics track readers (src/hjif). Any bytes,
// read as .hjif (JSON) and as .hmpg (binary), must give either an
// experience that passes validate(), survives write → read and maps to a
// playback (or says why not), or false with a message naming a path: never
// a crash, never a hang. The slowest call is printed at exit.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "hjif/hjif.h"

namespace {

struct Timing {
  double ms = 0.0;
  size_t bytes = 0, calls = 0;
  ~Timing() {
    if (calls)
      std::fprintf(stderr, "slowest hjif read in %zu calls: %.3f ms wall (%zu bytes)\n", calls, ms,
                   bytes);
  }
} timing;

void check(const std::string &in, bool binary) {
  using namespace haptic::hjif;
  Experience e;
  std::string err;
  const bool ok = binary ? read_hmpg(in, &e, &err) : read_hjif(in, &e, &err);
  if (!ok) {
    if (err.empty()) __builtin_trap();  // a refusal says why
    return;
  }
  if (!validate(e).empty()) __builtin_trap();
  // What was read writes and reads back, in both formats.
  Experience back;
  if (!read_hjif(write_hjif(e), &back, &err)) __builtin_trap();
  std::string bytes;
  if (write_hmpg(e, &bytes, &err) && !read_hmpg(bytes, &back, &err)) __builtin_trap();
  Playback pb;
  if (to_playback(e, &pb, &err)) {
    for (size_t i = 1; i < pb.times_ms.size(); ++i)
      if (pb.times_ms[i] <= pb.times_ms[i - 1]) __builtin_trap();
    if (!pb.times_ms.empty()) (void)pb.force[0].at(pb.times_ms.back() / 2);
  } else if (err.empty()) {
    __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const std::string in(reinterpret_cast<const char *>(data), size);
  const auto t0 = std::chrono::steady_clock::now();
  check(in, false);
  check(in, true);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++timing.calls;
  if (ms > timing.ms) {
    timing.ms = ms;
    timing.bytes = size;
  }
  return 0;
}
