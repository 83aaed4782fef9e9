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

#include <opencv2/calib3d.hpp>
#include <opencv2/video/tracking.hpp>

#include <opencv2/core/utility.hpp>

#include "geometry/rotation.h"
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

// The pose sequences the velocity estimators are measured on: the cube's own
// motion (constant ω and V, where a delay costs nothing) and the same cube
// with a 1 Hz swing added to both, R(t) = exp(φ(t)·u)·R_cube(t),
// φ(t) = a·sin(2π·1 Hz·t) with u ⟂ ω_cube and a·2π = |ω_cube|, and
// T(t) = T_cube(t) + b·sin(2π·1 Hz·t)·x̂ with b·2π = |V_cube|: then
// ω(t) = φ'(t)·u + exp(φ(t)·u)·ω_cube and V(t) = V_cube + b·2π·cos(2π t)·x̂
// exactly, at any t, so the estimate at frame f is compared with the truth
// at t_f (the error) and at t_f − d (the lag: the d that fits best).
struct Motion {
  const synth::SceneRenderer *scene;
  bool varying;
  cv::Vec3d u, w_cube, v_cube;
  double a, b;
  explicit Motion(const synth::SceneRenderer &s, bool var) : scene(&s), varying(var) {
    w_cube = s.truth(1).pose.angular_velocity_rad_s;
    v_cube = s.truth(1).pose.linear_velocity_m_s;
    const cv::Vec3d any =
        std::fabs(w_cube[0]) < 0.9 * cv::norm(w_cube) ? cv::Vec3d(1, 0, 0) : cv::Vec3d(0, 1, 0);
    u = cv::normalize(w_cube.cross(any));
    a = cv::norm(w_cube) / (2.0 * M_PI);
    b = cv::norm(v_cube) / (2.0 * M_PI);
  }
  double t_s(int f) const { return double(scene->pts_ns(f)) * 1e-9; }
  synth::PoseTruth pose(int f) const {
    synth::PoseTruth p = scene->truth(f).pose;
    if (!varying) return p;
    const double ph = 2.0 * M_PI * t_s(f);
    p.rotation = haptic::rotation_exp(u * (a * std::sin(ph))) * p.rotation;
    p.translation_m += cv::Vec3d(b * std::sin(ph), 0, 0);
    return p;
  }
  // The instantaneous ω and V at time t (s); for the cube the chords are exact.
  cv::Vec3d w(double t) const {
    if (!varying) return w_cube;
    const double ph = 2.0 * M_PI * t;
    return u * (a * 2.0 * M_PI * std::cos(ph)) +
           haptic::rotation_exp(u * (a * std::sin(ph))) * w_cube;
  }
  cv::Vec3d v(double t) const {
    return varying ? v_cube + cv::Vec3d(b * 2.0 * M_PI * std::cos(2.0 * M_PI * t), 0, 0) : v_cube;
  }
};

struct PoseSeq {
  std::vector<int> frame;
  std::vector<cv::Matx33d> r;
  std::vector<cv::Vec3d> t;
  Stats rot_deg;
};

PoseSeq estimate_poses(const Motion &mo, const synth::CubeModelFile &file,
                       const pose::CameraIntrinsics &camera, const cv::Matx33d &k,
                       pose::PoseMethod method, double sigma, int frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  pose::PoseEstimatorOptions o;
  o.method = method;
  pose::PoseEstimator est(file.model_points_m, camera, o);
  PoseSeq out;
  for (int f = 0; f < frames; ++f) {
    const synth::PoseTruth truth = mo.pose(f);
    est.begin_frame();
    for (size_t i = 0; i < file.model_points_m.size(); ++i)
      est.add_point(
          int(i), project(k, truth, file.model_points_m[i]) + cv::Point2d(noise(rng), noise(rng)));
    const pose::PoseEstimate &e = est.estimate();
    if (!e.valid()) continue;
    out.rot_deg.add(cv::norm(pose::rotation_log(e.rotation * truth.rotation.t())) * kDeg);
    out.frame.push_back(f);
    out.r.push_back(e.rotation);
    out.t.push_back(e.translation_m);
  }
  return out;
}

// One velocity estimator: the local fit (window, lag; window 2 is the
// two-pose difference), then the 1€ filter (min_cutoff 0: none).
struct Variant {
  int window;
  double lag_frames;
  pose::OneEuroOptions euro;
};

struct VelocityFigures {
  double w_pct = 0, v_pct = 0, w_lag = 0, v_lag = 0;
};

VelocityFigures measure(const std::vector<PoseSeq> &seqs, const Motion &mo, const Variant &var) {
  Stats w_pct, v_pct;
  constexpr int kLags = 51;  // 0..5 frames in 0.1 steps
  std::vector<double> w_lag(kLags, 0.0), v_lag(kLags, 0.0);
  const double frame_s = 1.0 / mo.scene->params().fps;
  for (const PoseSeq &seq : seqs) {
    pose::PoseVelocityOptions vo;
    vo.window_frames = var.window;
    vo.lag_frames = var.lag_frames;
    pose::PoseVelocityEstimator vel(vo);
    pose::OneEuroFilter3 fw(var.euro), fv(var.euro);
    const bool filter = var.euro.min_cutoff_hz > 0 || var.euro.beta > 0;
    for (size_t i = 0; i < seq.frame.size(); ++i) {
      const int f = seq.frame[i];
      const pose::PoseVelocity &v = vel.update(seq.r[i], seq.t[i], mo.scene->pts_ns(f));
      if (!v.valid()) continue;
      const double te = 1e-9 * double(v.dt_ns);
      const cv::Vec3d w = filter ? fw.filter(v.angular_rad_s, te) : v.angular_rad_s;
      const cv::Vec3d lin = filter ? fv.filter(v.linear_m_s, te) : v.linear_m_s;
      if (f < 12) continue;  // the window and the filter fill
      const double t = mo.t_s(f);
      w_pct.add(100.0 * cv::norm(w - mo.w(t)) / cv::norm(mo.w(t)));
      v_pct.add(100.0 * cv::norm(lin - mo.v(t)) / cv::norm(mo.v(t)));
      for (int d = 0; d < kLags; ++d) {
        const double td = t - 0.1 * d * frame_s;
        w_lag[size_t(d)] += std::pow(cv::norm(w - mo.w(td)), 2);
        v_lag[size_t(d)] += std::pow(cv::norm(lin - mo.v(td)), 2);
      }
    }
  }
  VelocityFigures out;
  out.w_pct = w_pct.median();
  out.v_pct = v_pct.median();
  out.w_lag = 0.1 * double(std::min_element(w_lag.begin(), w_lag.end()) - w_lag.begin());
  out.v_lag = 0.1 * double(std::min_element(v_lag.begin(), v_lag.end()) - v_lag.begin());
  return out;
}

std::string variant_name(const Variant &v) {
  char b[96];
  int n = v.window <= 2 ? std::snprintf(b, sizeof b, "difference")
                        : std::snprintf(b, sizeof b, "fit N=%d lag %.1f", v.window, v.lag_frames);
  if (v.euro.min_cutoff_hz > 0 || v.euro.beta > 0)
    std::snprintf(b + n, sizeof b - size_t(n), " + 1€ %.1f Hz β %.2f", v.euro.min_cutoff_hz,
                  v.euro.beta);
  return b;
}

// Per method at σ px: the rotation error median, then per velocity
// estimator the ω and V error medians (% of |ω|, |V|) on the constant and
// the varying motion, and the lags (frames) measured on the varying one.
void velocity_rows(const synth::SceneRenderer &scene, const synth::CubeModelFile &file,
                   const pose::CameraIntrinsics &camera, const cv::Matx33d &k,
                   pose::PoseMethod method, double sigma, int frames, int runs,
                   const std::vector<Variant> &variants) {
  const Motion still(scene, false), swing(scene, true);
  std::vector<PoseSeq> cs, vs;
  Stats rot;
  for (int run = 0; run < runs; ++run) {
    cs.push_back(
        estimate_poses(still, file, camera, k, method, sigma, frames, 500u + unsigned(run)));
    vs.push_back(
        estimate_poses(swing, file, camera, k, method, sigma, frames, 700u + unsigned(run)));
    for (double x : cs.back().rot_deg.v) rot.add(x);
  }
  std::printf("%s σ=%.1f px: rot° median %.3f p95 %.3f; |ω| = %.3f rad/s, |V| = %.4f m/s\n",
              pose::pose_method_name(method), sigma, rot.median(), rot.p95(),
              cv::norm(still.w_cube), cv::norm(still.v_cube));
  std::printf("  %-36s %9s %9s %7s | %9s %9s %7s\n", "velocity estimator", "ω cube", "ω swing",
              "ω lag", "V cube", "V swing", "V lag");
  for (const Variant &var : variants) {
    const VelocityFigures c = measure(cs, still, var), v = measure(vs, swing, var);
    std::printf("  %-36s %8.0f%% %8.0f%% %7.1f | %8.0f%% %8.0f%% %7.1f\n",
                variant_name(var).c_str(), c.w_pct, v.w_pct, v.w_lag, c.v_pct, v.v_pct, v.v_lag);
  }
}

// A coplanar model: the cube's face alone (5×5 points, 10 cm at 0.45 m)
// swinging ±34° about an axis near y at 0.1 and 0.3 Hz, through the
// fronto-parallel view where IPPE's two solutions meet, σ = 1 px, 20 s,
// five seeds. Prints per method the worst rotation error, the frames over
// 15° and refused, and the worst error of the better of IPPE's candidates
// (what any choice between them could reach).
void coplanar_rows(const char *label, double edge_m, double distance_m) {
  std::vector<cv::Point3d> model;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) model.emplace_back(edge_m / 4 * (i - 2), edge_m / 4 * (j - 2), 0.0);
  const cv::Matx33d k(576, 0, 319.5, 0, 576, 239.5, 0, 0, 1);
  pose::CameraIntrinsics cam;
  cam.fx_px = cam.fy_px = 576;
  cam.principal_point_px = {319.5, 239.5};
  for (const pose::PoseMethod m :
       {pose::PoseMethod::Iterative, pose::PoseMethod::Ippe, pose::PoseMethod::Posit}) {
    double worst = 0, floor_deg = 0;
    int over = 0, refused = 0, frames = 0;
    for (const double hz : {0.1, 0.3}) {
      for (unsigned seed = 1; seed <= 5; ++seed) {
        std::mt19937 rng(seed);
        std::normal_distribution<double> noise(0.0, 1.0);
        pose::PoseEstimatorOptions o;
        o.method = m;
        pose::PoseEstimator est(model, cam, o);
        std::vector<cv::Point2d> px(model.size());
        std::vector<cv::Mat> rv, tv;
        for (int f = 0; f < 600; ++f, ++frames) {
          const double t = f / 30.0;
          const cv::Matx33d r =
              haptic::rotation_exp({0, 0, 0.1}) *
              haptic::rotation_exp({0, 0.6 * std::sin(2 * M_PI * hz * t + 0.3), 0}) *
              haptic::rotation_exp({0.08 * std::sin(0.9 * t + 0.1 * seed), 0, 0});
          synth::PoseTruth truth;
          truth.rotation = r;
          truth.translation_m = cv::Vec3d(0.02 * std::sin(0.3 * t), 0.01, distance_m);
          est.begin_frame();
          for (size_t i = 0; i < model.size(); ++i) {
            px[i] = project(k, truth, model[i]) + cv::Point2d(noise(rng), noise(rng));
            est.add_point(int(i), px[i]);
          }
          const pose::PoseEstimate &e = est.estimate();
          const int n =
              cv::solvePnPGeneric(model, px, k, cv::noArray(), rv, tv, false, cv::SOLVEPNP_IPPE);
          double better = 1e9;
          for (int i = 0; i < n; ++i) {
            cv::Matx33d ri;
            cv::Rodrigues(rv[size_t(i)], ri);
            better = std::min(better, cv::norm(pose::rotation_log(ri * r.t())) * kDeg);
          }
          floor_deg = std::max(floor_deg, better);
          if (!e.valid()) {
            ++refused;
            continue;
          }
          const double err = cv::norm(pose::rotation_log(e.rotation * r.t())) * kDeg;
          worst = std::max(worst, err);
          over += err > 15.0;
        }
      }
    }
    std::printf(
        "coplanar %s, %-9s: worst rotation error %.1f°, %d of %d frames over 15°, %d refused "
        "(the better IPPE candidate: worst %.1f°)\n",
        label, pose::pose_method_name(m), worst, over, frames, refused, floor_deg);
  }
}

// ~170 points on the cube's faces seen in frame 0, tracked by LK through the
// rendered 640×480 frames, posed, gated, re-acquired and filtered per frame
// on one thread, with posit-pose's defaults (LK window 11, re-anchoring):
// the 6DOF chain's own cost (render excluded, as decode is). bench-pose-chain
// measures the elements in a pipeline.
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
  rq.enable_anchoring(model);       // posit-pose's default (anchor-period 8)
  pose::PoseVelocityEstimator vel;  // the default: the local fit, no 1€ stage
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
                               cv::Size(11, 11), 3);  // featuretrack's default window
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
      vel.update(e.rotation, e.translation_m, scene.pts_ns(f));
    }
    const auto b = std::chrono::steady_clock::now();
    if (f > 0) us.add(std::chrono::duration<double, std::micro>(b - a).count());
    p0 = p1;
    lost += rq.lost_this_frame();
    reacq += rq.reacquired_this_frame();
  }
  std::printf(
      "chain (LK + gate + re-acquire + anchoring + iterative + velocity fit), %zu points, 640×480, "
      "one thread: "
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
  // Velocity estimators at σ = 1 px; the first is posit-pose's default
  // (pose_velocity.h, gstpositpose.cpp), the second the old one.
  const pose::PoseVelocityOptions dv;
  const pose::OneEuroOptions off{0.0, 0.0, 1.0};
  std::vector<Variant> variants = {
      {dv.window_frames, dv.lag_frames, off}, {2, 0.0, {2.0, 0.1, 1.0}}, {2, 0.0, off}};
  for (const double mc : {1.5, 2.0, 3.0})
    for (const double beta : {0.0, 0.1}) variants.push_back({2, 0.0, {mc, beta, 1.0}});
  for (const int n : {5, 8, 10, 12, 16})
    for (const double lag : {1.0, 1.5, 2.0})
      if (lag <= 0.5 * (n - 1)) variants.push_back({n, lag, off});
  for (const double mc : {3.0, 5.0}) variants.push_back({10, 1.0, {mc, 0.0, 1.0}});
  velocity_rows(scene, file, camera, k, pose::PoseMethod::Iterative, 1.0, frames, runs, variants);
  const std::vector<Variant> two = {variants[0], variants[1]};
  for (const pose::PoseMethod m : methods)
    if (m != pose::PoseMethod::Iterative)
      velocity_rows(scene, file, camera, k, m, 1.0, frames, runs, two);
  std::printf("\n");
  coplanar_rows("face 10 cm at 0.45 m", 0.10, 0.45);
  coplanar_rows("face 6 cm at 0.6 m", 0.06, 0.6);
  std::printf("\n");
  chain_cost(scene, camera, k, frames);
  return 0;
}
