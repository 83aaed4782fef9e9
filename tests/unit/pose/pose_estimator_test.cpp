// PoseEstimator: every method against the generated cube's truth, with pixel
// noise; degenerate and extreme inputs give a status, never NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "cube_points.h"
#include "pose/pose_estimator.h"

using namespace haptic::pose;
using namespace pose_test;

namespace {

constexpr PoseMethod kMethods[] = {PoseMethod::Posit, PoseMethod::Epnp, PoseMethod::Sqpnp,
                                   PoseMethod::Iterative, PoseMethod::Ippe};

CameraIntrinsics camera_of(const Cube &cube) {
  CameraIntrinsics k;
  k.fx_px = cube.k(0, 0);
  k.fy_px = cube.k(1, 1);
  k.principal_point_px = {cube.k(0, 2), cube.k(1, 2)};
  return k;
}

const PoseEstimate &run(PoseEstimator &est, const std::vector<int> &rows,
                        const std::vector<cv::Point2d> &px) {
  est.begin_frame();
  for (size_t i = 0; i < rows.size(); ++i) est.add_point(rows[i], px[i]);
  return est.estimate();
}

std::vector<int> all_rows(size_t n) {
  std::vector<int> r(n);
  for (size_t i = 0; i < n; ++i) r[i] = int(i);
  return r;
}

void expect_finite(const PoseEstimate &e) {
  EXPECT_TRUE(finite(e.rotation));
  EXPECT_TRUE(finite(e.translation_m));
  EXPECT_TRUE(std::isfinite(e.reprojection_error_px));
  EXPECT_TRUE(std::isfinite(e.min_depth_m));
}

struct Accuracy {
  double mean_deg = 0, max_deg = 0, mean_pct = 0, max_pct = 0;
  int valid = 0, fallbacks = 0;
};

Accuracy cube_accuracy(PoseMethod method, bool refine, double sigma_px, int frames = 60) {
  const Cube cube;
  PoseEstimatorOptions o;
  o.method = method;
  o.refine = refine;
  PoseEstimator est(cube.file.model_points_m, camera_of(cube), o);
  std::mt19937 rng(1234);
  const auto rows = all_rows(cube.file.model_points_m.size());
  Accuracy a;
  for (int f = 0; f < frames; ++f) {
    const auto truth = cube.truth(f);
    const PoseEstimate &e = run(est, rows, cube.image_px(f, sigma_px, &rng));
    expect_finite(e);
    if (!e.valid()) continue;
    ++a.valid;
    a.fallbacks += e.fallback;
    const double deg = rotation_error_deg(e.rotation, truth.rotation);
    const double pct = translation_error_pct(e.translation_m, truth.translation_m);
    a.mean_deg += deg / frames;
    a.mean_pct += pct / frames;
    a.max_deg = std::max(a.max_deg, deg);
    a.max_pct = std::max(a.max_pct, pct);
  }
  return a;
}

}  // namespace

class PerMethod : public ::testing::TestWithParam<PoseMethod> {};

TEST_P(PerMethod, CubeWithPixelNoise) {
  const PoseMethod m = GetParam();
  // (σ px, mean rotation error bound deg, mean translation error bound %)
  struct Case {
    double sigma, deg, pct;
  };
  // Bounds with margin over what was measured (EPnP, the least accurate here,
  // gave 0.90° and 0.36 % at σ = 1 px; the optimum, iterative LM, 0.75° and 0.29 %).
  for (const Case &c :
       {Case{0.0, 1e-5, 1e-5}, Case{0.5, 0.65, 0.3}, Case{1.0, 1.3, 0.6}, Case{2.0, 2.6, 1.2}}) {
    for (const bool refine : {false, true}) {
      const Accuracy a = cube_accuracy(m, refine, c.sigma);
      std::printf(
          "%-9s refine=%d σ=%.1f px: rotation %.4f° (max %.4f), translation %.4f %% (max "
          "%.4f), %d/60 valid, %d fallbacks\n",
          pose_method_name(m), refine, c.sigma, a.mean_deg, a.max_deg, a.mean_pct, a.max_pct,
          a.valid, a.fallbacks);
      EXPECT_EQ(a.valid, 60) << pose_method_name(m) << " σ " << c.sigma;
      EXPECT_LT(a.mean_deg, c.deg) << pose_method_name(m) << " σ " << c.sigma;
      EXPECT_LT(a.mean_pct, c.pct) << pose_method_name(m) << " σ " << c.sigma;
      // The cube's 27 points are not coplanar: only ippe falls back (to SQPnP).
      EXPECT_EQ(a.fallbacks, m == PoseMethod::Ippe ? 60 : 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Pose, PerMethod, ::testing::ValuesIn(kMethods),
                         [](const ::testing::TestParamInfo<PoseMethod> &i) {
                           return std::string(pose_method_name(i.param));
                         });

TEST(PoseEstimator, CoplanarPointsFallBackFromPositAndSuitIppe) {
  const Cube cube;
  const auto truth = cube.truth(5);
  std::mt19937 rng(2);
  const auto px = cube.image_px(5, 0.0, &rng);
  std::vector<int> face;  // the 9 points of one face
  for (size_t i = 0; i < cube.file.model_points_m.size(); ++i)
    if (std::abs(cube.file.model_points_m[i].x - cube.file.model_points_m[0].x) < 1e-12)
      face.push_back(int(i));
  ASSERT_EQ(face.size(), 9u);
  std::vector<cv::Point2d> face_px;
  for (int r : face) face_px.push_back(px[r]);
  for (const PoseMethod m : kMethods) {
    PoseEstimatorOptions o;
    o.method = m;
    PoseEstimator est(cube.file.model_points_m, camera_of(cube), o);
    const PoseEstimate &e = run(est, face, face_px);
    expect_finite(e);
    EXPECT_EQ(e.geometry, PointGeometry::Coplanar);
    ASSERT_TRUE(e.valid()) << pose_method_name(m) << ": " << pose_status_name(e.status);
    // POSIT needs 3D spread, OpenCV 4.6's EPnP and SQPnP are wrong on planes: IPPE.
    const bool falls_back = m != PoseMethod::Iterative && m != PoseMethod::Ippe;
    EXPECT_EQ(e.fallback, falls_back) << pose_method_name(m);
    EXPECT_EQ(e.method_used, falls_back ? PoseMethod::Ippe : m);
    if (m == PoseMethod::Posit) {
      EXPECT_EQ(e.posit_status, PositStatus::Coplanar);
    }
    EXPECT_LT(rotation_error_deg(e.rotation, truth.rotation), 1e-4) << pose_method_name(m);
    EXPECT_LT(translation_error_pct(e.translation_m, truth.translation_m), 1e-4)
        << pose_method_name(m);
  }
}

TEST(PoseEstimator, CollinearCoincidentAndTooFewGiveAStatus) {
  const Cube cube;
  std::mt19937 rng(2);
  const auto px = cube.image_px(0, 0.0, &rng);
  // The cube's points plus five on one line through it (a model edge, say).
  std::vector<cv::Point3d> m = cube.file.model_points_m;
  std::vector<int> line;
  std::vector<cv::Point2d> lp;
  const auto truth = cube.truth(0);
  for (int i = 0; i < 5; ++i) {
    line.push_back(int(m.size()));
    m.emplace_back(-0.04 + 0.02 * i, 0.01 * i, 0.03);
    lp.push_back(project(cube.k, truth.rotation, truth.translation_m, m.back()));
  }
  for (const PoseMethod meth : kMethods) {
    PoseEstimatorOptions o;
    o.method = meth;
    PoseEstimator est(m, camera_of(cube), o);
    // < 4 points, including none at all.
    for (int n : {0, 1, 3}) {
      const auto rows = all_rows(size_t(n));
      const PoseEstimate &e = run(est, rows, {px.begin(), px.begin() + n});
      EXPECT_EQ(e.status, PoseStatus::TooFewPoints);
      EXPECT_EQ(e.n_points, n);
      expect_finite(e);
    }
    {
      const PoseEstimate &e = run(est, line, lp);
      EXPECT_EQ(e.status, PoseStatus::Collinear) << pose_method_name(meth);
      expect_finite(e);
    }
    // A model with coincident points (only through the constructor: the file reader refuses it).
    PoseEstimator same(std::vector<cv::Point3d>(5, cv::Point3d(0.1, 0.1, 0.1)), camera_of(cube), o);
    const PoseEstimate &e = run(same, all_rows(5), {px.begin(), px.begin() + 5});
    EXPECT_EQ(e.status, PoseStatus::Coincident);
    expect_finite(e);
  }
}

TEST(PoseEstimator, AddPointRefusesBadRowsDuplicatesAndNaN) {
  const Cube cube;
  PoseEstimator est(cube.file.model_points_m, camera_of(cube), PoseEstimatorOptions());
  est.begin_frame();
  EXPECT_TRUE(est.add_point(0, {100, 100}));
  EXPECT_FALSE(est.add_point(0, {101, 100}));  // duplicate id
  EXPECT_FALSE(est.add_point(-1, {100, 100}));
  EXPECT_FALSE(est.add_point(int(cube.file.model_points_m.size()), {100, 100}));
  EXPECT_FALSE(est.add_point(1, {std::nan(""), 100}));
  EXPECT_FALSE(est.add_point(2, {100, INFINITY}));
  EXPECT_TRUE(est.add_point(1, {120, 100}));
  EXPECT_EQ(est.estimate().n_points, 2);
  est.begin_frame();  // a new frame forgets the ids
  EXPECT_TRUE(est.add_point(0, {100, 100}));
}

TEST(PoseEstimator, PointsLostOneByOneDownToFour) {
  // Tracks get lost; the pose stays right until fewer than 4 remain.
  const Cube cube;
  std::mt19937 rng(9);
  for (const PoseMethod meth : kMethods) {
    PoseEstimatorOptions o;
    o.method = meth;
    // The same frame again and again: P4P's other solution is not a jump to refuse here.
    o.max_rotation_jump_rad = 0.0;
    PoseEstimator est(cube.file.model_points_m, camera_of(cube), o);
    const auto truth = cube.truth(20);
    const auto px = cube.image_px(20, 0.0, &rng);
    auto rows = all_rows(px.size());
    std::vector<cv::Point2d> p = px;
    std::mt19937 pick(meth == PoseMethod::Posit ? 1 : 2);
    while (!rows.empty()) {
      const PoseEstimate &e = run(est, rows, p);
      expect_finite(e);
      if (rows.size() < 4) {
        EXPECT_EQ(e.status, PoseStatus::TooFewPoints);
      } else if (e.geometry == PointGeometry::General || e.geometry == PointGeometry::Coplanar) {
        // 4 and 5 points: P4P/P5P can be ambiguous for the non-global methods.
        if (rows.size() >= 6 || meth == PoseMethod::Posit || meth == PoseMethod::Sqpnp) {
          EXPECT_TRUE(e.valid()) << pose_method_name(meth) << " with " << rows.size() << ": "
                                 << pose_status_name(e.status);
          if (e.valid() && rows.size() >= 6) {
            EXPECT_LT(rotation_error_deg(e.rotation, truth.rotation), 1e-3)
                << pose_method_name(meth) << " with " << rows.size() << " points";
          }
        }
      }
      const size_t k = pick() % rows.size();
      rows.erase(rows.begin() + long(k));
      p.erase(p.begin() + long(k));
    }
  }
}

TEST(PoseEstimator, PointBehindTheCameraIsNeverAValidPose) {
  // A big object around the camera, one point behind it.
  const std::vector<cv::Point3d> model = {{-0.3, -0.2, 0.0}, {0.3, -0.2, 0.1}, {0.0, 0.3, 0.2},
                                          {0.1, 0.1, -1.2},  {-0.2, 0.2, 0.4}, {0.2, 0.0, -0.3},
                                          {0.25, 0.25, 0.3}};
  cv::Matx33d r;
  cv::Rodrigues(cv::Vec3d(0.1, -0.2, 0.05), r);
  const cv::Vec3d t(0.0, 0.0, 1.0);
  CameraIntrinsics k;
  k.fx_px = k.fy_px = 500;
  k.principal_point_px = {320, 240};
  std::vector<cv::Point2d> px;
  for (const auto &m : model) px.push_back(project(k.matrix(), r, t, m));
  for (const PoseMethod meth : kMethods) {
    PoseEstimatorOptions o;
    o.method = meth;
    PoseEstimator est(model, k, o);
    const PoseEstimate &e = run(est, all_rows(model.size()), px);
    expect_finite(e);
    if (e.valid()) {  // a different pose with every point in front is acceptable
      EXPECT_GT(e.min_depth_m, 0.0);
    } else
      EXPECT_TRUE(e.status == PoseStatus::BehindCamera || e.status == PoseStatus::SolverFailed)
          << pose_status_name(e.status);
    std::printf("%-9s behind camera: %s, min depth %.3f m\n", pose_method_name(meth),
                pose_status_name(e.status), e.min_depth_m);
  }
}

TEST(PoseEstimator, VeryFarAndVeryNear) {
  const Cube cube;
  const auto truth = cube.truth(0);
  const CameraIntrinsics k = camera_of(cube);
  // Distances from the cube centre: the near one has the cube's nearest
  // corner 1.4 cm from the camera, the far one makes it 0.3 px wide.
  for (const double z : {0.1, 0.15, 0.3, 3.0, 30.0, 200.0}) {
    const cv::Vec3d t(0.01 * z, -0.005 * z, z);
    std::vector<cv::Point2d> px;
    for (const auto &m : cube.file.model_points_m)
      px.push_back(project(k.matrix(), truth.rotation, t, m));
    for (const PoseMethod meth : kMethods) {
      PoseEstimatorOptions o;
      o.method = meth;
      PoseEstimator est(cube.file.model_points_m, k, o);
      const PoseEstimate &e = run(est, all_rows(px.size()), px);
      expect_finite(e);
      ASSERT_TRUE(e.valid()) << pose_method_name(meth) << " z " << z << ": "
                             << pose_status_name(e.status);
      const double deg = rotation_error_deg(e.rotation, truth.rotation);
      const double pct = translation_error_pct(e.translation_m, t);
      std::printf("%-9s z=%6.2f m: rotation %.2e°, translation %.2e %%, fallback %d (%s)\n",
                  pose_method_name(meth), z, deg, pct, e.fallback,
                  posit_status_name(e.posit_status));
      // Without noise every method is exact; far away rotation is barely observable
      // (the cube is under a pixel), so only at z ≤ 30 m.
      if (z <= 30.0) {
        EXPECT_LT(deg, 0.01) << pose_method_name(meth) << " z " << z;
      }
      EXPECT_LT(pct, 0.01) << pose_method_name(meth) << " z " << z;
    }
  }
}

TEST(PoseEstimator, RefineDoesNotMakeItWorse) {
  for (const PoseMethod m : kMethods) {
    const Accuracy plain = cube_accuracy(m, false, 1.0, 30);
    const Accuracy refined = cube_accuracy(m, true, 1.0, 30);
    EXPECT_LE(refined.mean_deg, plain.mean_deg * 1.05 + 1e-6) << pose_method_name(m);
  }
}
