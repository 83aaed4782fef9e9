// The 6DOF sample scene (thesis Fig. 22): a textured cube moving and
// turning in front of a pinhole camera, with its exact pose per frame and the
// model file (3D points and where they are in frame 0) that posit-pose reads.
//
// Camera frame (OpenCV): x right, y down, z forward, metres; pixel (x, y) has
// its centre at (x, y). Model frame: origin at the cube centre, axes along the
// cube's edges; X_camera = R·X_model + T.
//
// Each face carries low-contrast noise and, over its central 80 %, a 4×4
// high-contrast checkerboard whose 9 inner X-corners (face coordinates 0.3,
// 0.5, 0.7) are the model points: strong Shi-Tomasi corners at exactly known
// 3D positions, unlike the cube's own corners, which sit on the silhouette.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "synth/scene.h"
#include "synth/texture.h"

namespace haptic::synth {

// What posit-pose reads (src/pose/model_file.h): model points in the object
// frame (metres), the same points in frame 0 (px), and the camera.
struct CubeModelFile {
  std::vector<cv::Point3d> model_points_m;
  std::vector<cv::Point2d> image_points_px;
  double focal_length_px = 0.0;
  cv::Point2d principal_point_px;
  cv::Size image_size_px;
  double edge_m = 0.0;
};

// cv::FileStorage, format from the extension (.yml/.yaml, .json, .xml):
// model_points (N×3, m), image_points (N×2, px), focal_length (px),
// principal_point ([cx, cy], px), image_size ([w, h]), edge_m.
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

  // All 54 checker corners (9 per face) in the model frame, and those of them
  // on faces turned towards the camera and inside the image at time t.
  std::vector<cv::Point3d> checker_corners_m() const;
  // min_cos: cosine of the angle between face normal and line of sight.
  std::vector<cv::Point3d> visible_checker_corners_m(double t_s, double margin_px = 8.0,
                                                     double min_cos = 0.4) const;
  // Points visible in frame `index` with their projections there.
  CubeModelFile model_file(int index = 0) const;

  void render(double t_s, const PeriodicTexture &background, cv::Mat &frame32) const;

 private:
  struct Ray;
  // Face hit by the ray through pixel position (x, y): 0..5, or -1 for none;
  // *value is the face texture there.
  int trace(const Ray &ray, double x_px, double y_px, float *value) const;
  Ray ray_at(double t_s) const;
  double face_cos(int face, const cv::Matx33d &r, const cv::Vec3d &t, const cv::Vec3d &p) const;

  SceneParams p_;
  double f_px_ = 0.0;
  cv::Point2d c_px_;
  double half_m_ = 0.0;
  PeriodicTexture faces_;  // 3×2 atlas, one face per cell
  int face_texels_ = 0;
};

}  // namespace haptic::synth
