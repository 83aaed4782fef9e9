#include "synth/texture_warp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace haptic::synth {

namespace {

void check(bool ok, const std::string &what) {
  if (!ok) throw std::invalid_argument("texture scene: " + what);
}

SceneParams motion_only(const SceneParams &p) {
  SceneParams m = p;
  m.textureless = true;  // the truth needs no texture
  return m;
}

uint64_t frame_seed(uint32_t seed, int index) {
  // splitmix64 of (seed, index), another stream than SceneRenderer's.
  uint64_t z = (uint64_t(seed) << 32) ^ uint64_t(uint32_t(index)) ^ 0xD1B54A32D192ED03ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return z ? z : 1;
}

// The photograph as a grey plane: scaled to cover the frame, mirrored into a
// seamless 2w×2h tile (see the header).
cv::Mat mirrored_tile(const cv::Mat &photo, cv::Size frame) {
  check(!photo.empty() && photo.depth() == CV_8U &&
            (photo.channels() == 1 || photo.channels() == 3 || photo.channels() == 4),
        "the photograph must be 8-bit grey, BGR or BGRA");
  check(photo.cols >= 16 && photo.rows >= 16, "the photograph must be at least 16x16 px");
  cv::Mat grey;
  if (photo.channels() == 3)
    cv::cvtColor(photo, grey, cv::COLOR_BGR2GRAY);
  else if (photo.channels() == 4)
    cv::cvtColor(photo, grey, cv::COLOR_BGRA2GRAY);
  else
    grey = photo;
  const double cover = std::max(frame.width / double(grey.cols), frame.height / double(grey.rows));
  const double cap = 2048.0 / std::max(grey.cols, grey.rows);
  cv::Mat scaled;
  if (cover > 1.0) {
    const cv::Size s(int(std::ceil(grey.cols * cover)), int(std::ceil(grey.rows * cover)));
    cv::resize(grey, scaled, s, 0, 0, cv::INTER_CUBIC);
  } else if (cap < 1.0) {
    const cv::Size s(std::max(frame.width, int(std::lround(grey.cols * cap))),
                     std::max(frame.height, int(std::lround(grey.rows * cap))));
    cv::resize(grey, scaled, s, 0, 0, cv::INTER_AREA);
  } else {
    scaled = grey;
  }
  cv::Mat f32;
  scaled.convertTo(f32, CV_32F);
  cv::Mat tile(2 * f32.rows, 2 * f32.cols, CV_32F);
  const int w = f32.cols, h = f32.rows;
  f32.copyTo(tile(cv::Rect(0, 0, w, h)));
  cv::flip(f32, tile(cv::Rect(w, 0, w, h)), 1);
  cv::flip(f32, tile(cv::Rect(0, h, w, h)), 0);
  cv::flip(f32, tile(cv::Rect(w, h, w, h)), -1);
  return tile;
}

}  // namespace

TextureWarpRenderer::TextureWarpRenderer(const cv::Mat &photo, const TextureWarpParams &p)
    : p_(p), motion_(motion_only(p.scene)) {
  const SceneKind k = p.scene.kind;
  check(k == SceneKind::Pan || k == SceneKind::Rotate || k == SceneKind::Zoom,
        "the scene must be pan, rotate or zoom");
  check(std::isfinite(p.shot_noise) && p.shot_noise >= 0.0, "shot_noise must be >= 0");
  check(std::isfinite(p.shutter) && p.shutter >= 0.0 && p.shutter <= 1.0,
        "shutter must be in [0, 1]");
  const cv::Size frame(p.scene.width_px, p.scene.height_px);
  const cv::Mat tile = mirrored_tile(photo, frame);
  plane_ = PeriodicTexture::from_image(tile);
  centre_px_ = {(frame.width - 1) / 2.0, (frame.height - 1) / 2.0};
  photo_centre_px_ = {(tile.cols / 2 - 1) / 2.0, (tile.rows / 2 - 1) / 2.0};
  if (p.shutter > 0.0) {
    // Enough sub-frame samples that consecutive ones are under half a pixel
    // apart where the image moves fastest (a corner or the centre).
    double fastest_px_s = 0.0;
    const cv::Point2d probes[] = {{0, 0},
                                  {frame.width - 1.0, 0},
                                  {0, frame.height - 1.0},
                                  {frame.width - 1.0, frame.height - 1.0},
                                  centre_px_};
    for (const cv::Point2d &q : probes)
      fastest_px_s = std::max(fastest_px_s, cv::norm(motion_.velocity_at(q, 1)));
    const double blur_px = fastest_px_s * p.shutter / p.scene.fps;
    samples_ = std::clamp(1 + int(std::ceil(2.0 * blur_px)), 2, 32);
  }
}

TextureWarpRenderer::~TextureWarpRenderer() = default;
TextureWarpRenderer::TextureWarpRenderer(TextureWarpRenderer &&) noexcept = default;
TextureWarpRenderer &TextureWarpRenderer::operator=(TextureWarpRenderer &&) noexcept = default;

cv::Matx23d TextureWarpRenderer::image_to_tile(double t) const {
  // As SceneRenderer moves its plane: pan u = p − v·t; rotate / zoom
  // u = c + R(−θ)·(p − c)/s; then the photograph's centre at c.
  cv::Matx22d A(1, 0, 0, 1);
  cv::Vec2d off(0, 0);
  if (p_.scene.kind == SceneKind::Pan) {
    off = -p_.scene.pan_velocity_px_s * t;
  } else {
    const double inv_s = std::exp(-p_.scene.zoom_per_s * t);
    const double th = p_.scene.rotation_rad_s * t;
    const double a = std::cos(th) * inv_s, b = std::sin(th) * inv_s;
    A = cv::Matx22d(a, b, -b, a);
    const cv::Vec2d c(centre_px_.x, centre_px_.y);
    off = c - A * c;
  }
  off += cv::Vec2d(photo_centre_px_.x - centre_px_.x, photo_centre_px_.y - centre_px_.y);
  return {A(0, 0), A(0, 1), off[0], A(1, 0), A(1, 1), off[1]};
}

void TextureWarpRenderer::render_plane(double t, cv::Mat &frame, bool accumulate) const {
  const cv::Matx23d m = image_to_tile(t);
  const float w = 1.0f / static_cast<float>(samples_);
  for (int y = 0; y < frame.rows; ++y) {
    float *row = frame.ptr<float>(y);
    const double u0 = m(0, 1) * y + m(0, 2), v0 = m(1, 1) * y + m(1, 2);
    if (accumulate) {
      for (int x = 0; x < frame.cols; ++x)
        row[x] += w * plane_.sample(u0 + m(0, 0) * x, v0 + m(1, 0) * x);
    } else {
      for (int x = 0; x < frame.cols; ++x)
        row[x] = plane_.sample(u0 + m(0, 0) * x, v0 + m(1, 0) * x);
    }
  }
}

void TextureWarpRenderer::render_gray(int index, cv::Mat &out) const {
  thread_local cv::Mat frame;
  const SceneParams &s = p_.scene;
  frame.create(s.height_px, s.width_px, CV_32FC1);
  out.create(s.height_px, s.width_px, CV_8UC1);
  const double t = index / s.fps;
  if (samples_ == 1) {
    render_plane(t, frame, false);
  } else {
    frame.setTo(0.0);
    const double exposure_s = p_.shutter / s.fps;
    for (int k = 0; k < samples_; ++k)
      render_plane(t + ((k + 0.5) / samples_ - 0.5) * exposure_s, frame, true);
  }
  if (s.blur_sigma_px > 0.0)
    cv::GaussianBlur(frame, frame, cv::Size(), s.blur_sigma_px, s.blur_sigma_px,
                     cv::BORDER_REFLECT);
  const double offset = s.illumination_per_s * t;
  const bool noisy = s.noise_sigma > 0.0 || p_.shot_noise > 0.0;
  const double read_var = s.noise_sigma * s.noise_sigma;
  cv::RNG rng(frame_seed(s.seed, index));
  for (int y = 0; y < frame.rows; ++y) {
    const float *src = frame.ptr<float>(y);
    uint8_t *dst = out.ptr<uint8_t>(y);
    for (int x = 0; x < frame.cols; ++x) {
      double v = src[x] + offset;
      if (noisy) v += rng.gaussian(std::sqrt(read_var + p_.shot_noise * std::max(v, 0.0)));
      dst[x] = cv::saturate_cast<uint8_t>(v);
    }
  }
}

void TextureWarpRenderer::render_bgr(int index, cv::Mat &out) const {
  thread_local cv::Mat gray;
  render_gray(index, gray);
  cv::cvtColor(gray, out, cv::COLOR_GRAY2BGR);
}

}  // namespace haptic::synth
