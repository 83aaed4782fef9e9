// Tests of the 6DOF cube scene: its truth pose, model file and rendering agree.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "synth/cube.h"
#include "synth/scene.h"

using namespace haptic::synth;

namespace {

std::vector<cv::Point2d> project(const std::vector<cv::Point3d> &model, const PoseTruth &pose,
                                 const cv::Matx33d &k) {
  cv::Vec3d rvec;
  cv::Rodrigues(pose.rotation, rvec);
  std::vector<cv::Point2d> out;
  cv::projectPoints(model, rvec, pose.translation_m, k, cv::noArray(), out);
  return out;
}

}  // namespace

TEST(Cube, ModelPointsProjectedWithTruthPoseLandOnImagePoints) {
  const SceneRenderer r(default_scene(SceneKind::Cube, 640, 480));
  const CubeModel &cube = *r.cube();
  const CubeModelFile m = cube.model_file(0);
  ASSERT_GE(m.model_points_m.size(), 9u);
  ASSERT_EQ(m.model_points_m.size(), m.image_points_px.size());
  const FrameTruth t = r.truth(0);
  ASSERT_TRUE(t.has_pose);
  const auto q = project(m.model_points_m, t.pose, cube.camera_matrix());
  for (size_t i = 0; i < q.size(); ++i) EXPECT_LT(cv::norm(q[i] - m.image_points_px[i]), 1e-9);
  // Not coplanar: POSIT needs points off one plane (at least two faces).
  cv::Mat pts = cv::Mat(m.model_points_m, true).reshape(1);  // N×3
  cv::Mat mean;
  cv::reduce(pts, mean, 0, cv::REDUCE_AVG);
  cv::Mat w;
  cv::SVD::compute(pts - cv::repeat(mean, pts.rows, 1), w);
  EXPECT_GT(w.at<double>(2), 1e-3);
}

TEST(Cube, SolvePnpOnTheModelFileRecoversTheTruthPose) {
  const SceneRenderer r(default_scene(SceneKind::Cube, 640, 480));
  const CubeModelFile m = r.cube()->model_file(0);
  cv::Vec3d rvec, tvec;
  ASSERT_TRUE(cv::solvePnP(m.model_points_m, m.image_points_px, r.cube()->camera_matrix(),
                           cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE));
  const PoseTruth truth = r.truth(0).pose;
  cv::Vec3d truth_r;
  cv::Rodrigues(truth.rotation, truth_r);
  EXPECT_LT(cv::norm(rvec - truth_r), 1e-6);
  EXPECT_LT(cv::norm(tvec - truth.translation_m), 1e-6);
}

TEST(Cube, RenderedCheckerCornersAreWhereTheTruthPoseProjectsThem) {
  const SceneRenderer r(default_scene(SceneKind::Cube, 640, 480));
  // In every 10th frame, sub-pixel corner refinement started 0.8 px off the
  // projected truth converges onto it: the rendered X-corners are where the
  // truth pose puts them.
  for (int i = 0; i < 90; i += 10) {
    const CubeModelFile m = r.cube()->model_file(i);  // points visible in frame i
    ASSERT_GE(m.model_points_m.size(), 9u) << "frame " << i;
    cv::Mat frame;
    r.render_gray(i, frame);
    std::vector<cv::Point2f> pts;
    for (const auto &p : m.image_points_px) pts.emplace_back(p + cv::Point2d(0.6, -0.5));
    cv::cornerSubPix(frame, pts, cv::Size(6, 6), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-4));
    // cornerSubPix itself scatters by ~0.05 px on these textured cells (and
    // more on foreshortened faces); what matters is that it is unbiased. The
    // mean offset left (< 0.05 px) shrinks as the window grows: the estimator's.
    cv::Point2d mean_error(0, 0);
    double mean_abs = 0.0;
    for (size_t k = 0; k < pts.size(); ++k) {
      const cv::Point2d d = cv::Point2d(pts[k]) - m.image_points_px[k];
      EXPECT_LT(cv::norm(d), 0.35) << "point " << k << " frame " << i;
      mean_error += d / double(pts.size());
      mean_abs += cv::norm(d) / pts.size();
    }
    EXPECT_LT(cv::norm(mean_error), 0.06) << "frame " << i;
    EXPECT_LT(mean_abs, 0.12) << "frame " << i;
  }
}

TEST(Cube, LucasKanadeFollowsTheModelPoints) {
  const SceneRenderer r(default_scene(SceneKind::Cube, 640, 480));
  const CubeModelFile m = r.cube()->model_file(0);
  cv::Mat prev, cur;
  r.render_gray(0, prev);
  std::vector<cv::Point2f> pts;
  for (const auto &p : m.image_points_px) pts.emplace_back(p);
  for (int i = 1; i <= 10; ++i) {
    r.render_gray(i, cur);
    std::vector<cv::Point2f> next;
    std::vector<uchar> status;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(prev, cur, pts, next, status, err, cv::Size(15, 15), 2);
    const auto truth = project(m.model_points_m, r.truth(i).pose, r.cube()->camera_matrix());
    for (size_t k = 0; k < pts.size(); ++k) {
      ASSERT_TRUE(status[k]) << "point " << k << " lost at frame " << i;
      // Frame to frame the tracked motion matches the truth; chained LK drifts
      // slowly on a turning face, hence the loose bound after 10 frames.
      EXPECT_LT(cv::norm(cv::Point2d(next[k]) - truth[k]), 0.05 + 0.03 * i)
          << "point " << k << " frame " << i;
    }
    pts = next;
    std::swap(prev, cur);
  }
}

TEST(Cube, VelocityTruth) {
  SceneParams p = default_scene(SceneKind::Cube, 640, 480);
  const SceneRenderer r(p);
  const PoseTruth pose = r.truth(12).pose;
  EXPECT_LT(cv::norm(pose.linear_velocity_m_s - p.cube.linear_velocity_m_s), 1e-9);
  EXPECT_LT(cv::norm(pose.angular_velocity_rad_s - p.cube.angular_velocity_rad_s), 1e-9);
  // Image velocity of a model point equals the difference of its projections.
  const cv::Vec3d x(r.cube()->model_file(12).model_points_m.at(0));
  const cv::Point2d now = r.cube()->project_px(x, 12 / p.fps);
  const cv::Point2d before = r.cube()->project_px(x, 11 / p.fps);
  const cv::Vec2d v = r.velocity_at(now, 12);
  EXPECT_NEAR(v[0], (now.x - before.x) * p.fps, 1e-6);
  EXPECT_NEAR(v[1], (now.y - before.y) * p.fps, 1e-6);
  EXPECT_EQ(cv::norm(r.velocity_at({2, 2}, 12)), 0.0);  // background
  // Box and centre velocity in the truth.
  const ObjectTruth o = r.truth(12).objects.at(0);
  EXPECT_TRUE(o.box_px.contains(r.cube()->project_centre_px(12 / p.fps)));
}

TEST(Cube, ModelFileRoundTrip) {
  const SceneRenderer r(default_scene(SceneKind::Cube, 320, 240));
  const CubeModelFile m = r.cube()->model_file(0);
  const std::string path = ::testing::TempDir() + "synth_cube_model.yml";
  write_model_file(path, m);
  cv::FileStorage fs(path, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat model, image;
  fs["model_points"] >> model;
  fs["image_points"] >> image;
  EXPECT_EQ(model.rows, int(m.model_points_m.size()));
  EXPECT_EQ(model.cols, 3);
  EXPECT_EQ(image.cols, 2);
  EXPECT_EQ(image.rows, model.rows);
  EXPECT_DOUBLE_EQ(model.at<double>(1, 2), m.model_points_m[1].z);
  EXPECT_DOUBLE_EQ(image.at<double>(2, 0), m.image_points_px[2].x);
  EXPECT_DOUBLE_EQ(double(fs["focal_length"]), m.focal_length_px);
  cv::Point2d c;
  fs["principal_point"] >> c;
  EXPECT_EQ(c, m.principal_point_px);
  std::remove(path.c_str());
  EXPECT_THROW(write_model_file("/nonexistent-dir/x.yml", m), std::runtime_error);
}

TEST(Cube, RejectsACubeThatReachesTheCamera) {
  SceneParams p = default_scene(SceneKind::Cube, 320, 240);
  p.cube.linear_velocity_m_s = {0, 0, -0.5};
  EXPECT_THROW(SceneRenderer{p}, std::invalid_argument);
  p = default_scene(SceneKind::Cube, 320, 240);
  p.cube.edge_m = 0;
  EXPECT_THROW(SceneRenderer{p}, std::invalid_argument);
}
