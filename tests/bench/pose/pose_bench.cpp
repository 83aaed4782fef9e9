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

#include <opencv2/core/utility.hpp>

#include "pose/euler.h"
#include "pose/one_euro_filter.h"
#include "pose/track_reacquirer.h"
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

// --- the targets ----------------------------------------------------

double sine_lag_frames(const pose::OneEuroOptions &fo, double amplitude, double noise_std,
                       double te_s) {
  std::vector<double> err(101, 0.0);
  for (int run = 0; run < 20; ++run) {
    std::mt19937 rng(900u + unsigned(run));
    std::normal_distribution<double> noise(0.0, noise_std);
    pose::OneEuroFilter3 f(fo);
    std::vector<double> clean, out;
    for (int i = 0; i < 300; ++i) {
      const double x = amplitude * std::sin(2.0 * 3.14159265358979 * 1.0 * i * te_s);
      clean.push_back(x);
      out.push_back(f.filter(cv::Vec3d(x + noise(rng), noise(rng), noise(rng)), te_s)[0]);
    }
    for (int d = 0; d <= 100; ++d) {
      const double dd = 0.1 * d;
      for (size_t i = 30; i < out.size(); ++i) {
        const double at = double(i) - dd;
        const size_t j = size_t(at);
        const double fr = at - double(j);
        const double ref = clean[j] * (1.0 - fr) + clean[std::min(j + 1, clean.size() - 1)] * fr;
        err[size_t(d)] += (out[i] - ref) * (out[i] - ref);
      }
    }
  }
  return 0.1 * double(std::min_element(err.begin(), err.end()) - err.begin());
}

// Rotation error median and the angular velocity error median (% of |ω|),
// raw and after the 1€ filter, and the filter's lag (frames: the delay that
// best aligns the filtered ω with the true one), for one method at σ px.
void velocity_filter_rows(const synth::SceneRenderer &scene, const synth::CubeModelFile &file,
                          const pose::CameraIntrinsics &camera, const cv::Matx33d &k,
                          pose::PoseMethod method, double sigma, int frames, int runs,
                          const pose::OneEuroOptions &fo) {
  Stats rot, raw_pct, filt_pct, rot_all;
  std::vector<double> lag_err(8, 0.0);
  for (int run = 0; run < runs; ++run) {
    std::mt19937 rng(500u + unsigned(run));
    std::normal_distribution<double> noise(0.0, sigma);
    pose::PoseEstimatorOptions o;
    o.method = method;
    pose::PoseEstimator est(file.model_points_m, camera, o);
    pose::PoseVelocityEstimator vel;
    pose::OneEuroFilter3 filt(fo);
    std::vector<cv::Vec3d> truth_w, filt_w;
    for (int f = 0; f < frames; ++f) {
      const synth::PoseTruth truth = scene.truth(f).pose;
      est.begin_frame();
      for (size_t i = 0; i < file.model_points_m.size(); ++i)
        est.add_point(int(i), project(k, truth, file.model_points_m[i]) +
                                  cv::Point2d(noise(rng), noise(rng)));
      const pose::PoseEstimate &e = est.estimate();
      if (!e.valid()) continue;
      rot.add(cv::norm(pose::rotation_log(e.rotation * truth.rotation.t())) * kDeg);
      const pose::PoseVelocity &v = vel.update(e.rotation, e.translation_m, scene.pts_ns(f));
      if (!v.valid()) continue;
      const double ratio = 1e9 / scene.params().fps / double(v.dt_ns);
      const cv::Vec3d w = truth.angular_velocity_rad_s * ratio;
      const cv::Vec3d wf = filt.filter(v.angular_rad_s, 1e-9 * double(v.dt_ns));
      if (f > 5) {
        raw_pct.add(100.0 * cv::norm(v.angular_rad_s - w) / cv::norm(w));
        filt_pct.add(100.0 * cv::norm(wf - w) / cv::norm(w));
      }
      truth_w.push_back(w);
      filt_w.push_back(wf);
    }
    for (int d = 0; d < 8; ++d)
      for (size_t i = 10; i < filt_w.size(); ++i)
        lag_err[size_t(d)] += std::pow(cv::norm(filt_w[i] - truth_w[i - size_t(d)]), 2);
  }
  // The cube turns at a constant ω, where a delay cannot be seen: the lag is
  // measured on a known signal, a 1 Hz swing of amplitude |ω| at 30 fps with
  // the raw ω's own noise (the std of its error here, per component), as the
  // delay (0.1-frame steps, linear interpolation) that best aligns the
  // filtered swing with the clean one.
  double noise_var = 0.0;
  for (double x : raw_pct.v) noise_var += x * x;
  const double w_abs = cv::norm(scene.truth(1).pose.angular_velocity_rad_s);
  const double noise_std =
      raw_pct.v.empty() ? 0.0
                        : std::sqrt(noise_var / double(raw_pct.v.size()) / 3.0) / 100.0 * w_abs;
  const double lag = sine_lag_frames(fo, w_abs, noise_std, 1.0 / scene.params().fps);
  (void)lag_err;
  std::printf(
      "%-10s σ=%.1f  rot° median %.3f  p95 %.3f | ω err median %% of |ω|: raw %.0f %%, "
      "1€ (min %.1f Hz, β %.3f) %.0f %%, lag %.1f frames\n",
      pose::pose_method_name(method), sigma, rot.median(), rot.p95(), raw_pct.median(),
      fo.min_cutoff_hz, fo.beta, filt_pct.median(), lag);
}

// ~170 points on the cube's faces seen in frame 0, tracked by LK through the
// rendered 640×480 frames, posed, gated, re-acquired and filtered per frame
// on one thread: the 6DOF chain's own cost (render excluded, as decode is).
void chain_cost(const synth::SceneRenderer &scene, const pose::CameraIntrinsics &camera,
                const cv::Matx33d &k, int frames) {
  cv::setNumThreads(1);
  const double h = 0.5 * scene.cube()->model_file(0).edge_m;
  const synth::PoseTruth t0 = scene.truth(0).pose;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.9 * h, 0.9 * h);
  std::vector<cv::Point3d> model;
  for (int face = 0; face < 6 && model.size() < 170; ++face) {
    const int axis = face / 2;
    const double side = face % 2 ? -h : h;
    cv::Vec3d n(0, 0, 0);
    n[axis] = side > 0 ? 1 : -1;
    const cv::Vec3d c = t0.rotation * (n * h) + t0.translation_m;
    if ((t0.rotation * n).dot(c) > -0.3 * cv::norm(c)) continue;  // turned away
    for (int i = 0; i < 60; ++i) {
      cv::Vec3d p(u(rng), u(rng), u(rng));
      p[axis] = side;
      model.emplace_back(p[0], p[1], p[2]);
    }
  }
  pose::PoseEstimatorOptions o;
  o.method = pose::PoseMethod::Iterative;
  pose::PoseEstimator est(model, camera, o);
  pose::TrackReacquirer rq(model.size());
  pose::PoseVelocityEstimator vel;
  pose::OneEuroFilter3 lin, ang;
  std::vector<cv::Mat> gray(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) scene.render_gray(f, gray[size_t(f)]);
  std::vector<cv::Point2f> p0, p1;
  for (const auto &m : model) p0.emplace_back(project(k, t0, m));
  std::vector<unsigned char> st;
  std::vector<float> err;
  Stats us;
  int lost = 0, reacq = 0;
  for (int f = 0; f < frames; ++f) {
    const auto a = std::chrono::steady_clock::now();
    if (f > 0)
      cv::calcOpticalFlowPyrLK(gray[size_t(f) - 1], gray[size_t(f)], p0, p1, st, err,
                               cv::Size(21, 21), 3);
    else
      p1 = p0, st.assign(p0.size(), 1);
    rq.begin_frame(gray[size_t(f)]);
    est.begin_frame();
    for (size_t i = 0; i < model.size(); ++i) {
      cv::Point2d q;
      if (rq.position(int(i), st[i] != 0, cv::Point2d(p1[i]), &q)) est.add_point(int(i), q);
    }
    const pose::PoseEstimate &e = est.estimate();
    rq.end_frame(est);
    if (e.valid()) {
      const pose::PoseVelocity &v = vel.update(e.rotation, e.translation_m, scene.pts_ns(f));
      if (v.valid()) {
        lin.filter(v.linear_m_s, 1e-9 * double(v.dt_ns));
        ang.filter(v.angular_rad_s, 1e-9 * double(v.dt_ns));
      }
    }
    const auto b = std::chrono::steady_clock::now();
    if (f > 0) us.add(std::chrono::duration<double, std::micro>(b - a).count());
    p0 = p1;
    lost += rq.lost_this_frame();
    reacq += rq.reacquired_this_frame();
  }
  std::printf(
      "chain (LK + gate + re-acquire + iterative + 1€), %zu points, 640×480, one thread: "
      "%.2f ms/frame median, %.2f p95; %d rejected, %d re-acquired over %d frames\n",
      model.size(), us.median() / 1000.0, us.p95() / 1000.0, lost, reacq, frames);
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
      "µs: estimate + velocity per frame, this machine, one thread.\n\n");
  // The default 1€ options of posit-pose (gst/elements/gstpositpose.cpp).
  const pose::OneEuroOptions fo{2.0, 0.1, 1.0};
  for (const pose::PoseMethod m : methods)
    velocity_filter_rows(scene, file, camera, k, m, 1.0, frames, runs, fo);
  for (const double mc : {1.5, 2.0, 2.5, 3.0})
    for (const double beta : {0.0, 0.01, 0.03, 0.1})
      velocity_filter_rows(scene, file, camera, k, pose::PoseMethod::Iterative, 1.0, frames, runs,
                           pose::OneEuroOptions{mc, beta, 1.0});
  std::printf("\n");
  chain_cost(scene, camera, k, frames);
  return 0;
}
