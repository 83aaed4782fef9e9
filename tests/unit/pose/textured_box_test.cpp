// The generated textured box (src/synth/textured_box.h) with a texture made
// here: its model file is exact (model points reproject onto the image
// points under the true pose), spread over more than one face, and the pose
// from it is right on the rendered frame 0.
#include <gtest/gtest.h>

#include <opencv2/video/tracking.hpp>

#include "cube_points.h"
#include "pose/pose_estimator.h"
#include "synth/textured_box.h"

using namespace haptic;

TEST(TexturedBox, ModelFileFromOneFrameIsExactAndSpread) {
  synth::TexturedBoxParams p;
  std::vector<cv::Mat> tex;
  for (uint32_t i = 0; i < 3; ++i) tex.push_back(synth::random_texture({320, 240}, 10 + i));
  const synth::TexturedBox box(p, tex, synth::random_texture({320, 240}, 99));
  const synth::CubeModelFile f = box.model_file(0, 170);
  ASSERT_GE(f.model_points_m.size(), 150u);
  const synth::PoseTruth t = box.pose(0);
  const cv::Matx33d k = box.camera_matrix();
  int faces[6] = {0, 0, 0, 0, 0, 0};
  for (size_t i = 0; i < f.model_points_m.size(); ++i) {
    const cv::Point2d q = pose_test::project(k, t.rotation, t.translation_m, f.model_points_m[i]);
    EXPECT_LT(cv::norm(q - f.image_points_px[i]), 1e-6);
    const cv::Point3d &m = f.model_points_m[i];
    for (int a = 0; a < 3; ++a) {
      const double h = 0.5 * p.size_m[a], v = a == 0 ? m.x : a == 1 ? m.y : m.z;
      if (std::abs(std::abs(v) - h) < 1e-9) ++faces[2 * a + (v < 0)];
    }
  }
  int used = 0;
  for (int n : faces) used += n >= 10;
  EXPECT_GE(used, 2);  // not coplanar
  pose::CameraIntrinsics cam;
  cam.fx_px = k(0, 0), cam.fy_px = k(1, 1), cam.principal_point_px = {k(0, 2), k(1, 2)};
  pose::PoseEstimator est(f.model_points_m, cam, pose::PoseEstimatorOptions());
  est.begin_frame();
  for (size_t i = 0; i < f.image_points_px.size(); ++i) est.add_point(int(i), f.image_points_px[i]);
  const pose::PoseEstimate &e = est.estimate();
  ASSERT_TRUE(e.valid());
  EXPECT_LT(pose_test::rotation_error_deg(e.rotation, t.rotation), 1e-4);
  EXPECT_EQ(e.n_rejected, 0);
  // The box moves: frame 10 is not frame 0, and the truth's ω is its chord.
  EXPECT_GT(pose_test::rotation_error_deg(box.pose(10).rotation, t.rotation), 1.0);
  EXPECT_NEAR(cv::norm(box.pose(5).angular_velocity_rad_s) / p.fps * pose_test::kDeg,
              pose_test::rotation_error_deg(box.pose(5).rotation, box.pose(4).rotation), 1e-6);
}
