// Section 2: pose, every posit-pose method (with and without refine) on the
// synthetic cube (src/synth/cube.h), over pixel noise and point counts.
// Errors against the exact pose: rotation (deg, angle of R_est·R_trueᵀ),
// translation (% of the distance), angular velocity (% of |ω_true|, the
// relative-rotation velocity posit-pose reports by default). µs per frame
// covers estimate + velocity; per run the median over frames, reported as
// the median of runs with min–max. One thread.
//
// Writes pose.csv.
#include <opencv2/core.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "pose/euler.h"
#include "pose/pose_estimator.h"
#include "pose/pose_velocity.h"
#include "report_util.h"
#include "synth/cube.h"
#include "synth/scene.h"

namespace pose = haptic::pose;
namespace synth = haptic::synth;

namespace report {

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
  cv::setNumThreads(-1);
  return 0;
}

}  // namespace report
