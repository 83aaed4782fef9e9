// The 6DOF chain's cost in a pipeline: a textured box (hapticgen --scene box,
// photographs when HAPTIC_PHOTOS or opencv-doc's examples/data has them),
// 640×480, 25 fps, ~170 model points, against baselines in the same run:
//   decode        filesrc ! decodebin ! fakesink
//   featuretrack  ... ! featuretrack model-file=F ! fakesink
//   chain         ... ! featuretrack model-file=F ! posit-pose model-file=F ! fakesink
// OpenCV on one thread (cv::setNumThreads(1): the elements run in this
// process). Steady state: the second half of a clip twice as long, measured
// inside the run (tests/bench/pipeline_run.h); ms/frame and minor page faults
// per frame are medians over the repeats.
//
// usage: bench-pose-chain HAPTICGEN [--frames N] [--repeats R] [--points N]
#include <gst/gst.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "../pipeline_run.h"

namespace {

struct Sample {
  double ms = 0, faults = 0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string photographs() {
  const char *env = std::getenv("HAPTIC_PHOTOS");
  const std::string dir = env ? env : "/work/data/x/usr/share/doc/opencv-doc/examples/data";
  std::string list;
  for (const char *name : {"baboon.jpg", "fruits.jpg", "lena.jpg", "graf1.png", "building.jpg",
                           "home.jpg"}) {
    const std::string p = dir + "/" + name;
    if (!g_file_test(p.c_str(), G_FILE_TEST_IS_REGULAR)) continue;
    list += (list.empty() ? "" : ",") + p;
  }
  return list;
}

}  // namespace

int main(int argc, char **argv) {
  bench::use_build_plugins("bench-pose-chain");
  gst_init(&argc, &argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s HAPTICGEN [--frames N] [--repeats R] [--points N]\n", argv[0]);
    return 2;
  }
  bench::require_element("bench-pose-chain", "featuretrack");
  bench::require_element("bench-pose-chain", "posit-pose");
  const std::string gen = argv[1];
  int frames = 150, repeats = 5, points = 170;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--frames") frames = std::atoi(argv[i + 1]);
    if (a == "--repeats") repeats = std::atoi(argv[i + 1]);
    if (a == "--points") points = std::atoi(argv[i + 1]);
  }
  char tmpl[] = "/tmp/haptic-bench-pose-XXXXXX";
  const std::string dir = g_mkdtemp(tmpl);
  const std::string file = dir + "/box.webm", model = dir + "/box.yml";
  const std::string tex = photographs();
  const std::string cmd = gen + " -q --scene box --fps 25 --frames " + std::to_string(2 * frames) +
                          " --model-points " + std::to_string(points) + " -o " + file +
                          " --model " + model + (tex.empty() ? "" : " --texture " + tex);
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "bench-pose-chain: %s failed\n", cmd.c_str());
    return 1;
  }
  cv::setNumThreads(1);
  const std::string src = "filesrc location=" + file + " ! decodebin ! ";
  const std::string ft = "featuretrack model-file=" + model + " ! ";
  const std::string pp = "posit-pose model-file=" + model + " ! ";
  const std::string sink = "fakesink sync=false";
  const char *what[] = {"decode only", "decode + featuretrack", "decode + featuretrack + posit-pose"};
  const std::string desc[] = {src + sink, src + ft + sink, src + ft + pp + sink};
  std::vector<double> ms[3], faults[3];
  for (int r = 0; r < repeats; ++r)
    for (int i = 0; i < 3; ++i) {
      const bench::PipelineRun run = bench::run_to_eos(desc[i], "bench-pose-chain", frames);
      ms[i].push_back(run.ms_after_mark / run.frames_after_mark);
      faults[i].push_back(double(run.faults_after_mark) / run.frames_after_mark);
    }
  std::printf(
      "6DOF chain in a pipeline: box, %s, %d model points asked, 640x480, OpenCV 1 thread; "
      "steady state (frames %d-%d), median of %d runs\n",
      tex.empty() ? "generated textures" : "photographs", points, frames, 2 * frames - 1, repeats);
  std::printf("%-38s %9s %12s %7s %10s\n", "what", "ms/frame", "faults/frame", "ratio",
              "over decode");
  const double d = median(ms[0]);
  for (int i = 0; i < 3; ++i) {
    const double m = median(ms[i]);
    std::printf("%-38s %9.3f %12.2f %7.2f %10.3f\n", what[i], m, median(faults[i]), m / d, m - d);
  }
  std::printf("%-38s %9.3f\n", "  posit-pose's share (chain - featuretrack)",
              median(ms[2]) - median(ms[1]));
  const std::string cleanup = "rm -rf " + dir;
  return std::system(cleanup.c_str()) == 0 ? 0 : 1;
}
