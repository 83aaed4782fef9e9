// Section 2: pose, every posit-pose method (with and without refine) on the
// synthetic cube (src/synth/cube.h), over pixel noise and point counts.
// Errors against the exact pose: rotation (deg, angle of R_est·R_trueᵀ),
// translation (% of the distance), angular velocity (% of |ω_true|, the
// relative-rotation velocity posit-pose reports by default). µs per frame
// covers estimate + velocity; per run the median over frames, reported as
// the median of runs with min–max. One thread.
//
// Then the real-texture row: a box textured with photographs (OpenCV's
// sample images, when /work/data or HAPTIC_PHOTOS has them; generated
// textures otherwise, said in the CSV), a webcam's camera (f = 600 px,
// 640×480, 25 fps), blur and noise, a hand's to-and-fro motion, ~170 model
// points from frame 0 (src/pose/README.md). The chain per frame: LK of the
// model points (featuretrack's tracker), the outlier gate and re-acquisition,
// the pose and the velocity (posit-pose's default, the local fit; beside it
// the two-pose difference it replaced). Error against the known motion
// per third of the clip (how it grows), tracks rejected and re-acquired, the
// largest residual of a point that fed the pose.
//
// Writes pose.csv and pose_box.csv.
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "features/feature_tracker.h"
#include "pose/euler.h"
#include "pose/pose_estimator.h"
#include "pose/pose_velocity.h"
#include "pose/track_reacquirer.h"
#include "report_util.h"
#include "synth/cube.h"
#include "synth/scene.h"
#include "synth/textured_box.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/video/tracking.hpp>

namespace pose = haptic::pose;
namespace synth = haptic::synth;

namespace report {

namespace {

std::vector<cv::Mat> photographs(std::string *source) {
  const char *env = std::getenv("HAPTIC_PHOTOS");
  const std::string dir = env ? env : "/work/data/x/usr/share/doc/opencv-doc/examples/data";
  std::vector<cv::Mat> out;
  for (const char *name : {"baboon.jpg", "fruits.jpg", "lena.jpg", "graf1.png", "building.jpg",
                           "home.jpg", "board.jpg"}) {
    cv::Mat m = cv::imread(dir + "/" + name, cv::IMREAD_GRAYSCALE);
    if (!m.empty()) out.push_back(m);
  }
  *source = out.size() >= 3 ? "photographs" : "generated";
  if (out.size() < 3) {
    out.clear();
    for (uint32_t i = 0; i < 7; ++i) out.push_back(synth::random_texture({400, 300}, 40 + i));
  }
  return out;
}

}  // namespace

int run_pose_box(const Options &o) {
  std::string source;
  std::vector<cv::Mat> tex = photographs(&source);
  const cv::Mat background = tex.back();
  tex.pop_back();
  synth::TexturedBoxParams bp;
  const int frames = o.quick ? 75 : 300;
  const synth::TexturedBox box(bp, tex, background);
  const synth::CubeModelFile file = box.model_file(0, 170);
  const cv::Matx33d k = box.camera_matrix();
  pose::CameraIntrinsics camera;
  camera.fx_px = k(0, 0);
  camera.fy_px = k(1, 1);
  camera.principal_point_px = {k(0, 2), k(1, 2)};
  std::vector<cv::Mat> gray(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) box.render(f, gray[size_t(f)]);

  Csv csv(o.out_dir + "/pose_box.csv",
          "method,anchor,texture,points,segment,frames,valid,rot_err_median_deg,rot_err_p95_deg,"
          "trans_err_median_pct,angvel_difference_err_median_pct,angvel_err_median_pct,"
          "fed_points_median,rejected,reacquired,max_fed_residual_px,fed_drift_median_px,"
          "fed_drift_p95_px,ms_median");
  // Each method with the re-anchoring on the seed frame (posit-pose's
  // default, src/pose/README.md "Anchoring"); iterative also without it.
  struct Config {
    pose::PoseMethod method;
    bool anchor;
  };
  for (const Config c :
       {Config{pose::PoseMethod::Iterative, true}, Config{pose::PoseMethod::Iterative, false},
        Config{pose::PoseMethod::Sqpnp, true}, Config{pose::PoseMethod::Posit, true},
        Config{pose::PoseMethod::Epnp, true}}) {
    const pose::PoseMethod m = c.method;
    pose::PoseEstimatorOptions eo;
    eo.method = m;
    pose::PoseEstimator est(file.model_points_m, camera, eo);
    pose::TrackReacquirer rq(file.model_points_m.size());
    if (c.anchor) rq.enable_anchoring(file.model_points_m);
    pose::PoseVelocityEstimator vel;  // posit-pose's default: the local fit
    pose::PoseVelocityOptions difference_options;
    difference_options.window_frames = 2;
    pose::PoseVelocityEstimator vel_difference(difference_options);
    const int win = haptic::TrackerParams().win_size_px;  // featuretrack's default window
    std::vector<cv::Point2f> p0(file.image_points_px.begin(), file.image_points_px.end()), p1;
    std::vector<unsigned char> alive(p0.size(), 1), st;
    std::vector<float> err;
    std::vector<unsigned char> fed_at(p0.size(), 0);
    std::vector<cv::Point2d> fed_px(p0.size());
    const int segments = 3;
    for (int seg = 0; seg < segments; ++seg) {
      std::vector<double> rot, trans, w_difference, w_fit, fed, ms, drift;
      int valid = 0, n = 0, rejected = 0, reacquired = 0;
      double max_fed = 0.0;
      for (int f = seg * frames / segments; f < (seg + 1) * frames / segments; ++f, ++n) {
        const auto t0 = Clock::now();
        if (f > 0) {
          cv::calcOpticalFlowPyrLK(gray[size_t(f) - 1], gray[size_t(f)], p0, p1, st, err,
                                   cv::Size(win, win), 3);
          for (size_t i = 0; i < p0.size(); ++i) alive[i] = alive[i] && st[i];
          p0 = p1;
        }
        rq.begin_frame(gray[size_t(f)]);
        est.begin_frame();
        for (size_t i = 0; i < p0.size(); ++i) {
          cv::Point2d q;
          fed_at[i] = rq.position(int(i), alive[i] != 0, cv::Point2d(p0[i]), &q);
          if (fed_at[i]) est.add_point(int(i), q), fed_px[i] = q;
        }
        const pose::PoseEstimate &e = est.estimate();
        rq.end_frame(est);
        pose::PoseVelocity v, vd;
        if (e.valid()) {
          v = vel.update(e.rotation, e.translation_m, box.pts_ns(f));
          vd = vel_difference.update(e.rotation, e.translation_m, box.pts_ns(f));
        }
        ms.push_back(elapsed_ms(t0, Clock::now()));
        rejected += rq.lost_this_frame();
        reacquired += rq.reacquired_this_frame();
        if (!e.valid()) continue;
        ++valid;
        const synth::PoseTruth t = box.pose(f);
        rot.push_back(cv::norm(pose::rotation_log(e.rotation * t.rotation.t())) * 180.0 / M_PI);
        trans.push_back(100.0 * cv::norm(e.translation_m - t.translation_m) /
                        cv::norm(t.translation_m));
        fed.push_back(e.n_points);
        // How far what fed the pose is from the truth (px): the tracks' drift.
        for (size_t i = 0; i < p0.size(); ++i) {
          if (!fed_at[i] || est.rejected(int(i))) continue;
          const cv::Vec3d x = t.rotation * cv::Vec3d(file.model_points_m[i]) + t.translation_m;
          const cv::Point2d truth_px(k(0, 0) * x[0] / x[2] + k(0, 2),
                                     k(1, 1) * x[1] / x[2] + k(1, 2));
          drift.push_back(cv::norm(fed_px[i] - truth_px));
        }
        max_fed = std::max(max_fed, e.max_residual_px);
        if (v.valid() && vd.valid() && cv::norm(t.angular_velocity_rad_s) > 0.05) {
          w_difference.push_back(100.0 * cv::norm(vd.angular_rad_s - t.angular_velocity_rad_s) /
                                 cv::norm(t.angular_velocity_rad_s));
          w_fit.push_back(100.0 * cv::norm(v.angular_rad_s - t.angular_velocity_rad_s) /
                          cv::norm(t.angular_velocity_rad_s));
        }
      }
      char segment[32];
      std::snprintf(segment, sizeof segment, "%.1f-%.1f s", seg * frames / segments / bp.fps,
                    (seg + 1) * frames / segments / bp.fps);
      std::fprintf(
          csv.file(),
          "%s,%s,%s,%zu,%s,%d,%d,%.3f,%.3f,%.3f,%.1f,%.1f,%.0f,%d,%d,%.2f,%.2f,%.2f,%.3f\n",
          pose::pose_method_name(m), c.anchor ? "on" : "off", source.c_str(),
          file.model_points_m.size(), segment, n, valid, quantile(rot, 0.5), quantile(rot, 0.95),
          quantile(trans, 0.5), quantile(w_difference, 0.5), quantile(w_fit, 0.5),
          quantile(fed, 0.5), rejected, reacquired, max_fed, quantile(drift, 0.5),
          quantile(drift, 0.95), quantile(ms, 0.5));
    }
  }
  return 0;
}

int run_pose(const Options &o) {
  cv::setNumThreads(1);
  const synth::SceneRenderer scene(synth::default_scene(synth::SceneKind::Cube, 640, 480));
  const synth::CubeModelFile file = scene.cube()->model_file(0);
  const cv::Matx33d k = scene.cube()->camera_matrix();
  pose::CameraIntrinsics camera;
  camera.fx_px = k(0, 0);
  camera.fy_px = k(1, 1);
  camera.principal_point_px = {k(0, 2), k(1, 2)};
  const int frames = std::min(o.quick ? 30 : 60, scene.params().n_frames);
  const int runs = 3;
  const std::vector<double> sigmas =
      o.quick ? std::vector<double>{0.0, 1.0} : std::vector<double>{0.0, 0.5, 1.0, 2.0, 4.0};
  const int n_model = static_cast<int>(file.model_points_m.size());
  const std::vector<int> counts =
      o.quick ? std::vector<int>{6, n_model} : std::vector<int>{6, 12, n_model};
  const pose::PoseMethod methods[] = {pose::PoseMethod::Posit, pose::PoseMethod::Epnp,
                                      pose::PoseMethod::Sqpnp, pose::PoseMethod::Iterative,
                                      pose::PoseMethod::Ippe};

  std::vector<synth::PoseTruth> truth;
  for (int f = 0; f < frames; ++f) truth.push_back(scene.truth(f).pose);
  // Exact projections of every model point in every frame.
  std::vector<std::vector<cv::Point2d>> exact(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f)
    for (const auto &m : file.model_points_m) {
      const cv::Vec3d x = truth[size_t(f)].rotation * cv::Vec3d(m) + truth[size_t(f)].translation_m;
      exact[size_t(f)].push_back(
          {k(0, 0) * x[0] / x[2] + k(0, 2), k(1, 1) * x[1] / x[2] + k(1, 2)});
    }

  Csv csv(o.out_dir + "/pose.csv",
          "method,refine,sigma_px,points,rot_err_median_deg,rot_err_p95_deg,trans_err_median_pct,"
          "trans_err_p95_pct,angvel_err_median_pct,angvel_err_p95_pct,invalid,fallbacks,frames,"
          "us_median,us_min,us_max");
  std::vector<cv::Point2d> pts;
  for (const bool refine : {false, true})
    for (const pose::PoseMethod m : methods)
      for (const double sigma : sigmas)
        for (const int n : counts) {
          // n rows spread over the model's rows (which go face by face), so
          // every subset spans the three faces: never coplanar.
          std::vector<int> rows;
          for (int i = 0; i < n; ++i) rows.push_back(i * n_model / n);
          std::vector<double> rot, trans, angvel, run_us;
          int invalid = 0, fallbacks = 0, total = 0;
          for (int run = 0; run < runs; ++run) {
            std::mt19937 rng(1000u + static_cast<unsigned>(run));
            std::normal_distribution<double> noise(0.0, sigma > 0 ? sigma : 1.0);
            pose::PoseEstimatorOptions eo;
            eo.method = m;
            eo.refine = refine;
            pose::PoseEstimator est(file.model_points_m, camera, eo);
            pose::PoseVelocityEstimator vel;
            std::vector<double> us;
            for (int f = 0; f < frames; ++f) {
              pts.clear();
              for (int r : rows) {
                cv::Point2d p = exact[size_t(f)][size_t(r)];
                if (sigma > 0) p += cv::Point2d(noise(rng), noise(rng));
                pts.push_back(p);
              }
              const auto t0 = Clock::now();
              est.begin_frame();
              for (size_t i = 0; i < rows.size(); ++i) est.add_point(rows[i], pts[i]);
              const pose::PoseEstimate &e = est.estimate();
              pose::PoseVelocity v;
              if (e.valid()) v = vel.update(e.rotation, e.translation_m, scene.pts_ns(f));
              const auto t1 = Clock::now();
              us.push_back(elapsed_ms(t0, t1) * 1e3);
              ++total;
              if (!e.valid()) {
                ++invalid;
                continue;
              }
              fallbacks += e.fallback;
              const synth::PoseTruth &t = truth[size_t(f)];
              rot.push_back(cv::norm(pose::rotation_log(e.rotation * t.rotation.t())) * 180.0 /
                            M_PI);
              trans.push_back(100.0 * cv::norm(e.translation_m - t.translation_m) /
                              cv::norm(t.translation_m));
              if (v.valid()) {
                const double ratio = 1e9 / scene.params().fps / static_cast<double>(v.dt_ns);
                const cv::Vec3d w = t.angular_velocity_rad_s * ratio;
                angvel.push_back(100.0 * cv::norm(v.angular_rad_s - w) / cv::norm(w));
              }
            }
            run_us.push_back(quantile(us, 0.5));
          }
          const Spread s = spread(run_us);
          std::fprintf(csv.file(),
                       "%s,%s,%.1f,%d,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%d,%d,%d,%.2f,%.2f,%.2f\n",
                       pose::pose_method_name(m), refine ? "yes" : "no", sigma, n,
                       quantile(rot, 0.5), quantile(rot, 0.95), quantile(trans, 0.5),
                       quantile(trans, 0.95), quantile(angvel, 0.5), quantile(angvel, 0.95),
                       invalid, fallbacks, total, s.median, s.min, s.max);
        }
  const int box_rc = run_pose_box(o);
  cv::setNumThreads(-1);
  return box_rc;
}

}  // namespace report
