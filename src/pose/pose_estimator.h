// Object pose from tracked model points, thesis 3.3.1: X_cam = R·X_model + T
// (eq. (13)-(15)); camera frame x right, y down, z forward, metres.
//
// Methods: POSIT (ours, posit.h: the thesis's method) or, through
// cv::solvePnP, EPnP, SQPnP, the iterative Levenberg-Marquardt solver and
// IPPE, so a user can trade speed for accuracy; optionally polished with
// cv::solvePnPRefineLM.
//
// Fallbacks (PoseEstimate::fallback and method_used say when one was taken;
// never silent). The first solver of a chain that gives a finite pose with
// every used point in front of the camera wins:
//   points not coplanar:  posit → sqpnp → iterative
//                         epnp, sqpnp → iterative;  iterative → sqpnp
//                         ippe (planar only) → sqpnp → iterative
//   coplanar points (σ3/σ1 < PositOptions::planarity_ratio, see posit.h):
//                         iterative → ippe;  every other method → ippe → iterative
//                         (POSIT needs 3D spread; OpenCV 4.6's SQPnP and EPnP
//                         return wrong poses for exactly planar points)
// No method returns a pose from fewer than 4 points, or from coincident or
// collinear points (rotation about the line is not determined): those give a
// status and no pose.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pose/camera.h"
#include "pose/model_file.h"
#include "pose/posit.h"

namespace haptic::pose {

// --- the estimator ---------------------------------------------------------------

enum class PoseMethod { Posit, Epnp, Sqpnp, Iterative, Ippe };
const char *pose_method_name(PoseMethod m);  // "posit", "epnp", ...

enum class PoseStatus {
  Ok,
  TooFewPoints,  // fewer than 4 usable points this frame
  Coincident,    // the points used this frame coincide
  Collinear,     // ... lie on one line
  BehindCamera,  // the pose found puts a used model point at Z ≤ 0
  SolverFailed,  // the solver (and its fallback) found no pose, or a non-finite one
};
const char *pose_status_name(PoseStatus s);

struct PoseEstimatorOptions {
  PoseMethod method = PoseMethod::Posit;
  bool refine = false;  // cv::solvePnPRefineLM after the method
  PositOptions posit;   // also supplies the planarity threshold for every method
};

struct PoseEstimate {
  PoseStatus status = PoseStatus::TooFewPoints;
  bool valid() const { return status == PoseStatus::Ok; }
  cv::Matx33d rotation = cv::Matx33d::eye();       // R (finite always, a rotation when valid)
  cv::Vec3d translation_m{0, 0, 0};                // T
  int n_points = 0;                                // correspondences used
  double reprojection_error_px = 0.0;              // RMS over them (0 when not valid)
  double min_depth_m = 0.0;                        // smallest Z of a used point
  PointGeometry geometry = PointGeometry::TooFew;  // of the points used
  PoseMethod method_used = PoseMethod::Posit;      // differs from the option after a fallback
  bool fallback = false;
  PositStatus posit_status = PositStatus::Ok;  // POSIT's own status, when it ran or was skipped
  bool refined = false;
};

class PoseEstimator {
 public:
  // Preconditions: model_m finite (read_model_file checks), intrinsics with
  // fx, fy > 0 and finite.
  PoseEstimator(const std::vector<cv::Point3d> &model_m, const CameraIntrinsics &camera,
                const PoseEstimatorOptions &options);

  const PoseEstimatorOptions &options() const { return options_; }
  void set_options(const PoseEstimatorOptions &options) { options_ = options; }
  const CameraIntrinsics &camera() const { return camera_; }
  size_t model_size() const { return model_m_.size(); }

  // Forgets the previous pose (the iterative method starts from it).
  void reset();

  // One frame: begin_frame(), add_point() for each tracked point, estimate().
  // add_point returns false, and ignores the point, when the row is outside
  // the model, was already added this frame, or the position is not finite.
  void begin_frame();
  bool add_point(int model_row, cv::Point2d image_px);
  const PoseEstimate &estimate();

  const PoseEstimate &last() const { return estimate_; }

 private:
  static int solver_chain(PoseMethod method, bool coplanar, PoseMethod chain[3]);
  bool solve_pnp(PoseMethod method);
  bool attempt(PoseMethod method);
  void evaluate();

  std::vector<cv::Point3d> model_m_;
  CameraIntrinsics camera_;
  cv::Matx33d camera_matrix_;
  PoseEstimatorOptions options_;

  // Per frame, reused: no heap allocation once grown (the OpenCV solvers
  // allocate internally; POSIT does not).
  std::vector<unsigned char> used_;
  std::vector<cv::Point3d> frame_model_m_;
  std::vector<cv::Point2d> frame_image_px_, frame_image_normalized_;
  PositWorkspace posit_workspace_;
  PositResult posit_result_;
  PoseEstimate estimate_;

  bool have_previous_ = false;
  cv::Matx33d previous_rotation_ = cv::Matx33d::eye();
  cv::Vec3d previous_tvec_m_;
};

}  // namespace haptic::pose
