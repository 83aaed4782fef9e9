#include "synth/cube.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/calib3d.hpp>

namespace haptic::synth {

namespace {

constexpr int kFaceTexels = 160;
constexpr double kCheckerLo = 0.1, kCheckerHi = 0.9;  // face coordinates
constexpr int kCheckerCells = 4;

// Face f = 2·axis + (negative ? 1 : 0); its in-face axes, in order.
constexpr int kFaceAxes[3][2] = {{1, 2}, {0, 2}, {0, 1}};

cv::Matx33d rodrigues(const cv::Vec3d &r) {
  cv::Matx33d m;
  cv::Rodrigues(r, m);
  return m;
}

cv::Vec3d face_normal(int face) {
  cv::Vec3d n(0, 0, 0);
  n[face / 2] = face % 2 ? -1.0 : 1.0;
  return n;
}

void check(bool ok, const std::string &what) {
  if (!ok) throw std::invalid_argument("cube scene: " + what);
}

}  // namespace

struct CubeModel::Ray {
  cv::Matx33d rt;    // Rᵀ: camera to model
  cv::Vec3d origin;  // camera centre in the model frame, −Rᵀ·T
};

CubeModel::CubeModel(const SceneParams &p) : p_(p) {
  const CubeParams &c = p.cube;
  check(std::isfinite(c.edge_m) && c.edge_m > 0.0, "edge_m must be > 0");
  f_px_ = c.focal_length_px > 0.0 ? c.focal_length_px : 0.9 * p.width_px;
  c_px_ = c.principal_point_px.x >= 0.0 && c.principal_point_px.y >= 0.0
              ? c.principal_point_px
              : cv::Point2d((p.width_px - 1) / 2.0, (p.height_px - 1) / 2.0);
  check(std::isfinite(f_px_), "focal_length_px must be finite");
  for (int i = 0; i < 3; ++i)
    check(std::isfinite(c.position_m[i]) && std::isfinite(c.initial_rotation_rad[i]) &&
              std::isfinite(c.linear_velocity_m_s[i]) && std::isfinite(c.angular_velocity_rad_s[i]),
          "pose and velocities must be finite");
  half_m_ = 0.5 * c.edge_m;
  // The whole cube stays in front of the camera for every frame.
  const double r = half_m_ * std::sqrt(3.0);
  for (int i = 0; i <= p.n_frames; ++i) {
    const double z = c.position_m[2] + c.linear_velocity_m_s[2] * (i / p.fps);
    check(z - r > 0.01, "the cube reaches the camera plane by frame " + std::to_string(i) +
                            " (z of its centre must stay above edge_m·0.87 + 1 cm)");
  }

  if (p.textureless) return;
  // Face atlas: noise of the face's own (lower) contrast, checkerboard on top.
  face_texels_ = kFaceTexels;
  const PeriodicTexture noise(cv::Size(3 * kFaceTexels, 2 * kFaceTexels), p.seed + 104729u, 128.0,
                              18.0);
  cv::Mat atlas = noise.data()(cv::Rect(1, 1, 3 * kFaceTexels, 2 * kFaceTexels)).clone();
  const int lo = int(std::lround(kCheckerLo * kFaceTexels));
  const int cell = int(std::lround((kCheckerHi - kCheckerLo) * kFaceTexels / kCheckerCells));
  for (int face = 0; face < 6; ++face) {
    const cv::Point origin((face % 3) * kFaceTexels, (face / 3) * kFaceTexels);
    for (int j = 0; j < kCheckerCells; ++j)
      for (int i = 0; i < kCheckerCells; ++i) {
        const cv::Rect r(origin.x + lo + i * cell, origin.y + lo + j * cell, cell, cell);
        const float shade = ((i + j + face) % 2) ? 215.0f : 40.0f;
        cv::Mat roi = atlas(r);
        roi = 0.25 * (roi - 128.0) + shade;  // checker with a little texture inside
      }
  }
  faces_ = PeriodicTexture::from_image(atlas);
}

cv::Matx33d CubeModel::camera_matrix() const {
  return {f_px_, 0, c_px_.x, 0, f_px_, c_px_.y, 0, 0, 1};
}

void CubeModel::pose_at(double t, cv::Matx33d &r, cv::Vec3d &tr) const {
  const CubeParams &c = p_.cube;
  // Constant angular velocity in the camera frame: R(t) = exp([ω]× t)·R0.
  r = rodrigues(c.angular_velocity_rad_s * t) * rodrigues(c.initial_rotation_rad);
  tr = c.position_m + c.linear_velocity_m_s * t;
}

PoseTruth CubeModel::pose(int index) const {
  const double t = index / p_.fps, dt = 1.0 / p_.fps;
  PoseTruth out;
  cv::Matx33d r_prev;
  cv::Vec3d t_prev;
  pose_at(t, out.rotation, out.translation_m);
  pose_at(t - dt, r_prev, t_prev);
  out.linear_velocity_m_s = (out.translation_m - t_prev) * p_.fps;
  cv::Vec3d w;
  cv::Rodrigues(out.rotation * r_prev.t(), w);  // log map of the relative rotation
  out.angular_velocity_rad_s = w * p_.fps;
  return out;
}

cv::Point2d CubeModel::project_px(const cv::Vec3d &x_m, double t) const {
  cv::Matx33d r;
  cv::Vec3d tr;
  pose_at(t, r, tr);
  const cv::Vec3d c = r * x_m + tr;
  return {c_px_.x + f_px_ * c[0] / c[2], c_px_.y + f_px_ * c[1] / c[2]};
}

cv::Point2d CubeModel::project_centre_px(double t) const {
  return project_px({0, 0, 0}, t);
}

cv::Rect2d CubeModel::bounding_box_px(double t) const {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int k = 0; k < 8; ++k) {
    const cv::Vec3d v(k & 1 ? half_m_ : -half_m_, k & 2 ? half_m_ : -half_m_,
                      k & 4 ? half_m_ : -half_m_);
    const cv::Point2d q = project_px(v, t);
    x0 = std::min(x0, q.x);
    y0 = std::min(y0, q.y);
    x1 = std::max(x1, q.x);
    y1 = std::max(y1, q.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

CubeModel::Ray CubeModel::ray_at(double t) const {
  cv::Matx33d r;
  cv::Vec3d tr;
  pose_at(t, r, tr);
  Ray ray;
  ray.rt = r.t();
  ray.origin = -(ray.rt * tr);
  return ray;
}

int CubeModel::trace(const Ray &ray, double x, double y, float *value) const {
  const cv::Vec3d d = ray.rt * cv::Vec3d((x - c_px_.x) / f_px_, (y - c_px_.y) / f_px_, 1.0);
  // Slab test against the axis-aligned cube [−h, h]³ in the model frame.
  double t_near = -1e300, t_far = 1e300;
  int axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (std::abs(ray.origin[i]) > half_m_) return -1;
      continue;
    }
    double t1 = (-half_m_ - ray.origin[i]) / d[i], t2 = (half_m_ - ray.origin[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) {
      t_near = t1;
      axis = i;
    }
    t_far = std::min(t_far, t2);
  }
  if (axis < 0 || t_near > t_far || t_near <= 0.0) return -1;
  const cv::Vec3d hit = ray.origin + t_near * d;
  const int face = 2 * axis + (d[axis] > 0 ? 1 : 0);  // entering +X means coming from +X side
  if (value) {
    // Face coordinate a ∈ [0, 1] ↦ texel a·F − 0.5, so that texel edges and
    // the checker's cell edges fall at exact face coordinates.
    const double a = hit[kFaceAxes[axis][0]] / (2.0 * half_m_) + 0.5;
    const double b = hit[kFaceAxes[axis][1]] / (2.0 * half_m_) + 0.5;
    const double u = (face % 3) * face_texels_ + std::clamp(a, 0.0, 1.0) * face_texels_ - 0.5;
    const double v = (face / 3) * face_texels_ + std::clamp(b, 0.0, 1.0) * face_texels_ - 0.5;
    *value = faces_.empty() ? 128.0f : faces_.sample(u, v);
  }
  return face;
}

double CubeModel::face_cos(int face, const cv::Matx33d &r, const cv::Vec3d &tr,
                           const cv::Vec3d &p) const {
  const cv::Vec3d n = r * face_normal(face);
  const cv::Vec3d to_camera = -(r * p + tr);
  return n.dot(to_camera) / cv::norm(to_camera);
}

std::vector<cv::Point3d> CubeModel::checker_corners_m() const {
  std::vector<cv::Point3d> out;
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2;
    for (int j = 1; j < kCheckerCells; ++j)
      for (int i = 1; i < kCheckerCells; ++i) {
        const double step = (kCheckerHi - kCheckerLo) / kCheckerCells;
        const double a = kCheckerLo + i * step, b = kCheckerLo + j * step;
        cv::Vec3d v;
        v[axis] = face % 2 ? -half_m_ : half_m_;
        v[kFaceAxes[axis][0]] = (a - 0.5) * 2.0 * half_m_;
        v[kFaceAxes[axis][1]] = (b - 0.5) * 2.0 * half_m_;
        out.emplace_back(v[0], v[1], v[2]);
      }
  }
  return out;
}

std::vector<cv::Point3d> CubeModel::visible_checker_corners_m(double t, double margin,
                                                              double min_cos) const {
  cv::Matx33d r;
  cv::Vec3d tr;
  pose_at(t, r, tr);
  std::vector<cv::Point3d> out;
  const std::vector<cv::Point3d> all = checker_corners_m();
  for (size_t k = 0; k < all.size(); ++k) {
    const cv::Vec3d v(all[k]);
    // Faces seen at a grazing angle give poor corners (cos 0.4 is about 66°).
    if (face_cos(int(k / 9), r, tr, v) < min_cos) continue;
    const cv::Point2d q = project_px(v, t);
    if (q.x < margin || q.y < margin || q.x > p_.width_px - 1 - margin ||
        q.y > p_.height_px - 1 - margin)
      continue;
    out.push_back(all[k]);
  }
  return out;
}

CubeModelFile CubeModel::model_file(int index) const {
  const double t = index / p_.fps;
  CubeModelFile m;
  m.model_points_m = visible_checker_corners_m(t);
  for (const auto &v : m.model_points_m) m.image_points_px.push_back(project_px(cv::Vec3d(v), t));
  m.focal_length_px = f_px_;
  m.principal_point_px = c_px_;
  m.image_size_px = {p_.width_px, p_.height_px};
  m.edge_m = 2.0 * half_m_;
  return m;
}

void write_model_file(const std::string &path, const CubeModelFile &m) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::WRITE)) throw std::runtime_error("cannot open for writing");
  } catch (const cv::Exception &e) {
    throw std::runtime_error(e.what());
  }
  cv::Mat model(int(m.model_points_m.size()), 3, CV_64F),
      image(int(m.image_points_px.size()), 2, CV_64F);
  for (int i = 0; i < model.rows; ++i) {
    model.at<double>(i, 0) = m.model_points_m[i].x;
    model.at<double>(i, 1) = m.model_points_m[i].y;
    model.at<double>(i, 2) = m.model_points_m[i].z;
  }
  for (int i = 0; i < image.rows; ++i) {
    image.at<double>(i, 0) = m.image_points_px[i].x;
    image.at<double>(i, 1) = m.image_points_px[i].y;
  }
  fs.writeComment(
      "gst-haptic model file (hapticgen --scene cube or box). Row i of image_points is row i "
      "of model_points seen in frame 0. Model frame: object centre, metres; camera: x right, y "
      "down, z forward; X_cam = R X_model + T.");
  fs << "model_points" << model;
  fs << "image_points" << image;
  fs << "focal_length" << m.focal_length_px;
  fs << "principal_point" << m.principal_point_px;
  fs << "image_size" << m.image_size_px;
  fs << "edge_m" << m.edge_m;
  fs.release();
}

cv::Vec2d CubeModel::velocity_at(cv::Point2d p, int index) const {
  const double t = index / p_.fps, dt = 1.0 / p_.fps;
  const Ray ray = ray_at(t);
  const cv::Vec3d d = ray.rt * cv::Vec3d((p.x - c_px_.x) / f_px_, (p.y - c_px_.y) / f_px_, 1.0);
  if (trace(ray, p.x, p.y, nullptr) < 0) return {0.0, 0.0};  // static background
  // The model point under p: intersect again to get the hit position.
  double t_near = -1e300;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) continue;
    const double t1 = (-half_m_ - ray.origin[i]) / d[i], t2 = (half_m_ - ray.origin[i]) / d[i];
    t_near = std::max(t_near, std::min(t1, t2));
  }
  const cv::Vec3d x_model = ray.origin + t_near * d;
  const cv::Point2d prev = project_px(x_model, t - dt);
  return {(p.x - prev.x) * p_.fps, (p.y - prev.y) * p_.fps};
}

void CubeModel::render(double t, const PeriodicTexture &bg, cv::Mat &frame) const {
  const Ray ray = ray_at(t);
  const cv::Rect2d box = bounding_box_px(t);
  const int x0 = std::max(0, int(std::floor(box.x)) - 1);
  const int x1 = std::min(frame.cols - 1, int(std::ceil(box.br().x)) + 1);
  const int y0 = std::max(0, int(std::floor(box.y)) - 1);
  const int y1 = std::min(frame.rows - 1, int(std::ceil(box.br().y)) + 1);
  auto background = [&](double x, double y) { return bg.empty() ? 128.0f : bg.sample(x, y); };
  for (int y = 0; y < frame.rows; ++y) {
    float *row = frame.ptr<float>(y);
    for (int x = 0; x < frame.cols; ++x) {
      if (y < y0 || y > y1 || x < x0 || x > x1) {
        row[x] = background(x, y);
        continue;
      }
      float centre = 0.0f;
      const int face = trace(ray, x, y, &centre);
      // Pixels whose corners all see the same face as the centre are
      // interior; the others (silhouette and cube edges) are averaged over
      // 4×4 sub-samples, so edges move smoothly with sub-pixel motion.
      bool uniform = true;
      for (int k = 0; k < 4 && uniform; ++k)
        uniform = trace(ray, x + (k & 1 ? 0.5 : -0.5), y + (k & 2 ? 0.5 : -0.5), nullptr) == face;
      if (uniform) {
        row[x] = face >= 0 ? centre : background(x, y);
        continue;
      }
      float sum = 0.0f;
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
          const double sx = x - 0.375 + 0.25 * i, sy = y - 0.375 + 0.25 * j;
          float v = 0.0f;
          sum += trace(ray, sx, sy, &v) >= 0 ? v : background(sx, sy);
        }
      row[x] = sum / 16.0f;
    }
  }
}

}  // namespace haptic::synth
