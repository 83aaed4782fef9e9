#include "pose/posit.h"

#include <algorithm>
#include <cmath>

#include "geometry/rotation.h"
#include "geometry/vec.h"
#include "pose/euler.h"

namespace haptic::pose {

namespace {

// Centroid and scatter matrix Σ (M_i − M̄)(M_i − M̄)ᵀ of the model points.
void scatter(const std::vector<cv::Point3d> &model_m, cv::Vec3d *centroid, cv::Matx33d *s) {
  cv::Vec3d c(0, 0, 0);
  for (const auto &p : model_m) c += cv::Vec3d(p.x, p.y, p.z);
  c *= 1.0 / double(model_m.size());
  cv::Matx33d m = cv::Matx33d::zeros();
  for (const auto &p : model_m) {
    const cv::Vec3d q = cv::Vec3d(p.x, p.y, p.z) - c;
    m += q * q.t();
  }
  *centroid = c;
  *s = m;
}

// Eigenvalues of a symmetric 3×3 matrix, descending, in closed form (the
// trigonometric solution of the characteristic cubic; cv::eigen would
// allocate). Absolute error ~1e-16 of the largest, plenty for the planarity
// ratios tested here.
cv::Vec3d symmetric_eigenvalues(const cv::Matx33d &a) {
  const double off = a(0, 1) * a(0, 1) + a(0, 2) * a(0, 2) + a(1, 2) * a(1, 2);
  if (off == 0.0) {
    cv::Vec3d d(a(0, 0), a(1, 1), a(2, 2));
    std::sort(d.val, d.val + 3, [](double x, double y) { return x > y; });
    return d;
  }
  const double q = cv::trace(a) / 3.0;
  const double p2 = (a(0, 0) - q) * (a(0, 0) - q) + (a(1, 1) - q) * (a(1, 1) - q) +
                    (a(2, 2) - q) * (a(2, 2) - q) + 2.0 * off;
  const double p = std::sqrt(p2 / 6.0);
  const cv::Matx33d b = (a - q * cv::Matx33d::eye()) * (1.0 / p);
  const double r = std::clamp(cv::determinant(b) / 2.0, -1.0, 1.0);
  const double phi = std::acos(r) / 3.0;
  const double l1 = q + 2.0 * p * std::cos(phi);
  const double l3 = q + 2.0 * p * std::cos(phi + 2.0 * 3.14159265358979323846 / 3.0);
  return cv::Vec3d(l1, 3.0 * q - l1 - l3, l3);
}

PointGeometry classify_scatter(const cv::Matx33d &s, size_t n, double planarity_ratio,
                               cv::Vec3d *spread_m) {
  cv::Vec3d lambda = symmetric_eigenvalues(s);  // descending
  for (int i = 0; i < 3; ++i) lambda[i] = std::max(0.0, lambda[i]);
  const cv::Vec3d spread(std::sqrt(lambda[0] / n), std::sqrt(lambda[1] / n),
                         std::sqrt(lambda[2] / n));
  if (spread_m) *spread_m = spread;
  if (n < 4) return PointGeometry::TooFew;
  if (!(spread[0] > 1e-12)) return PointGeometry::Coincident;
  if (spread[1] < planarity_ratio * spread[0]) return PointGeometry::Collinear;
  if (spread[2] < planarity_ratio * spread[0]) return PointGeometry::Coplanar;
  return PointGeometry::General;
}

}  // namespace

const char *point_geometry_name(PointGeometry g) {
  switch (g) {
    case PointGeometry::General:
      return "general";
    case PointGeometry::Coplanar:
      return "coplanar";
    case PointGeometry::Collinear:
      return "collinear";
    case PointGeometry::Coincident:
      return "coincident";
    case PointGeometry::TooFew:
      return "too few";
  }
  return "?";
}

const char *posit_status_name(PositStatus s) {
  switch (s) {
    case PositStatus::Ok:
      return "ok";
    case PositStatus::TooFewPoints:
      return "fewer than 4 points";
    case PositStatus::Coincident:
      return "coincident model points";
    case PositStatus::Collinear:
      return "collinear model points";
    case PositStatus::Coplanar:
      return "coplanar model points";
    case PositStatus::NotConverged:
      return "did not converge";
    case PositStatus::BehindCamera:
      return "a model point behind the camera";
    case PositStatus::ImageDegenerate:
      return "degenerate image points";
    case PositStatus::InvalidInput:
      return "invalid input";
  }
  return "?";
}

PointGeometry classify_point_geometry(const std::vector<cv::Point3d> &model_m,
                                      double planarity_ratio, cv::Vec3d *spread_m) {
  if (model_m.empty()) {
    if (spread_m) *spread_m = cv::Vec3d(0, 0, 0);
    return PointGeometry::TooFew;
  }
  cv::Vec3d centroid;
  cv::Matx33d s;
  scatter(model_m, &centroid, &s);
  return classify_scatter(s, model_m.size(), planarity_ratio, spread_m);
}

PositStatus posit(const std::vector<cv::Point3d> &model_m,
                  const std::vector<cv::Point2d> &image_normalized, const PositOptions &options,
                  PositResult *result, PositWorkspace *ws) {
  PositResult &out = *result;
  out = PositResult();
  const size_t n = model_m.size();
  if (n != image_normalized.size()) return out.status = PositStatus::InvalidInput;
  if (n < 4) return out.status = PositStatus::TooFewPoints;
  for (size_t i = 0; i < n; ++i) {
    const cv::Point3d &m = model_m[i];
    const cv::Point2d &p = image_normalized[i];
    if (!std::isfinite(m.x) || !std::isfinite(m.y) || !std::isfinite(m.z) || !std::isfinite(p.x) ||
        !std::isfinite(p.y))
      return out.status = PositStatus::InvalidInput;
  }

  cv::Vec3d centroid;
  cv::Matx33d s;
  scatter(model_m, &centroid, &s);
  switch (classify_scatter(s, n, options.planarity_ratio, nullptr)) {
    case PointGeometry::General:
      break;
    case PointGeometry::Coplanar:
      return out.status = PositStatus::Coplanar;
    case PointGeometry::Collinear:
      return out.status = PositStatus::Collinear;
    case PointGeometry::Coincident:
      return out.status = PositStatus::Coincident;
    case PointGeometry::TooFew:
      return out.status = PositStatus::TooFewPoints;
  }

  // With the points centred on their centroid, the normal matrix of the
  // system [Q_i 1]·(I, x_0) = x'_i is block diagonal: I = (Σ Q Qᵀ)⁻¹ Σ Q_i x'_i
  // (the paper's "object matrix" B = (AᵀA)⁻¹Aᵀ applied to x') and x_0 is the
  // mean of the x'_i. Not coplanar, so Σ Q Qᵀ is invertible.
  const cv::Matx33d s_inv = s.inv(cv::DECOMP_CHOLESKY);
  ws->centred_m.resize(n);
  ws->epsilon.assign(n, 0.0);  // ε_i = 0: the first pass is scaled orthography (POS)
  for (size_t i = 0; i < n; ++i)
    ws->centred_m[i] = cv::Vec3d(model_m[i].x, model_m[i].y, model_m[i].z) - centroid;

  cv::Vec3d r1, r2, r3;
  double scale = 0.0, x0 = 0.0, y0 = 0.0;  // s = 1/Z of the centroid; its image
  bool have_pose = false, converged = false;
  int it = 0;
  for (it = 1; it <= options.max_iterations; ++it) {
    // POS: least squares for I = s·r1, J = s·r2 and the centroid's image.
    cv::Vec3d bx(0, 0, 0), by(0, 0, 0);
    double mx = 0.0, my = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double w = 1.0 + ws->epsilon[i];
      const double xi = image_normalized[i].x * w, yi = image_normalized[i].y * w;
      bx += ws->centred_m[i] * xi;
      by += ws->centred_m[i] * yi;
      mx += xi;
      my += yi;
    }
    const cv::Vec3d big_i = s_inv * bx, big_j = s_inv * by;
    const double ni = cv::norm(big_i), nj = cv::norm(big_j);
    if (!(ni > 1e-300) || !(nj > 1e-300) || !std::isfinite(ni) || !std::isfinite(nj)) {
      if (!have_pose) return out.status = PositStatus::ImageDegenerate;
      break;  // keep the last good iterate
    }
    const cv::Vec3d c1 = big_i / ni, c2 = big_j / nj;
    cv::Vec3d c3 = c1.cross(c2);
    const double n3 = cv::norm(c3);
    if (!(n3 > 1e-9)) {  // I ∥ J: the image is (nearly) a line
      if (!have_pose) return out.status = PositStatus::ImageDegenerate;
      break;
    }
    c3 /= n3;
    r1 = c1;
    r2 = c2;
    r3 = c3;
    scale = 0.5 * (ni + nj);  // the paper's s = (|I| + |J|) / 2
    x0 = mx / double(n);
    y0 = my / double(n);
    have_pose = true;

    // Iteration: new ε_i = r3·Q_i / Z_centroid = s·(r3·Q_i).
    double change = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double e = scale * r3.dot(ws->centred_m[i]);
      change = std::max(change, std::abs(e - ws->epsilon[i]));
      ws->epsilon[i] = e;
    }
    if (!std::isfinite(change)) break;
    if (change < options.epsilon_tolerance) {
      converged = true;
      break;
    }
  }
  out.iterations = std::min(it, options.max_iterations);

  // r1, r2 are unit but not exactly orthogonal (noise); take the rotation
  // nearest to [r1; r2; r3].
  const cv::Matx33d rows(r1[0], r1[1], r1[2], r2[0], r2[1], r2[2], r3[0], r3[1], r3[2]);
  cv::Matx33d rot;
  if (!nearest_rotation(rows, &rot)) return out.status = PositStatus::ImageDegenerate;
  const double z_c = 1.0 / scale;
  const cv::Vec3d t_centroid(x0 * z_c, y0 * z_c, z_c);
  if (!finite(t_centroid)) return out.status = PositStatus::ImageDegenerate;
  out.rotation = rot;
  out.translation_m = t_centroid - rot * centroid;  // T for the caller's model origin

  double min_z = 1e300;
  const cv::Vec3d rz(rot(2, 0), rot(2, 1), rot(2, 2));
  for (size_t i = 0; i < n; ++i) min_z = std::min(min_z, rz.dot(ws->centred_m[i]) + z_c);
  out.min_depth_m = min_z;
  if (!(min_z > 0.0)) return out.status = PositStatus::BehindCamera;
  return out.status = converged ? PositStatus::Ok : PositStatus::NotConverged;
}

}  // namespace haptic::pose
