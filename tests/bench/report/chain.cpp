// Section 3: the whole chain, frames per second of the 2DOF, 3DOF and 6DOF
// pipelines on generated files (hapticgen), each against the decode-only
// pipeline on the same file measured in the same run, interleaved repeat by
// repeat (the pattern of tests/bench/chain_bench.cpp). Wall time from
// PLAYING to EOS, sync=false everywhere; the sink records the forces
// (spidarsink device=record), so nothing waits for a clock or a device.
//
// Writes chain.csv.
#include "../pipeline_run.h"
#include <gst/gst.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "report_util.h"

namespace report {
namespace {

double run_pipeline_s(const std::string &desc) {
  return bench::run_to_eos(desc, "bench-report").wall_ms / 1e3;
}

void generate(const Options &o, const std::string &args, const std::string &file) {
  if (g_file_test(file.c_str(), G_FILE_TEST_EXISTS)) return;
  const std::string cmd = o.hapticgen + " -q " + args;
  std::fprintf(stderr, "chain: %s\n", cmd.c_str());
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "bench-report: hapticgen failed\n");
    std::exit(1);
  }
}

}  // namespace

int run_chain(const Options &o) {
  if (o.hapticgen.empty()) {
    std::fprintf(stderr, "bench-report chain: --hapticgen PATH is required\n");
    return 2;
  }
  g_mkdir_with_parents(o.media_dir.c_str(), 0755);
  const std::vector<std::string> sizes =
      o.quick ? std::vector<std::string>{"640x480"}
              : std::vector<std::string>{"640x480", "1280x720", "1920x1080"};
  const int frames = o.quick ? 30 : 60;
  const int repeats = o.quick ? 2 : 3;
  const std::string forces = o.media_dir + "/chain-forces.csv";
  const std::string sink =
      " ! gaincontrol ! spidarsink device=record location=" + forces + " sync=false";

  Csv csv(o.out_dir + "/chain.csv",
          "size,pipeline,frames,fps_median,fps_min,fps_max,decode_fps_median,ratio_median,"
          "ratio_min,ratio_max");
  for (const std::string &size : sizes) {
    const std::string tag = size + "-f" + std::to_string(frames);
    const std::string pan = o.media_dir + "/pan-" + tag + ".webm";
    const std::string cube = o.media_dir + "/cube-" + tag + ".webm";
    const std::string model = o.media_dir + "/cube-" + tag + ".yml";
    const std::string n = std::to_string(frames);
    generate(o, "--scene pan --size " + size + " --frames " + n + " -o " + pan, pan);
    generate(o,
             "--scene cube --size " + size + " --frames " + n + " -o " + cube + " --model " + model,
             cube);
    const std::string pan_src = "filesrc location=" + pan + " ! decodebin";
    const std::string cube_src = "filesrc location=" + cube + " ! decodebin";
    struct Case {
      const char *name;
      std::string desc;
      int baseline;  // index of its decode-only case
    };
    const std::vector<Case> cases = {
        {"decode only (pan file)", pan_src + " ! fakesink sync=false", -1},
        {"2DOF featuretrack ! flowvelocity", pan_src + " ! featuretrack ! flowvelocity" + sink, 0},
        {"3DOF roi-mode=fixed roi-size=0.2",
         pan_src + " ! featuretrack roi-mode=fixed roi-size=0.2 ! flowvelocity" + sink, 0},
        {"decode only (cube file)", cube_src + " ! fakesink sync=false", -1},
        {"6DOF model-file ! posit-pose",
         cube_src + " ! featuretrack model-file=" + model + " ! posit-pose model-file=" + model +
             sink,
         3},
    };
    std::fprintf(stderr, "chain %s: %zu pipelines × %d runs\n", size.c_str(), cases.size(),
                 repeats);
    // Warm-up: the first run of a pipeline pays for plugin loading and caches.
    run_pipeline_s(cases[1].desc);
    std::vector<std::vector<double>> fps(cases.size()), ratio(cases.size());
    for (int r = 0; r < repeats; ++r) {
      std::vector<double> this_run(cases.size());
      for (size_t c = 0; c < cases.size(); ++c) {
        this_run[c] = frames / run_pipeline_s(cases[c].desc);
        fps[c].push_back(this_run[c]);
      }
      for (size_t c = 0; c < cases.size(); ++c)
        ratio[c].push_back(
            cases[c].baseline < 0 ? 1.0 : this_run[c] / this_run[size_t(cases[c].baseline)]);
    }
    for (size_t c = 0; c < cases.size(); ++c) {
      const Spread f = spread(fps[c]), q = spread(ratio[c]);
      const double base =
          cases[c].baseline < 0 ? f.median : spread(fps[size_t(cases[c].baseline)]).median;
      std::fprintf(csv.file(), "%s,%s,%d,%.1f,%.1f,%.1f,%.1f,%.3f,%.3f,%.3f\n", size.c_str(),
                   cases[c].name, frames, f.median, f.min, f.max, base, q.median, q.min, q.max);
    }
  }
  std::remove(forces.c_str());
  return 0;
}

}  // namespace report
