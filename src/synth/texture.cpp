#include "synth/texture.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace haptic::synth {

namespace {

// Band-limited 1/f noise, periodic by construction (filtered in the DFT domain).
// Amplitude ∝ 1/f gives equal contrast per octave, so corners exist at every
// scale; the Gaussian roll-off above ~0.3 cycles/px keeps sub-pixel sampling
// free of aliasing.
cv::Mat pink_noise(cv::Size size, cv::RNG &rng) {
  cv::Mat white(size, CV_32F);
  rng.fill(white, cv::RNG::NORMAL, 0.0, 1.0);
  cv::Mat spectrum;
  cv::dft(white, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const double f_max = 0.3, f_min = 1.5 / std::max(size.width, size.height);
  for (int ky = 0; ky < size.height; ++ky) {
    const double fy = (ky <= size.height / 2 ? ky : ky - size.height) / double(size.height);
    auto *row = spectrum.ptr<cv::Vec2f>(ky);
    for (int kx = 0; kx < size.width; ++kx) {
      const double fx = (kx <= size.width / 2 ? kx : kx - size.width) / double(size.width);
      const double f = std::sqrt(fx * fx + fy * fy);
      const double gain = f < f_min ? 0.0 : std::exp(-(f / f_max) * (f / f_max)) / f;
      row[kx] *= static_cast<float>(gain);
    }
  }
  cv::Mat noise;
  cv::idft(spectrum, noise, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  return noise;
}

// Periodic Gaussian low-pass (in the DFT domain, so the texture stays seamless).
void band_limit(cv::Mat &img, double sigma_px) {
  cv::Mat spectrum;
  cv::dft(img, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const double k = 2.0 * CV_PI * CV_PI * sigma_px * sigma_px;
  for (int ky = 0; ky < img.rows; ++ky) {
    const double fy = (ky <= img.rows / 2 ? ky : ky - img.rows) / double(img.rows);
    auto *row = spectrum.ptr<cv::Vec2f>(ky);
    for (int kx = 0; kx < img.cols; ++kx) {
      const double fx = (kx <= img.cols / 2 ? kx : kx - img.cols) / double(img.cols);
      row[kx] *= static_cast<float>(std::exp(-k * (fx * fx + fy * fy)));
    }
  }
  cv::idft(spectrum, img, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
}

// Draws a shape at every periodic copy that can touch the tile, so shapes that
// cross the border wrap around instead of being cut.
void fill_wrapped(cv::Mat &img8, const std::vector<cv::Point> &poly, int radius,
                  const cv::Scalar &grey) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const cv::Point shift(dx * img8.cols, dy * img8.rows);
      if (radius > 0) {
        const cv::Point c = poly[0] + shift;
        if (c.x + radius < 0 || c.y + radius < 0 || c.x - radius >= img8.cols ||
            c.y - radius >= img8.rows)
          continue;
        cv::circle(img8, c, radius, grey, cv::FILLED, cv::LINE_AA);
      } else {
        std::vector<cv::Point> moved(poly.size());
        for (size_t i = 0; i < poly.size(); ++i) moved[i] = poly[i] + shift;
        cv::fillConvexPoly(img8, moved, grey, cv::LINE_AA);
      }
    }
  }
}

}  // namespace

PeriodicTexture::PeriodicTexture(cv::Size period_px, uint32_t seed, double mean, double contrast_sd)
    : period_px_(period_px) {
  if (period_px.width < 16 || period_px.height < 16)
    throw std::invalid_argument("PeriodicTexture: period must be at least 16x16 px");
  cv::RNG rng(0x9E3779B97F4A7C15ULL ^ (uint64_t(seed) * 0x2545F4914F6CDD1DULL + 1));

  cv::Mat noise = pink_noise(period_px, rng);
  cv::Scalar m, sd;
  cv::meanStdDev(noise, m, sd);
  // Noise carries 60 % of the contrast; shapes bring the rest and the corners.
  cv::Mat base8;
  noise.convertTo(base8, CV_8U, 0.6 * contrast_sd / std::max(sd[0], 1e-9),
                  mean - 0.6 * contrast_sd * m[0] / std::max(sd[0], 1e-9));

  // Random polygons (3 to 5 corners) and discs, sizes 3..40 px, about one per
  // 900 px² so a 21×21 LK window nearly always sees an edge or a corner.
  const int n_shapes = period_px.area() / 900;
  for (int i = 0; i < n_shapes; ++i) {
    const cv::Point c(rng.uniform(0, period_px.width), rng.uniform(0, period_px.height));
    const double r = std::exp(rng.uniform(std::log(3.0), std::log(40.0)));
    // Grey far from the local mean: dark or bright, never mid-grey.
    const double g = rng.uniform(0, 2) ? rng.uniform(190.0, 255.0) : rng.uniform(0.0, 65.0);
    if (rng.uniform(0, 5) == 0) {
      fill_wrapped(base8, {c}, std::max(2, int(std::lround(r))), cv::Scalar(g));
      continue;
    }
    const int n = rng.uniform(3, 6);
    const double phase = rng.uniform(0.0, 2.0 * CV_PI);
    std::vector<cv::Point> poly(n);
    for (int k = 0; k < n; ++k) {
      const double a = phase + 2.0 * CV_PI * (k + rng.uniform(-0.25, 0.25)) / n;
      const double rk = r * rng.uniform(0.6, 1.0);
      poly[k] =
          c + cv::Point(int(std::lround(rk * std::cos(a))), int(std::lround(rk * std::sin(a))));
    }
    fill_wrapped(base8, poly, 0, cv::Scalar(g));
  }

  cv::Mat f32;
  base8.convertTo(f32, CV_32F);
  band_limit(f32, 0.8);
  cv::meanStdDev(f32, m, sd);
  f32.convertTo(f32, CV_32F, contrast_sd / std::max(sd[0], 1e-9),
                mean - contrast_sd * m[0] / std::max(sd[0], 1e-9));
  // Wrap border so that the 4×4 bicubic footprint never needs a modulo.
  cv::copyMakeBorder(f32, tex_, 1, 2, 1, 2, cv::BORDER_WRAP);
}

PeriodicTexture PeriodicTexture::from_image(const cv::Mat &image32f) {
  if (image32f.type() != CV_32FC1 || image32f.cols < 16 || image32f.rows < 16)
    throw std::invalid_argument("PeriodicTexture::from_image: needs CV_32FC1, at least 16x16");
  PeriodicTexture t;
  t.period_px_ = image32f.size();
  cv::Mat f32 = image32f.clone();
  band_limit(f32, 0.8);
  cv::copyMakeBorder(f32, t.tex_, 1, 2, 1, 2, cv::BORDER_WRAP);
  return t;
}

}  // namespace haptic::synth
