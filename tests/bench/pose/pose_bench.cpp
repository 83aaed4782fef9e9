// Pose benchmark: per method, on the synthetic
// cube (27 model points on three faces, 0.1 m at 0.45 m, f = 576 px), the
// rotation error (deg), translation error (% of the distance), linear and
// angular velocity errors and the time per frame, at pixel noise
// σ = 0, 0.5, 1, 2 px, and on points tracked by pyramidal Lucas-Kanade
// through the rendered frames (what featuretrack model-file=... feeds).
//
//   build/tests/bench/pose/bench-pose [--runs N] [--frames N]
//   meson test -C build-pose --benchmark --suite pose -v
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <opencv2/video/tracking.hpp>

#include "pose/euler.h"
#include "pose/pose_estimator.h"
#include "pose/pose_velocity.h"
#include "synth/cube.h"
#include "synth/scene.h"

namespace pose = haptic::pose;
namespace synth = haptic::synth;

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

struct Stats {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / double(v.size());
  }
  double p95() {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(0.95 * double(v.size())))];
  }
  double median() {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }
};

struct Row {
  Stats rot_deg, trans_pct, v_err_m_s, w_err_rad_s, w_euler_err_rad_s, us;
  int frames = 0, valid = 0, fallbacks = 0;
};

cv::Point2d project(const cv::Matx33d &k, const synth::PoseTruth &p, const cv::Point3d &m) {
  const cv::Vec3d x = p.rotation * cv::Vec3d(m) + p.translation_m;
  return {k(0, 0) * x[0] / x[2] + k(0, 2), k(1, 1) * x[1] / x[2] + k(1, 2)};
}

// Feeds one sequence of image points (one vector per frame) through an
// estimator and both velocity modes, accumulating errors against the truth.
void run_sequence(const synth::SceneRenderer &scene, const synth::CubeModelFile &file,
                  const pose::CameraIntrinsics &camera, pose::PoseMethod method, bool refine,
                  const std::vector<std::vector<cv::Point2d>> &points,
                  const std::vector<std::vector<unsigned char>> &found, Row *row) {
  pose::PoseEstimatorOptions o;
  o.method = method;
  o.refine = refine;
  pose::PoseEstimator est(file.model_points_m, camera, o);
  pose::PoseVelocityEstimator rel, eul;
  pose::PoseVelocityOptions eo;
  eo.angular = pose::AngularVelocityMode::EulerDifference;
  eul.set_options(eo);
  for (size_t f = 0; f < points.size(); ++f) {
    const synth::PoseTruth truth = scene.truth(int(f)).pose;
    const auto t0 = std::chrono::steady_clock::now();
    est.begin_frame();
    for (size_t i = 0; i < points[f].size(); ++i)
      if (found.empty() || found[f][i]) est.add_point(int(i), points[f][i]);
    const pose::PoseEstimate &e = est.estimate();
    pose::PoseVelocity v;
    if (e.valid()) v = rel.update(e.rotation, e.translation_m, scene.pts_ns(int(f)));
    const auto t1 = std::chrono::steady_clock::now();
    row->us.add(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++row->frames;
    if (!e.valid()) continue;
    ++row->valid;
    row->fallbacks += e.fallback;
    row->rot_deg.add(cv::norm(pose::rotation_log(e.rotation * truth.rotation.t())) * kDeg);
    row->trans_pct.add(100.0 * cv::norm(e.translation_m - truth.translation_m) /
                       cv::norm(truth.translation_m));
    const pose::PoseVelocity &w = eul.update(e.rotation, e.translation_m, scene.pts_ns(int(f)));
    if (v.valid()) {
      // The truth is the chord over exactly 1/fps; PTS are rounded to ns.
      const double ratio = 1e9 / scene.params().fps / double(v.dt_ns);
      row->v_err_m_s.add(cv::norm(v.linear_m_s - truth.linear_velocity_m_s * ratio));
      row->w_err_rad_s.add(cv::norm(v.angular_rad_s - truth.angular_velocity_rad_s * ratio));
    }
    if (w.valid() && f > 0) {
      // Against eq. (34) on the true poses: the error of the method's input, not of the method.
      const cv::Vec3d a = pose::euler_from_rotation(truth.rotation).theta_rad;
      const cv::Vec3d b =
          pose::euler_from_rotation(scene.truth(int(f) - 1).pose.rotation).theta_rad;
      cv::Vec3d d;
      for (int i = 0; i < 3; ++i) d[i] = -pose::wrap_angle_difference_rad(a[i], b[i]);
      row->w_euler_err_rad_s.add(cv::norm(w.angular_rad_s - d * (1e9 / double(w.dt_ns))));
    }
  }
}

void print_header() {
  std::printf("%-10s %-6s %-7s %8s %8s %8s %8s %9s %9s %9s %8s %8s %6s\n", "method", "refine",
              "input", "rot°", "rot°p95", "T %", "T %p95", "V m/s", "ω rad/s", "ωeul r/s", "µs med",
              "µs p95", "fallb");
}

void print_row(const char *method, bool refine, const std::string &input, Row &r) {
  std::printf(
      "%-10s %-6s %-7s %8.4f %8.4f %8.4f %8.4f %9.4f %9.4f %9.4f %8.1f %8.1f %6d%s\n", method,
      refine ? "yes" : "no", input.c_str(), r.rot_deg.mean(), r.rot_deg.p95(), r.trans_pct.mean(),
      r.trans_pct.p95(), r.v_err_m_s.mean(), r.w_err_rad_s.mean(), r.w_euler_err_rad_s.mean(),
      r.us.median(), r.us.p95(), r.fallbacks,
      r.valid < r.frames ? (" (" + std::to_string(r.frames - r.valid) + " invalid)").c_str() : "");
}

}  // namespace

int main(int argc, char **argv) {
  int runs = 5, frames = 60;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs"))
      runs = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--frames"))
      frames = std::atoi(argv[++i]);
  }
  const synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Cube, 640, 480));
  const synth::CubeModelFile file = scene.cube()->model_file(0);
  const cv::Matx33d k = scene.cube()->camera_matrix();
  pose::CameraIntrinsics camera;
  camera.fx_px = k(0, 0);
  camera.fy_px = k(1, 1);
  camera.principal_point_px = {k(0, 2), k(1, 2)};
  frames = std::min(frames, scene.params().n_frames);

  // LK tracks of the model file's image points through the rendered frames,
  // as featuretrack with a model file does (21 px window, 3 levels).
  std::vector<std::vector<cv::Point2d>> tracked(static_cast<size_t>(frames));
  std::vector<std::vector<unsigned char>> found(static_cast<size_t>(frames));
  {
    cv::Mat prev, cur;
    std::vector<cv::Point2f> p0(file.image_points_px.begin(), file.image_points_px.end()), p1;
    std::vector<unsigned char> alive(p0.size(), 1), status;
    std::vector<float> err;
    scene.render_gray(0, prev);
    for (int f = 0; f < frames; ++f) {
      if (f > 0) {
        scene.render_gray(f, cur);
        cv::calcOpticalFlowPyrLK(prev, cur, p0, p1, status, err, cv::Size(21, 21), 3);
        for (size_t i = 0; i < p0.size(); ++i) alive[i] = alive[i] && status[i];
        p0 = p1;
        std::swap(prev, cur);
      }
      tracked[size_t(f)].assign(p0.begin(), p0.end());
      found[size_t(f)] = alive;
    }
    double sum = 0;
    int n = 0;
    for (int f = 0; f < frames; ++f)
      for (size_t i = 0; i < file.model_points_m.size(); ++i)
        if (found[size_t(f)][i]) {
          sum += cv::norm(tracked[size_t(f)][i] -
                          project(k, scene.truth(f).pose, file.model_points_m[i]));
          ++n;
        }
    std::printf("LK tracks: %d point-frames, mean |tracked − true| = %.3f px\n", n, sum / n);
  }

  std::printf(
      "cube: %zu model points, %d frames × %d noise runs; truth |V| = %.4f m/s, |ω| = "
      "%.4f rad/s; errors are means over frames (p95 where shown)\n\n",
      file.model_points_m.size(), frames, runs, cv::norm(scene.truth(1).pose.linear_velocity_m_s),
      cv::norm(scene.truth(1).pose.angular_velocity_rad_s));
  print_header();
  const pose::PoseMethod methods[] = {pose::PoseMethod::Posit, pose::PoseMethod::Epnp,
                                      pose::PoseMethod::Sqpnp, pose::PoseMethod::Iterative,
                                      pose::PoseMethod::Ippe};
  for (const bool refine : {false, true}) {
    for (const pose::PoseMethod m : methods) {
      for (const double sigma : {0.0, 0.5, 1.0, 2.0}) {
        Row row;
        for (int run = 0; run < (sigma > 0 ? runs : 1); ++run) {
          std::mt19937 rng(1000u + unsigned(run));
          std::normal_distribution<double> noise(0.0, sigma);
          std::vector<std::vector<cv::Point2d>> pts(static_cast<size_t>(frames));
          for (int f = 0; f < frames; ++f)
            for (const auto &mp : file.model_points_m) {
              cv::Point2d p = project(k, scene.truth(f).pose, mp);
              if (sigma > 0) p += cv::Point2d(noise(rng), noise(rng));
              pts[size_t(f)].push_back(p);
            }
          run_sequence(scene, file, camera, m, refine, pts, {}, &row);
        }
        char input[16];
        std::snprintf(input, sizeof input, "σ=%.1f", sigma);
        print_row(pose::pose_method_name(m), refine, input, row);
      }
      Row row;
      run_sequence(scene, file, camera, m, refine, tracked, found, &row);
      print_row(pose::pose_method_name(m), refine, "LK", row);
    }
    std::printf("\n");
  }
  std::printf(
      "V, ω: |estimate − truth| of the relative-rotation velocity, eq. (32) and the log map;\n"
      "ωeul: eq. (34)/(35) on the estimated poses against eq. (34) on the true poses.\n"
      "µs: estimate + velocity per frame, this machine, one thread.\n");
  return 0;
}
