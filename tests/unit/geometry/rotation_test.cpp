// Rotations written once (src/geometry/rotation.h): exp and log round trips
// near 0 and near π, against OpenCV's Rodrigues, the nearest rotation of
// matrices that are not orthonormal, and non-finite input.
#include "geometry/rotation.h"

#include "geometry/vec.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <limits>
#include <random>

namespace haptic {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

double orthonormality_error(const cv::Matx33d &r) {
  return cv::norm(r * r.t() - cv::Matx33d::eye());
}

cv::Vec3d unit(const cv::Vec3d &v) {
  return v / cv::norm(v);
}

TEST(Rotation, ExpAndLogRoundTrip) {
  for (const cv::Vec3d &w : {cv::Vec3d(0, 0, 0), cv::Vec3d(1e-9, 0, 0), cv::Vec3d(0.3, -0.2, 0.1),
                             cv::Vec3d(0, 3.0, 0), cv::Vec3d(0, 0, kPi - 1e-9)}) {
    const cv::Matx33d r = rotation_exp(w);
    EXPECT_LT(orthonormality_error(r), 1e-12);
    EXPECT_LT(cv::norm(rotation_log(r) - w), 1e-6) << w;
  }
}

TEST(Rotation, ExpMatchesOpenCvRodrigues) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> angle(0, kPi);
  for (int k = 0; k < 300; ++k) {
    const cv::Vec3d w = unit(cv::Vec3d(n(rng), n(rng), n(rng))) * angle(rng);
    cv::Matx33d expected;
    cv::Rodrigues(w, expected);
    EXPECT_LT(cv::norm(rotation_exp(w) - expected), 1e-14) << w;
  }
}

TEST(Rotation, RoundTripNearZeroKeepsEveryDigit) {
  // The series below 1e-4 rad and atan2 in the log keep small steps (the pose
  // solver's, the simulator's 0.1 ms ones) exact to rounding, relative to
  // their own size.
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  for (const double angle : {1e-15, 1e-12, 1e-9, 1e-6, 9.9e-5, 1e-4, 1.01e-4, 1e-3}) {
    for (int k = 0; k < 20; ++k) {
      const cv::Vec3d w = unit(cv::Vec3d(n(rng), n(rng), n(rng))) * angle;
      const cv::Matx33d r = rotation_exp(w);
      EXPECT_LT(orthonormality_error(r), 1e-15) << angle;
      EXPECT_LT(cv::norm(rotation_log(r) - w), 1e-12 * angle) << angle;
    }
  }
  EXPECT_EQ(rotation_log(cv::Matx33d::eye()), cv::Vec3d(0, 0, 0));
  EXPECT_EQ(rotation_exp(cv::Vec3d(0, 0, 0)), cv::Matx33d::eye());
}

TEST(Rotation, RoundTripNearPiKeepsTheAxis) {
  // Near π the skew part of R vanishes; the axis comes from the symmetric
  // part. exp(log(R)) must give R back, and the vector must be w or, at π
  // itself, −w (the same rotation).
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1);
  for (const double gap : {1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 0.0}) {
    for (int k = 0; k < 20; ++k) {
      const cv::Vec3d axis = unit(cv::Vec3d(n(rng), n(rng), n(rng)));
      const cv::Vec3d w = axis * (kPi - gap);
      const cv::Matx33d r = rotation_exp(w);
      const cv::Vec3d back = rotation_log(r);
      ASSERT_TRUE(finite(back)) << gap;
      EXPECT_NEAR(cv::norm(back), kPi - gap, 1e-9) << gap;
      EXPECT_LT(cv::norm(rotation_exp(back) - r), 1e-12) << gap;
      const double miss = std::min(cv::norm(back - w), cv::norm(back + w));
      EXPECT_LT(miss, 1e-7) << gap;
      if (gap >= 1e-6) {
        EXPECT_LT(cv::norm(back - w), 1e-7) << gap;  // the sign too
      }
    }
  }
  // Half turns about the axes, where the diagonal picks the axis.
  for (int i = 0; i < 3; ++i) {
    cv::Vec3d w(0, 0, 0);
    w[i] = kPi;
    const cv::Vec3d back = rotation_log(rotation_exp(w));
    EXPECT_NEAR(std::abs(back[i]), kPi, 1e-12);
    EXPECT_NEAR(cv::norm(back), kPi, 1e-12);
  }
}

TEST(Rotation, NonFiniteInputIsNeverASilentRotation) {
  EXPECT_FALSE(finite(rotation_exp(cv::Vec3d(kNan, 0, 0))));
  EXPECT_FALSE(finite(rotation_exp(cv::Vec3d(0, std::numeric_limits<double>::infinity(), 0))));
  cv::Matx33d r = rotation_exp(cv::Vec3d(0.1, 0.2, 0.3));
  r(1, 2) = kNan;
  EXPECT_FALSE(finite(rotation_log(r)));
  cv::Matx33d out = cv::Matx33d::eye() * 7;
  EXPECT_FALSE(nearest_rotation(r, &out));
  EXPECT_EQ(out, cv::Matx33d::eye() * 7);  // left alone
}

TEST(NearestRotation, RotationsComeBackUnchanged) {
  std::mt19937 rng(13);
  std::normal_distribution<double> n(0, 1);
  for (int k = 0; k < 100; ++k) {
    const cv::Matx33d r = rotation_exp(cv::Vec3d(n(rng), n(rng), n(rng)));
    cv::Matx33d out;
    ASSERT_TRUE(nearest_rotation(r, &out));
    EXPECT_LT(cv::norm(out - r), 1e-14);
  }
}

TEST(NearestRotation, IsThePolarFactorOfADriftedMatrix) {
  // m = R·P with P symmetric positive definite has R as its polar factor,
  // the nearest rotation in the Frobenius norm. Gram-Schmidt on the columns
  // (the copy this replaced in the SPIDAR-G kinematics) keeps column 0 and
  // misses R by the size of the drift; the polar factor does not.
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0, 1);
  for (const double drift : {1e-12, 1e-6, 1e-3, 0.1}) {
    for (int k = 0; k < 20; ++k) {
      const cv::Matx33d r = rotation_exp(cv::Vec3d(n(rng), n(rng), n(rng)));
      cv::Matx33d s;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j <= i; ++j) s(i, j) = s(j, i) = drift * n(rng);
      const cv::Matx33d m = r * (cv::Matx33d::eye() + s);
      cv::Matx33d out;
      ASSERT_TRUE(nearest_rotation(m, &out)) << drift;
      EXPECT_LT(orthonormality_error(out), 1e-13) << drift;
      EXPECT_NEAR(cv::determinant(out), 1.0, 1e-13) << drift;
      EXPECT_LT(cv::norm(out - r), 1e-12) << drift;
    }
  }
}

TEST(NearestRotation, ReflectionsAndDegenerateMatrices) {
  cv::Matx33d out;
  // A reflection comes back as the nearest proper rotation (through the SVD).
  ASSERT_TRUE(nearest_rotation(cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, -1), &out));
  EXPECT_NEAR(cv::determinant(out), 1.0, 1e-12);
  EXPECT_LT(orthonormality_error(out), 1e-12);
  // Rank 2 still has a nearest rotation; rank 1 and 0 do not.
  ASSERT_TRUE(nearest_rotation(cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, 0), &out));
  EXPECT_LT(cv::norm(out - cv::Matx33d::eye()), 1e-12);
  EXPECT_FALSE(nearest_rotation(cv::Matx33d(1, 0, 0, 0, 0, 0, 0, 0, 0), &out));
  EXPECT_FALSE(nearest_rotation(cv::Matx33d::zeros(), &out));
}

}  // namespace
}  // namespace haptic
