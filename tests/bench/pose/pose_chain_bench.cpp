// The 6DOF chain's cost in a pipeline: a textured box (hapticgen --scene box,
// photographs when HAPTIC_PHOTOS or opencv-doc's examples/data has them),
// 640×480, 25 fps, ~170 model points, against baselines in the same run:
//   decode        filesrc ! decodebin ! fakesink
//   featuretrack  ... ! featuretrack model-file=F ! fakesink
//   chain         ... ! featuretrack model-file=F ! posit-pose model-file=F ! fakesink
// OpenCV on one thread (cv::setNumThreads(1): the elements run in this
// process). Steady state: the second half of a clip twice as long, measured
// inside the run (tests/bench/pipeline_run.h); ms/frame and minor page faults
// per frame are medians over the repeats. Heap allocations per frame made
// inside posit-pose's (and featuretrack's) transform: malloc and friends are
// interposed here (glibc exports the originals as __libc_*) and counted on
// the streaming thread between a probe on the element's sink pad and one on
// its src pad, so OpenCV's allocations inside the element count and the
// decoder's threads do not. Not built under a sanitizer (its runtime owns
// malloc).
//
// Then the error growth in the same pipeline: the pose meta at the sink
// against hapticgen's truth, rotation error median per third of the clip,
// with posit-pose's re-anchoring (the default) and without (anchor-period=0).
//
// usage: bench-pose-chain HAPTICGEN [--frames N] [--repeats R] [--points N]
#include <gst/gst.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gst/haptic/hapticmeta.h>

#include <fstream>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "../pipeline_run.h"
#include "truth_csv.h"

extern "C" {
void *__libc_malloc(size_t);
void *__libc_calloc(size_t, size_t);
void *__libc_realloc(void *, size_t);
void *__libc_memalign(size_t, size_t);
}

namespace {

// Counting on this thread only while it runs one element's transform.
thread_local bool t_counting = false;
thread_local long t_allocations = 0;
inline void note() {
  if (t_counting) ++t_allocations;
}

}  // namespace

extern "C" {
void *malloc(size_t n) {
  note();
  return __libc_malloc(n);
}
void *calloc(size_t a, size_t b) {
  note();
  return __libc_calloc(a, b);
}
void *realloc(void *p, size_t n) {
  note();
  return __libc_realloc(p, n);
}
int posix_memalign(void **out, size_t align, size_t n) {
  note();
  *out = __libc_memalign(align, n);
  return *out ? 0 : ENOMEM;
}
void *aligned_alloc(size_t align, size_t n) {
  note();
  return __libc_memalign(align, n);
}
void *memalign(size_t align, size_t n) {
  note();
  return __libc_memalign(align, n);
}
}

namespace {

// Allocations inside one element per buffer, from frame `from` on.
struct AllocProbe {
  int from = 0;
  std::atomic<int> frames{0};
  std::atomic<long> allocations{0};
  long at_sink = 0;  // the streaming thread's count when the buffer entered
};

GstPadProbeReturn enter(GstPad *, GstPadProbeInfo *, gpointer data) {
  auto *p = static_cast<AllocProbe *>(data);
  p->at_sink = t_allocations;
  t_counting = true;
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn leave(GstPad *, GstPadProbeInfo *, gpointer data) {
  auto *p = static_cast<AllocProbe *>(data);
  t_counting = false;
  if (p->frames.fetch_add(1) >= p->from) p->allocations += t_allocations - p->at_sink;
  return GST_PAD_PROBE_OK;
}

// Runs desc to EOS counting the allocations inside the element named `name`
// per frame after the first `from`.
double allocations_per_frame(const std::string &desc, const char *name, int from) {
  GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
  if (!p) return -1;
  GstElement *e = gst_bin_get_by_name(GST_BIN(p), name);
  AllocProbe probe;
  probe.from = from;
  GstPad *in = gst_element_get_static_pad(e, "sink"), *out = gst_element_get_static_pad(e, "src");
  gst_pad_add_probe(in, GST_PAD_PROBE_TYPE_BUFFER, enter, &probe, nullptr);
  gst_pad_add_probe(out, GST_PAD_PROBE_TYPE_BUFFER, leave, &probe, nullptr);
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 300 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  const bool eos = m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS;
  if (m) gst_message_unref(m);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(in);
  gst_object_unref(out);
  gst_object_unref(e);
  gst_object_unref(bus);
  gst_object_unref(p);
  const int n = probe.frames - from;
  return eos && n > 0 ? double(probe.allocations) / n : -1;
}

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
  for (const char *name :
       {"baboon.jpg", "fruits.jpg", "lena.jpg", "graf1.png", "building.jpg", "home.jpg"}) {
    const std::string p = dir + "/" + name;
    if (!g_file_test(p.c_str(), G_FILE_TEST_IS_REGULAR)) continue;
    list += (list.empty() ? "" : ",") + p;
  }
  return list;
}

// hapticgen's truth: the rotation per frame (rx_rad..rz_rad, a rotation vector).
std::vector<cv::Matx33d> truth_rotations(const std::string &csv) {
  std::vector<cv::Matx33d> out;
  for (const std::vector<double> &v :
       haptic_test::read_truth_columns(csv, {"rx_rad", "ry_rad", "rz_rad"}, nullptr)) {
    if (!std::isfinite(v[0] + v[1] + v[2])) break;
    cv::Matx33d r;
    cv::Rodrigues(cv::Vec3d(v[0], v[1], v[2]), r);
    out.push_back(r);
  }
  return out;
}

GstPadProbeReturn keep_pose(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *poses = static_cast<std::vector<std::pair<bool, cv::Matx33d>> *>(data);
  const GstHapticPoseMeta *m = gst_buffer_get_haptic_pose_meta(GST_PAD_PROBE_INFO_BUFFER(info));
  cv::Matx33d r = cv::Matx33d::eye();
  if (m)
    for (int i = 0; i < 9; ++i) r.val[i] = m->rotation[i];
  poses->emplace_back(m && m->valid, r);
  return GST_PAD_PROBE_OK;
}

// The pose meta of every buffer reaching the sink of desc (named "out").
std::vector<std::pair<bool, cv::Matx33d>> poses_at_sink(const std::string &desc) {
  std::vector<std::pair<bool, cv::Matx33d>> poses;
  GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
  if (!p) return poses;
  GstElement *sink = gst_bin_get_by_name(GST_BIN(p), "out");
  GstPad *pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, keep_pose, &poses, nullptr);
  gst_element_set_state(p, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(p);
  GstMessage *m = gst_bus_timed_pop_filtered(
      bus, 300 * GST_SECOND, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  if (m) gst_message_unref(m);
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(pad);
  gst_object_unref(sink);
  gst_object_unref(bus);
  gst_object_unref(p);
  return poses;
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
  const std::string file = dir + "/box.webm", model = dir + "/box.yml", truth = dir + "/box.csv";
  const std::string tex = photographs();
  const std::string cmd = gen + " -q --scene box --fps 25 --frames " + std::to_string(2 * frames) +
                          " --model-points " + std::to_string(points) + " -o " + file +
                          " --truth " + truth + " --model " + model +
                          (tex.empty() ? "" : " --texture " + tex);
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "bench-pose-chain: %s failed\n", cmd.c_str());
    return 1;
  }
  cv::setNumThreads(1);
  const std::string src = "filesrc location=" + file + " ! decodebin ! ";
  const std::string ft = "featuretrack model-file=" + model + " ! ";
  const std::string pp = "posit-pose model-file=" + model + " ! ";
  const std::string sink = "fakesink sync=false";
  const char *what[] = {"decode only", "decode + featuretrack",
                        "decode + featuretrack + posit-pose"};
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
  // Heap allocations inside each element per frame, steady state; posit-pose
  // also with anchor-period=0 and with reacquire=false (what its LK and
  // pyramid calls and the anchoring add).
  const std::string named = src + "featuretrack name=ft model-file=" + model + " ! posit-pose " +
                            "name=pp model-file=" + model + " ";
  std::printf("heap allocations per frame inside the element (steady state, this thread):\n");
  std::printf("  featuretrack                       %8.2f\n",
              allocations_per_frame(named + "! " + sink, "ft", frames));
  std::printf("  posit-pose                         %8.2f\n",
              allocations_per_frame(named + "! " + sink, "pp", frames));
  std::printf("  posit-pose anchor-period=0         %8.2f\n",
              allocations_per_frame(named + "anchor-period=0 ! " + sink, "pp", frames));
  std::printf("  posit-pose reacquire=false         %8.2f\n",
              allocations_per_frame(named + "reacquire=false ! " + sink, "pp", frames));
  // Error growth in the pipeline: rotation error against the truth per
  // third of the clip (the pose relative to the first frame's is what drifts).
  const std::vector<cv::Matx33d> truth_r = truth_rotations(truth);
  std::printf(
      "rotation error against the truth in the pipeline, median (p95) per third of %d "
      "frames at 25 fps:\n",
      2 * frames);
  for (const char *anchor : {"anchor-period=0", ""}) {
    const auto poses = poses_at_sink(src + ft + "posit-pose model-file=" + model + " " + anchor +
                                     " ! fakesink name=out sync=false");
    std::vector<double> third[3];
    int invalid = 0;
    for (size_t i = 0; i < poses.size() && i < truth_r.size(); ++i) {
      if (!poses[i].first) {
        ++invalid;
        continue;
      }
      const cv::Matx33d d = poses[i].second * truth_r[i].t();
      const double c = std::clamp((cv::trace(d) - 1.0) / 2.0, -1.0, 1.0);
      third[i * 3 / poses.size()].push_back(std::acos(c) * 180.0 / M_PI);
    }
    std::printf("  %-22s", *anchor ? anchor : "anchoring (default)");
    for (auto &t : third) {
      std::sort(t.begin(), t.end());
      if (t.empty()) {
        std::printf("      -      ");
        continue;
      }
      std::printf(" %6.2f° (%5.2f°)", t[t.size() / 2], t[size_t(0.95 * double(t.size() - 1))]);
    }
    std::printf("  %d frames without a pose\n", invalid);
  }
  const std::string cleanup = "rm -rf " + dir;
  return std::system(cleanup.c_str()) == 0 ? 0 : 1;
}
