// Steady state of posit-pose's chain in src/pose with the default method
// (iterative, our own Levenberg-Marquardt from the last pose), the outlier
// gate, the re-acquirer with re-anchoring on the seed frame, the velocity
// and its 1€ filter allocates nothing on the heap, on the textured box with
// tracks a little off the truth (so the anchoring corrects them). malloc and
// friends are interposed for the whole process (tests/common/
// malloc_counter.h), OpenCV's allocations included. Re-acquisition's
// cv::buildOpticalFlowPyramid and cv::calcOpticalFlowPyrLK allocate inside
// OpenCV; a frame that needs them is counted apart and printed.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include <opencv2/video/tracking.hpp>

#include "pose/one_euro_filter.h"
#include "pose/pose_estimator.h"
#include "pose/pose_velocity.h"
#include "pose/track_reacquirer.h"
#include "synth/textured_box.h"

#include "malloc_counter.h"

using namespace haptic;

TEST(ChainSteadyState, IterativeGateAndAnchoringAllocateNothing) {
  synth::TexturedBoxParams bp;
  std::vector<cv::Mat> tex;
  for (uint32_t i = 0; i < 3; ++i) tex.push_back(synth::random_texture({320, 240}, 20 + i));
  const synth::TexturedBox box(bp, tex, synth::random_texture({320, 240}, 98));
  const synth::CubeModelFile file = box.model_file(0, 170);
  const cv::Matx33d k = box.camera_matrix();
  pose::CameraIntrinsics cam;
  cam.fx_px = k(0, 0), cam.fy_px = k(1, 1), cam.principal_point_px = {k(0, 2), k(1, 2)};
  pose::PoseEstimator est(file.model_points_m, cam, pose::PoseEstimatorOptions());
  pose::TrackReacquirer rq(file.model_points_m.size());
  rq.enable_anchoring(file.model_points_m);
  pose::PoseVelocityEstimator vel;
  pose::OneEuroFilter3 lin, ang;
  const int frames = 60;
  std::vector<cv::Mat> gray(frames);
  for (int f = 0; f < frames; ++f) box.render(f, gray[size_t(f)]);
  // The tracks: the truth, a drift all share (0.05 px a frame) and noise.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::vector<std::vector<cv::Point2d>> tracks(frames);
  for (int f = 0; f < frames; ++f) {
    const synth::PoseTruth t = box.pose(f);
    for (const cv::Point3d &m : file.model_points_m) {
      const cv::Vec3d x = t.rotation * cv::Vec3d(m) + t.translation_m;
      tracks[size_t(f)].emplace_back(k(0, 0) * x[0] / x[2] + k(0, 2) + 0.05 * f + noise(rng),
                                     k(1, 1) * x[1] / x[2] + k(1, 2) - 0.03 * f + noise(rng));
    }
  }
  long steady = 0, with_lk = 0;
  int steady_frames = 0, lk_frames = 0, anchored = 0, valid = 0;
  for (int f = 0; f < frames; ++f) {
    if (f >= 10) malloc_counter::start();
    rq.begin_frame(gray[size_t(f)]);
    est.begin_frame();
    for (size_t i = 0; i < file.model_points_m.size(); ++i) {
      cv::Point2d q;
      if (rq.position(int(i), true, tracks[size_t(f)][i], &q)) est.add_point(int(i), q);
    }
    const pose::PoseEstimate &e = est.estimate();
    rq.end_frame(est);
    if (e.valid()) {
      ++valid;
      const pose::PoseVelocity &v = vel.update(e.rotation, e.translation_m, box.pts_ns(f));
      if (v.valid()) {
        lin.filter(v.linear_m_s, 1e-9 * double(v.dt_ns));
        ang.filter(v.angular_rad_s, 1e-9 * double(v.dt_ns));
      }
    }
    if (f < 10) continue;
    const long n = malloc_counter::stop().allocations;
    anchored += rq.anchored_this_frame();
    // A frame with a lost or re-acquired row ran OpenCV's pyramid and LK.
    bool lk = rq.lost_this_frame() > 0 || rq.reacquired_this_frame() > 0;
    for (size_t r = 0; r < rq.rows(); ++r) lk = lk || rq.state(int(r)) != pose::RowState::Upstream;
    if (lk)
      with_lk += n, ++lk_frames;
    else
      steady += n, ++steady_frames;
  }
  std::printf(
      "%d frames without LK: %.2f allocations/frame; %d with re-acquisition's LK: %.1f; "
      "%d rows anchored\n",
      steady_frames, steady_frames ? double(steady) / steady_frames : 0.0, lk_frames,
      lk_frames ? double(with_lk) / lk_frames : 0.0, anchored);
  EXPECT_EQ(valid, frames);
  EXPECT_GE(steady_frames, 30);
  EXPECT_GT(anchored, 100);  // the anchoring ran
  EXPECT_EQ(steady, 0);
}

// For the record: what re-acquisition's two OpenCV calls allocate inside,
// with every argument kept from call to call (pyramids, point, status and
// error vectors): the part of posit-pose's per-frame allocations that
// cannot be preallocated from outside.
TEST(ChainSteadyState, OpenCvPyramidAndLkForTheRecord) {
  const cv::Mat a = synth::random_texture({640, 480}, 3), b = synth::random_texture({640, 480}, 3);
  std::vector<cv::Mat> pa, pb;
  std::vector<cv::Point2f> from(40), to(40);
  for (size_t i = 0; i < from.size(); ++i) from[i] = cv::Point2f(100.f + 10.f * float(i), 200.f);
  std::vector<unsigned char> status;
  std::vector<float> err;
  const cv::Size win(11, 11);
  for (int warm = 0; warm < 2; ++warm) {
    cv::buildOpticalFlowPyramid(a, pa, win, 3, true);
    cv::buildOpticalFlowPyramid(b, pb, win, 3, true);
    to = from;
    cv::calcOpticalFlowPyrLK(pa, pb, from, to, status, err, win, 3);
  }
  malloc_counter::start();
  cv::buildOpticalFlowPyramid(b, pb, win, 3, true);
  const long pyramid = malloc_counter::stop().allocations;
  malloc_counter::start();
  cv::calcOpticalFlowPyrLK(pa, pb, from, to, status, err, win, 3);
  const long lk = malloc_counter::stop().allocations;
  std::printf(
      "inside OpenCV, buffers kept: buildOpticalFlowPyramid (3 levels, derivatives) %ld "
      "allocations, calcOpticalFlowPyrLK (40 points) %ld\n",
      pyramid, lk);
  EXPECT_EQ(to.size(), from.size());
}
