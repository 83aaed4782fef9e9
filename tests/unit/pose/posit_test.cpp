// Our POSIT (DeMenthon & Davis 1995): exact on noise-free perspective data,
// statuses instead of NaN on degenerate input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "cube_points.h"
#include "pose/posit.h"

using namespace haptic::pose;
using namespace pose_test;

namespace {

std::vector<cv::Point2d> normalized(const std::vector<cv::Point3d> &model, const cv::Matx33d &r,
                                    const cv::Vec3d &t) {
  std::vector<cv::Point2d> out;
  for (const auto &m : model) {
    const cv::Vec3d x = r * cv::Vec3d(m) + t;
    out.emplace_back(x[0] / x[2], x[1] / x[2]);
  }
  return out;
}

cv::Matx33d active(const cv::Vec3d &rvec) {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  return r;
}

void expect_finite(const PositResult &r) {
  EXPECT_TRUE(finite(r.rotation));
  EXPECT_TRUE(finite(r.translation_m));
  EXPECT_TRUE(std::isfinite(r.min_depth_m));
}

}  // namespace

TEST(Posit, RecoversTheCubePoseExactlyWithoutNoise) {
  const Cube cube;
  PositWorkspace ws;
  PositResult res;
  for (int frame = 0; frame < 60; ++frame) {
    const auto truth = cube.truth(frame);
    const auto img = normalized(cube.file.model_points_m, truth.rotation, truth.translation_m);
    ASSERT_EQ(posit(cube.file.model_points_m, img, PositOptions(), &res, &ws), PositStatus::Ok)
        << "frame " << frame;
    EXPECT_LT(rotation_error_deg(res.rotation, truth.rotation), 1e-7);
    EXPECT_LT(translation_error_pct(res.translation_m, truth.translation_m), 1e-7);
    EXPECT_GT(res.min_depth_m, 0.3);
    EXPECT_LT(res.iterations, 40);
  }
}

TEST(Posit, RandomObjectsAndPosesFarAndNear) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  PositWorkspace ws;
  PositResult res;
  // distance / object size from 200 (nearly orthographic) to 2 (close).
  for (const double z : {20.0, 5.0, 1.0, 0.5, 0.2}) {
    int ok = 0;
    for (int k = 0; k < 50; ++k) {
      std::vector<cv::Point3d> model;
      for (int i = 0; i < 8; ++i) model.emplace_back(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
      const cv::Matx33d r = active({2 * u(rng), 2 * u(rng), 2 * u(rng)});
      const cv::Vec3d t(0.2 * z * u(rng), 0.2 * z * u(rng), z);
      const auto img = normalized(model, r, t);
      const PositStatus s = posit(model, img, PositOptions(), &res, &ws);
      expect_finite(res);
      if (s == PositStatus::Ok) {
        ++ok;
        EXPECT_LT(rotation_error_deg(res.rotation, r), 1e-6) << "z " << z;
        EXPECT_LT(translation_error_pct(res.translation_m, t), 1e-6) << "z " << z;
      } else {
        // Close up POSIT may fail to contract; it must say so, not return junk as Ok.
        EXPECT_TRUE(s == PositStatus::NotConverged || s == PositStatus::BehindCamera ||
                    s == PositStatus::Coplanar)
            << posit_status_name(s);
      }
    }
    if (z >= 0.5) {
      EXPECT_GE(ok, 48) << "z " << z;
    }
  }
}

TEST(Posit, VeryFarObjectIsWeakPerspectiveAndStillRight) {
  // 0.1 m cube at 200 m: the image spans a fraction of a pixel at f = 576 px;
  // in normalised coordinates there is still a pose to find.
  const Cube cube;
  const auto truth = cube.truth(10);
  const cv::Vec3d far_t(1.0, -2.0, 200.0);
  const auto img = normalized(cube.file.model_points_m, truth.rotation, far_t);
  PositWorkspace ws;
  PositResult res;
  ASSERT_EQ(posit(cube.file.model_points_m, img, PositOptions(), &res, &ws), PositStatus::Ok);
  EXPECT_LT(rotation_error_deg(res.rotation, truth.rotation), 1e-4);
  EXPECT_LT(translation_error_pct(res.translation_m, far_t), 1e-6);
}

TEST(Posit, GeometryIsClassified) {
  std::vector<cv::Point3d> plane, line, same, tetra;
  for (int i = 0; i < 6; ++i) {
    plane.emplace_back(0.01 * i, 0.02 * (i % 3), 0.0);
    line.emplace_back(0.01 * i, 0.02 * i, -0.03 * i);
    same.emplace_back(0.1, 0.2, 0.3);
  }
  tetra = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}};
  cv::Vec3d spread;
  EXPECT_EQ(classify_point_geometry(plane, kDefaultPlanarityRatio, &spread),
            PointGeometry::Coplanar);
  EXPECT_LT(spread[2], 1e-7 * spread[0]);  // √ε: a backward-stable λ3 is exact to ε·λ1
  EXPECT_EQ(classify_point_geometry(line), PointGeometry::Collinear);
  EXPECT_EQ(classify_point_geometry(same), PointGeometry::Coincident);
  EXPECT_EQ(classify_point_geometry(tetra), PointGeometry::General);
  EXPECT_EQ(classify_point_geometry({tetra.begin(), tetra.begin() + 3}), PointGeometry::TooFew);
  EXPECT_EQ(classify_point_geometry({}), PointGeometry::TooFew);
  // Slightly off the plane, under 1 % of its extent: still coplanar for POSIT.
  auto nearly = plane;
  nearly[2].z = 1e-5;
  EXPECT_EQ(classify_point_geometry(nearly), PointGeometry::Coplanar);
  nearly[2].z = 0.01;
  EXPECT_EQ(classify_point_geometry(nearly), PointGeometry::General);
}

TEST(Posit, DegenerateInputGivesAStatusAndAFinitePose) {
  const Cube cube;
  const auto truth = cube.truth(0);
  PositWorkspace ws;
  PositResult res;
  const auto status = [&](const std::vector<cv::Point3d> &model) {
    const auto img = normalized(model, truth.rotation, truth.translation_m);
    const PositStatus s = posit(model, img, PositOptions(), &res, &ws);
    expect_finite(res);
    return s;
  };
  // One face of the cube: coplanar.
  std::vector<cv::Point3d> face;
  for (const auto &p : cube.file.model_points_m)
    if (std::abs(p.x - cube.file.model_points_m[0].x) < 1e-12) face.push_back(p);
  ASSERT_GE(face.size(), 4u);
  EXPECT_EQ(status(face), PositStatus::Coplanar);
  EXPECT_EQ(status({{0, 0, 0}, {0.01, 0, 0}, {0.02, 0, 0}, {0.03, 0, 0}}), PositStatus::Collinear);
  EXPECT_EQ(status({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}}), PositStatus::Coincident);
  EXPECT_EQ(status({{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}}), PositStatus::TooFewPoints);
  EXPECT_EQ(status({}), PositStatus::TooFewPoints);

  const std::vector<cv::Point3d> tetra = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}};
  auto img = normalized(tetra, truth.rotation, truth.translation_m);
  img.pop_back();
  EXPECT_EQ(posit(tetra, img, PositOptions(), &res, &ws), PositStatus::InvalidInput);
  img = normalized(tetra, truth.rotation, truth.translation_m);
  img[1].y = std::nan("");
  EXPECT_EQ(posit(tetra, img, PositOptions(), &res, &ws), PositStatus::InvalidInput);
  auto bad_model = tetra;
  bad_model[2].z = INFINITY;
  EXPECT_EQ(posit(bad_model, normalized(tetra, truth.rotation, truth.translation_m), PositOptions(),
                  &res, &ws),
            PositStatus::InvalidInput);
  expect_finite(res);
  // All image points on one spot: an object at infinity, no pose.
  const std::vector<cv::Point2d> spot(4, cv::Point2d(0.1, 0.2));
  EXPECT_EQ(posit(tetra, spot, PositOptions(), &res, &ws), PositStatus::ImageDegenerate);
  expect_finite(res);
  // On one line.
  const std::vector<cv::Point2d> line = {{0, 0}, {0.1, 0.1}, {0.2, 0.2}, {0.3, 0.3}};
  EXPECT_EQ(posit(tetra, line, PositOptions(), &res, &ws), PositStatus::ImageDegenerate);
  expect_finite(res);
}

TEST(Posit, PointBehindTheCameraIsReported) {
  // A large object around the camera: one of its points is behind it (Z < 0),
  // the others in front. Its projection x/Z is a valid-looking image point.
  const std::vector<cv::Point3d> model = {{-0.3, -0.2, 0.0}, {0.3, -0.2, 0.1}, {0.0, 0.3, 0.2},
                                          {0.1, 0.1, -1.2},  {-0.2, 0.2, 0.4}, {0.2, 0.0, -0.3}};
  const cv::Matx33d r = active({0.1, -0.2, 0.05});
  const cv::Vec3d t(0.0, 0.0, 1.0);
  double min_z = 1e9;
  for (const auto &m : model) min_z = std::min(min_z, (r * cv::Vec3d(m) + t)[2]);
  ASSERT_LT(min_z, 0.0);
  PositWorkspace ws;
  PositResult res;
  const PositStatus s = posit(model, normalized(model, r, t), PositOptions(), &res, &ws);
  expect_finite(res);
  EXPECT_NE(s, PositStatus::Ok) << "min depth " << res.min_depth_m;
}

TEST(Posit, NoisyCubeStaysClose) {
  const Cube cube;
  std::mt19937 rng(7);
  PositWorkspace ws;
  PositResult res;
  const double fx = cube.k(0, 0), cx = cube.k(0, 2), cy = cube.k(1, 2);
  double worst_deg = 0, worst_pct = 0;
  for (int frame = 0; frame < 60; ++frame) {
    const auto truth = cube.truth(frame);
    std::vector<cv::Point2d> img;
    for (const auto &p : cube.image_px(frame, 1.0, &rng))
      img.emplace_back((p.x - cx) / fx, (p.y - cy) / fx);
    ASSERT_EQ(posit(cube.file.model_points_m, img, PositOptions(), &res, &ws), PositStatus::Ok);
    worst_deg = std::max(worst_deg, rotation_error_deg(res.rotation, truth.rotation));
    worst_pct = std::max(worst_pct, translation_error_pct(res.translation_m, truth.translation_m));
  }
  RecordProperty("worst_rotation_deg", std::to_string(worst_deg));
  EXPECT_LT(worst_deg, 3.0);
  EXPECT_LT(worst_pct, 3.0);
}
