// A box textured with images (photographs, or random_texture for tests)
// turning and swaying in front of a pinhole webcam like a hand-held object,
// with its exact pose per frame, and a model file made the way a user makes
// one for a real object (src/pose/README.md, "A model file for your
// object"): Shi-Tomasi corners of one frame, spread apart, on the box's
// visible faces, back-projected onto the box.
//
// Camera frame (OpenCV): x right, y down, z forward, metres. Model frame:
// origin at the box centre, axes along its edges (half-sizes size_m / 2);
// X_camera = R·X_model + T.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "synth/cube.h"
#include "synth/scene.h"

namespace haptic::synth {

struct TexturedBoxParams {
  cv::Size image_size_px{640, 480};
  double fps = 25.0;
  double focal_length_px = 600.0;                  // a VGA webcam's (~56° horizontal field)
  cv::Vec3d size_m{0.14, 0.10, 0.07};              // edges along model x, y, z
  cv::Vec3d position_m{0.0, 0.0, 0.40};            // centre at t = 0
  cv::Vec3d initial_rotation_rad{0.5, -0.6, 0.1};  // rotation vector
  // The hand: each axis swings as amplitude · sin(2π f t) (rotation vector
  // about the initial pose, rad; translation, m).
  cv::Vec3d swing_rad{0.35, 0.45, 0.2};
  cv::Vec3d swing_hz{0.23, 0.17, 0.11};
  cv::Vec3d sway_m{0.03, 0.02, 0.03};
  cv::Vec3d sway_hz{0.13, 0.19, 0.07};
  double noise_sigma = 2.0;    // grey levels, fresh every frame
  double blur_sigma_px = 0.8;  // before the noise
  uint32_t seed = 1;
};

class TexturedBox {
 public:
  // textures: CV_8UC1 or CV_8UC3, any size, one per face (cycled when fewer
  // than 6); background likewise. Throws std::invalid_argument when empty.
  TexturedBox(const TexturedBoxParams &p, const std::vector<cv::Mat> &textures,
              const cv::Mat &background);

  const TexturedBoxParams &params() const { return p_; }
  cv::Matx33d camera_matrix() const;
  PoseTruth pose(int frame) const;
  int64_t pts_ns(int frame) const;
  // CV_8UC1 image_size_px.
  void render(int frame, cv::Mat &gray8) const;
  // Up to n_points Shi-Tomasi corners of frame `frame` (at least
  // min_distance_px apart, ≥ 6 px inside a face seen at ≥ 25° from edge-on),
  // back-projected onto the box: model_points (m), image_points (px), camera.
  CubeModelFile model_file(int frame, int n_points, double min_distance_px = 8.0) const;

 private:
  // Face hit by the ray through pixel (x, y) under pose (r, t): 0..5 or -1;
  // the model point it hits.
  int trace(const cv::Matx33d &r, const cv::Vec3d &t, double x, double y, cv::Vec3d *hit) const;
  float texel(int face, const cv::Vec3d &model_point) const;

  TexturedBoxParams p_;
  std::vector<cv::Mat> faces_;  // CV_32FC1, 0..255
  cv::Mat background_;          // CV_32FC1, image size
};

// A texture made here (tests may not depend on photographs): random
// rectangles and discs of random grey over noise, CV_8UC1.
cv::Mat random_texture(cv::Size size, uint32_t seed);

}  // namespace haptic::synth
