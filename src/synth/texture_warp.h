// A real photograph warped along a known path, for measuring motion on real
// textures (hapticgen --texture, the report's real-footage section).
//
// The generated scenes (synth/scene.h) use textures made of 1/f noise and
// polygons; a photograph has what they lack: large flat areas, repeated
// structure, soft edges, JPEG artefacts. Here the photograph is the plane of
// a Pan, Rotate or Zoom scene, moved exactly as SceneRenderer moves its plane,
// so the ground truth (truth(), velocity_at(), region_velocity()) is the same
// closed form, delegated to a textureless SceneRenderer with the same motion.
//
// How the photograph becomes a plane:
//  - scaled up (bicubic) when it does not cover the frame, never down unless
//    its longer side exceeds 2048 px;
//  - mirrored at its borders into a 2w×2h tile, which is periodic and
//    seamless, so the plane never ends (a pan runs off the photo into its
//    mirror image, which moves with it);
//  - band-limited like every synthetic texture (Gaussian σ = 0.8 px) and
//    sampled by Catmull-Rom at full precision (PeriodicTexture), so sub-pixel
//    motion is faithful (cv::warpAffine would quantise positions to 1/32 px).
// The photograph's centre is at the frame's centre at t = 0.
//
// Degradations, in the order a camera applies them:
//  - motion blur: the frame integrates the scene over an exposure of
//    shutter/fps centred on the frame time (centred, so a pan's blurred frames
//    are still displaced by the chord of the truth);
//  - Gaussian blur (defocus), blur_sigma_px;
//  - illumination drift (grey levels/s, added);
//  - noise: signal-dependent shot noise, variance shot_noise·I (I in grey
//    levels, a sensor's photon noise with gain shot_noise), plus additive
//    Gaussian read noise noise_sigma, fresh every frame; then 8-bit rounding.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "synth/scene.h"
#include "synth/texture.h"

namespace haptic::synth {

struct TextureWarpParams {
  // kind must be Pan, Rotate or Zoom; its size, timing, motion, noise_sigma,
  // blur_sigma_px, illumination_per_s and seed apply; textureless is ignored.
  SceneParams scene;
  double shot_noise = 0.0;  // variance per grey level (0: none)
  double shutter = 0.0;     // exposure as a fraction of the frame interval, 0..1 (0: none)
};

class TextureWarpRenderer {
 public:
  // photo: CV_8UC1, CV_8UC3 (BGR) or CV_8UC4 (BGRA), at least 16×16 px.
  // Throws std::invalid_argument with a sentence naming the problem.
  TextureWarpRenderer(const cv::Mat &photo, const TextureWarpParams &p);
  ~TextureWarpRenderer();
  TextureWarpRenderer(TextureWarpRenderer &&) noexcept;
  TextureWarpRenderer &operator=(TextureWarpRenderer &&) noexcept;

  const TextureWarpParams &params() const { return p_; }
  // The plane's tile size (2× the photograph as used, after scaling).
  cv::Size tile_px() const { return plane_.period_px(); }
  // Sub-frame samples integrated per frame (1 without motion blur).
  int exposure_samples() const { return samples_; }

  // Allocate `out` only when its size or type is wrong (per-thread scratch).
  void render_gray(int index, cv::Mat &out_gray8) const;
  void render_bgr(int index, cv::Mat &out_bgr) const;  // grey replicated

  FrameTruth truth(int index) const { return motion_.truth(index); }
  int64_t pts_ns(int index) const { return motion_.pts_ns(index); }
  int64_t frame_duration_ns() const { return motion_.frame_duration_ns(); }
  cv::Vec2d velocity_at(cv::Point2d p_px, int index) const {
    return motion_.velocity_at(p_px, index);
  }
  cv::Vec2d region_velocity(const cv::Rect2d &roi_px, int index, double step_px = 2.0) const {
    return motion_.region_velocity(roi_px, index, step_px);
  }

 private:
  // Image point at time t to tile coordinates.
  cv::Matx23d image_to_tile(double t_s) const;
  void render_plane(double t_s, cv::Mat &frame32, bool accumulate) const;

  TextureWarpParams p_;
  SceneRenderer motion_;  // the same motion, textureless: the truth
  PeriodicTexture plane_;
  cv::Point2d centre_px_, photo_centre_px_;
  int samples_ = 1;
};

}  // namespace haptic::synth
