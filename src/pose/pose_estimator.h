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
//
// Outliers (src/pose/README.md, "Outliers, continuity"): with
// max_residual_px > 0, after the solve every used point is reprojected; when
// more than 5 % land further than the gate (max_residual_px, or less: see
// min_residual_px) from their tracks, cv::solvePnPRansac (AP3P minimal sets,
// that threshold) picks the inliers, else those few are dropped; the method
// solves again on the rest, and any point still over the threshold is
// dropped and the method solves again (at most 4 rounds). The iterative
// method from a guess (the last pose; the gate's re-solves: this frame's) is
// our own Levenberg-Marquardt (pnp_refine.h): no heap allocation. The pose returned is solved only
// from points within max_residual_px of their reprojection; rejected(row)
// names the others.
//
// Continuity: IPPE's two solutions (cv::solvePnPGeneric) are both kept and
// the one that best fits the rotation predicted by the last clearly chosen
// poses (a constant angular velocity) and this frame's residuals is taken,
// unless the other one's residuals have been clearly lower over the last
// frames (planar models otherwise flip to the mirror pose through a
// fronto-parallel view). The iterative method on coplanar points starts
// again from IPPE's choice when it has slid onto the other solution. A pose
// that turns more than max_rotation_jump_rad, or
// moves more than max_translation_jump_ratio of its distance, from the last
// accepted pose is not returned (status Jumped) unless jump_relock_frames
// frames in a row say so: then it is the object, not a flip, and accepted.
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
  Jumped,        // the pose jumped further from the last one than the motion allows
};
const char *pose_status_name(PoseStatus s);

struct PoseEstimatorOptions {
  // Iterative by measurement (README.md, "Default method"): as accurate as
  // SQPnP on the cube at σ = 1 px, the most accurate on real footage, and
  // continuous (it starts from the last pose).
  PoseMethod method = PoseMethod::Iterative;
  bool refine = false;  // cv::solvePnPRefineLM after the method
  PositOptions posit;   // also supplies the planarity threshold for every method
  // Outlier gate: no point whose reprojection is further than this from its
  // track feeds the pose (px; 0 turns the gate off).
  double max_residual_px = 10.0;
  // Below that bound the gate is residual_median_factor × the median
  // residual, but never under min_residual_px: a track sliding off the
  // object is dropped at a few px, before it has pulled the pose.
  double min_residual_px = 3.0;
  double residual_median_factor = 4.0;
  // The largest change from the last accepted pose in one estimate (rad, and
  // a fraction of the distance |T|); 0 turns that test off. 0.35 rad is 20°
  // in a frame, 500°/s at 25 fps: a hand turning a box does not do it, a flip does.
  double max_rotation_jump_rad = 0.35;
  double max_translation_jump_ratio = 0.25;
  int jump_relock_frames = 5;  // consecutive jumps accepted as real motion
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
  int n_rejected = 0;            // points used by no solve: residual > max_residual_px
  bool ransac = false;           // cv::solvePnPRansac picked the inliers
  double max_residual_px = 0;    // largest residual of a point that fed the pose
  double gate_px = 0;            // the gate this frame (0: off)
  double rotation_jump_rad = 0;  // from the last accepted pose (0 without one)
  bool branch_switch = false;    // IPPE's other solution won on accumulated residuals
  // Share of the offered points that fed the pose (1 with no outlier).
  double inlier_ratio() const {
    return n_points + n_rejected > 0 ? double(n_points) / double(n_points + n_rejected) : 0.0;
  }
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

  // After estimate(): whether the point added for `row` this frame was
  // rejected by the outlier gate, and its reprojection residual (px) under
  // the pose (0 for rows not added, or without a pose).
  bool rejected(int row) const {
    return row >= 0 && size_t(row) < rejected_.size() && rejected_[row];
  }
  double residual_px(int row) const {
    return row >= 0 && size_t(row) < residual_px_.size() ? residual_px_[row] : 0.0;
  }
  // The last accepted pose (valid() after a good estimate since reset()).
  bool has_previous() const { return have_previous_; }
  const cv::Matx33d &previous_rotation() const { return previous_rotation_; }
  const cv::Vec3d &previous_translation_m() const { return previous_tvec_m_; }
  // Where the pose puts a model row in the image (px); false behind the camera.
  bool project(int row, const cv::Matx33d &r, const cv::Vec3d &t_m, cv::Point2d *px) const;

 private:
  static int solver_chain(PoseMethod method, bool coplanar, PoseMethod chain[3]);
  bool solve_pnp(PoseMethod method);
  bool attempt(PoseMethod method);
  void evaluate();
  bool solve_chain(PoseStatus *worst);
  void compute_residuals();
  bool gate_outliers();
  void compact(const std::vector<unsigned char> &keep);

  std::vector<cv::Point3d> model_m_;
  CameraIntrinsics camera_;
  cv::Matx33d camera_matrix_;
  PoseEstimatorOptions options_;

  // Per frame, reused: no heap allocation once grown (the OpenCV solvers
  // allocate internally; POSIT does not).
  std::vector<unsigned char> used_;
  std::vector<cv::Point3d> frame_model_m_;
  std::vector<cv::Point2d> frame_image_px_, frame_image_normalized_;
  std::vector<int> frame_rows_;                                      // row of each frame point
  std::vector<unsigned char> rejected_, keep_, ransac_mask_;         // per row / per frame point
  std::vector<double> residual_px_, frame_residual_px_, sorted_px_;  // per row / frame point
  std::vector<cv::Mat> generic_rvecs_, generic_tvecs_;
  std::vector<int> ransac_inliers_;
  std::vector<cv::Point2d> added_px_;  // per row, this frame's position
  PositWorkspace posit_workspace_;
  PositResult posit_result_;
  PoseEstimate estimate_;

  bool have_previous_ = false;
  cv::Matx33d previous_rotation_ = cv::Matx33d::eye();
  cv::Vec3d previous_tvec_m_;
  int consecutive_jumps_ = 0;
  bool have_previous2_ = false;  // the pose before the previous
  cv::Matx33d previous2_rotation_ = cv::Matx33d::eye();
  double ippe_cost_ours_ = 0.0, ippe_cost_other_ = 0.0;  // px², decayed sums
  double ippe_next_ours_ = 0.0, ippe_next_other_ = 0.0;  // this frame's, if accepted
  bool ippe_updated_ = false;
  // The last accepted rotations and the frames they were accepted at, a ring
  // (no allocation): the motion they continue predicts the next rotation,
  // which picks among IPPE's candidates (README.md, "Outliers, continuity").
  static constexpr int kHistory = 16;
  cv::Matx33d history_rotation_[kHistory];
  int64_t history_frame_[kHistory] = {};
  int history_head_ = 0, n_history_ = 0;
  int64_t frame_index_ = 0;
  bool ippe_confident_ = true;      // this frame's choice was clear from its residuals
  int ippe_best_ = 0, ippe_n_ = 0;  // IPPE's choice this frame, of how many
  void check_iterative_branch();
  cv::Matx33d predicted_rotation() const;
  bool resolve_from_current_ = false;  // the gate's re-solve starts from this frame's pose
};

}  // namespace haptic::pose
