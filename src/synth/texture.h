// Periodic textures for the synthetic scenes.
//
// A scene samples its texture at sub-pixel positions many times, so the
// texture is generated once, is periodic (it tiles without a seam, so a plane
// can pan forever), and holds corners at every scale: 1/f filtered noise (the
// amplitude spectrum of natural images) plus random high-contrast polygons and
// discs, whose corners and edges are what Shi-Tomasi picks.
#pragma once

#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>

namespace haptic::synth {

// A periodic grey-level texture, values roughly 0..255 (not clipped).
// The stored texture is band-limited (Gaussian, sigma 0.8 px, applied
// periodically) so that sub-pixel sampling is faithful.
class PeriodicTexture {
 public:
  PeriodicTexture() = default;
  // size: the period in px (both sides >= 16). seed: deterministic content.
  // mean, contrast_sd: grey level and standard deviation of the result.
  PeriodicTexture(cv::Size period_px, uint32_t seed, double mean = 128.0,
                  double contrast_sd = 55.0);

  // Wraps an existing image (CV_32FC1, any content) as one period, band-limited
  // like the generated ones; for atlases such as the cube's faces.
  static PeriodicTexture from_image(const cv::Mat &image32f);

  cv::Size period_px() const { return period_px_; }
  bool empty() const { return tex_.empty(); }
  // CV_32FC1, (h+3)×(w+3): the period with one texel of wrap before and two after.
  const cv::Mat &data() const { return tex_; }

  // Sample at texture position (u, v), px, wrapping around the period, by
  // Catmull-Rom bicubic interpolation: its phase error on a sub-pixel shift is
  // far below bilinear's (which biases measured motion by up to ~0.03 px), so
  // the image motion of the rendered frame is the nominal one.
  float sample(double u_px, double v_px) const {
    const double fu = std::floor(u_px), fv = std::floor(v_px);
    int iu = static_cast<int>(static_cast<int64_t>(fu) % period_px_.width);
    int iv = static_cast<int>(static_cast<int64_t>(fv) % period_px_.height);
    if (iu < 0) iu += period_px_.width;
    if (iv < 0) iv += period_px_.height;
    float wu[4], wv[4];
    catmull_rom(static_cast<float>(u_px - fu), wu);
    catmull_rom(static_cast<float>(v_px - fv), wv);
    // tex_ starts one texel before the period's origin: row iv of the period is iv + 1.
    float acc = 0.0f;
    for (int j = 0; j < 4; ++j) {
      const float *r = tex_.ptr<float>(iv + j) + iu;
      acc += wv[j] * (wu[0] * r[0] + wu[1] * r[1] + wu[2] * r[2] + wu[3] * r[3]);
    }
    return acc;
  }

 private:
  static void catmull_rom(float a, float w[4]) {
    w[0] = ((-0.5f * a + 1.0f) * a - 0.5f) * a;
    w[1] = (1.5f * a - 2.5f) * a * a + 1.0f;
    w[2] = ((-1.5f * a + 2.0f) * a + 0.5f) * a;
    w[3] = (0.5f * a - 0.5f) * a * a;
  }

  cv::Size period_px_;
  cv::Mat tex_;
};

}  // namespace haptic::synth
