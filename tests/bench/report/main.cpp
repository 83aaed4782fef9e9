// bench-report: the measurements behind report/REPORT.md, error against run
// time for every choice the elements offer. Prints CSV files into an output
// directory; tests/bench/report/report.sh runs the sections, draws the plots
// with gnuplot and writes the report.
//
//   bench-report motion|pose|chain|gain|real|all --out DIR [--quick]
//                [--hapticgen PATH] [--media DIR] [--clips DIR]
//
// chain and gain use the plugin of the build this executable is in (in a
// registry of its own); chain needs hapticgen. --clips: opencv-doc's
// examples/data, for real (the clips) and motion (photographs as textures).
// --quick: smaller grids and fewer frames (CI keeps it working).
#include <gst/gst.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "../pipeline_run.h"
#include "report_util.h"

int main(int argc, char **argv) {
  bench::use_build_plugins("bench-report");
  gst_init(&argc, &argv);
  report::Options o;
  std::string section;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick")
      o.quick = true;
    else if (a == "--out" && i + 1 < argc)
      o.out_dir = argv[++i];
    else if (a == "--hapticgen" && i + 1 < argc)
      o.hapticgen = argv[++i];
    else if (a == "--media" && i + 1 < argc)
      o.media_dir = argv[++i];
    else if (a == "--clips" && i + 1 < argc)
      o.clips_dir = argv[++i];
    else if (section.empty() && a[0] != '-')
      section = a;
    else {
      std::fprintf(stderr, "bench-report: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (section.empty() || o.out_dir.empty()) {
    std::fprintf(stderr,
                 "usage: bench-report motion|pose|chain|gain|real|all --out DIR [--quick] "
                 "[--hapticgen PATH] [--media DIR] [--clips DIR]\n");
    return 2;
  }
  if (o.media_dir.empty()) o.media_dir = o.out_dir + "/media";
  g_mkdir_with_parents(o.out_dir.c_str(), 0755);
  const bool all = section == "all";
  if (all || section == "gain") bench::require_element("bench-report", "gaincontrol");
  if (all || section == "chain")
    for (const char *e :
         {"featuretrack", "flowvelocity", "posit-pose", "gaincontrol", "spidarsink"})
      bench::require_element("bench-report", e);
  int rc = 0;
  if (all || section == "gain") rc |= report::run_gain(o);
  if (all || section == "pose") rc |= report::run_pose(o);
  if (all || section == "motion") rc |= report::run_motion(o);
  if (all || section == "chain") rc |= report::run_chain(o);
  if (section == "real") {
    for (const char *e : {"featuretrack", "flowvelocity", "gaincontrol"})
      bench::require_element("bench-report", e);
    rc |= report::run_real(o);
  }
  if (!all && section != "gain" && section != "pose" && section != "motion" && section != "chain" &&
      section != "real") {
    std::fprintf(stderr, "bench-report: unknown section %s\n", section.c_str());
    return 2;
  }
  return rc;
}
