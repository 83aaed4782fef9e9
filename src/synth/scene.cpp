#include "synth/scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "synth/cube.h"

namespace haptic::synth {

namespace {

// Side of a plane texture: larger than the frame so that the period (where the
// pattern repeats) is never visible in one frame at scale 1, and a good DFT size.
cv::Size plane_period(int w, int h) {
  const int side = cv::getOptimalDFTSize(std::max(w, h) + 256);
  return {side, side};
}

// Position on [lo, lo + span] of a point moving at constant speed and
// reflected at both ends (a triangle wave), defined for every t, also t < 0.
double reflect(double x, double lo, double span) {
  if (span <= 0.0) return lo;
  double m = std::fmod(x - lo, 2.0 * span);
  if (m < 0.0) m += 2.0 * span;
  if (m > span) m = 2.0 * span - m;
  return lo + m;
}

// Fraction of pixel [x-0.5, x+0.5] covered by [a, b].
double coverage(int x, double a, double b) {
  return std::clamp(std::min(x + 0.5, b) - std::max(x - 0.5, a), 0.0, 1.0);
}

uint64_t frame_seed(uint32_t seed, int index) {
  // splitmix64 of (seed, index): independent noise per frame, reproducible.
  uint64_t z = (uint64_t(seed) << 32) ^ uint64_t(uint32_t(index)) ^ 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return z ? z : 1;  // cv::RNG treats 0 specially
}

cv::Matx23d invert_affine(const cv::Matx23d &m) {
  cv::Matx23d inv;
  cv::invertAffineTransform(m, inv);
  return inv;
}

cv::Point2d apply(const cv::Matx23d &m, cv::Point2d p) {
  return {m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2), m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2)};
}

void check(bool ok, const std::string &what) {
  if (!ok) throw std::invalid_argument("scene: " + what);
}

}  // namespace

SceneRenderer::SceneRenderer(const SceneParams &p) : p_(p) {
  check(p.width_px >= 16 && p.height_px >= 16 && p.width_px <= 8192 && p.height_px <= 8192,
        "width and height must be 16..8192 px");
  check(std::isfinite(p.fps) && p.fps > 0.0 && p.fps <= 1000.0, "fps must be in (0, 1000]");
  check(p.n_frames >= 1, "n_frames must be at least 1");
  check(std::isfinite(p.noise_sigma) && p.noise_sigma >= 0.0, "noise_sigma must be >= 0");
  check(std::isfinite(p.blur_sigma_px) && p.blur_sigma_px >= 0.0, "blur_sigma_px must be >= 0");
  check(std::isfinite(p.illumination_per_s), "illumination_per_s must be finite");
  check(std::isfinite(p.pan_velocity_px_s[0]) && std::isfinite(p.pan_velocity_px_s[1]),
        "pan_velocity_px_s must be finite");
  check(std::isfinite(p.rotation_rad_s) && std::isfinite(p.zoom_per_s),
        "rotation_rad_s and zoom_per_s must be finite");
  centre_px_ = {(p.width_px - 1) / 2.0, (p.height_px - 1) / 2.0};

  if (p.kind == SceneKind::Cube) {
    cube_ = std::make_unique<CubeModel>(p);
  } else if (p.kind == SceneKind::Objects) {
    for (size_t k = 0; k < p.objects.size(); ++k) {
      const MovingObject &o = p.objects[k];
      const std::string name = "object " + std::to_string(k + 1) + ": ";
      check(o.size_px.width >= 1 && o.size_px.height >= 1 && o.size_px.width < p.width_px &&
                o.size_px.height < p.height_px,
            name + "size must be at least 1 px and smaller than the frame");
      check(o.start_px.x >= 0 && o.start_px.y >= 0 &&
                o.start_px.x + o.size_px.width <= p.width_px &&
                o.start_px.y + o.size_px.height <= p.height_px,
            name + "must start inside the frame");
      check(std::isfinite(o.velocity_px_s[0]) && std::isfinite(o.velocity_px_s[1]),
            name + "velocity must be finite");
    }
  }
  if (p.textureless) return;  // flat grey needs no texture
  // Behind the cube the background is darker and flatter, so the cube stands out.
  if (p.kind == SceneKind::Cube)
    plane_ = PeriodicTexture(plane_period(p.width_px, p.height_px), p.seed, 90.0, 25.0);
  else
    plane_ = PeriodicTexture(plane_period(p.width_px, p.height_px), p.seed);
  if (p.kind == SceneKind::Objects && !p.objects.empty()) {
    // Objects get their own texture, brighter and with more contrast than the
    // background, so their outline is an edge too.
    objects_ = PeriodicTexture(plane_period(p.width_px, p.height_px), p.seed + 7919u, 140.0, 65.0);
    cv::RNG rng(frame_seed(p.seed, -1));
    const cv::Size per = objects_.period_px();
    for (size_t k = 0; k < p.objects.size(); ++k)
      object_offset_px_.emplace_back(rng.uniform(0, per.width), rng.uniform(0, per.height));
  }
}

SceneRenderer::~SceneRenderer() = default;
SceneRenderer::SceneRenderer(SceneRenderer &&) noexcept = default;
SceneRenderer &SceneRenderer::operator=(SceneRenderer &&) noexcept = default;

int64_t SceneRenderer::pts_ns(int index) const {
  return static_cast<int64_t>(std::llround(index * 1e9 / p_.fps));
}

int64_t SceneRenderer::frame_duration_ns() const {
  return static_cast<int64_t>(std::llround(1e9 / p_.fps));
}

cv::Matx23d SceneRenderer::plane_image_to_texture(double t) const {
  if (p_.kind == SceneKind::Pan) {
    return {1, 0, -p_.pan_velocity_px_s[0] * t, 0, 1, -p_.pan_velocity_px_s[1] * t};
  }
  if (p_.kind == SceneKind::Rotate || p_.kind == SceneKind::Zoom) {
    // image p = c + s·R(θ)·(u − c)  =>  u = c + R(−θ)·(p − c)/s
    const double inv_s = std::exp(-p_.zoom_per_s * t);
    const double th = p_.rotation_rad_s * t;
    const double a = std::cos(th) * inv_s, b = std::sin(th) * inv_s;
    const cv::Matx22d A(a, b, -b, a);
    const cv::Vec2d c(centre_px_.x, centre_px_.y);
    const cv::Vec2d off = c - A * c;
    return {A(0, 0), A(0, 1), off[0], A(1, 0), A(1, 1), off[1]};
  }
  return {1, 0, 0, 0, 1, 0};  // Objects: static background
}

cv::Point2d SceneRenderer::object_position_px(size_t k, double t) const {
  const MovingObject &o = p_.objects.at(k);
  return {reflect(o.start_px.x + o.velocity_px_s[0] * t, 0.0, p_.width_px - o.size_px.width),
          reflect(o.start_px.y + o.velocity_px_s[1] * t, 0.0, p_.height_px - o.size_px.height)};
}

void SceneRenderer::render_scene(int index, cv::Mat &frame) const {
  const double t = index / p_.fps;
  if (p_.textureless) {
    frame.setTo(128.0);
    return;
  }
  if (p_.kind == SceneKind::Cube) {
    cube_->render(t, plane_, frame);
    return;
  }
  const cv::Matx23d m = plane_image_to_texture(t);
  for (int y = 0; y < frame.rows; ++y) {
    float *row = frame.ptr<float>(y);
    const double u0 = m(0, 1) * y + m(0, 2), v0 = m(1, 1) * y + m(1, 2);
    for (int x = 0; x < frame.cols; ++x) row[x] = plane_.sample(u0 + m(0, 0) * x, v0 + m(1, 0) * x);
  }
  if (p_.kind != SceneKind::Objects) return;
  // Objects in order, later ones on top; edges are area-weighted so that an
  // object's outline moves by exactly its sub-pixel displacement.
  for (size_t k = 0; k < p_.objects.size(); ++k) {
    const cv::Point2d pos = object_position_px(k, t);
    const cv::Size2d sz = p_.objects[k].size_px;
    const int x0 = std::max(0, int(std::floor(pos.x - 0.5)));
    const int x1 = std::min(frame.cols - 1, int(std::ceil(pos.x + sz.width + 0.5)));
    const int y0 = std::max(0, int(std::floor(pos.y - 0.5)));
    const int y1 = std::min(frame.rows - 1, int(std::ceil(pos.y + sz.height + 0.5)));
    const cv::Vec2d off = object_offset_px_[k];
    for (int y = y0; y <= y1; ++y) {
      const double ay = coverage(y, pos.y, pos.y + sz.height);
      if (ay <= 0.0) continue;
      float *row = frame.ptr<float>(y);
      for (int x = x0; x <= x1; ++x) {
        const double a = ay * coverage(x, pos.x, pos.x + sz.width);
        if (a <= 0.0) continue;
        const float obj = objects_.sample(x - pos.x + off[0], y - pos.y + off[1]);
        row[x] = static_cast<float>(row[x] + a * (obj - row[x]));
      }
    }
  }
}

void SceneRenderer::finish(int index, const cv::Mat &frame, cv::Mat &out) const {
  const double offset = p_.illumination_per_s * (index / p_.fps);
  cv::RNG rng(frame_seed(p_.seed, index));
  for (int y = 0; y < frame.rows; ++y) {
    const float *src = frame.ptr<float>(y);
    uint8_t *dst = out.ptr<uint8_t>(y);
    if (p_.noise_sigma > 0.0) {
      for (int x = 0; x < frame.cols; ++x)
        dst[x] = cv::saturate_cast<uint8_t>(src[x] + offset + rng.gaussian(p_.noise_sigma));
    } else {
      for (int x = 0; x < frame.cols; ++x) dst[x] = cv::saturate_cast<uint8_t>(src[x] + offset);
    }
  }
}

void SceneRenderer::render_gray(int index, cv::Mat &out) const {
  // Per-thread scratch: allocated on the first frame, reused afterwards.
  thread_local cv::Mat frame;
  frame.create(p_.height_px, p_.width_px, CV_32FC1);
  out.create(p_.height_px, p_.width_px, CV_8UC1);
  render_scene(index, frame);
  if (p_.blur_sigma_px > 0.0)
    cv::GaussianBlur(frame, frame, cv::Size(), p_.blur_sigma_px, p_.blur_sigma_px,
                     cv::BORDER_REFLECT);
  finish(index, frame, out);
}

void SceneRenderer::render_bgr(int index, cv::Mat &out) const {
  thread_local cv::Mat gray;
  render_gray(index, gray);
  cv::cvtColor(gray, out, cv::COLOR_GRAY2BGR);
}

cv::Vec2d SceneRenderer::velocity_at(cv::Point2d p, int index) const {
  const double t = index / p_.fps, dt = 1.0 / p_.fps;
  switch (p_.kind) {
    case SceneKind::Pan:
      return p_.pan_velocity_px_s;
    case SceneKind::Rotate:
    case SceneKind::Zoom: {
      // Where the texture point under p now was one frame earlier.
      const cv::Point2d u = apply(plane_image_to_texture(t), p);
      const cv::Point2d prev = apply(invert_affine(plane_image_to_texture(t - dt)), u);
      return {(p.x - prev.x) * p_.fps, (p.y - prev.y) * p_.fps};
    }
    case SceneKind::Objects:
      for (size_t k = p_.objects.size(); k-- > 0;) {
        const cv::Point2d pos = object_position_px(k, t);
        const cv::Rect2d box(pos, p_.objects[k].size_px);
        if (box.contains(p)) {
          const cv::Point2d prev = object_position_px(k, t - dt);
          return {(pos.x - prev.x) * p_.fps, (pos.y - prev.y) * p_.fps};
        }
      }
      return {0.0, 0.0};
    case SceneKind::Cube:
      return cube_->velocity_at(p, index);
  }
  return {0.0, 0.0};
}

cv::Vec2d SceneRenderer::region_velocity(const cv::Rect2d &roi, int index, double step) const {
  const cv::Rect2d clipped = roi & cv::Rect2d(0, 0, p_.width_px, p_.height_px);
  if (clipped.width <= 0 || clipped.height <= 0 || !(step > 0)) return {0.0, 0.0};
  cv::Vec2d sum(0.0, 0.0);
  int n = 0;
  for (double y = clipped.y + 0.5 * std::min(step, clipped.height); y < clipped.br().y; y += step)
    for (double x = clipped.x + 0.5 * std::min(step, clipped.width); x < clipped.br().x;
         x += step) {
      sum += velocity_at({x, y}, index);
      ++n;
    }
  return n ? sum / n : cv::Vec2d(0.0, 0.0);
}

FrameTruth SceneRenderer::truth(int index) const {
  FrameTruth f;
  f.index = index;
  f.pts_ns = pts_ns(index);
  const double t = index / p_.fps, dt = 1.0 / p_.fps;
  const cv::Rect2d frame_box(0, 0, p_.width_px, p_.height_px);
  switch (p_.kind) {
    case SceneKind::Pan:
    case SceneKind::Rotate:
    case SceneKind::Zoom: {
      ObjectTruth plane;
      plane.box_px = frame_box;
      plane.velocity_px_s = velocity_at(centre_px_, index);
      if (p_.kind != SceneKind::Pan) {
        plane.rotation_rad_s = p_.rotation_rad_s;
        plane.zoom_per_s = p_.zoom_per_s;
      }
      f.objects.push_back(plane);
      break;
    }
    case SceneKind::Objects: {
      ObjectTruth bg;
      bg.box_px = frame_box;
      f.objects.push_back(bg);
      for (size_t k = 0; k < p_.objects.size(); ++k) {
        const cv::Point2d pos = object_position_px(k, t), prev = object_position_px(k, t - dt);
        ObjectTruth o;
        o.id = static_cast<int>(k + 1);
        o.box_px = cv::Rect2d(pos, p_.objects[k].size_px);
        o.velocity_px_s = {(pos.x - prev.x) * p_.fps, (pos.y - prev.y) * p_.fps};
        f.objects.push_back(o);
      }
      break;
    }
    case SceneKind::Cube: {
      f.has_pose = true;
      f.pose = cube_->pose(index);
      ObjectTruth c;
      c.box_px = cube_->bounding_box_px(t) & frame_box;
      const cv::Point2d now = cube_->project_centre_px(t), prev = cube_->project_centre_px(t - dt);
      c.velocity_px_s = {(now.x - prev.x) * p_.fps, (now.y - prev.y) * p_.fps};
      f.objects.push_back(c);
      break;
    }
  }
  return f;
}

SceneParams default_objects_scene(int w, int h) {
  SceneParams p;
  p.kind = SceneKind::Objects;
  p.width_px = w;
  p.height_px = h;
  const cv::Size2d size(0.25 * w, 0.30 * h);
  // Opposite directions on separate rows, so they pass without overlapping;
  // at 90 frames neither reaches an edge (no bounce in the default run).
  p.objects.push_back({{0.10 * w, 0.12 * h}, size, {0.14 * w, 0.01 * h}});
  p.objects.push_back({{0.60 * w, 0.55 * h}, size, {-0.14 * w, -0.01 * h}});
  return p;
}

SceneParams default_scene(SceneKind kind, int w, int h) {
  if (kind == SceneKind::Objects) return default_objects_scene(w, h);
  SceneParams p;
  p.kind = kind;
  p.width_px = w;
  p.height_px = h;
  if (kind == SceneKind::Rotate) p.rotation_rad_s = 0.5;
  if (kind == SceneKind::Zoom) p.zoom_per_s = 0.2;
  return p;
}

bool parse_scene_kind(const std::string &name, SceneKind *out) {
  static const struct {
    const char *name;
    SceneKind kind;
  } kinds[] = {{"pan", SceneKind::Pan},
               {"objects", SceneKind::Objects},
               {"rotate", SceneKind::Rotate},
               {"zoom", SceneKind::Zoom},
               {"cube", SceneKind::Cube}};
  for (const auto &k : kinds)
    if (name == k.name) {
      if (out) *out = k.kind;
      return true;
    }
  return false;
}

const char *scene_kind_name(SceneKind kind) {
  switch (kind) {
    case SceneKind::Pan:
      return "pan";
    case SceneKind::Objects:
      return "objects";
    case SceneKind::Rotate:
      return "rotate";
    case SceneKind::Zoom:
      return "zoom";
    case SceneKind::Cube:
      return "cube";
  }
  return "?";
}

}  // namespace haptic::synth
