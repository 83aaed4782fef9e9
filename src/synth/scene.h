// Synthetic scenes with exact ground truth, for the tests, the demo
// (hapticgen) and the benchmarks (tests/bench).
//
// Every frame is rendered from closed-form motion by sampling precomputed
// periodic textures bilinearly at sub-pixel positions, so the true image motion
// of every pixel is known exactly. Frame `index` shows the scene at time
// t = index / fps. A tracker that compares frame index-1 with frame index
// measures the chord displacement over that interval divided by Δt = 1/fps:
// that is what `truth()` and `velocity_at()` report (not the instantaneous
// derivative, which differs for rotation, zoom and bounces).
//
// Conventions (src/README.md, Conventions): image x right, y down, px, pixel
// (x, y) has its centre at (x, y); times in ns; velocities in px/s.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "synth/texture.h"

namespace haptic::synth {

enum class SceneKind {
  Pan,      // the whole textured plane translates at pan_velocity_px_s
  Objects,  // textured rectangles over a static textured background, bouncing off the edges
  Rotate,   // the plane rotates (and optionally scales) about the image centre
  Zoom,     // the plane scales (and optionally rotates) about the image centre
  Cube,     // a textured cube seen by a pinhole camera (6DOF, thesis 3.3)
};

struct MovingObject {
  cv::Point2d start_px;     // top-left corner at t = 0
  cv::Size2d size_px;       // must fit inside the frame
  cv::Vec2d velocity_px_s;  // reflected at the frame edges
};

// 6DOF scene (SceneKind::Cube): a cube of side edge_m, its centre at
// position_m + linear_velocity_m_s·t in the camera frame (x right, y down,
// z forward, metres), orientation R(t) = exp([angular_velocity_rad_s]× t)·R0
// with R0 = Rodrigues(initial_rotation_rad). Pinhole camera, no distortion.
struct CubeParams {
  double edge_m = 0.10;
  double focal_length_px = 0.0;            // 0: 0.9 × image width
  cv::Point2d principal_point_px{-1, -1};  // negative: image centre ((w-1)/2, (h-1)/2)
  cv::Vec3d position_m{0.0, 0.0, 0.45};
  // Default: seen along its diagonal (three faces, 27 model points), turning
  // slowly enough that all 27 stay in view for 60 frames and two faces for 90.
  cv::Vec3d initial_rotation_rad{-1.546, 1.546, 0.0};
  cv::Vec3d linear_velocity_m_s{0.03, -0.015, 0.02};
  cv::Vec3d angular_velocity_rad_s{0.1, 0.2, 0.1};
};

struct SceneParams {
  SceneKind kind = SceneKind::Pan;
  int width_px = 640, height_px = 480;
  double fps = 30.0;
  int n_frames = 90;
  cv::Vec2d pan_velocity_px_s{120.0, -40.0};  // Pan
  std::vector<MovingObject> objects;          // Objects
  // Rotate / Zoom, about the image centre ((w-1)/2, (h-1)/2). Scale at time t is
  // exp(zoom_per_s·t) (positive zooms in), angle is rotation_rad_s·t
  // (positive turns from +x towards +y, i.e. clockwise on screen).
  double rotation_rad_s = 0.0, zoom_per_s = 0.0;
  CubeParams cube;                  // Cube
  double noise_sigma = 0.0;         // additive Gaussian, grey levels, fresh every frame
  double blur_sigma_px = 0.0;       // Gaussian blur of the rendered frame, before noise
  double illumination_per_s = 0.0;  // brightness drift, grey levels per second (added)
  bool textureless = false;         // flat grey: no features at all
  uint32_t seed = 1;
};

// id 0 is the background (Objects), the whole plane (Pan, Rotate, Zoom) or the
// cube (Cube); ids 1..n are params.objects in order.
struct ObjectTruth {
  int id = 0;
  cv::Rect2d box_px;        // where it is in frame `index` (the whole frame for id 0 of a plane)
  cv::Vec2d velocity_px_s;  // chord velocity over [index-1, index] of its reference point
      // (box centre; the image centre for a plane; projected centre for the cube)
  double rotation_rad_s = 0.0;  // in-plane angle rate over the interval (Rotate, Zoom)
  double zoom_per_s = 0.0;      // log scale rate over the interval (Rotate, Zoom)
};

// Cube pose: X_camera = R·X_model + T, model origin at the cube centre.
struct PoseTruth {
  cv::Matx33d rotation;              // R
  cv::Vec3d translation_m;           // T
  cv::Vec3d linear_velocity_m_s;     // (T(index) − T(index−1)) · fps
  cv::Vec3d angular_velocity_rad_s;  // log(R(index)·R(index−1)ᵀ) · fps, camera frame
};

struct FrameTruth {
  int index = 0;
  int64_t pts_ns = 0;  // round(index · 1e9 / fps)
  std::vector<ObjectTruth> objects;
  bool has_pose = false;  // Cube only
  PoseTruth pose;
};

class CubeModel;  // synth/cube.h

class SceneRenderer {
 public:
  // Throws std::invalid_argument with a sentence naming the bad field.
  explicit SceneRenderer(const SceneParams &p);
  ~SceneRenderer();
  SceneRenderer(SceneRenderer &&) noexcept;
  SceneRenderer &operator=(SceneRenderer &&) noexcept;

  const SceneParams &params() const { return p_; }

  // Allocates `out` only when its size or type is wrong, so a caller reusing
  // one Mat renders without heap allocation (thread-safe: scratch is per thread).
  void render_gray(int index, cv::Mat &out_gray8) const;  // CV_8UC1, width×height
  void render_bgr(int index, cv::Mat &out_bgr) const;     // CV_8UC3 (grey replicated)

  FrameTruth truth(int index) const;
  int64_t pts_ns(int index) const;
  int64_t frame_duration_ns() const;

  // Chord velocity over [index-1, index] of the scene point that is at p_px in
  // frame `index` (the topmost object there, else the background).
  cv::Vec2d velocity_at(cv::Point2d p_px, int index) const;
  // Mean of velocity_at over the pixels of roi_px (clipped to the frame),
  // sampled every step_px: what an ideal dense estimator reports for a region.
  cv::Vec2d region_velocity(const cv::Rect2d &roi_px, int index, double step_px = 2.0) const;

  // Top-left corner of object k (0-based into params().objects) at time t.
  cv::Point2d object_position_px(size_t k, double t_s) const;
  const CubeModel *cube() const { return cube_.get(); }

 private:
  // Maps an image point at time t to texture coordinates (plane scenes).
  cv::Matx23d plane_image_to_texture(double t_s) const;
  void render_scene(int index, cv::Mat &frame32) const;
  void finish(int index, const cv::Mat &frame32, cv::Mat &out_gray8) const;

  SceneParams p_;
  cv::Point2d centre_px_;
  PeriodicTexture plane_;    // background / plane
  PeriodicTexture objects_;  // shared by all objects, each at its own offset
  std::vector<cv::Vec2d> object_offset_px_;
  std::unique_ptr<CubeModel> cube_;
};

SceneParams default_scene(SceneKind kind, int w, int h);
// Two textured objects moving in opposite directions over a static background.
SceneParams default_objects_scene(int w, int h);
bool parse_scene_kind(const std::string &name, SceneKind *out);
const char *scene_kind_name(SceneKind kind);

}  // namespace haptic::synth
