// The 6DOF sample scene (issue 5, thesis Fig. 22): a textured cube moving and
// turning in front of a pinhole camera, with its exact pose per frame and the
// model file (3D points and where they are in frame 0) that posit-pose reads.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "synth/scene.h"
#include "synth/texture.h"

namespace haptic::synth {

// What posit-pose reads (issue 5): model points in the object frame (metres),
// the same points in frame 0 (px), and the camera.
struct CubeModelFile {
  std::vector<cv::Point3d> model_points_m;
  std::vector<cv::Point2d> image_points_px;
  double focal_length_px = 0.0;
  cv::Point2d principal_point_px;
};

// cv::FileStorage, format from the extension (.yml/.yaml, .json, .xml).
// Throws std::runtime_error when the file cannot be written.
void write_model_file(const std::string &path, const CubeModelFile &model);

class CubeModel {
 public:
  explicit CubeModel(const SceneParams &p);  // throws std::invalid_argument

  cv::Matx33d camera_matrix() const;  // [f 0 cx; 0 f cy; 0 0 1]
  double focal_length_px() const { return f_px_; }
  cv::Point2d principal_point_px() const { return c_px_; }

  void pose_at(double t_s, cv::Matx33d &r, cv::Vec3d &t_m) const;
  PoseTruth pose(int index) const;
  cv::Point2d project_px(const cv::Vec3d &model_point_m, double t_s) const;
  cv::Point2d project_centre_px(double t_s) const;
  cv::Rect2d bounding_box_px(double t_s) const;
  cv::Vec2d velocity_at(cv::Point2d p_px, int index) const;

  CubeModelFile model_file() const;

  void render(double t_s, const PeriodicTexture &background, cv::Mat &frame32) const;

 private:
  SceneParams p_;
  double f_px_ = 0.0;
  cv::Point2d c_px_;
};

}  // namespace haptic::synth
