// The pose's outlier gate and its temporal continuity (src/pose/README.md,
// "Outliers, continuity"): injected outlier tracks are rejected and the pose
// stays right; a planar model over a long generated clip with pixel noise
// never flips to IPPE's mirror solution; a sudden jump is refused, then
// accepted when it persists.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "cube_points.h"
#include "pose/pose_estimator.h"

using namespace haptic::pose;
using namespace pose_test;

namespace {

CameraIntrinsics camera_of(const cv::Matx33d &k) {
  CameraIntrinsics c;
  c.fx_px = k(0, 0);
  c.fy_px = k(1, 1);
  c.principal_point_px = {k(0, 2), k(1, 2)};
  return c;
}

cv::Matx33d rot(double rx, double ry, double rz) {
  cv::Matx33d r;
  cv::Rodrigues(cv::Vec3d(rx, 0, 0), r);
  cv::Matx33d a, b;
  cv::Rodrigues(cv::Vec3d(0, ry, 0), a);
  cv::Rodrigues(cv::Vec3d(0, 0, rz), b);
  return b * a * r;
}

}  // namespace

TEST(Outliers, InjectedOutlierTracksAreRejectedAndThePoseStaysRight) {
  const Cube cube;
  for (const PoseMethod meth :
       {PoseMethod::Posit, PoseMethod::Sqpnp, PoseMethod::Iterative, PoseMethod::Epnp}) {
    for (const int n_bad : {3, 10}) {  // 11 % and 37 % of the 27 points
      std::mt19937 rng(7 + n_bad);
      PoseEstimatorOptions o;
      o.method = meth;
      PoseEstimator est(cube.file.model_points_m, camera_of(cube.k), o);
      PoseEstimatorOptions og = o;  // the same method on the good points alone
      og.max_residual_px = 0.0;
      PoseEstimator good(cube.file.model_points_m, camera_of(cube.k), og);
      std::uniform_real_distribution<double> off(15.0, 60.0), sign(-1.0, 1.0);
      for (int f = 10; f < 20; ++f) {
        std::vector<cv::Point2d> px = cube.image_px(f, 0.5, &rng);
        std::vector<int> bad;
        for (int i = 0; i < n_bad; ++i) {
          const int row = int((7 * i + f) % px.size());
          if (std::find(bad.begin(), bad.end(), row) != bad.end()) continue;
          bad.push_back(row);
          px[size_t(row)] += cv::Point2d(off(rng) * (sign(rng) < 0 ? -1 : 1), off(rng));
        }
        est.begin_frame();
        for (size_t i = 0; i < px.size(); ++i) est.add_point(int(i), px[i]);
        const PoseEstimate &e = est.estimate();
        ASSERT_TRUE(e.valid()) << pose_method_name(meth) << " " << n_bad << ": "
                               << pose_status_name(e.status);
        const auto truth = cube.truth(f);
        EXPECT_LT(rotation_error_deg(e.rotation, truth.rotation), 1.5)
            << pose_method_name(meth) << " " << n_bad << " frame " << f;
        // As good as the method on the good points alone (σ = 0.5 px: ~0.5°).
        const cv::Matx33d r = e.rotation;
        good.begin_frame();
        for (size_t i = 0; i < px.size(); ++i)
          if (std::find(bad.begin(), bad.end(), int(i)) == bad.end()) good.add_point(int(i), px[i]);
        const PoseEstimate &g = good.estimate();
        ASSERT_TRUE(g.valid());
        EXPECT_LT(rotation_error_deg(r, g.rotation), 0.05)
            << pose_method_name(meth) << " " << n_bad << " frame " << f;
        EXPECT_EQ(e.n_rejected, int(bad.size())) << pose_method_name(meth) << " frame " << f;
        EXPECT_LE(e.max_residual_px, e.gate_px);
        EXPECT_LE(e.gate_px, o.max_residual_px);
        for (size_t row = 0; row < px.size(); ++row) {
          const bool is_bad = std::find(bad.begin(), bad.end(), int(row)) != bad.end();
          EXPECT_EQ(est.rejected(int(row)), is_bad) << "row " << row << " frame " << f;
          if (is_bad) {
            EXPECT_GT(est.residual_px(int(row)), 10.0);
          }
        }
        EXPECT_NEAR(e.inlier_ratio(), double(px.size() - bad.size()) / double(px.size()), 1e-9);
      }
    }
  }
}

TEST(Outliers, NoGateKeepsEveryPoint) {
  const Cube cube;
  std::mt19937 rng(1);
  PoseEstimatorOptions o;
  o.method = PoseMethod::Sqpnp;
  o.max_residual_px = 0.0;
  PoseEstimator est(cube.file.model_points_m, camera_of(cube.k), o);
  std::vector<cv::Point2d> px = cube.image_px(5, 0.0, &rng);
  px[3] += cv::Point2d(40, 0);
  est.begin_frame();
  for (size_t i = 0; i < px.size(); ++i) est.add_point(int(i), px[i]);
  const PoseEstimate &e = est.estimate();
  ASSERT_TRUE(e.valid());
  EXPECT_EQ(e.n_rejected, 0);
  EXPECT_GT(rotation_error_deg(e.rotation, cube.truth(5).rotation), 0.5);  // pulled by it
}

// A 6 cm planar target (5×5 points) turning ±40° about x and y and
// drifting at 0.6 m, 1800 frames (60 s at 30 fps), σ = 1 px.
TEST(Continuity, CoplanarModelNeverFlipsOverALongClip) {
  std::vector<cv::Point3d> model;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) model.emplace_back(0.015 * (i - 2), 0.015 * (j - 2), 0.0);
  const cv::Matx33d k(576, 0, 319.5, 0, 576, 239.5, 0, 0, 1);
  const int frames = 1800;
  for (const PoseMethod meth : {PoseMethod::Ippe, PoseMethod::Posit, PoseMethod::Sqpnp}) {
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 1.0);
    PoseEstimatorOptions o;
    o.method = meth;
    PoseEstimator est(model, camera_of(k), o);
    int worst_frame = -1, not_valid = 0, lowest_error_flips = 0, run = 0, longest = 0, over = 0;
    double worst = 0.0;
    std::vector<cv::Point2d> px(model.size());
    for (int f = 0; f < frames; ++f) {
      const double t = f / 30.0;
      const cv::Matx33d r =
          rot(0.7 * std::sin(0.7 * t), 0.7 * std::sin(0.43 * t + 1.0), 0.3 * std::sin(0.2 * t));
      const cv::Vec3d tr(0.04 * std::sin(0.3 * t), 0.03 * std::cos(0.5 * t), 0.6);
      for (size_t i = 0; i < model.size(); ++i)
        px[i] = project(k, r, tr, model[i]) + cv::Point2d(noise(rng), noise(rng));
      est.begin_frame();
      for (size_t i = 0; i < model.size(); ++i) est.add_point(int(i), px[i]);
      const PoseEstimate &e = est.estimate();
      const double err = e.valid() ? rotation_error_deg(e.rotation, r) : 0.0;
      if (!e.valid()) ++not_valid;
      if (err > worst) worst = err, worst_frame = f;
      run = err > 15.0 ? run + 1 : 0;
      longest = std::max(longest, run);
      over += err > 15.0;
      if (meth == PoseMethod::Ippe) {
        // What taking IPPE's lower-error solution alone would have done.
        std::vector<cv::Mat> rv, tv;
        cv::Mat errs;
        const int n = cv::solvePnPGeneric(model, px, k, cv::noArray(), rv, tv, false,
                                          cv::SOLVEPNP_IPPE, cv::noArray(), cv::noArray(), errs);
        int best = 0;
        for (int i = 1; i < n; ++i)
          if (errs.at<double>(i) < errs.at<double>(best)) best = i;
        cv::Matx33d rb;
        cv::Rodrigues(rv[size_t(best)], rb);
        lowest_error_flips += rotation_error_deg(rb, r) > 20.0;
      }
    }
    // Through a fronto-parallel view the two solutions cross and, with 1 px
    // of noise on a 6 cm target, cannot be told apart for a few frames: the
    // mirror may be taken there (errors up to ~35°), never for longer than
    // 10 frames (1/3 s) and never kept, where the lower-error choice alone
    // flips back and forth all through the clip.
    std::printf(
        "%-6s: worst %.1f°, %d of %d frames over 15° (longest %d), %d refused; IPPE's "
        "lower-error candidate alone: %d flips\n",
        pose_method_name(meth), worst, over, frames, longest, not_valid, lowest_error_flips);
    EXPECT_LE(longest, 10) << pose_method_name(meth);
    EXPECT_LT(over, frames / 50) << pose_method_name(meth);
    EXPECT_LT(worst, 45.0) << pose_method_name(meth) << ": worst at frame " << worst_frame << ", "
                           << lowest_error_flips << " flips of the lowest-error choice, "
                           << not_valid << " refused, " << over << " over 15°, longest " << longest;
    EXPECT_LT(not_valid, frames / 100) << pose_method_name(meth);
    if (meth == PoseMethod::Ippe) {
      EXPECT_GT(lowest_error_flips, 10);  // the clip is ambiguous
    }
  }
}

// A face of 5×5 points swinging ±34° about an axis near y, so that it
// crosses the fronto-parallel view (where IPPE's two solutions meet) twice
// per swing, with σ = 1 px. Per clip: the worst rotation error (deg), the
// frames over 15° and the longest run of them, the refused frames, and what
// the candidates allowed: the worst over frames of the better candidate's
// error, and the frames where IPPE's lower-error candidate is over 15° off.
struct Face {
  double edge_m, distance_m;
};

struct CrossingResult {
  double worst_deg = 0, floor_deg = 0;
  int over_15 = 0, longest = 0, not_valid = 0, crossings = 0, lowest_error_over_15 = 0;
};

CrossingResult run_crossing(const Face &face, PoseMethod method, double swing_hz, unsigned seed,
                            int frames) {
  std::vector<cv::Point3d> model;
  const double step = face.edge_m / 4;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) model.emplace_back(step * (i - 2), step * (j - 2), 0.0);
  const cv::Matx33d k(576, 0, 319.5, 0, 576, 239.5, 0, 0, 1);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  PoseEstimatorOptions o;
  o.method = method;
  PoseEstimator est(model, camera_of(k), o);
  CrossingResult out;
  std::vector<cv::Point2d> px(model.size());
  std::vector<cv::Mat> rv, tv;
  cv::Mat errs;
  double previous_ty = 0;
  int run = 0;
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;
    const double ty = 0.6 * std::sin(2 * kPi * swing_hz * t + 0.3);
    const cv::Matx33d r = rot(0.08 * std::sin(0.9 * t + 0.1 * seed), ty, 0.1);
    if (f > 0 && (ty > 0) != (previous_ty > 0)) ++out.crossings;
    previous_ty = ty;
    const cv::Vec3d tr(0.02 * std::sin(0.3 * t), 0.01, face.distance_m);
    for (size_t i = 0; i < model.size(); ++i)
      px[i] = project(k, r, tr, model[i]) + cv::Point2d(noise(rng), noise(rng));
    est.begin_frame();
    for (size_t i = 0; i < model.size(); ++i) est.add_point(int(i), px[i]);
    const PoseEstimate &e = est.estimate();
    const int n = cv::solvePnPGeneric(model, px, k, cv::noArray(), rv, tv, false, cv::SOLVEPNP_IPPE,
                                      cv::noArray(), cv::noArray(), errs);
    double better = 1e9;
    int lowest = 0;
    for (int i = 0; i < n; ++i) {
      cv::Matx33d ri;
      cv::Rodrigues(rv[size_t(i)], ri);
      better = std::min(better, rotation_error_deg(ri, r));
      if (errs.at<double>(i) < errs.at<double>(lowest)) lowest = i;
    }
    cv::Matx33d rl;
    cv::Rodrigues(rv[size_t(lowest)], rl);
    out.lowest_error_over_15 += rotation_error_deg(rl, r) > 15.0;
    out.floor_deg = std::max(out.floor_deg, better);
    if (!e.valid()) {
      ++out.not_valid;
      continue;
    }
    const double err = rotation_error_deg(e.rotation, r);
    out.worst_deg = std::max(out.worst_deg, err);
    out.over_15 += err > 15.0;
    run = err > 15.0 ? run + 1 : 0;
    out.longest = std::max(out.longest, run);
  }
  return out;
}

// The cube's face (10 cm at 0.45 m, 128 px wide): there the better of IPPE's
// two candidates is never more than ~11° off, so which one is taken decides
// whether a frame is over 15°. 20 s per clip, a slow and a fast swing
// (1.2 and 2.2 °/frame through the crossing), five noise seeds.
TEST(Continuity, AFaceCrossingFrontoParallelStaysWithin15Degrees) {
  const Face face{0.10, 0.45};
  for (const PoseMethod meth : {PoseMethod::Ippe, PoseMethod::Posit, PoseMethod::Iterative}) {
    for (const double hz : {0.1, 0.3}) {
      double worst = 0;
      for (unsigned seed = 1; seed <= 5; ++seed) {
        const CrossingResult c = run_crossing(face, meth, hz, seed, 600);
        const std::string what = std::string(pose_method_name(meth)) + " at " + std::to_string(hz) +
                                 " Hz, seed " + std::to_string(seed);
        EXPECT_EQ(c.crossings, int(hz * 40)) << what;
        EXPECT_LT(c.floor_deg, 12.0) << what;  // the candidates allow it
        EXPECT_EQ(c.over_15, 0) << what << ": worst " << c.worst_deg << "°";
        EXPECT_EQ(c.not_valid, 0) << what;
        worst = std::max(worst, c.worst_deg);
      }
      std::printf("%-9s %.1f Hz: worst %.1f° over 5 seeds\n", pose_method_name(meth), hz, worst);
    }
  }
}

// A smaller face (6 cm at 0.6 m, 58 px): the better candidate itself is up
// to ~17° off near the crossing, so frames over 15° remain; what must not
// happen is staying on the mirror (the iterative method did, from the last
// pose, for hundreds of frames).
TEST(Continuity, ASmallFaceNeverStaysOnTheMirror) {
  const Face face{0.06, 0.6};
  for (const PoseMethod meth : {PoseMethod::Ippe, PoseMethod::Iterative}) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const CrossingResult c = run_crossing(face, meth, 0.1, seed, 600);
      EXPECT_LE(c.longest, 15) << pose_method_name(meth) << " seed " << seed;
      EXPECT_LT(c.worst_deg, 40.0) << pose_method_name(meth) << " seed " << seed;
      EXPECT_LT(c.over_15, 40) << pose_method_name(meth) << " seed " << seed;
      // There IPPE's lower-error candidate alone is wrong more often.
      EXPECT_GT(c.lowest_error_over_15, c.over_15) << pose_method_name(meth) << " seed " << seed;
      std::printf(
          "%-9s seed %u: worst %.1f°, %d frames over 15° (longest %d), better candidate "
          "≤ %.1f°, lower-error candidate %d frames over 15°\n",
          pose_method_name(meth), seed, c.worst_deg, c.over_15, c.longest, c.floor_deg,
          c.lowest_error_over_15);
    }
  }
}

TEST(Continuity, AJumpIsRefusedThenAcceptedWhenItPersists) {
  const Cube cube;
  std::mt19937 rng(2);
  PoseEstimatorOptions o;
  o.method = PoseMethod::Sqpnp;
  PoseEstimator est(cube.file.model_points_m, camera_of(cube.k), o);
  const auto feed = [&](const cv::Matx33d &r, const cv::Vec3d &t) -> const PoseEstimate & {
    est.begin_frame();
    for (size_t i = 0; i < cube.file.model_points_m.size(); ++i)
      est.add_point(int(i), project(cube.k, r, t, cube.file.model_points_m[i]));
    return est.estimate();
  };
  const auto truth = cube.truth(0);
  ASSERT_TRUE(feed(truth.rotation, truth.translation_m).valid());
  const cv::Matx33d turned = rot(0.0, 0.0, 0.6) * truth.rotation;  // 34° in one frame
  for (int i = 1; i < o.jump_relock_frames; ++i) {
    const PoseEstimate &e = feed(turned, truth.translation_m);
    EXPECT_EQ(e.status, PoseStatus::Jumped) << i;
    EXPECT_NEAR(e.rotation_jump_rad, 0.6, 1e-3);
  }
  const PoseEstimate &e = feed(turned, truth.translation_m);  // it persists: the object did turn
  ASSERT_TRUE(e.valid());
  EXPECT_LT(rotation_error_deg(e.rotation, turned), 1e-3);
  const PoseEstimate &small = feed(rot(0.0, 0.0, 0.1) * turned, truth.translation_m);
  EXPECT_TRUE(small.valid());  // 5.7°: motion, not a jump
}
