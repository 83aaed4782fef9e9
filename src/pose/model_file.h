// The model file of the 6DOF scene (thesis 3.3.1: POSIT needs a known model
// with its 2D-3D correspondences): the object's points and where they are
// in the first frame, and optionally the camera.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace haptic::pose {

// What the model file holds (issue 5): row i of image_points is row i of
// model_points seen in the first frame; a featuretrack with this file tracks
// exactly those points, with track id = row.
struct ModelFile {
  std::vector<cv::Point3d> model_points_m;   // object frame, metres
  std::vector<cv::Point2d> image_points_px;  // first frame, px
  std::optional<cv::Vec2d> focal_length_px;  // (fx, fy)
  std::optional<cv::Point2d> principal_point_px;
  std::optional<cv::Size> image_size_px;  // the image the values above refer to
};

// Reads an OpenCV FileStorage file (YAML, JSON or XML, told apart by content):
//   model_points     N×3 matrix, metres (an opencv-matrix, or a sequence of
//                    N sequences [x, y, z]); N ≥ 4, all finite;
//   image_points     N×2 matrix, px, the same N rows; all finite;
//   focal_length     optional, px: one number f (fx = fy = f) or [fx, fy], > 0;
//   principal_point  optional, px: [cx, cy];
//   image_size       optional, px: [width, height], > 0.
// Returns false with *error a sentence that names the file and the field
// ("model_points: row 2 has 2 values, expected 3 (x, y, z in metres)").
// Also refused: model points that are all coincident or collinear (no pose
// can be found from them). Coplanar points are accepted (see the fallbacks).
bool read_model_file(const std::string &path, ModelFile *out, std::string *error);

}  // namespace haptic::pose
