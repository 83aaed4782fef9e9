#include "pose/pnp_refine.h"

#include <cmath>

namespace haptic::pose {

namespace {

// exp([w]×), Rodrigues' formula.
cv::Matx33d exp_so3(const cv::Vec3d &w) {
  const double th = cv::norm(w);
  const cv::Matx33d k(0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0);
  if (th < 1e-12) return cv::Matx33d::eye() + k;
  const double a = std::sin(th) / th, b = (1 - std::cos(th)) / (th * th);
  return cv::Matx33d::eye() + a * k + b * (k * k);
}

// Solves a·x = b for a symmetric positive definite 6×6 a (Cholesky).
bool solve6(cv::Matx66d a, cv::Vec6d b, cv::Vec6d *x) {
  for (int j = 0; j < 6; ++j) {
    double d = a(j, j);
    for (int k = 0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > 0.0)) return false;
    a(j, j) = std::sqrt(d);
    for (int i = j + 1; i < 6; ++i) {
      double s = a(i, j);
      for (int k = 0; k < j; ++k) s -= a(i, k) * a(j, k);
      a(i, j) = s / a(j, j);
    }
  }
  for (int i = 0; i < 6; ++i) {  // L·y = b
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= a(i, k) * b[k];
    b[i] = s / a(i, i);
  }
  for (int i = 5; i >= 0; --i) {  // Lᵀ·x = y
    double s = b[i];
    for (int k = i + 1; k < 6; ++k) s -= a(k, i) * b[k];
    b[i] = s / a(i, i);
  }
  *x = b;
  return true;
}

// Sum of squared residuals (px²) under (r, t); false with a point at z ≤ 0.
bool cost(const std::vector<cv::Point3d> &m, const std::vector<cv::Point2d> &u,
          const CameraIntrinsics &c, const cv::Matx33d &r, const cv::Vec3d &t, double *out) {
  double s = 0.0;
  for (size_t i = 0; i < m.size(); ++i) {
    const cv::Vec3d x = r * cv::Vec3d(m[i]) + t;
    if (!(x[2] > 0.0)) return false;
    const double du = c.fx_px * x[0] / x[2] + c.principal_point_px.x - u[i].x;
    const double dv = c.fy_px * x[1] / x[2] + c.principal_point_px.y - u[i].y;
    s += du * du + dv * dv;
  }
  *out = s;
  return std::isfinite(s);
}

}  // namespace

PnpRefineResult refine_pnp_lm(const std::vector<cv::Point3d> &model_m,
                              const std::vector<cv::Point2d> &image_px,
                              const CameraIntrinsics &camera, cv::Matx33d *r_io, cv::Vec3d *t_io,
                              int max_iterations) {
  PnpRefineResult res;
  if (model_m.size() < 4 || model_m.size() != image_px.size()) return res;
  cv::Matx33d r = *r_io;
  cv::Vec3d t = *t_io;
  double c0 = 0.0;
  if (!cost(model_m, image_px, camera, r, t, &c0)) return res;
  double lambda = 1e-3;
  for (int it = 0; it < max_iterations; ++it) {
    res.iterations = it + 1;
    // JᵀJ and Jᵀe over the points; the parameters are (δω, δt), X_c = R·X + t.
    cv::Matx66d jtj = cv::Matx66d::zeros();
    cv::Vec6d jte(0, 0, 0, 0, 0, 0);
    for (size_t i = 0; i < model_m.size(); ++i) {
      const cv::Vec3d rx = r * cv::Vec3d(model_m[i]);
      const cv::Vec3d x = rx + t;
      const double iz = 1.0 / x[2];
      const double eu = camera.fx_px * x[0] * iz + camera.principal_point_px.x - image_px[i].x;
      const double ev = camera.fy_px * x[1] * iz + camera.principal_point_px.y - image_px[i].y;
      // ∂π/∂X_c rows, times ∂X_c/∂(δω, δt) = [−[R·X]× | I].
      const cv::Vec3d pu(camera.fx_px * iz, 0.0, -camera.fx_px * x[0] * iz * iz);
      const cv::Vec3d pv(0.0, camera.fy_px * iz, -camera.fy_px * x[1] * iz * iz);
      const cv::Vec3d wu = rx.cross(pu), wv = rx.cross(pv);  // pᵀ·(−[rx]×) = (rx × p)ᵀ
      const cv::Vec6d ju(wu[0], wu[1], wu[2], pu[0], pu[1], pu[2]);
      const cv::Vec6d jv(wv[0], wv[1], wv[2], pv[0], pv[1], pv[2]);
      for (int a = 0; a < 6; ++a) {
        for (int b = a; b < 6; ++b) jtj(a, b) += ju[a] * ju[b] + jv[a] * jv[b];
        jte[a] += ju[a] * eu + jv[a] * ev;
      }
    }
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < a; ++b) jtj(a, b) = jtj(b, a);
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      cv::Matx66d damped = jtj;
      for (int a = 0; a < 6; ++a) damped(a, a) *= 1.0 + lambda;
      cv::Vec6d d;
      if (!solve6(damped, -jte, &d)) {
        lambda *= 10.0;
        continue;
      }
      const cv::Matx33d r1 = exp_so3(cv::Vec3d(d[0], d[1], d[2])) * r;
      const cv::Vec3d t1 = t + cv::Vec3d(d[3], d[4], d[5]);
      double c1 = 0.0;
      if (cost(model_m, image_px, camera, r1, t1, &c1) && c1 <= c0) {
        const bool done = c0 - c1 <= 1e-12 * c0 + 1e-18;
        r = r1, t = t1, c0 = c1;
        lambda = std::max(1e-9, lambda * 0.1);
        improved = true;
        if (done) it = max_iterations;  // converged
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;  // no step lowers the cost: at the minimum
  }
  // Re-orthonormalise is not needed: exp_so3 products stay rotations to
  // rounding; the caller's checks (finite, in front) follow.
  *r_io = r;
  *t_io = t;
  res.ok = true;
  res.rms_px = std::sqrt(c0 / double(model_m.size()));
  return res;
}

}  // namespace haptic::pose
