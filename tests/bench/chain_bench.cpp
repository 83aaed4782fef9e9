// featuretrack + flowvelocity cost at 640×480 and 1280×720, on generated
// sequences, against baselines measured in the same run:
//   decode     the pipeline decoding the file to fakesink
//   chain      the same pipeline with featuretrack ! flowvelocity
//   ours       FeatureTracker + FlowVelocity on the decoded frames, 1 thread,
//              the defaults (track checks, robust estimator); beside it the
//              tracker without its checks and the mean estimator (before
//              them), the checks with the mean, and method=dis (dense
//              inverse search read at the features) with the robust estimator
//   pyramid    the tracker's pyramid alone: OpenCV's with derivatives at
//              every pixel against LkPyramid's at the tracks only
//   naive      goodFeaturesToTrack + calcOpticalFlowPyrLK, detecting every
//              frame with fresh buffers
// ms/frame are medians of repeats; minor page faults per frame from getrusage,
// under glibc's default allocator (no mallopt here). The steady state is the
// second half of a run twice as long, measured inside that run
// (tests/bench/pipeline_run.h): without each pipeline's start-up (plugin,
// first-frame buffers) spread over its frames. The plugin is the one of the
// build this executable is in, in a registry of its own.
//
// usage: bench-chain HAPTICGEN [--frames N] [--repeats R]
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <string>
#include <utility>
#include <vector>

#include "features/feature_tracker.h"
#include "features/lk_pyramid.h"
#include "pipeline_run.h"
#include "motion/flow_velocity.h"
#include "synth/scene.h"

namespace {

using Clock = std::chrono::steady_clock;

using bench::minor_faults;

struct Sample {
  double ms_per_frame;
  double faults_per_frame;
};

// Median time and median faults, each over the runs on its own.
Sample median(std::vector<Sample> v) {
  std::sort(v.begin(), v.end(),
            [](const Sample &a, const Sample &b) { return a.ms_per_frame < b.ms_per_frame; });
  Sample m = v[v.size() / 2];
  std::sort(v.begin(), v.end(), [](const Sample &a, const Sample &b) {
    return a.faults_per_frame < b.faults_per_frame;
  });
  m.faults_per_frame = v[v.size() / 2].faults_per_frame;
  return m;
}

// Runs a gst-launch description to EOS; returns wall ms and faults per frame
// of the whole run.
Sample run_pipeline(const std::string &desc) {
  const bench::PipelineRun r = bench::run_to_eos(desc, "bench-chain");
  return {r.wall_ms / r.frames, static_cast<double>(r.minor_faults) / r.frames};
}

// The same per frame of the frames after the first `skip`, in one run.
Sample run_pipeline_after(const std::string &desc, int skip) {
  const bench::PipelineRun r = bench::run_to_eos(desc, "bench-chain", skip);
  return {r.ms_after_mark / r.frames_after_mark,
          static_cast<double>(r.faults_after_mark) / r.frames_after_mark};
}

std::vector<cv::Mat> decode_gray(const std::string &file) {
  const std::string desc = "filesrc location=" + file +
                           " ! decodebin ! videoconvert ! video/x-raw,format=GRAY8 ! appsink "
                           "name=s sync=false";
  GstElement *p = gst_parse_launch(desc.c_str(), nullptr);
  GstElement *s = gst_bin_get_by_name(GST_BIN(p), "s");
  gst_element_set_state(p, GST_STATE_PLAYING);
  std::vector<cv::Mat> frames;
  while (GstSample *smp = gst_app_sink_pull_sample(GST_APP_SINK(s))) {
    GstVideoInfo info;
    gst_video_info_from_caps(&info, gst_sample_get_caps(smp));
    GstMapInfo map;
    GstBuffer *b = gst_sample_get_buffer(smp);
    gst_buffer_map(b, &map, GST_MAP_READ);
    frames.push_back(cv::Mat(info.height, info.width, CV_8UC1, map.data, info.stride[0]).clone());
    gst_buffer_unmap(b, &map);
    gst_sample_unref(smp);
  }
  gst_element_set_state(p, GST_STATE_NULL);
  gst_object_unref(s);
  gst_object_unref(p);
  return frames;
}

// The tracker's rejection of tracks (LK error, forward-backward) and its
// shot-cut detector off: the tracker as it was before them.
haptic::TrackerParams without_checks() {
  haptic::TrackerParams p;
  p.max_error = 0;
  p.fb_threshold_px = 0;
  p.cut_histogram_distance = 0;
  p.cut_lost_fraction = 0;
  return p;
}

Sample run_ours(const std::vector<cv::Mat> &frames, cv::Rect roi = cv::Rect(),
                const haptic::TrackerParams &params = haptic::TrackerParams(),
                haptic::VelocityEstimator estimator = haptic::FlowVelocitySettings().estimator) {
  haptic::FeatureTracker tracker;
  haptic::FlowVelocity fv;
  haptic::FlowVelocitySettings fs;
  fs.estimator = estimator;
  std::vector<haptic::MotionSample> samples;
  samples.reserve(1024);
  const cv::Rect full = roi.empty() ? cv::Rect(0, 0, frames[0].cols, frames[0].rows) : roi;
  double sink = 0;
  auto step = [&](const cv::Mat &f) {
    const auto &tracks = tracker.process(f, full, params);
    samples.clear();
    for (const auto &t : tracks)
      if (t.status == haptic::TrackStatus::Tracked) samples.push_back({t.prev_px, t.cur_px});
    sink += fv.estimate(samples, 33'333'333, fs).velocity_px_s[0];
  };
  // The first two frames size the buffers (two pyramids: previous and
  // current), as a pipeline's first frames do.
  step(frames[0]);
  step(frames[1]);
  const long f0 = minor_faults();
  const auto t0 = Clock::now();
  for (size_t i = 2; i < frames.size(); ++i) step(frames[i]);
  const auto t1 = Clock::now();
  const double n = static_cast<double>(frames.size() - 2);
  if (sink == 12345.678) std::puts("");  // keep the work observable
  return {std::chrono::duration<double, std::milli>(t1 - t0).count() / n,
          static_cast<double>(minor_faults() - f0) / n};
}

// The tracker's pyramid per frame, built two ways on the same frames: as
// cv::buildOpticalFlowPyramid makes it with derivatives (every pixel of
// every level; the tracker before LkPyramid), and as LkPyramid does (image
// levels, derivatives only around the points tracked from: here the 200
// corners of the first frame). Window 11, 3 levels, kept buffers.
std::pair<Sample, Sample> run_pyramids(const std::vector<cv::Mat> &frames) {
  std::vector<cv::Point2f> pts;
  cv::goodFeaturesToTrack(frames[0], pts, 200, 0.01, 10);
  std::vector<cv::Mat> full;
  haptic::LkPyramid sparse;
  auto time = [&](auto &&build) {
    build(frames[0]);  // sizes the buffers
    const long f0 = minor_faults();
    const auto t0 = Clock::now();
    for (size_t i = 1; i < frames.size(); ++i) build(frames[i]);
    const double n = static_cast<double>(frames.size() - 1);
    return Sample{std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / n,
                  static_cast<double>(minor_faults() - f0) / n};
  };
  const Sample a = time([&](const cv::Mat &f) {
    cv::buildOpticalFlowPyramid(f, full, cv::Size(11, 11), 3, true, cv::BORDER_REFLECT_101,
                                cv::BORDER_CONSTANT, false);
  });
  const Sample b = time([&](const cv::Mat &f) {
    sparse.build(f, 11, 3);
    sparse.add_derivatives(pts);
  });
  return {a, b};
}

Sample run_naive(const std::vector<cv::Mat> &frames) {
  double sink = 0;
  const long f0 = minor_faults();
  const auto t0 = Clock::now();
  for (size_t i = 1; i < frames.size(); ++i) {
    std::vector<cv::Point2f> prev, next;
    std::vector<uchar> status;
    std::vector<float> err;
    cv::goodFeaturesToTrack(frames[i - 1], prev, 200, 0.01, 10);
    if (prev.empty()) continue;
    cv::calcOpticalFlowPyrLK(frames[i - 1], frames[i], prev, next, status, err, cv::Size(21, 21),
                             3);
    for (size_t k = 0; k < prev.size(); ++k)
      if (status[k]) sink += next[k].x - prev[k].x;
  }
  const auto t1 = Clock::now();
  const double n = static_cast<double>(frames.size() - 1);
  if (sink == 12345.678) std::puts("");
  return {std::chrono::duration<double, std::milli>(t1 - t0).count() / n,
          static_cast<double>(minor_faults() - f0) / n};
}

}  // namespace

int main(int argc, char **argv) {
  bench::use_build_plugins("bench-chain");
  gst_init(&argc, &argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s HAPTICGEN [--frames N] [--repeats R]\n", argv[0]);
    return 2;
  }
  bench::require_element("bench-chain", "featuretrack");
  bench::require_element("bench-chain", "flowvelocity");
  const std::string gen = argv[1];
  int frames = 120, repeats = 5;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--frames") frames = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--repeats") repeats = std::atoi(argv[i + 1]);
  }
  char tmpl[] = "/tmp/haptic-bench-XXXXXX";
  const std::string dir = g_mkdtemp(tmpl);
  std::printf("featuretrack+flowvelocity, %d-frame pan, median of %d runs (%d cores)\n", frames,
              repeats, cv::getNumberOfCPUs());
  std::printf("%-9s %-34s %9s %12s %9s\n", "size", "what", "ms/frame", "faults/frame", "ratio");
  for (const char *size : {"640x480", "1280x720"}) {
    const std::string file = dir + "/pan-" + size + ".webm";
    const std::string cmd = gen + " -q --scene pan --size " + size + " --frames " +
                            std::to_string(frames) + " -o " + file;
    if (std::system(cmd.c_str()) != 0) return 1;
    // The same scene twice as long: its second half is the steady state.
    const std::string file2 = dir + "/pan2-" + size + ".webm";
    const std::string cmd2 = gen + " -q --scene pan --size " + size + " --frames " +
                             std::to_string(2 * frames) + " -o " + file2;
    if (std::system(cmd2.c_str()) != 0) return 1;
    const std::string src = "filesrc location=" + file + " ! decodebin ! ";
    const std::string src2 = "filesrc location=" + file2 + " ! decodebin ! ";
    const std::string chain_tail = "featuretrack ! flowvelocity ! fakesink sync=false";
    std::vector<Sample> dec, chain, dec2, chain2, ours, naive, before, checks_mean, dis, pyr_full,
        pyr_sparse;
    const std::vector<cv::Mat> gray = decode_gray(file);
    for (int r = 0; r < repeats; ++r) {
      dec.push_back(run_pipeline(src + "fakesink sync=false"));
      chain.push_back(run_pipeline(src + chain_tail));
      dec2.push_back(run_pipeline_after(src2 + "fakesink sync=false", frames));
      chain2.push_back(run_pipeline_after(src2 + chain_tail, frames));
      cv::setNumThreads(1);
      ours.push_back(run_ours(gray));
      naive.push_back(run_naive(gray));
      before.push_back(
          run_ours(gray, cv::Rect(), without_checks(), haptic::VelocityEstimator::Mean));
      checks_mean.push_back(
          run_ours(gray, cv::Rect(), haptic::TrackerParams(), haptic::VelocityEstimator::Mean));
      haptic::TrackerParams dis_params;
      dis_params.method = haptic::TrackMethod::Dis;
      dis.push_back(run_ours(gray, cv::Rect(), dis_params));
      const auto [pf, ps] = run_pyramids(gray);
      pyr_full.push_back(pf);
      pyr_sparse.push_back(ps);
      cv::setNumThreads(-1);
    }
    const Sample d = median(dec), c = median(chain), o = median(ours), nv = median(naive);
    const Sample ds = median(dec2), cs = median(chain2), b = median(before),
                 cm = median(checks_mean), di = median(dis), pyf = median(pyr_full),
                 pys = median(pyr_sparse);
    std::printf("%-9s %-34s %9.2f %12.2f %9s\n", size, "decode only (pipeline)", d.ms_per_frame,
                d.faults_per_frame, "1.00");
    std::printf("%-9s %-34s %9.2f %12.2f %9.2f\n", size, "decode + featuretrack ! flowvelocity",
                c.ms_per_frame, c.faults_per_frame, c.ms_per_frame / d.ms_per_frame);
    std::printf("%-9s %-34s %9.2f %12s %9s\n", size, "  elements' share (difference)",
                c.ms_per_frame - d.ms_per_frame, "", "");
    std::printf("%-9s %-34s %9.2f %12.2f %9s\n", size, "  steady state: decode only",
                ds.ms_per_frame, ds.faults_per_frame, "1.00");
    std::printf("%-9s %-34s %9.2f %12.2f %9.2f\n", size, "  steady state: decode + elements",
                cs.ms_per_frame, cs.faults_per_frame, cs.ms_per_frame / ds.ms_per_frame);
    std::printf("%-9s %-34s %9.2f %12.2f %9s\n", size, "tracker+velocity, 1 thread (src/)",
                o.ms_per_frame, o.faults_per_frame, "1.00");
    std::printf("%-9s %-34s %9.2f %12.2f %9.2f\n", size, "  no track checks, mean (before)",
                b.ms_per_frame, b.faults_per_frame, b.ms_per_frame / o.ms_per_frame);
    std::printf("%-9s %-34s %9.2f %12.2f %9.2f\n", size, "  track checks, mean", cm.ms_per_frame,
                cm.faults_per_frame, cm.ms_per_frame / o.ms_per_frame);
    std::printf("%-9s %-34s %9.2f %12.2f %9.2f\n", size, "  method=dis, robust", di.ms_per_frame,
                di.faults_per_frame, di.ms_per_frame / o.ms_per_frame);
    std::printf("%-9s %-34s %9.2f %12.2f %9s\n", size, "pyramid, derivatives everywhere",
                pyf.ms_per_frame, pyf.faults_per_frame, "1.00");
    std::printf("%-9s %-34s %9.2f %12.2f %9.2f\n", size, "  derivatives at 200 tracks (ours)",
                pys.ms_per_frame, pys.faults_per_frame, pys.ms_per_frame / pyf.ms_per_frame);
    std::printf("%-9s %-34s %9.2f %12.2f %9.2f\n", size, "naive GFTT+LK every frame, 1 thread",
                nv.ms_per_frame, nv.faults_per_frame, nv.ms_per_frame / o.ms_per_frame);
  }
  // 3DOF: a square region of 20 % of the frame's area against the full
  // frame, 1280×720, one thread.
  {
    const std::string file = dir + "/pan-1280x720.webm";
    const std::vector<cv::Mat> gray = decode_gray(file);
    const int side = static_cast<int>(std::sqrt(0.2 * 1280 * 720));
    const cv::Rect region((1280 - side) / 2, (720 - side) / 2, side, side);
    std::vector<Sample> full, part;
    cv::setNumThreads(1);
    for (int r = 0; r < repeats; ++r) {
      full.push_back(run_ours(gray));
      part.push_back(run_ours(gray, region));
    }
    cv::setNumThreads(-1);
    const Sample f = median(full), p = median(part);
    std::printf("%-9s %-34s %9.2f %12.2f %9s\n", "1280x720", "full frame, 1 thread", f.ms_per_frame,
                f.faults_per_frame, "1.00");
    std::printf("%-9s %-34s %9.2f %12.2f %9.2f\n", "1280x720", "20 % region (429 px square)",
                p.ms_per_frame, p.faults_per_frame, p.ms_per_frame / f.ms_per_frame);
  }
  // 3DOF accuracy: the selected object's velocity with the other object and
  // the background present, the region following the object (as a user
  // keeps pointing at it) against the full frame; rendered frames, 1280×720.
  {
    namespace synth = haptic::synth;
    const synth::SceneParams sp = synth::default_objects_scene(1280, 720);
    synth::SceneRenderer scene(sp);
    haptic::FeatureTracker full_tracker, region_tracker;
    haptic::FlowVelocity fv;
    haptic::TrackerParams params;
    std::vector<haptic::MotionSample> samples;
    std::vector<double> err_full, err_region;
    cv::Mat frame;
    auto velocity = [&](const std::vector<haptic::Track> &tracks, int64_t dt_ns) {
      samples.clear();
      for (const auto &t : tracks)
        if (t.status == haptic::TrackStatus::Tracked) samples.push_back({t.prev_px, t.cur_px});
      return fv.estimate(samples, dt_ns, 0.25, haptic::VelocityEstimator::Mean).velocity_px_s;
    };
    for (int i = 0; i < sp.n_frames; ++i) {
      scene.render_gray(i, frame);
      const synth::ObjectTruth truth = scene.truth(i).objects[1];
      const cv::Point2d c(truth.box_px.x + truth.box_px.width / 2,
                          truth.box_px.y + truth.box_px.height / 2);
      const cv::Rect roi = haptic::square_roi(frame.size(), c.x / 1280, c.y / 720, 0.2);
      const int64_t dt = i > 0 ? scene.pts_ns(i) - scene.pts_ns(i - 1) : 0;
      const cv::Vec2d vf =
          velocity(full_tracker.process(frame, cv::Rect(0, 0, 1280, 720), params), dt);
      const cv::Vec2d vr = velocity(region_tracker.process(frame, roi, params), dt);
      if (i < 2) continue;
      const double speed = cv::norm(truth.velocity_px_s);
      err_full.push_back(cv::norm(vf - truth.velocity_px_s) / speed);
      err_region.push_back(cv::norm(vr - truth.velocity_px_s) / speed);
    }
    auto pct = [](std::vector<double> v, double q) {
      std::sort(v.begin(), v.end());
      return v[static_cast<size_t>(q * (v.size() - 1))];
    };
    std::printf(
        "\nselected object's velocity error (relative), two objects + background, 1280x720:\n");
    std::printf("  full frame: median %.3f p95 %.3f\n", pct(err_full, 0.5), pct(err_full, 0.95));
    std::printf("  region on the object (side 0.2): median %.3f p95 %.3f\n", pct(err_region, 0.5),
                pct(err_region, 0.95));
  }
  const std::string cleanup = "rm -rf " + dir;
  return std::system(cleanup.c_str()) == 0 ? 0 : 1;
}
