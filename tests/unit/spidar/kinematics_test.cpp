// Kinematics: structure matrix against finite differences, pose round trips
// (pose -> string lengths -> pose) over the workspace including its edges,
// tracking at 2 Gauss-Newton iterations a tick, and damping under rank loss.
// The rotation maths it uses is tested in tests/unit/geometry.
#include "spidar/kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace haptic::spidar {
namespace {

double rotation_error_rad(const cv::Matx33d &a, const cv::Matx33d &b) {
  return cv::norm(rotation_log(a * b.t()));
}

// The grip centre can go as far as the frame half-size less the grip radius
// on each (unturned) axis; `fraction` of that, turned by −45° about y.
cv::Vec3d workspace_point(const FramePreset &f, double fx, double fy, double fz) {
  const double a = -M_PI / 4;
  const cv::Matx33d ry(std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a));
  const cv::Vec3d reach = f.half_size_m - cv::Vec3d::all(f.grip_radius_m);
  return ry * cv::Vec3d(fx * reach[0], fy * reach[1], fz * reach[2]);
}

TEST(Kinematics, StructureMatrixIsMinusLengthJacobian) {
  const Kinematics k(g6x3_frame());
  Pose pose;
  pose.position_m = cv::Vec3d(0.01, -0.02, 0.005);
  pose.orientation = rotation_exp(cv::Vec3d(0.2, -0.1, 0.3));
  StringGeometry g;
  k.geometry(pose, &g);
  const double h = 1e-7;
  for (int axis = 0; axis < 6; ++axis) {
    Pose p = pose;
    cv::Vec3d d(0, 0, 0);
    d[axis % 3] = h;
    if (axis < 3)
      p.position_m += d;
    else
      p.orientation = rotation_exp(d) * p.orientation;
    const StringLengths l = k.string_lengths(p);
    for (int i = 0; i < kStrings; ++i)
      EXPECT_NEAR((l[i] - g.length_m[i]) / h, -g.a(i, axis), 1e-5)
          << "string " << i << " axis " << axis;
  }
}

TEST(Kinematics, CalibrationAtCentre) {
  const FramePreset f = g6x3_frame();
  Kinematics k(f);
  EncoderCounts c = {100, -5, 7, 0, 65535, -70000, 3, 9};
  k.calibrate(c);
  StringLengths l;
  k.lengths_from_counts(c, &l);
  for (int i = 0; i < kStrings; ++i)
    EXPECT_NEAR(l[i], cv::norm(f.motor_m[i] - f.attach_m[i]), 1e-15);
  // A string 2 (negative length per pulse) count +10 shortens it by 10 pulses.
  c[2] += 10;
  k.lengths_from_counts(c, &l);
  EXPECT_NEAR(l[2], cv::norm(f.motor_m[2] - f.attach_m[2]) - 10 * 1.66555e-5, 1e-15);
  const EncoderCounts back = k.counts_from_lengths(l, {100, -5, 7, 0, 65535, -70000, 3, 9});
  EXPECT_EQ(back, c);
}

struct Case {
  double fx, fy, fz;
  cv::Vec3d rot;
};

void expect_round_trip(const FramePreset &f, const Pose &truth, int iterations, double tol_m,
                       double tol_rad) {
  const Kinematics k(f);
  const StringLengths l = k.string_lengths(truth);
  Pose est;  // centre, identity: where calibration leaves the solver
  const PoseSolveResult r = k.solve_pose(l, &est, iterations);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(cv::norm(est.position_m - truth.position_m), tol_m) << truth.position_m;
  EXPECT_LT(rotation_error_rad(est.orientation, truth.orientation), tol_rad) << truth.position_m;
  EXPECT_LT(r.rms_residual_m, 1e-9);
}

TEST(Kinematics, PoseRoundTripOverWorkspace) {
  for (const FramePreset &f : {g6x3_frame(), x5_frame(), x4_frame()}) {
    SCOPED_TRACE(f.name);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> rot(-0.5, 0.5);
    for (double fx : {-0.6, 0.0, 0.6})
      for (double fy : {-0.6, 0.0, 0.6})
        for (double fz : {-0.6, 0.0, 0.6}) {
          Pose truth;
          truth.position_m = workspace_point(f, fx, fy, fz);
          truth.orientation = rotation_exp(cv::Vec3d(rot(rng), rot(rng), rot(rng)));
          expect_round_trip(f, truth, 2000, 1e-9, 1e-7);
        }
  }
}

TEST(Kinematics, PoseRoundTripNearEdges) {
  // Corners and face centres at 95 % of the reach, with 20° turns: strings
  // grow nearly parallel here and AᵀA loses rank; the damping must keep the
  // solve converging.
  const FramePreset f = g6x3_frame();
  for (double fx : {-0.95, 0.95})
    for (double fy : {-0.95, 0.95})
      for (double fz : {-0.95, 0.95}) {
        Pose truth;
        truth.position_m = workspace_point(f, fx, fy, fz);
        truth.orientation = rotation_exp(cv::Vec3d(0.35 * fx, -0.35 * fy, 0.35 * fz));
        expect_round_trip(f, truth, 2000, 1e-8, 1e-6);
      }
  for (int axis = 0; axis < 3; ++axis)
    for (double s : {-0.98, 0.98}) {
      double fr[3] = {0, 0, 0};
      fr[axis] = s;
      Pose truth;
      truth.position_m = workspace_point(f, fr[0], fr[1], fr[2]);
      expect_round_trip(f, truth, 2000, 1e-8, 1e-6);
    }
}

TEST(Kinematics, TracksMotionAtTwoIterationsPerTick) {
  // A 1 Hz circle of 2 cm radius with a wobble, sampled at 1 kHz through the
  // encoders (quantised to one pulse): 2 GN iterations a tick, warm started.
  const FramePreset f = g6x3_frame();
  Kinematics k(f);
  const EncoderCounts zero{};
  k.calibrate(zero);
  Pose est;
  double worst_m = 0, worst_rad = 0;
  for (int tick = 0; tick < 3000; ++tick) {
    const double t = tick * 1e-3;
    Pose truth;
    truth.position_m = cv::Vec3d(0.02 * std::cos(2 * M_PI * t) - 0.02,
                                 0.02 * std::sin(2 * M_PI * t), 0.01 * std::sin(4 * M_PI * t));
    truth.orientation = rotation_exp(cv::Vec3d(0, 0.3 * std::sin(2 * M_PI * t), 0));
    const EncoderCounts counts = k.counts_from_lengths(k.string_lengths(truth), zero);
    StringLengths l;
    k.lengths_from_counts(counts, &l);
    ASSERT_TRUE(k.solve_pose(l, &est, 2).ok);
    if (tick > 200) {
      worst_m = std::max(worst_m, cv::norm(est.position_m - truth.position_m));
      worst_rad = std::max(worst_rad, rotation_error_rad(est.orientation, truth.orientation));
    }
  }
  EXPECT_LT(worst_m, 1e-4);
  // The σ = 0.001 damping weighs heavily on the rotation (moment arms ~2 cm),
  // so the orientation lags a few ticks behind a 1.9 rad/s swing.
  EXPECT_LT(worst_rad, 1e-2);
}

TEST(Kinematics, InconsistentLengthsStayFinite) {
  // Lengths no pose can produce (every string 3 cm longer, or all zero): the
  // damped solve must return a finite pose, never NaN.
  const Kinematics k(g6x3_frame());
  StringLengths l = k.string_lengths(Pose{});
  for (double &x : l) x += 0.03;
  Pose est;
  k.solve_pose(l, &est, 50);
  EXPECT_TRUE(std::isfinite(cv::norm(est.position_m)));
  EXPECT_LT(cv::norm(est.orientation * est.orientation.t() - cv::Matx33d::eye()), 1e-9);
  StringLengths zeros{};
  Pose est2;
  k.solve_pose(zeros, &est2, 50);
  EXPECT_TRUE(std::isfinite(cv::norm(est2.position_m)));
}

TEST(GripVelocity, ConstantMotion) {
  GripVelocity v(1000.0);
  Pose p;
  for (int i = 0; i <= 100; ++i) {
    p.position_m = cv::Vec3d(0.1 * i * 1e-3, 0, -0.05 * i * 1e-3);
    p.orientation = rotation_exp(cv::Vec3d(0, 0, 2.0 * i * 1e-3));
    v.update(p, i * 1'000'000);
  }
  EXPECT_NEAR(v.linear_m_s()[0], 0.1, 1e-6);
  EXPECT_NEAR(v.linear_m_s()[2], -0.05, 1e-6);
  EXPECT_NEAR(v.angular_rad_s()[2], 2.0, 1e-5);
}

}  // namespace
}  // namespace haptic::spidar
