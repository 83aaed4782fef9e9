// Shared by the pose tests: the generated cube (synth) as 2D-3D correspondences
// with its exact pose, plus helpers to perturb and compare.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "pose/euler.h"
#include "synth/cube.h"
#include "synth/scene.h"

namespace pose_test {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

inline cv::Point2d project(const cv::Matx33d &k, const cv::Matx33d &r, const cv::Vec3d &t,
                           const cv::Point3d &m) {
  const cv::Vec3d x = r * cv::Vec3d(m) + t;
  return {k(0, 0) * x[0] / x[2] + k(0, 2), k(1, 1) * x[1] / x[2] + k(1, 2)};
}

// Angle of R_a·R_bᵀ, degrees.
inline double rotation_error_deg(const cv::Matx33d &a, const cv::Matx33d &b) {
  return cv::norm(haptic::pose::rotation_log(a * b.t())) * kDeg;
}

// |T_a − T_b| as a percentage of |T_b|.
inline double translation_error_pct(const cv::Vec3d &a, const cv::Vec3d &b) {
  return 100.0 * cv::norm(a - b) / cv::norm(b);
}

inline bool finite(const cv::Matx33d &r) {
  for (double v : r.val)
    if (!std::isfinite(v)) return false;
  return true;
}
inline bool finite(const cv::Vec3d &v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// The default cube scene (640×480, 30 fps): its model file (27 points, three
// faces, frame 0) and truth poses.
struct Cube {
  haptic::synth::SceneRenderer scene{
      haptic::synth::default_scene(haptic::synth::SceneKind::Cube, 640, 480)};
  haptic::synth::CubeModelFile file = scene.cube()->model_file(0);
  cv::Matx33d k = scene.cube()->camera_matrix();

  haptic::synth::PoseTruth truth(int frame) const { return scene.truth(frame).pose; }
  // The file's model points in frame `frame`, exactly, plus N(0, σ²) px noise.
  std::vector<cv::Point2d> image_px(int frame, double sigma_px, std::mt19937 *rng) const {
    const auto t = truth(frame);
    std::normal_distribution<double> noise(0.0, sigma_px);
    std::vector<cv::Point2d> out;
    for (const auto &m : file.model_points_m) {
      cv::Point2d p = project(k, t.rotation, t.translation_m, m);
      if (sigma_px > 0) p += cv::Point2d(noise(*rng), noise(*rng));
      out.push_back(p);
    }
    return out;
  }
};

}  // namespace pose_test
