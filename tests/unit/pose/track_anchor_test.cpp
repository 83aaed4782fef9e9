// Re-anchoring (src/pose/track_anchor.h) on the generated textured box: the
// seed frame's template, warped by the true pose, finds each model point in a
// later frame from a guess a few px off, where the truth puts it; a guess on
// a textureless or unseen place is refused, not moved.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "cube_points.h"
#include "pose/track_anchor.h"
#include "synth/textured_box.h"

using namespace haptic;

namespace {

struct Box {
  synth::TexturedBoxParams p;
  std::vector<cv::Mat> tex;
  std::unique_ptr<synth::TexturedBox> box;
  synth::CubeModelFile file;
  pose::CameraIntrinsics cam;
  cv::Matx33d k;
  Box() {
    for (uint32_t i = 0; i < 3; ++i) tex.push_back(synth::random_texture({320, 240}, 10 + i));
    box = std::make_unique<synth::TexturedBox>(p, tex, synth::random_texture({320, 240}, 99));
    file = box->model_file(0, 170);
    k = box->camera_matrix();
    cam.fx_px = k(0, 0), cam.fy_px = k(1, 1), cam.principal_point_px = {k(0, 2), k(1, 2)};
  }
  cv::Point2d truth(int frame, size_t row) const {
    const synth::PoseTruth t = box->pose(frame);
    return pose_test::project(k, t.rotation, t.translation_m, file.model_points_m[row]);
  }
};

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[size_t(q * double(v.size() - 1))];
}

}  // namespace

TEST(TrackAnchor, FindsEachPointWhereTheTruthPutsItFramesLater) {
  const Box b;
  pose::TrackAnchor anchor(b.file.model_points_m);
  cv::Mat seed, now;
  b.box->render(0, seed);
  anchor.set_seed_image(seed);
  for (size_t i = 0; i < b.file.image_points_px.size(); ++i)
    anchor.set_seed_position(int(i), b.file.image_points_px[i]);
  const synth::PoseTruth t0 = b.box->pose(0);
  anchor.set_seed_pose(t0.rotation, t0.translation_m);
  ASSERT_TRUE(anchor.seeded());
  int planes = 0;
  for (size_t i = 0; i < b.file.model_points_m.size(); ++i) planes += anchor.has_plane(int(i));
  EXPECT_GT(planes, int(b.file.model_points_m.size()) / 2);  // edges' rows have none

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> off(-2.5, 2.5);
  for (int frame : {25, 100, 200}) {  // 1, 4, 8 s: the box has turned by tens of degrees
    b.box->render(frame, now);
    const synth::PoseTruth t = b.box->pose(frame);
    std::vector<double> before, after;
    int tried = 0;
    for (size_t i = 0; i < b.file.model_points_m.size(); ++i) {
      if (!anchor.has_plane(int(i))) continue;
      const cv::Point2d truth = b.truth(frame, i);
      const cv::Point2d guess = truth + cv::Point2d(off(rng), off(rng));
      cv::Point2d out;
      ++tried;
      if (anchor.refine(int(i), now, t.rotation, t.translation_m, b.cam, guess, &out) !=
          pose::AnchorResult::Anchored)
        continue;
      before.push_back(cv::norm(guess - truth));
      after.push_back(cv::norm(out - truth));
    }
    ASSERT_GT(after.size(), size_t(tried) / 2) << "frame " << frame;
    std::printf("frame %d: %zu of %d anchored, error %.2f -> %.2f px median, p95 %.2f px\n", frame,
                after.size(), tried, quantile(before, 0.5), quantile(after, 0.5),
                quantile(after, 0.95));
    EXPECT_LT(quantile(after, 0.5), 0.3) << "frame " << frame;
    EXPECT_LT(quantile(after, 0.95), 1.0) << "frame " << frame;
  }
}

TEST(TrackAnchor, RefusesWithoutTextureOrSeed) {
  const Box b;
  pose::TrackAnchor anchor(b.file.model_points_m);
  cv::Mat seed;
  b.box->render(0, seed);
  const synth::PoseTruth t0 = b.box->pose(0);
  size_t row = 0;
  while (!anchor.has_plane(int(row))) ++row;
  cv::Point2d out;
  // Not seeded yet.
  EXPECT_NE(anchor.refine(int(row), seed, t0.rotation, t0.translation_m, b.cam,
                          b.file.image_points_px[row], &out),
            pose::AnchorResult::Anchored);
  anchor.set_seed_image(seed);
  anchor.set_seed_position(int(row), b.file.image_points_px[row]);
  anchor.set_seed_pose(t0.rotation, t0.translation_m);
  EXPECT_EQ(anchor.refine(int(row), seed, t0.rotation, t0.translation_m, b.cam,
                          b.file.image_points_px[row] + cv::Point2d(1.2, -0.8), &out),
            pose::AnchorResult::Anchored);
  EXPECT_LT(cv::norm(out - b.file.image_points_px[row]), 0.2);
  // A flat grey frame: nothing to match.
  const cv::Mat grey(seed.size(), CV_8UC1, cv::Scalar(128));
  EXPECT_NE(anchor.refine(int(row), grey, t0.rotation, t0.translation_m, b.cam,
                          b.file.image_points_px[row], &out),
            pose::AnchorResult::Anchored);
}

// The same on the generated cube (its checker corners: X junctions).
TEST(TrackAnchor, FindsTheCubesCornersToo) {
  const pose_test::Cube cube;
  pose::CameraIntrinsics cam;
  cam.fx_px = cube.k(0, 0), cam.fy_px = cube.k(1, 1);
  cam.principal_point_px = {cube.k(0, 2), cube.k(1, 2)};
  pose::TrackAnchor anchor(cube.file.model_points_m);
  cv::Mat seed, now;
  cube.scene.render_gray(0, seed);
  anchor.set_seed_image(seed);
  for (size_t i = 0; i < cube.file.image_points_px.size(); ++i)
    anchor.set_seed_position(int(i), cube.file.image_points_px[i]);
  const auto t0 = cube.truth(0);
  anchor.set_seed_pose(t0.rotation, t0.translation_m);
  int planes = 0;
  for (size_t i = 0; i < cube.file.model_points_m.size(); ++i) planes += anchor.has_plane(int(i));
  const int frame = 40;
  cube.scene.render_gray(frame, now);
  const auto t = cube.truth(frame);
  std::vector<double> after;
  for (size_t i = 0; i < cube.file.model_points_m.size(); ++i) {
    if (!anchor.has_plane(int(i))) continue;
    const cv::Point2d truth =
        pose_test::project(cube.k, t.rotation, t.translation_m, cube.file.model_points_m[i]);
    cv::Point2d out;
    if (anchor.refine(int(i), now, t.rotation, t.translation_m, cam, truth + cv::Point2d(1.5, -1.0),
                      &out) == pose::AnchorResult::Anchored)
      after.push_back(cv::norm(out - truth));
  }
  std::printf("cube: %d of %zu rows with a plane, %zu anchored in frame %d, error median %.2f px\n",
              planes, cube.file.model_points_m.size(), after.size(), frame,
              after.empty() ? -1.0 : quantile(after, 0.5));
  ASSERT_GT(after.size(), size_t(planes) / 2);
  EXPECT_LT(quantile(after, 0.5), 0.3);
}
