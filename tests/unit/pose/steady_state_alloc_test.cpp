// Steady state of the POSIT path allocates nothing on the heap: estimator,
// POSIT, Euler angles and velocity reuse their buffers frame after frame.
// malloc and friends are interposed for the whole process (glibc exports the
// originals as __libc_*), so allocations inside OpenCV count as well. The
// The iterative method from the last frame's pose is our own
// Levenberg-Marquardt (pnp_refine.h) and allocates nothing either; EPnP and
// SQPnP allocate inside cv::solvePnP: their counts are printed only.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <random>

#include "cube_points.h"
#include "pose/pose_estimator.h"
#include "pose/pose_velocity.h"

#include "malloc_counter.h"

using namespace haptic::pose;

namespace {

long allocations_per_run(PoseMethod method, AngularVelocityMode mode, int *valid) {
  const pose_test::Cube cube;
  CameraIntrinsics k;
  k.fx_px = cube.k(0, 0);
  k.fy_px = cube.k(1, 1);
  k.principal_point_px = {cube.k(0, 2), cube.k(1, 2)};
  PoseEstimatorOptions o;
  o.method = method;
  PoseEstimator est(cube.file.model_points_m, k, o);
  PoseVelocityOptions vo;
  vo.angular = mode;
  PoseVelocityEstimator vel(vo);
  std::mt19937 rng(5);
  std::vector<std::vector<cv::Point2d>> px;
  for (int f = 0; f < 40; ++f) px.push_back(cube.image_px(f, 0.5, &rng));
  *valid = 0;
  const auto step = [&](int f) {
    est.begin_frame();
    for (size_t i = 0; i < px[size_t(f)].size(); ++i) est.add_point(int(i), px[size_t(f)][i]);
    const PoseEstimate &e = est.estimate();
    if (e.valid()) {
      vel.update(e.rotation, e.translation_m, int64_t(f) * 33333333);
      ++*valid;
    }
  };
  for (int f = 0; f < 5; ++f) step(f);  // warm-up
  malloc_counter::start();
  for (int f = 5; f < 40; ++f) step(f);
  return malloc_counter::stop().allocations;
}

}  // namespace

TEST(SteadyState, PositPathAllocatesNothing) {
  for (const auto mode :
       {AngularVelocityMode::RelativeRotation, AngularVelocityMode::EulerDifference}) {
    int valid = 0;
    EXPECT_EQ(allocations_per_run(PoseMethod::Posit, mode, &valid), 0);
    EXPECT_EQ(valid, 40);
  }
}

TEST(SteadyState, IterativePathAllocatesNothing) {
  int valid = 0;
  EXPECT_EQ(
      allocations_per_run(PoseMethod::Iterative, AngularVelocityMode::RelativeRotation, &valid), 0);
  EXPECT_EQ(valid, 40);
}

TEST(SteadyState, OpenCvMethodsForTheRecord) {
  for (const PoseMethod m : {PoseMethod::Epnp, PoseMethod::Sqpnp}) {
    int valid = 0;
    const long n = allocations_per_run(m, AngularVelocityMode::RelativeRotation, &valid);
    std::printf("%-9s %.1f heap allocations per frame (inside cv::solvePnP)\n", pose_method_name(m),
                double(n) / 35.0);
    EXPECT_EQ(valid, 40);
  }
}
