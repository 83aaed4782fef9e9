#include "synth/textured_box.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace haptic::synth {

namespace {

constexpr double kTwoPi = 6.283185307179586;

cv::Mat to_float_gray(const cv::Mat &m) {
  cv::Mat g, f;
  if (m.channels() == 3)
    cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  else
    g = m;
  g.convertTo(f, CV_32F);
  return f;
}

cv::Matx33d rodrigues(const cv::Vec3d &v) {
  cv::Matx33d r;
  cv::Rodrigues(v, r);
  return r;
}

}  // namespace

cv::Mat random_texture(cv::Size size, uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat m(size, CV_8UC1);
  cv::randu(m, 90, 160);
  std::uniform_int_distribution<int> x(0, size.width - 1), y(0, size.height - 1), g(0, 255),
      r(3, std::max(4, std::min(size.width, size.height) / 8));
  for (int i = 0; i < 220; ++i) {
    if (i % 2)
      cv::rectangle(m, cv::Rect(x(rng), y(rng), r(rng), r(rng)), cv::Scalar(g(rng)), cv::FILLED);
    else
      cv::circle(m, cv::Point(x(rng), y(rng)), r(rng) / 2, cv::Scalar(g(rng)), cv::FILLED);
  }
  return m;
}

TexturedBox::TexturedBox(const TexturedBoxParams &p, const std::vector<cv::Mat> &textures,
                         const cv::Mat &background)
    : p_(p) {
  if (textures.empty() || background.empty())
    throw std::invalid_argument("TexturedBox needs at least one texture and a background");
  for (int i = 0; i < 6; ++i)
    faces_.push_back(to_float_gray(textures[size_t(i) % textures.size()]));
  cv::resize(to_float_gray(background), background_, p.image_size_px, 0, 0, cv::INTER_AREA);
}

cv::Matx33d TexturedBox::camera_matrix() const {
  return {p_.focal_length_px,
          0,
          0.5 * (p_.image_size_px.width - 1),
          0,
          p_.focal_length_px,
          0.5 * (p_.image_size_px.height - 1),
          0,
          0,
          1};
}

int64_t TexturedBox::pts_ns(int frame) const {
  return std::llround(frame * 1e9 / p_.fps);
}

PoseTruth TexturedBox::pose(int frame) const {
  auto at = [this](double t, cv::Matx33d &r, cv::Vec3d &tr) {
    cv::Vec3d w, s;
    for (int i = 0; i < 3; ++i) {
      w[i] = p_.swing_rad[i] * std::sin(kTwoPi * p_.swing_hz[i] * t);
      s[i] = p_.sway_m[i] * std::sin(kTwoPi * p_.sway_hz[i] * t);
    }
    r = rodrigues(w) * rodrigues(p_.initial_rotation_rad);
    tr = p_.position_m + s;
  };
  PoseTruth out;
  cv::Matx33d rp;
  cv::Vec3d tp;
  at(frame / p_.fps, out.rotation, out.translation_m);
  at((frame - 1) / p_.fps, rp, tp);
  out.linear_velocity_m_s = (out.translation_m - tp) * p_.fps;
  cv::Vec3d w;
  cv::Rodrigues(out.rotation * rp.t(), w);
  out.angular_velocity_rad_s = w * p_.fps;
  return out;
}

int TexturedBox::trace(const cv::Matx33d &r, const cv::Vec3d &t, double x, double y,
                       cv::Vec3d *hit) const {
  const cv::Matx33d k = camera_matrix();
  // The ray in the model frame: origin o, direction d.
  const cv::Vec3d dc((x - k(0, 2)) / k(0, 0), (y - k(1, 2)) / k(1, 1), 1.0);
  const cv::Vec3d o = r.t() * (-t), d = r.t() * dc;
  double t_near = -1e300, t_far = 1e300;
  int face = -1;
  for (int a = 0; a < 3; ++a) {
    const double h = 0.5 * p_.size_m[a];
    if (std::abs(d[a]) < 1e-12) {
      if (std::abs(o[a]) > h) return -1;
      continue;
    }
    double t0 = (-h - o[a]) / d[a], t1 = (h - o[a]) / d[a];
    int f0 = 2 * a + 1, f1 = 2 * a;  // face 2a: +h, 2a+1: −h
    if (t0 > t1) std::swap(t0, t1), std::swap(f0, f1);
    if (t0 > t_near) t_near = t0, face = f0;
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far || t_near <= 0.0) return -1;
  *hit = o + d * t_near;
  return face;
}

float TexturedBox::texel(int face, const cv::Vec3d &m) const {
  const int a = face / 2, u = (a + 1) % 3, v = (a + 2) % 3;
  const cv::Mat &tex = faces_[size_t(face)];
  const double su = (m[u] / p_.size_m[u] + 0.5) * (tex.cols - 1);
  const double sv = (m[v] / p_.size_m[v] + 0.5) * (tex.rows - 1);
  const int iu = std::clamp(int(su), 0, tex.cols - 2), iv = std::clamp(int(sv), 0, tex.rows - 2);
  const float fu = float(su - iu), fv = float(sv - iv);
  const float *r0 = tex.ptr<float>(iv), *r1 = tex.ptr<float>(iv + 1);
  return (r0[iu] * (1 - fu) + r0[iu + 1] * fu) * (1 - fv) +
         (r1[iu] * (1 - fu) + r1[iu + 1] * fu) * fv;
}

void TexturedBox::render(int frame, cv::Mat &gray8) const {
  const PoseTruth pt = pose(frame);
  cv::Mat f = background_.clone();
  // 2×2 supersampling on the box's edges is not needed for tracking: one ray per pixel.
  for (int y = 0; y < f.rows; ++y) {
    float *row = f.ptr<float>(y);
    for (int x = 0; x < f.cols; ++x) {
      cv::Vec3d hit;
      const int face = trace(pt.rotation, pt.translation_m, x, y, &hit);
      if (face >= 0) row[x] = texel(face, hit);
    }
  }
  if (p_.blur_sigma_px > 0) cv::GaussianBlur(f, f, cv::Size(0, 0), p_.blur_sigma_px);
  if (p_.noise_sigma > 0) {
    cv::Mat n(f.size(), CV_32F);
    cv::theRNG().state = uint64_t(p_.seed) * 1000003u + uint64_t(frame);
    cv::randn(n, 0.0, p_.noise_sigma);
    f += n;
  }
  f.convertTo(gray8, CV_8U);
}

CubeModelFile TexturedBox::model_file(int frame, int n_points, double min_distance_px) const {
  cv::Mat g;
  render(frame, g);
  const PoseTruth pt = pose(frame);
  // Where faces are seen well enough: the mask of pixels ≥ 6 px inside a face
  // that is turned ≥ 25° from edge-on.
  cv::Mat mask(g.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat face_id(g.size(), CV_8SC1, cv::Scalar(-1));
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) {
      cv::Vec3d hit;
      const int face = trace(pt.rotation, pt.translation_m, x, y, &hit);
      if (face < 0) continue;
      cv::Vec3d n(0, 0, 0);
      n[face / 2] = face % 2 ? -1.0 : 1.0;
      const cv::Vec3d nc = pt.rotation * n, pc = pt.rotation * hit + pt.translation_m;
      if (-nc.dot(pc) / cv::norm(pc) < std::sin(25.0 * kTwoPi / 360.0)) continue;
      face_id.at<signed char>(y, x) = static_cast<signed char>(face);
      mask.at<uint8_t>(y, x) = 255;
    }
  cv::erode(mask, mask, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(13, 13)));
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(g, corners, n_points, 0.01, min_distance_px, mask, 5);
  CubeModelFile m;
  for (const cv::Point2f &c : corners) {
    cv::Vec3d hit;
    if (trace(pt.rotation, pt.translation_m, c.x, c.y, &hit) < 0) continue;
    m.model_points_m.emplace_back(hit[0], hit[1], hit[2]);
    m.image_points_px.emplace_back(c.x, c.y);
  }
  m.focal_length_px = p_.focal_length_px;
  const cv::Matx33d k = camera_matrix();
  m.principal_point_px = {k(0, 2), k(1, 2)};
  m.image_size_px = p_.image_size_px;
  m.edge_m = p_.size_m[0];
  return m;
}

}  // namespace haptic::synth
