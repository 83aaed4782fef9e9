// The per-frame path makes no frame-sized heap allocation in steady state.
//
// malloc and friends are interposed for the whole process (glibc exports the
// real ones as __libc_*), so allocations inside OpenCV count too. Our own code
// allocates nothing per frame; OpenCV's parallel loop bodies (Scharr
// derivatives in buildOpticalFlowPyramid, the LK invoker) make a few small
// row-buffer allocations per call, which glibc serves from its free lists
// without touching new pages. What costs page faults is a large block:
// there must be none, and the minor page faults per frame must be ~0.
#include <gtest/gtest.h>

#include <cstdlib>
#include <sys/resource.h>
#include <opencv2/core.hpp>

#include "features/feature_tracker.h"
#include "motion/flow_velocity.h"
#include "gain/gain_law.h"
#include "synth/scene.h"

#include "malloc_counter.h"

namespace {

long minor_faults() {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_minflt;
}

}  // namespace

TEST(SteadyState, NoFrameSizedAllocationNoPageFaults) {
  cv::setNumThreads(1);  // the element's single-thread budget; workers allocate job records
  namespace synth = haptic::synth;
  synth::SceneParams sp = synth::default_scene(synth::SceneKind::Pan, 640, 480);
  sp.n_frames = 60;
  synth::SceneRenderer scene(sp);
  std::vector<cv::Mat> frames(sp.n_frames);
  for (int i = 0; i < sp.n_frames; ++i) scene.render_gray(i, frames[i]);

  haptic::FeatureTracker tracker;
  haptic::FlowVelocity fv;
  haptic::GainController gain;
  haptic::TrackerParams p;
  p.min_features = 1;  // steady state: no re-detection in the measured stretch
  std::vector<haptic::MotionSample> samples;
  samples.reserve(1024);
  const cv::Rect full(0, 0, 640, 480);
  auto step = [&](int i) {
    const auto &tracks = tracker.process(frames[i], full, p);
    samples.clear();
    for (const auto &t : tracks)
      if (t.status == haptic::TrackStatus::Tracked) samples.push_back({t.prev_px, t.cur_px});
    const auto r = fv.estimate(samples, 33'333'333, haptic::FlowVelocitySettings{});  // robust
    return gain.force({r.velocity_px_s[0], r.velocity_px_s[1], 0}, {});
  };
  for (int i = 0; i < 5; ++i) step(i);  // warm-up: buffers grow to size
  const int measured = sp.n_frames - 5;
  const long faults_before = minor_faults();
  malloc_counter::start();
  cv::Vec3d f;
  for (int i = 5; i < sp.n_frames; ++i) f = step(i);
  const malloc_counter::Counts heap = malloc_counter::stop();
  const long faults = minor_faults() - faults_before;
  std::printf("%d frames: %ld allocations (%ld bytes, %ld large), %ld minor faults\n", measured,
              heap.allocations, heap.bytes, heap.large, faults);
  EXPECT_EQ(heap.large, 0);
  EXPECT_LT(heap.bytes / measured, 128 * 1024) << "bytes allocated per frame";
  EXPECT_LT(static_cast<double>(faults) / measured, 1.0) << "minor page faults per frame";
  EXPECT_GT(cv::norm(f), 0.0);
  EXPECT_EQ(tracker.detections(), 1u);
}
