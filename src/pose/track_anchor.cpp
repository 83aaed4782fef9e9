#include "pose/track_anchor.h"

#include <algorithm>
#include <cmath>

namespace haptic::pose {

namespace {

constexpr int kNeighbours = 8;         // model points that define a row's local plane
constexpr double kPlanarity = 0.05;    // smallest / middle variance of a plane
constexpr double kMinGradient = 4.0;   // grey² per px, smallest eigenvalue: texture
constexpr double kConvergedPx = 0.05;  // a step this small ends the iteration

inline float bilinear(const cv::Mat &m, double x, double y) {
  const int x0 = int(x), y0 = int(y);
  const float ax = float(x - x0), ay = float(y - y0);
  const uchar *r0 = m.ptr<uchar>(y0) + x0;
  const uchar *r1 = r0 + m.step[0];
  return (1 - ay) * ((1 - ax) * r0[0] + ax * r0[1]) + ay * ((1 - ax) * r1[0] + ax * r1[1]);
}

inline bool inside(const cv::Mat &m, double x, double y) {
  return x >= 0 && y >= 0 && x < m.cols - 1 && y < m.rows - 1;
}

}  // namespace

TrackAnchor::TrackAnchor(const std::vector<cv::Point3d> &model_m, const AnchorOptions &options)
    : options_(options),
      model_m_(model_m),
      tangent_u_(model_m.size()),
      tangent_v_(model_m.size()),
      normal_(model_m.size()),
      has_plane_(model_m.size(), 0),
      seed_px_(model_m.size()),
      seed_ok_(model_m.size(), 0) {
  // Each row's local plane: the principal directions of it and its nearest
  // model points (their covariance's eigenvectors, largest first); fewer
  // neighbours when the nearest 8 are not coplanar (a row near an edge of a
  // box: its nearest few are on its own face).
  const size_t n = model_m.size();
  std::vector<std::pair<double, size_t>> d(n);
  for (size_t i = 0; i < n && n > 4; ++i) {
    for (size_t j = 0; j < n; ++j) d[j] = {cv::norm(model_m[j] - model_m[i]), j};
    const int most = int(std::min<size_t>(kNeighbours, n - 1));
    std::partial_sort(d.begin(), d.begin() + most + 1, d.end());
    for (int k = most; k >= 4 && !has_plane_[i]; k -= 2) {
      cv::Vec3d mean(0, 0, 0);
      for (int q = 0; q <= k; ++q) mean += cv::Vec3d(model_m[d[size_t(q)].second]);
      mean *= 1.0 / (k + 1);
      cv::Matx33d cov = cv::Matx33d::zeros();
      for (int q = 0; q <= k; ++q) {
        const cv::Vec3d x = cv::Vec3d(model_m[d[size_t(q)].second]) - mean;
        cov += x * x.t();
      }
      cv::Matx31d values;
      cv::Matx33d vectors;
      cv::eigen(cov, values, vectors);
      if (!(values(1) > 0.0) || values(2) > kPlanarity * values(1)) continue;
      tangent_u_[i] = cv::Vec3d(vectors(0, 0), vectors(0, 1), vectors(0, 2));
      tangent_v_[i] = cv::Vec3d(vectors(1, 0), vectors(1, 1), vectors(1, 2));
      normal_[i] = cv::Vec3d(vectors(2, 0), vectors(2, 1), vectors(2, 2));
      has_plane_[i] = 1;
    }
  }
  const size_t w = size_t(2 * options_.half_window_px + 3);
  template_.resize(w * w);
  gx_.resize(w * w);
  gy_.resize(w * w);
}

void TrackAnchor::reset() {
  have_image_ = have_pose_ = false;
  std::fill(seed_ok_.begin(), seed_ok_.end(), 0);
}

void TrackAnchor::set_seed_image(const cv::Mat &luma) {
  if (luma.empty() || luma.type() != CV_8UC1) return;
  luma.copyTo(seed_);  // reuses the buffer once grown
  have_image_ = true;
  have_pose_ = false;
  std::fill(seed_ok_.begin(), seed_ok_.end(), 0);
}

void TrackAnchor::set_seed_position(int row, cv::Point2d px) {
  if (row < 0 || size_t(row) >= seed_px_.size()) return;
  seed_px_[size_t(row)] = px;
  seed_ok_[size_t(row)] = 1;
}

void TrackAnchor::set_seed_pose(const cv::Matx33d &r, const cv::Vec3d &t_m) {
  seed_r_ = r;
  seed_t_m_ = t_m;
  have_pose_ = have_image_;
}

// The map from offsets around the row in the image of pose (r, t_m) to
// offsets around it in the seed frame, through the row's local plane: the
// projection's Jacobian on the plane (2×2: its two tangents) in each view,
// a = J_seed · J_now⁻¹.
bool TrackAnchor::local_affine(int row, const cv::Matx33d &r, const cv::Vec3d &t_m,
                               const CameraIntrinsics &camera, cv::Matx22d *a) const {
  const size_t i = size_t(row);
  auto jacobian = [&](const cv::Matx33d &rr, const cv::Vec3d &tt, cv::Matx22d *j) {
    const cv::Vec3d x = rr * cv::Vec3d(model_m_[i]) + tt;
    if (!(x[2] > 0.0)) return false;
    const cv::Vec3d n = rr * normal_[i];
    if (std::abs(n.dot(x)) < options_.min_facing_cos * cv::norm(x)) return false;
    const double z = x[2];
    const cv::Matx23d p(camera.fx_px / z, 0, -camera.fx_px * x[0] / (z * z), 0, camera.fy_px / z,
                        -camera.fy_px * x[1] / (z * z));
    const cv::Vec2d du = p * (rr * tangent_u_[i]), dv = p * (rr * tangent_v_[i]);
    *j = cv::Matx22d(du[0], dv[0], du[1], dv[1]);
    return true;
  };
  cv::Matx22d j_seed, j_now;
  if (!jacobian(seed_r_, seed_t_m_, &j_seed) || !jacobian(r, t_m, &j_now)) return false;
  const double det = cv::determinant(j_now);
  if (!(std::abs(det) > 1e-12)) return false;
  *a = j_seed * j_now.inv();
  const double area = std::abs(cv::determinant(*a));
  return area <= options_.max_area_change && area >= 1.0 / options_.max_area_change;
}

AnchorResult TrackAnchor::refine(int row, const cv::Mat &luma, const cv::Matx33d &r,
                                 const cv::Vec3d &t_m, const CameraIntrinsics &camera,
                                 cv::Point2d guess_px, cv::Point2d *out_px) {
  if (row < 0 || size_t(row) >= model_m_.size() || !has_plane_[size_t(row)])
    return AnchorResult::NoPlane;
  if (!seeded() || !seed_ok_[size_t(row)] || luma.empty() || luma.type() != CV_8UC1)
    return AnchorResult::Unseen;
  cv::Matx22d a;
  if (!local_affine(row, r, t_m, camera, &a)) return AnchorResult::Unseen;
  const int h = options_.half_window_px, hb = h + 1, wb = 2 * hb + 1;
  const cv::Point2d s = seed_px_[size_t(row)];
  // The warped template, with a 1 px border for its gradients: every corner
  // of the (affine, so convex) footprint inside the seed frame.
  for (int cy : {-hb, hb})
    for (int cx : {-hb, hb})
      if (!inside(seed_, s.x + a(0, 0) * cx + a(0, 1) * cy, s.y + a(1, 0) * cx + a(1, 1) * cy))
        return AnchorResult::Unseen;
  for (int y = -hb; y <= hb; ++y) {
    // Along a row of the template the seed position moves by A's first column.
    double sx = s.x - a(0, 0) * hb + a(0, 1) * y, sy = s.y - a(1, 0) * hb + a(1, 1) * y;
    float *t = &template_[size_t((y + hb) * wb)];
    for (int x = 0; x < wb; ++x, sx += a(0, 0), sy += a(1, 0)) t[x] = bilinear(seed_, sx, sy);
  }
  // Gauss-Newton on (dx, dy, brightness offset b): H = Σ J Jᵀ with
  // J = (∂T/∂x, ∂T/∂y, 1), fixed (inverse compositional).
  double hxx = 0, hxy = 0, hyy = 0, hx = 0, hy = 0;
  for (int y = -h; y <= h; ++y) {
    float rxx = 0, rxy = 0, ryy = 0, rx = 0, ry = 0;
    for (int x = -h; x <= h; ++x) {
      const size_t k = size_t((y + hb) * wb + x + hb);
      const float gx = 0.5f * (template_[k + 1] - template_[k - 1]);
      const float gy = 0.5f * (template_[k + size_t(wb)] - template_[k - size_t(wb)]);
      gx_[k] = gx, gy_[k] = gy;
      rxx += gx * gx, rxy += gx * gy, ryy += gy * gy, rx += gx, ry += gy;
    }
    hxx += rxx, hxy += rxy, hyy += ryy, hx += rx, hy += ry;
  }
  const double n_px = double((2 * h + 1) * (2 * h + 1));
  const cv::Matx33d hess(hxx, hxy, hx, hxy, hyy, hy, hx, hy, n_px);
  // Texture: the smallest eigenvalue of the gradients' 2×2 matrix, per px.
  const double sxx = hxx / n_px, sxy = hxy / n_px, syy = hyy / n_px;
  const double min_eig = 0.5 * (sxx + syy - std::sqrt((sxx - syy) * (sxx - syy) + 4 * sxy * sxy));
  if (!(min_eig > kMinGradient)) return AnchorResult::Flat;
  bool ok = false;
  const cv::Matx33d inv = hess.inv(cv::DECOMP_CHOLESKY);
  cv::Point2d p = guess_px;
  double mean_error = 1e300;
  const int w = 2 * h + 1;
  for (int it = 0; it < options_.max_iterations; ++it) {
    if (!inside(luma, p.x - h, p.y - h) || !inside(luma, p.x + h, p.y + h))
      return AnchorResult::Unseen;
    const int x0 = int(p.x), y0 = int(p.y);
    const float ax = float(p.x - x0), ay = float(p.y - y0);
    const float w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay), w10 = (1 - ax) * ay, w11 = ax * ay;
    double b0 = 0, b1 = 0, b2 = 0;
    for (int y = -h; y <= h; ++y) {
      const uchar *r0 = luma.ptr<uchar>(y0 + y) + x0 - h;
      const uchar *r1 = r0 + luma.step[0];
      const size_t k0 = size_t((y + hb) * wb + 1);
      const float *t = &template_[k0], *gx = &gx_[k0], *gy = &gy_[k0];
      float s0 = 0, s1 = 0, s2 = 0;
      for (int x = 0; x < w; ++x) {
        const float e = w00 * r0[x] + w01 * r0[x + 1] + w10 * r1[x] + w11 * r1[x + 1] - t[x];
        s0 += gx[x] * e, s1 += gy[x] * e, s2 += e;
      }
      b0 += s0, b1 += s1, b2 += s2;
    }
    const cv::Vec3d step = inv * cv::Vec3d(b0, b1, b2);
    // The error under this offset: Σ|I − T − b| / n, with b from this step.
    if (it + 1 == options_.max_iterations || std::hypot(step[0], step[1]) < kConvergedPx) {
      double sum = 0;
      const float bias = float(step[2]);
      for (int y = -h; y <= h; ++y) {
        const uchar *r0 = luma.ptr<uchar>(y0 + y) + x0 - h;
        const uchar *r1 = r0 + luma.step[0];
        const float *t = &template_[size_t((y + hb) * wb + 1)];
        float rs = 0;
        for (int x = 0; x < w; ++x)
          rs +=
              std::abs(w00 * r0[x] + w01 * r0[x + 1] + w10 * r1[x] + w11 * r1[x + 1] - t[x] - bias);
        sum += rs;
      }
      mean_error = sum / n_px;
      ok = std::hypot(step[0], step[1]) < kConvergedPx;
      p.x -= step[0], p.y -= step[1];
      break;
    }
    p.x -= step[0], p.y -= step[1];
  }
  if (!ok || cv::norm(p - guess_px) > options_.max_shift_px || mean_error > options_.max_mean_error)
    return AnchorResult::Diverged;
  *out_px = p;
  return AnchorResult::Anchored;
}

}  // namespace haptic::pose
