// The thesis's Euler angles, eq. (16)-(31), and the rotation helpers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>

#include "cube_points.h"
#include "pose/euler.h"

using namespace haptic::pose;
using pose_test::kPi;

namespace {

cv::Matx33d active(const cv::Vec3d &rvec) {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  return r;
}

double max_abs_diff(const cv::Matx33d &a, const cv::Matx33d &b) {
  double m = 0;
  for (int i = 0; i < 9; ++i) m = std::max(m, std::abs(a.val[i] - b.val[i]));
  return m;
}

}  // namespace

TEST(Euler, EntriesTheAnglesAreReadFromMatchEq22) {
  const double tx = 0.3, ty = -0.4, tz = 1.1;
  const double a = std::cos(tx), b = std::sin(tx), c = std::cos(ty), d = std::sin(ty),
               e = std::cos(tz), f = std::sin(tz);
  const cv::Matx33d r = rotation_from_euler({tx, ty, tz});
  EXPECT_NEAR(r(0, 0), c * e, 1e-15);
  EXPECT_NEAR(r(0, 1), a * f + b * d * e, 1e-15);
  EXPECT_NEAR(r(0, 2), b * f - a * d * e, 1e-15);
  // The middle row of eq. (22) as printed has two signs swapped; the product is:
  EXPECT_NEAR(r(1, 0), -c * f, 1e-15);
  EXPECT_NEAR(r(1, 1), a * e - b * d * f, 1e-15);
  EXPECT_NEAR(r(1, 2), b * e + a * d * f, 1e-15);
  EXPECT_NEAR(r(2, 0), d, 1e-15);
  EXPECT_NEAR(r(2, 1), -b * c, 1e-15);
  EXPECT_NEAR(r(2, 2), a * c, 1e-15);
}

TEST(Euler, ElementaryRotationsAreFrameRotations) {
  // eq. (16): Rx(θ) turns vectors by −θ about x.
  EXPECT_LT(max_abs_diff(rotation_from_euler({0.2, 0, 0}), active({-0.2, 0, 0})), 1e-15);
  EXPECT_LT(max_abs_diff(rotation_from_euler({0, 0.2, 0}), active({0, -0.2, 0})), 1e-15);
  EXPECT_LT(max_abs_diff(rotation_from_euler({0, 0, 0.2}), active({0, 0, -0.2})), 1e-15);
}

TEST(Euler, MatchesTheThesisFormulasWhereTheyAreDefined) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.2, 1.2);  // |θ| < 90°: eq. (25)-(31) apply
  for (int k = 0; k < 200; ++k) {
    const cv::Vec3d th(u(rng), u(rng), u(rng));
    const cv::Matx33d r = rotation_from_euler(th);
    const EulerAngles e = euler_from_rotation(r);
    EXPECT_FALSE(e.gimbal_lock);
    const double tx = std::atan(-r(2, 1) / r(2, 2));                // eq. (25)
    const double ty = std::atan(r(2, 0) * std::cos(tx) / r(2, 2));  // eq. (28)
    const double tz = std::atan(-r(1, 0) / r(0, 0));                // eq. (31)
    EXPECT_NEAR(e.theta_rad[0], tx, 1e-12);
    EXPECT_NEAR(e.theta_rad[1], ty, 1e-12);
    EXPECT_NEAR(e.theta_rad[2], tz, 1e-12);
    EXPECT_NEAR(cv::norm(e.theta_rad - th), 0.0, 1e-12);
  }
}

TEST(Euler, RoundTripInEveryQuadrant) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> ux(-kPi, kPi), uy(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int k = 0; k < 1000; ++k) {
    const cv::Vec3d th(ux(rng), uy(rng), ux(rng));
    const cv::Matx33d r = rotation_from_euler(th);
    const EulerAngles e = euler_from_rotation(r);
    EXPECT_LT(max_abs_diff(rotation_from_euler(e.theta_rad), r), 1e-12);
    EXPECT_NEAR(e.theta_rad[1], th[1], 1e-9);
  }
}

TEST(Euler, DenominatorsOfTheThesisAtZeroAreFinite) {
  // r22 = 0 (θx = 90°) and r00 = 0 (θz = 90°): eq. (25) and (31) divide by zero.
  for (const cv::Vec3d &th : {cv::Vec3d(kPi / 2, 0.3, 0.2), cv::Vec3d(0.2, 0.3, kPi / 2),
                              cv::Vec3d(-kPi / 2, -0.3, -kPi / 2), cv::Vec3d(kPi, 0, kPi)}) {
    const cv::Matx33d r = rotation_from_euler(th);
    const EulerAngles e = euler_from_rotation(r);
    ASSERT_TRUE(pose_test::finite(e.theta_rad));
    EXPECT_LT(max_abs_diff(rotation_from_euler(e.theta_rad), r), 1e-12);
  }
}

TEST(Euler, GimbalLockKeepsThetaZAndIsExact) {
  for (const double sign : {1.0, -1.0}) {
    const cv::Vec3d th(0.7, sign * kPi / 2, -0.4);
    const cv::Matx33d r = rotation_from_euler(th);
    const EulerAngles free_angles = euler_from_rotation(r);
    EXPECT_TRUE(free_angles.gimbal_lock);
    ASSERT_TRUE(pose_test::finite(free_angles.theta_rad));
    EXPECT_EQ(free_angles.theta_rad[2], 0.0);
    EXPECT_LT(max_abs_diff(rotation_from_euler(free_angles.theta_rad), r), 1e-12);

    const cv::Vec3d previous(0.69, sign * (kPi / 2 - 0.01), -0.41);
    const EulerAngles hinted = euler_from_rotation(r, &previous);
    EXPECT_TRUE(hinted.gimbal_lock);
    EXPECT_EQ(hinted.theta_rad[2], previous[2]);
    EXPECT_LT(max_abs_diff(rotation_from_euler(hinted.theta_rad), r), 1e-12);
    EXPECT_LT(std::abs(hinted.theta_rad[0] - previous[0]), 0.05);
  }
}

TEST(Euler, ContinuousThroughThetaY90AndThetaZ180) {
  // Turning about y through ±90° and about z through 180°: with the previous
  // angles as a hint every step is small and the matrix is reproduced.
  struct Sweep {
    cv::Vec3d axis;
    double from, to;
  };
  for (const Sweep &s :
       {Sweep{{0, 1, 0}, 1.3, 1.9}, Sweep{{0, 1, 0}, -1.3, -1.9}, Sweep{{0, 0, 1}, 2.9, 3.5},
        Sweep{{0, 0, 1}, -2.9, -3.5}, Sweep{{1, 0, 0}, 2.9, 3.5}}) {
    const cv::Matx33d base = active({0.05, -0.02, 0.03});
    cv::Vec3d previous = euler_from_rotation(active(s.axis * s.from) * base).theta_rad;
    for (int k = 1; k <= 600; ++k) {
      const double angle = s.from + (s.to - s.from) * k / 600.0;
      const cv::Matx33d r = active(s.axis * angle) * base;
      const EulerAngles e = euler_from_rotation(r, &previous);
      ASSERT_TRUE(pose_test::finite(e.theta_rad));
      EXPECT_LT(max_abs_diff(rotation_from_euler(e.theta_rad), r), 1e-9);
      EXPECT_LT(cv::norm(e.theta_rad - previous), 0.05) << "step " << k << " axis " << s.axis;
      previous = e.theta_rad;
    }
  }
}

TEST(Euler, WrapAngleDifference) {
  EXPECT_NEAR(wrap_angle_difference_rad(3.1, -3.1), 6.2 - 2 * kPi, 1e-12);
  EXPECT_NEAR(wrap_angle_difference_rad(-3.1, 3.1), 2 * kPi - 6.2, 1e-12);
  EXPECT_NEAR(wrap_angle_difference_rad(kPi, 0.0), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle_difference_rad(-kPi, 0.0), kPi, 1e-12);  // (−π, π]
  EXPECT_NEAR(wrap_angle_difference_rad(100.0, 0.0), std::remainder(100.0, 2 * kPi), 1e-12);
}

TEST(RotationLog, MatchesRodriguesAndIsStableNearZeroAndPi) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> a(0, kPi - 1e-6);
  for (int k = 0; k < 500; ++k) {
    cv::Vec3d axis(n(rng), n(rng), n(rng));
    axis /= cv::norm(axis);
    const cv::Vec3d w = axis * a(rng);
    EXPECT_LT(cv::norm(rotation_log(active(w)) - w), 1e-9);
  }
  for (const double angle : {0.0, 1e-14, 1e-9, 1e-5, kPi / 2, kPi - 1e-5, kPi - 1e-9, kPi}) {
    cv::Vec3d axis(0.3, -0.5, 0.8);
    axis /= cv::norm(axis);
    const cv::Vec3d w = rotation_log(active(axis * angle));
    ASSERT_TRUE(pose_test::finite(w));
    EXPECT_NEAR(cv::norm(w), angle, 1e-9);
    if (angle > 1e-6 && angle < kPi - 1e-3) {
      EXPECT_LT(cv::norm(w / cv::norm(w) - axis), 1e-9);
    }
    if (angle >= kPi - 1e-3) {  // ±axis: the same rotation at π
      EXPECT_LT(std::min(cv::norm(w / cv::norm(w) - axis), cv::norm(w / cv::norm(w) + axis)), 1e-4);
    }
  }
}

TEST(NearestRotation, ProjectsOntoSO3AndRefusesDegenerate) {
  const cv::Matx33d r = active({0.3, 0.2, -0.1});
  cv::Matx33d noisy = r;
  noisy(0, 1) += 0.01;
  noisy(2, 2) *= 1.02;
  cv::Matx33d out;
  ASSERT_TRUE(nearest_rotation(noisy, &out));
  EXPECT_NEAR(cv::determinant(out), 1.0, 1e-12);
  EXPECT_LT(cv::norm(out * out.t() - cv::Matx33d::eye()), 1e-12);
  EXPECT_LT(max_abs_diff(out, r), 0.02);
  // A reflection comes back as the nearest proper rotation.
  ASSERT_TRUE(nearest_rotation(cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, -1), &out));
  EXPECT_NEAR(cv::determinant(out), 1.0, 1e-12);
  EXPECT_FALSE(nearest_rotation(cv::Matx33d::zeros(), &out));
  EXPECT_FALSE(nearest_rotation(cv::Matx33d(1, 0, 0, 0, 0, 0, 0, 0, 0), &out));
  cv::Matx33d bad = r;
  bad(1, 1) = std::nan("");
  EXPECT_FALSE(nearest_rotation(bad, &out));
}
