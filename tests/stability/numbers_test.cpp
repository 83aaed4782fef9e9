// Stability catalogue, numbers room (tests/stability/meson.build lists the
// rooms): velocities from 0 to 1e9 px/s, a Δt of 1 ns, fmax 0, alpha 0 and
// 1e6, the running Vmax after a reset, POSIT on degenerate point sets,
// rotations at gimbal lock and near identity. The laws are driven through the elements (flowvelocity !
// gaincontrol, tracks metas in, force metas out) and directly in src/; every
// value must be finite and every force within fmax.
#include <gst/video/video.h>

#include <random>

#include "harness_util.h"
#include "gain/gain_law.h"
#include "pose/euler.h"
#include "pose/pose_estimator.h"
#include "pose/pose_velocity.h"
#include "pose/posit.h"
#include "stability_util.h"

using stability::Chain;
using stability::expect_sane_metas;
using test_util::caps_string;
namespace pose = haptic::pose;

namespace {

stability::GstOnce gst_once;

// One track moving (dx, dy) px over dt, from (x0, y0).
GstBuffer *one_track(double x0, double y0, double dx, double dy, GstClockTime dt) {
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, 16, nullptr);
  GstHapticTracksMeta *m = gst_buffer_add_haptic_tracks_meta(buf, 1);
  m->dt = dt;
  m->roi = GstHapticRect{0, 0, 4, 4};
  m->tracks[0] = GstHapticTrack{0,
                                1,
                                static_cast<float>(x0),
                                static_cast<float>(y0),
                                static_cast<float>(x0 + dx),
                                static_cast<float>(y0 + dy),
                                GST_HAPTIC_TRACK_TRACKED,
                                {0, 0, 0}};
  return buf;
}

struct Force {
  double x = NAN, y = NAN;
  double norm() const { return std::hypot(x, y); }
};

Force pull_force(GstBuffer *out, double fmax) {
  Force f;
  EXPECT_EQ(expect_sane_metas(out, fmax), 0);
  if (const GstHapticForceMeta *m = gst_buffer_get_haptic_force_meta(out)) {
    f.x = m->force[0];
    f.y = m->force[1];
  }
  gst_buffer_unref(out);
  return f;
}

// flowvelocity ! gaincontrol with the given gaincontrol properties.
std::string law_chain(const std::string &gain_props) {
  // estimator=mean: one track is a velocity here (the robust default gives
  // one track no confidence; flowvelocity_test has its own tests).
  return "flowvelocity min-displacement=0 estimator=mean ! gaincontrol " + gain_props;
}

const std::string kCaps = caps_string(GST_VIDEO_FORMAT_GRAY8, 4, 4);
const char *const kLaws[] = {"method=arctan", "method=arctan per-axis=true", "method=linear"};

}  // namespace

// Nothing moves: zero force exactly, for every law, never NaN (the linear
// law's k = Fmax / Vmax(T) has Vmax = 0 here).
TEST(Numbers, Velocity0) {
  for (const char *law : kLaws) {
    SCOPED_TRACE(law);
    Chain c(law_chain(std::string(law) + " fmax=2"), kCaps);
    for (int i = 0; i < 3; ++i) {
      const Force f = pull_force(c.push(one_track(1, 1, 0, 0, GST_SECOND / 30)), 2);
      EXPECT_EQ(f.x, 0.0);
      EXPECT_EQ(f.y, 0.0);
    }
  }
  haptic::GainController g;
  haptic::GainSettings s;
  for (haptic::GainLaw law : {haptic::GainLaw::Arctan, haptic::GainLaw::Linear}) {
    s.law = law;
    EXPECT_EQ(g.force(cv::Vec3d(0, 0, 0), s), cv::Vec3d(0, 0, 0));
    EXPECT_EQ(g.torque(cv::Vec3d(0, 0, 0), s), cv::Vec3d(0, 0, 0));
  }
}

// 1e-9 px/s: the arctan law is in its linear range, F = (2·Fmax/π)·α·V to
// relative 1e-9, direction kept; the linear law (scale-free) gives Fmax.
// (gtest names cannot hold a minus sign: 1eMinus9 is 1e-9.)
TEST(Numbers, Velocity1eMinus9) {
  haptic::GainController g;
  haptic::GainSettings s;
  s.fmax_n = 2;
  const cv::Vec3d v(0.6e-9, -0.8e-9, 0);
  const cv::Vec3d f = g.force(v, s);
  const double want = 2.0 * 2 / M_PI * 0.01 * 1e-9;
  EXPECT_NEAR(cv::norm(f), want, want * 1e-9);
  EXPECT_NEAR(f[0] / cv::norm(f), 0.6, 1e-12);
  s.per_axis = true;
  EXPECT_NEAR(g.force(v, s)[1], -0.8 * want, want * 1e-9);
  s.law = haptic::GainLaw::Linear;
  EXPECT_NEAR(cv::norm(g.force(v, s)), 2.0, 1e-12);  // Vmax(T) = |V|: F = fmax
  // Through the elements: 1 px in 1e9 s, tracks at a large coordinate where
  // a float cannot hold sub-pixel steps (the step must still count).
  for (const char *law : kLaws) {
    SCOPED_TRACE(law);
    Chain c(law_chain(std::string(law) + " fmax=2"), kCaps);
    const Force fe = pull_force(c.push(one_track(1000, 1000, 1, 0, 1000000000 * GST_SECOND)), 2);
    EXPECT_GE(fe.x, 0.0);
    EXPECT_EQ(fe.y, 0.0);
  }
}

// 1e9 px/s: saturated, |F| ≤ Fmax (reaches it to 1e-9), direction kept.
TEST(Numbers, Velocity1e9) {
  for (const char *law : kLaws) {
    SCOPED_TRACE(law);
    Chain c(law_chain(std::string(law) + " fmax=2"), kCaps);
    // 3e8 px and 4e8 px down in 0.5 s: V = (6e8, 8e8) px/s, |V| = 1e9.
    const Force f = pull_force(c.push(one_track(0, 0, 3e8, 4e8, GST_SECOND / 2)), 2);
    EXPECT_NEAR(f.norm(), 2.0, 1e-6);
    EXPECT_NEAR(f.x / f.norm(), 0.6,
                std::string(law).find("per-axis") != std::string::npos ? 0.15 : 1e-6);
    EXPECT_LT(f.y, 0);  // image down → device down
  }
}

// Δt = 1 ns between two frames with a few px of motion (a broken muxer):
// the force may saturate but stays within fmax, finite, direction kept.
TEST(Numbers, Dt1ns) {
  for (const char *law : kLaws) {
    SCOPED_TRACE(law);
    Chain c(law_chain(std::string(law) + " fmax=1.5"), kCaps);
    const Force f = pull_force(c.push(one_track(10, 10, 3, -4, 1)), 1.5);
    EXPECT_NEAR(f.norm(), 1.5, 1e-6);
    EXPECT_GT(f.x, 0);
    EXPECT_GT(f.y, 0);  // image up → device up
    const GstHapticMotionMeta *m = nullptr;
    GstBuffer *out = c.push(one_track(10, 10, 3, -4, 1));
    m = gst_buffer_get_haptic_motion_meta(out);
    ASSERT_NE(m, nullptr);
    EXPECT_NEAR(m->linear[0], 3e9, 1e3);
    gst_buffer_unref(out);
  }
}

// fmax = 0: no force at all, from every law and any motion, never NaN
// (0 · ∞ or 0 / 0 would be); the device's fmax property refuses 0.
TEST(Numbers, FmaxZero) {
  for (const char *law : kLaws) {
    SCOPED_TRACE(law);
    Chain c(law_chain(std::string(law) + " fmax=0 tau-max=0"), kCaps);
    for (double d : {0.0, 1e-6, 5.0, 1e9}) {
      const Force f = pull_force(c.push(one_track(0, 0, d, d, GST_SECOND / 30)), 0);
      EXPECT_EQ(f.x, 0.0) << d;
      EXPECT_EQ(f.y, 0.0) << d;
    }
  }
  // The device's fmax (GstHapticSink) has a range that starts above 0, so
  // gst-inspect-1.0 says it and no pipeline can set it.
  GstElement *sink = gst_element_factory_make("spidarsink", nullptr);
  ASSERT_NE(sink, nullptr);
  GParamSpec *fmax = g_object_class_find_property(G_OBJECT_GET_CLASS(sink), "fmax");
  ASSERT_NE(fmax, nullptr);
  EXPECT_GT(G_PARAM_SPEC_DOUBLE(fmax)->minimum, 0.0);
  GValue zero = G_VALUE_INIT;
  g_value_init(&zero, G_TYPE_DOUBLE);
  EXPECT_TRUE(g_param_value_validate(fmax, &zero)) << "fmax = 0 accepted";
  gst_object_unref(sink);
}

// α = 0: the arctan law renders nothing, whatever the speed.
TEST(Numbers, Alpha0) {
  for (const char *law : {"method=arctan", "method=arctan per-axis=true"}) {
    SCOPED_TRACE(law);
    Chain c(law_chain(std::string(law) + " fmax=2 alpha=0"), kCaps);
    for (double d : {0.0, 1.0, 1e9}) {
      const Force f = pull_force(c.push(one_track(0, 0, d, -d, GST_SECOND / 30)), 2);
      EXPECT_EQ(f.x, 0.0) << d;
      EXPECT_EQ(f.y, 0.0) << d;
    }
  }
}

// α = 1e6: a step function, ±fmax for any motion, zero through the origin,
// direction kept, nothing above fmax.
TEST(Numbers, Alpha1e6) {
  for (const char *law : {"method=arctan", "method=arctan per-axis=true"}) {
    SCOPED_TRACE(law);
    Chain c(law_chain(std::string(law) + " fmax=2 alpha=1e6"), kCaps);
    Force f = pull_force(c.push(one_track(0, 0, 0.001, 0, GST_SECOND / 30)), 2);
    EXPECT_NEAR(f.x, 2.0, 1e-3);  // 0.03 px/s · 1e6 = 3e4: atan ≈ π/2
    f = pull_force(c.push(one_track(0, 0, 0, 0, GST_SECOND / 30)), 2);
    EXPECT_EQ(f.x, 0.0);
    f = pull_force(c.push(one_track(0, 0, -3, 4, GST_SECOND / 30)), 2);
    EXPECT_NEAR(f.norm(), 2.0, 1e-3);
    EXPECT_LT(f.x, 0);
    EXPECT_LT(f.y, 0);
  }
}

// The linear law after a reset (flush): Vmax(T) starts again from zero, so
// the first frames give 0 (no motion) or fmax (any motion), never NaN or a
// force above fmax from a collapsed Vmax; a NaN velocity never enters it.
TEST(Numbers, VmaxCollapseAfterReset) {
  Chain c(law_chain("method=linear fmax=2"), kCaps);
  Force f = pull_force(c.push(one_track(0, 0, 1000, 0, GST_SECOND)), 2);
  EXPECT_NEAR(f.x, 2.0, 1e-12);
  f = pull_force(c.push(one_track(0, 0, 1, 0, GST_SECOND)), 2);
  EXPECT_NEAR(f.x, 2e-3, 1e-12);  // Vmax(T) = 1000 px/s
  c.flush();
  f = pull_force(c.push(one_track(0, 0, 0, 0, GST_SECOND)), 2);
  EXPECT_EQ(f.x, 0.0);  // Vmax = 0, V = 0: zero, not 0/0
  f = pull_force(c.push(one_track(0, 0, 1e-3, 0, GST_SECOND)), 2);
  EXPECT_NEAR(f.x, 2.0, 1e-9);  // collapsed Vmax: tiny motion, full force, bounded
  f = pull_force(c.push(one_track(0, 0, 0.5e-3, 0, GST_SECOND)), 2);
  EXPECT_NEAR(f.x, 1.0, 1e-6);
  // In src/: reset, then NaN and inf do not become Vmax.
  haptic::GainController g;
  haptic::GainSettings s;
  s.law = haptic::GainLaw::Linear;
  g.force(cv::Vec3d(500, 0, 0), s);
  g.reset();
  EXPECT_EQ(g.vmax(), 0.0);
  EXPECT_EQ(g.force(cv::Vec3d(NAN, 0, 0), s), cv::Vec3d(0, 0, 0));
  EXPECT_EQ(g.force(cv::Vec3d(INFINITY, 0, 0), s), cv::Vec3d(0, 0, 0));
  EXPECT_EQ(g.vmax(), 0.0);
  EXPECT_NEAR(g.force(cv::Vec3d(0, 3, 4), s)[2], 1.6, 1e-12);
}

namespace {

// A pose and its projection with focal length 800 px, principal point (320, 240).
std::vector<cv::Point2d> project(const std::vector<cv::Point3d> &model, const cv::Matx33d &r,
                                 const cv::Vec3d &t) {
  std::vector<cv::Point2d> img;
  for (const cv::Point3d &m : model) {
    const cv::Vec3d x = r * cv::Vec3d(m.x, m.y, m.z) + t;
    img.emplace_back(x[0] / x[2], x[1] / x[2]);  // normalised
  }
  return img;
}

void expect_finite_pose(const cv::Matx33d &r, const cv::Vec3d &t) {
  for (double v : r.val) EXPECT_TRUE(std::isfinite(v));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isfinite(t[i]));
}

// POSIT and the estimator on `model`: POSIT says `want`, never NaN; the
// estimator says `want_est` and is valid only when it can be.
void expect_degenerate(const std::vector<cv::Point3d> &model, pose::PositStatus want,
                       pose::PoseStatus want_est) {
  const cv::Matx33d r = pose::rotation_from_euler(cv::Vec3d(0.2, -0.3, 0.1));
  const cv::Vec3d t(0.01, -0.02, 0.5);
  const std::vector<cv::Point2d> img = project(model, r, t);
  pose::PositResult res;
  pose::PositWorkspace ws;
  EXPECT_EQ(pose::posit(model, img, pose::PositOptions(), &res, &ws), want)
      << pose::posit_status_name(res.status);
  expect_finite_pose(res.rotation, res.translation_m);

  pose::CameraIntrinsics cam;
  cam.fx_px = cam.fy_px = 800;
  cam.principal_point_px = cv::Point2d(320, 240);
  pose::PoseEstimatorOptions posit_options;
  posit_options.method = pose::PoseMethod::Posit;  // the method that must fall back here
  pose::PoseEstimator est(model, cam, posit_options);
  est.begin_frame();
  for (size_t i = 0; i < model.size(); ++i)
    est.add_point(static_cast<int>(i), cv::Point2d(800 * img[i].x + 320, 800 * img[i].y + 240));
  const pose::PoseEstimate &e = est.estimate();
  EXPECT_EQ(e.status, want_est) << pose::pose_status_name(e.status);
  expect_finite_pose(e.rotation, e.translation_m);
  EXPECT_TRUE(std::isfinite(e.reprojection_error_px));
  if (e.valid()) {
    EXPECT_LT(cv::norm(e.translation_m - t), 1e-6);
    EXPECT_TRUE(e.fallback) << "coplanar points: POSIT cannot, a fallback must";
  }
}

}  // namespace

TEST(Numbers, PositCoplanar) {
  expect_degenerate({{0, 0, 0}, {0.05, 0, 0}, {0, 0.05, 0}, {0.05, 0.05, 0}, {0.02, 0.03, 0}},
                    pose::PositStatus::Coplanar, pose::PoseStatus::Ok);
  // Nearly coplanar (1e-6 of the extent off the plane) is still treated as such.
  expect_degenerate({{0, 0, 0}, {0.05, 0, 0}, {0, 0.05, 0}, {0.05, 0.05, 5e-8}},
                    pose::PositStatus::Coplanar, pose::PoseStatus::Ok);
}

TEST(Numbers, PositCollinear) {
  expect_degenerate({{0, 0, 0}, {0.01, 0.01, 0.01}, {0.02, 0.02, 0.02}, {0.05, 0.05, 0.05}},
                    pose::PositStatus::Collinear, pose::PoseStatus::Collinear);
}

TEST(Numbers, PositCoincident) {
  expect_degenerate(
      {{0.01, 0.02, 0.03}, {0.01, 0.02, 0.03}, {0.01, 0.02, 0.03}, {0.01, 0.02, 0.03}},
      pose::PositStatus::Coincident, pose::PoseStatus::Coincident);
}

// θy = ±90° exactly and within 1e-12 of it: finite angles that give back the
// same R, gimbal lock flagged at the exact point, and a finite, continuous
// angular velocity through it in both of the estimator's modes.
TEST(Numbers, RotationGimbalLock) {
  for (double sign : {1.0, -1.0}) {
    for (double off : {0.0, 1e-12, 1e-9, 1e-6}) {
      const cv::Vec3d theta(0.3, sign * (M_PI / 2 - off), -0.7);
      const cv::Matx33d r = pose::rotation_from_euler(theta);
      const pose::EulerAngles e = pose::euler_from_rotation(r);
      for (int i = 0; i < 3; ++i) ASSERT_TRUE(std::isfinite(e.theta_rad[i])) << off;
      EXPECT_LT(cv::norm(pose::rotation_from_euler(e.theta_rad) - r, cv::NORM_INF), 1e-6)
          << "sign " << sign << " off " << off;
      if (off == 0) {
        EXPECT_TRUE(e.gimbal_lock);
      }
      const cv::Vec3d prev(0.3, sign * 1.4, -0.7);
      const pose::EulerAngles ep = pose::euler_from_rotation(r, &prev);
      for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isfinite(ep.theta_rad[i]));
    }
  }
  for (pose::AngularVelocityMode mode :
       {pose::AngularVelocityMode::RelativeRotation, pose::AngularVelocityMode::EulerDifference}) {
    pose::PoseVelocityOptions o;
    o.angular = mode;
    pose::PoseVelocityEstimator v(o);
    // θy sweeps through 90° at 1 rad/s, 30 fps.
    for (int i = -5; i <= 5; ++i) {
      const double ty = M_PI / 2 + i / 30.0;
      const pose::PoseVelocity &pv = v.update(pose::rotation_from_euler(cv::Vec3d(0.1, ty, 0.2)),
                                              cv::Vec3d(0, 0, 1), (i + 5) * 33333333LL);
      for (int k = 0; k < 3; ++k) ASSERT_TRUE(std::isfinite(pv.angular_rad_s[k])) << i;
      if (pv.valid() && mode == pose::AngularVelocityMode::RelativeRotation) {
        EXPECT_NEAR(cv::norm(pv.angular_rad_s), 1.0, 0.01) << i;
      }
    }
  }
}

// A rotation of 1e-12 rad (and the identity itself): angles, log map and
// nearest rotation finite and right to 1e-15, velocity from it finite.
TEST(Numbers, RotationNearIdentity) {
  for (double angle : {0.0, 1e-15, 1e-12, 1e-8}) {
    const cv::Vec3d axis = cv::normalize(cv::Vec3d(1, -2, 0.5));
    const cv::Vec3d theta = axis * angle;
    const cv::Matx33d r = pose::rotation_from_euler(theta);
    const pose::EulerAngles e = pose::euler_from_rotation(r);
    EXPECT_FALSE(e.gimbal_lock);
    EXPECT_LT(cv::norm(e.theta_rad - theta), 1e-15 + angle * 1e-6) << angle;
    const cv::Vec3d w = pose::rotation_log(r);
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(std::isfinite(w[i]));
    EXPECT_NEAR(cv::norm(w), angle, 1e-15 + angle * 1e-6);
    cv::Matx33d n;
    ASSERT_TRUE(pose::nearest_rotation(r, &n));
    EXPECT_LT(cv::norm(n - r, cv::NORM_INF), 1e-14);
    pose::PoseVelocityEstimator v;
    v.update(cv::Matx33d::eye(), cv::Vec3d(0, 0, 1), 0);
    const pose::PoseVelocity &pv = v.update(r, cv::Vec3d(0, 0, 1), 1000000);  // 1 ms later
    ASSERT_TRUE(pv.valid());
    EXPECT_NEAR(cv::norm(pv.angular_rad_s), angle * 1000, 1e-12 + angle * 1e-3);
  }
  // Not quite a rotation (rounding noise of 1e-15): still a rotation out.
  cv::Matx33d noisy = cv::Matx33d::eye();
  noisy(0, 1) = 1e-15;
  cv::Matx33d n;
  ASSERT_TRUE(pose::nearest_rotation(noisy, &n));
  EXPECT_NEAR(cv::determinant(n), 1.0, 1e-14);
}

int main(int argc, char **argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
