// finite() and clamp_magnitude(): the checks and the clamp by norm that the
// servo, the gain laws and the pose stage share.
#include "geometry/vec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace haptic {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Finite, EveryEntryMustBeFinite) {
  EXPECT_TRUE(finite(cv::Vec3d(0, -1e308, 1e-308)));
  EXPECT_FALSE(finite(cv::Vec3d(0, kNan, 0)));
  EXPECT_FALSE(finite(cv::Vec3d(0, 0, -kInf)));
  cv::Matx33d m = cv::Matx33d::eye();
  EXPECT_TRUE(finite(m));
  m(2, 1) = kInf;
  EXPECT_FALSE(finite(m));
}

TEST(ClampMagnitude, ShortVectorsPassUnchanged) {
  bool clamped = true;
  const cv::Vec3d v(1, -2, 2);  // |v| = 3
  EXPECT_EQ(clamp_magnitude(v, 3.0, &clamped), v);
  EXPECT_FALSE(clamped);
  EXPECT_EQ(clamp_magnitude(v, 10.0), v);
}

TEST(ClampMagnitude, LongVectorsAreScaledDirectionKept) {
  bool clamped = false;
  const cv::Vec3d v(1e6, -1e6, 0);
  const cv::Vec3d c = clamp_magnitude(v, 6.0, &clamped);
  EXPECT_TRUE(clamped);
  EXPECT_NEAR(cv::norm(c), 6.0, 1e-12);
  EXPECT_NEAR(c[0], -c[1], 1e-12);
  EXPECT_GT(c[0], 0);
  EXPECT_EQ(c[2], 0.0);
}

TEST(ClampMagnitude, NonFiniteOrNoLimitGivesZero) {
  bool clamped = false;
  EXPECT_EQ(clamp_magnitude(cv::Vec3d(kNan, 0, 0), 1.0, &clamped), cv::Vec3d(0, 0, 0));
  EXPECT_TRUE(clamped);
  EXPECT_EQ(clamp_magnitude(cv::Vec3d(0, kInf, 0), 1.0), cv::Vec3d(0, 0, 0));
  EXPECT_EQ(clamp_magnitude(cv::Vec3d(1, 0, 0), 0.0, &clamped), cv::Vec3d(0, 0, 0));
  EXPECT_TRUE(clamped);
  EXPECT_EQ(clamp_magnitude(cv::Vec3d(1, 0, 0), kNan), cv::Vec3d(0, 0, 0));
  // Zero under a zero limit (taumax = 0 with no torque asked) is no clamp.
  EXPECT_EQ(clamp_magnitude(cv::Vec3d(0, 0, 0), 0.0, &clamped), cv::Vec3d(0, 0, 0));
  EXPECT_FALSE(clamped);
}

}  // namespace
}  // namespace haptic
