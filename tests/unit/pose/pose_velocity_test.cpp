// Linear and angular velocity from poses, eq. (32)-(35): against the cube's
// truth, through θy = ±90° and θz = ±180°, and never NaN (Δt = 0).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "cube_points.h"
#include "pose/euler.h"
#include "pose/pose_velocity.h"

using namespace haptic::pose;
using namespace pose_test;

namespace {

cv::Matx33d active(const cv::Vec3d &rvec) {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  return r;
}

constexpr int64_t kFrameNs = 33333333;  // 30 fps

void expect_finite(const PoseVelocity &v) {
  EXPECT_TRUE(finite(v.linear_m_s));
  EXPECT_TRUE(finite(v.angular_rad_s));
  EXPECT_TRUE(std::isfinite(v.rotation_angle_rad));
}

PoseVelocityOptions mode(AngularVelocityMode m) {
  PoseVelocityOptions o;
  o.angular = m;
  return o;
}

}  // namespace

TEST(PoseVelocity, MatchesTheCubeTruth) {
  const Cube cube;
  PoseVelocityEstimator v;
  for (int f = 0; f < 90; ++f) {
    const auto truth = cube.truth(f);
    const PoseVelocity &out = v.update(truth.rotation, truth.translation_m, cube.scene.pts_ns(f));
    expect_finite(out);
    if (f == 0) {
      EXPECT_EQ(out.status, VelocityStatus::NoPrevious);
      EXPECT_EQ(out.linear_m_s, cv::Vec3d(0, 0, 0));
      continue;
    }
    ASSERT_TRUE(out.valid());
    // The truth is over exactly 1/fps; the PTS are rounded to ns.
    const double dt_ratio = (1e9 / 30.0) / double(out.dt_ns);
    EXPECT_LT(cv::norm(out.linear_m_s - truth.linear_velocity_m_s * dt_ratio), 1e-9);  // eq. (32)
    EXPECT_LT(cv::norm(out.angular_rad_s - truth.angular_velocity_rad_s * dt_ratio), 1e-9);
  }
}

TEST(PoseVelocity, EulerDifferenceAgreesWithRelativeNearIdentity) {
  // Small turns about each camera axis: eq. (34) with the sign of the header
  // gives the same rate as the log map.
  for (const cv::Vec3d &w : {cv::Vec3d(0.5, 0, 0), cv::Vec3d(0, -0.5, 0), cv::Vec3d(0, 0, 0.5),
                             cv::Vec3d(0.2, 0.1, -0.3)}) {
    PoseVelocityEstimator rel(mode(AngularVelocityMode::RelativeRotation));
    PoseVelocityEstimator eul(mode(AngularVelocityMode::EulerDifference));
    for (int k = 0; k < 3; ++k) {
      const cv::Matx33d r = active(w * (k * 1e-3 / 30.0));
      rel.update(r, cv::Vec3d(0, 0, 1), k * kFrameNs);
      eul.update(r, cv::Vec3d(0, 0, 1), k * kFrameNs);
    }
    EXPECT_LT(cv::norm(rel.last().angular_rad_s - w * (1e-3 / 30.0 / (kFrameNs * 1e-9))), 1e-9);
    EXPECT_LT(cv::norm(eul.last().angular_rad_s - rel.last().angular_rad_s), 1e-3 * cv::norm(w))
        << w;
  }
}

// A constant turn about `axis` (camera frame) through a singular orientation
// of the thesis's angles: both modes stay finite and continuous; the relative
// one equals the true rate throughout.
void sweep(const cv::Vec3d &axis_rate_rad_s, const cv::Matx33d &start, int frames,
           bool euler_constant) {
  PoseVelocityEstimator rel(mode(AngularVelocityMode::RelativeRotation));
  PoseVelocityEstimator eul(mode(AngularVelocityMode::EulerDifference));
  cv::Vec3d previous_euler_w;
  double max_euler_step = 0;
  for (int k = 0; k <= frames; ++k) {
    const int64_t t_ns = k * kFrameNs;
    const cv::Matx33d r = active(axis_rate_rad_s * (t_ns * 1e-9)) * start;
    const cv::Vec3d pos(0.01 * k, 0, 0.5);
    const PoseVelocity &a = rel.update(r, pos, t_ns);
    const PoseVelocity &b = eul.update(r, pos, t_ns);
    expect_finite(a);
    expect_finite(b);
    if (k == 0) continue;
    ASSERT_TRUE(a.valid());
    ASSERT_TRUE(b.valid());
    EXPECT_LT(cv::norm(a.angular_rad_s - axis_rate_rad_s), 1e-9) << "frame " << k;
    EXPECT_NEAR(a.linear_m_s[0], 0.01 / (kFrameNs * 1e-9), 1e-9);
    if (euler_constant) {
      EXPECT_LT(cv::norm(b.angular_rad_s - axis_rate_rad_s), 1e-6) << k;
    }
    if (k > 1)
      max_euler_step = std::max(max_euler_step, cv::norm(b.angular_rad_s - previous_euler_w));
    previous_euler_w = b.angular_rad_s;
  }
  // No 2π / Δt jumps (that would be ~190 rad/s at 30 fps).
  EXPECT_LT(max_euler_step, 1.0) << "axis rate " << axis_rate_rad_s;
}

TEST(PoseVelocity, ThetaZThrough180) {
  // Pure turn about the camera's z axis from 170° to 230°: θz wraps at ±180°.
  const cv::Matx33d start = active({0, 0, 170.0 / kDeg});
  sweep(cv::Vec3d(0, 0, 1.0), start, 30, true);
  sweep(cv::Vec3d(0, 0, -1.0), active({0, 0, -170.0 / kDeg}), 30, true);
}

TEST(PoseVelocity, ThetaYThrough90) {
  // Pure turn about y from 80° to 110° and from −80° to −110°: the principal
  // branch of θy stops at 90°; the continuous branch carries on.
  sweep(cv::Vec3d(0, 1.0, 0), active({0, 80.0 / kDeg, 0}), 18, true);
  sweep(cv::Vec3d(0, -1.0, 0), active({0, -80.0 / kDeg, 0}), 18, true);
}

TEST(PoseVelocity, GeneralTurnNearGimbalLockRelativeStaysExact) {
  // Passing close to θy = 90° while also turning about x: the Euler rates
  // swing (that is the method), the relative rotation does not.
  PoseVelocityEstimator rel(mode(AngularVelocityMode::RelativeRotation));
  PoseVelocityEstimator eul(mode(AngularVelocityMode::EulerDifference));
  const cv::Vec3d w(0.3, 1.0, 0.0);
  const cv::Matx33d start = active({0, 70.0 / kDeg, 0});
  for (int k = 0; k <= 40; ++k) {
    const cv::Matx33d r = active(w * (k * kFrameNs * 1e-9)) * start;
    const PoseVelocity &a = rel.update(r, cv::Vec3d(0, 0, 0.5), k * kFrameNs);
    const PoseVelocity &b = eul.update(r, cv::Vec3d(0, 0, 0.5), k * kFrameNs);
    expect_finite(a);
    expect_finite(b);
    if (k > 0) {
      EXPECT_LT(cv::norm(a.angular_rad_s - w), 1e-9);
    }
  }
}

TEST(PoseVelocity, ExactlyAtGimbalLockIsFinite) {
  PoseVelocityEstimator eul(mode(AngularVelocityMode::EulerDifference));
  const cv::Matx33d locked = rotation_from_euler({0.3, kPi / 2, 0.2});
  for (int k = 0; k < 5; ++k) {
    const PoseVelocity &b = eul.update(locked, cv::Vec3d(0, 0, 1), k * kFrameNs);
    expect_finite(b);
    if (k > 0) {
      EXPECT_LT(cv::norm(b.angular_rad_s), 1e-9);  // not moving
    }
  }
  const PoseVelocity &b =
      eul.update(rotation_from_euler({0.3, kPi / 2 - 1e-3, 0.2}), cv::Vec3d(0, 0, 1), 5 * kFrameNs);
  expect_finite(b);
  EXPECT_TRUE(b.valid());
}

TEST(PoseVelocity, ZeroIntervalNeverNaN) {
  for (const auto m :
       {AngularVelocityMode::RelativeRotation, AngularVelocityMode::EulerDifference}) {
    PoseVelocityEstimator v(mode(m));
    const cv::Matx33d r0 = active({0.1, 0.2, 0.3}), r1 = active({0.12, 0.2, 0.3});
    v.update(r0, cv::Vec3d(0, 0, 1), 1000);
    const PoseVelocity &z = v.update(r1, cv::Vec3d(0.1, 0, 1), 1000);  // Δt = 0
    EXPECT_EQ(z.status, VelocityStatus::ZeroInterval);
    EXPECT_FALSE(z.valid());
    expect_finite(z);
    EXPECT_EQ(z.linear_m_s, cv::Vec3d(0, 0, 0));
    EXPECT_EQ(z.angular_rad_s, cv::Vec3d(0, 0, 0));
    // The older pose is kept: the next frame differences over the real interval.
    const PoseVelocity &n = v.update(r1, cv::Vec3d(0.1, 0, 1), 1000 + kFrameNs);
    ASSERT_TRUE(n.valid());
    EXPECT_EQ(n.dt_ns, kFrameNs);
    EXPECT_NEAR(n.linear_m_s[0], 0.1 / (kFrameNs * 1e-9), 1e-9);
  }
}

TEST(PoseVelocity, TimeBackwardsLongGapsAndReset) {
  PoseVelocityEstimator v;
  const cv::Matx33d r = cv::Matx33d::eye();
  EXPECT_EQ(v.update(r, cv::Vec3d(0, 0, 1), 5 * kFrameNs).status, VelocityStatus::NoPrevious);
  EXPECT_EQ(v.update(r, cv::Vec3d(0, 0, 1), 4 * kFrameNs).status, VelocityStatus::TimeWentBack);
  EXPECT_TRUE(v.update(r, cv::Vec3d(0, 0, 1), 5 * kFrameNs).valid());
  EXPECT_EQ(v.update(r, cv::Vec3d(0, 0, 2), 5 * kFrameNs + 600000000).status,
            VelocityStatus::GapTooLong);
  const PoseVelocity &after =
      v.update(r, cv::Vec3d(0, 0, 2.01), 5 * kFrameNs + 600000000 + kFrameNs);
  ASSERT_TRUE(after.valid());
  EXPECT_NEAR(after.linear_m_s[2], 0.01 / (kFrameNs * 1e-9), 1e-9);
  v.reset();
  EXPECT_FALSE(v.has_previous());
  EXPECT_EQ(v.update(r, cv::Vec3d(0, 0, 1), 0).status, VelocityStatus::NoPrevious);
}

TEST(PoseVelocity, HalfTurnPerFrameIsFinite) {
  // A rotation of exactly π between frames: the log map's worst case.
  PoseVelocityEstimator v;
  v.update(cv::Matx33d::eye(), cv::Vec3d(0, 0, 1), 0);
  const PoseVelocity &out = v.update(active({0, kPi, 0}), cv::Vec3d(0, 0, 1), kFrameNs);
  expect_finite(out);
  EXPECT_NEAR(out.rotation_angle_rad, kPi, 1e-9);
  EXPECT_NEAR(cv::norm(out.angular_rad_s), kPi / (kFrameNs * 1e-9), 1e-6);
}
