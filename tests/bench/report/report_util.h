// Shared by the report's sections: order statistics, timing spreads and CSV
// output. Every timing in the report is the median of repeated runs with the
// minimum and maximum beside it.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace report {

using Clock = std::chrono::steady_clock;

inline double elapsed_ms(Clock::time_point t0, Clock::time_point t1) {
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

// Nearest-rank quantile, q in [0, 1]; 0 for an empty sample.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t k = static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

struct Spread {
  double median = 0.0, min = 0.0, max = 0.0;
};

inline Spread spread(const std::vector<double> &runs) {
  Spread s;
  if (runs.empty()) return s;
  s.median = quantile(runs, 0.5);
  s.min = *std::min_element(runs.begin(), runs.end());
  s.max = *std::max_element(runs.begin(), runs.end());
  return s;
}

// A CSV file with a header line; rows are written with fprintf formats.
class Csv {
 public:
  Csv(const std::string &path, const char *header) : f_(std::fopen(path.c_str(), "w")) {
    if (!f_) {
      std::fprintf(stderr, "bench-report: cannot write %s\n", path.c_str());
      std::exit(1);
    }
    std::fprintf(f_, "%s\n", header);
  }
  ~Csv() {
    if (f_) std::fclose(f_);
  }
  Csv(const Csv &) = delete;
  Csv &operator=(const Csv &) = delete;
  std::FILE *file() const { return f_; }

 private:
  std::FILE *f_;
};

struct Options {
  std::string out_dir;
  std::string hapticgen;  // chain: the scene generator
  std::string media_dir;  // chain: where generated videos are kept (reused when present)
  std::string clips_dir;  // real, motion: opencv-doc's examples/data (clips and photographs)
  bool quick = false;
};

// The sections, one file each; each writes its CSV files into out_dir.
int run_motion(const Options &o);
int run_pose(const Options &o);
int run_chain(const Options &o);
int run_gain(const Options &o);
int run_real(const Options &o);

// An image decoded by GStreamer (decodebin), BGR; empty when it cannot be.
cv::Mat load_image_bgr(const std::string &path);

}  // namespace report
