// A 2-hour force track (25 fps, force and torque: 180000 samples, 6 axes)
// written and read as .hjif and .hmpg, through files in /tmp. Prints the
// seconds per hour of video for each step, in wall time and in this
// thread's CPU time (which a loaded machine's scheduling does not inflate),
// and, as the baseline of the same run, nlohmann/json's own DOM parse of the
// same text (what any reader of the JSON pays before looking at a field).
// Target: write + read under 1 s per hour of video.
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hjif/hjif.h"

using namespace haptic::hjif;
using Clock = std::chrono::steady_clock;

namespace {

struct Timer {
  Clock::time_point wall0 = Clock::now();
  double cpu0 = cpu();
  static double cpu() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
  }
  double wall_s() const { return std::chrono::duration<double>(Clock::now() - wall0).count(); }
  double cpu_s() const { return cpu() - cpu0; }
};

}  // namespace

int main() {
  constexpr double kHours = 2.0;
  constexpr int kFps = 25;
  const int64_t n = int64_t(kHours * 3600 * kFps);
  std::vector<Sample> track(size_t(n + 1));
  for (int64_t i = 0; i <= n; ++i) {
    Sample &s = track[size_t(i)];
    s.t_ms = i * 1000 / kFps;
    const double u = double(s.t_ms) * 1e-3;
    s.force_n = {{3.0 * std::sin(u), 2.0 * std::cos(0.7 * u), std::sin(0.1 * u)}};
    s.torque_nm = {{0.1 * std::sin(u), 0.0, 0.2 * std::cos(u)}};
  }
  TrackOptions o;
  o.fmax_n = 4.0;
  o.tau_max_nm = 0.5;
  o.torque = true;
  std::printf("bench-hjif: %.0f h at %d fps, %lld samples, force + torque\n", kHours, kFps,
              static_cast<long long>(n + 1));
  for (const char *ext : {"hjif", "hmpg"}) {
    const std::string path = std::string("/tmp/bench-hjif.") + ext;
    std::string err;
    Timer tw;
    const Experience e = from_track(track, o);
    if (!write_file(path, e, &err)) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 1;
    }
    const double w = tw.wall_s(), wc = tw.cpu_s();
    Timer tr;
    Experience back;
    Playback pb;
    if (!read_file(path, &back, &err) || !to_playback(back, &pb, &err)) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 1;
    }
    const double r = tr.wall_s(), rc = tr.cpu_s();
    if (pb.times_ms.size() != size_t(n + 1)) return 1;
    FILE *f = std::fopen(path.c_str(), "rb");
    std::fseek(f, 0, SEEK_END);
    const long bytes = std::ftell(f);
    std::fclose(f);
    std::printf(
        "  .%s: %.1f MB; per hour of video: write %.3f s, read %.3f s, write+read %.3f s "
        "(target < 1); CPU write+read %.3f s (write %.3f, read %.3f)\n",
        ext, double(bytes) / 1e6, w / kHours, r / kHours, (w + r) / kHours, (wc + rc) / kHours,
        wc / kHours, rc / kHours);
    if (std::string(ext) == "hjif") {
      const std::string text = write_hjif(e);
      Timer tb;
      const nlohmann::json doc = nlohmann::json::parse(text);
      const double b = tb.wall_s(), bc = tb.cpu_s();
      std::printf(
          "  baseline nlohmann::json::parse of the .hjif text alone: %.3f s per hour "
          "(CPU %.3f); our read / baseline %.2f (CPU %.2f)\n",
          b / kHours, bc / kHours, r / b, rc / bc);
    }
    std::remove(path.c_str());
  }
  return 0;
}
