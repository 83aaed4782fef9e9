// POSIT: pose from orthography and scaling with iteration (DeMenthon & Davis,
// "Model-based object pose in 25 lines of code", IJCV 15, 1995), the pose
// method of the thesis (3.3.1). OpenCV 4 no longer ships it; this is our own
// implementation from the paper's algorithm.
//
// The idea. With the camera frame x right, y down, z forward and normalised
// image coordinates x = X/Z, y = Y/Z (pixels minus the principal point,
// divided by the focal length), a model point M_i (object frame, metres) with
// X_cam = R·M_i + T projects to
//   x_i·(1 + ε_i) = s·(r1·M_i) + x_0,   y_i·(1 + ε_i) = s·(r2·M_i) + y_0,
//   ε_i = (r3·M_i) / T_z,   s = 1 / T_z,   (x_0, y_0) = (T_x, T_y) / T_z,
// where r1, r2, r3 are the rows of R. For known ε_i these are linear in the
// eight unknowns I = s·r1, J = s·r2, x_0, y_0 (the "scaled orthographic
// projection", POS); from I and J follow s, r1, r2, r3 = r1 × r2 and T; new
// ε_i follow from r3 and T_z; and so on until the ε_i stop changing (the
// "iteration"). The first pass, ε_i = 0, is the weak-perspective pose.
//
// Reference point. The paper measures every point from one model point M_0
// and takes x_0, y_0 from its image. We measure from the origin of the model
// frame and solve for x_0, y_0 together with I and J in the same least
// squares (the model points' homogeneous coordinates [M_i 1] are the linear
// system), so noise on any single image point weighs no more than on the
// others. The model points are centred on their centroid first, for
// conditioning; the pose is returned for the caller's model frame.
//
// Needs at least 4 points that are not coplanar (the 4 × 4 normal matrix of
// the system is singular for coplanar points). Coplanar, collinear and
// coincident point sets are detected and returned as a status, never as NaN;
// the caller picks a fallback (PoseEstimator: IPPE for coplanar points, SQPnP
// otherwise; see pose_estimator.h).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace haptic::pose {

// How a set of model points is spread in space, from the singular values
// σ1 ≥ σ2 ≥ σ3 of the centred N × 3 point matrix.
enum class PointGeometry {
  General,     // σ3 / σ1 ≥ planarity threshold
  Coplanar,    // σ3 / σ1 below the threshold: on (or very near) one plane
  Collinear,   // σ2 / σ1 below the threshold: on one line, rotation about it undefined
  Coincident,  // σ1 ≈ 0 (all points within 1e-12 m of their centroid)
  TooFew,      // fewer than 4 points (3 would be fine for the geometry, not for POSIT)
};
const char *point_geometry_name(PointGeometry g);

// Default planarity threshold: points whose spread off their best plane is
// under 1 % of their spread along it count as coplanar. Below that, POSIT's
// normal matrix is so ill-conditioned that a pixel of noise tilts the pose by
// degrees.
constexpr double kDefaultPlanarityRatio = 0.01;

// Classifies model points (metres). Precondition: all finite (else Coincident
// is not what you get: TooFew is returned for n < 4, otherwise the result is
// meaningless; PoseEstimator checks finiteness when it reads the model file).
// *spread_m, if given, receives (σ1, σ2, σ3) / √N: the RMS extent along the
// three principal axes (σ3 of exactly planar points comes out ≲ 1e-8·σ1, not
// 0: ratios below ~1e-7 cannot be told apart).
PointGeometry classify_point_geometry(const std::vector<cv::Point3d> &model_m,
                                      double planarity_ratio = kDefaultPlanarityRatio,
                                      cv::Vec3d *spread_m = nullptr);

enum class PositStatus {
  Ok,
  TooFewPoints,  // n < 4
  Coincident,    // see PointGeometry
  Collinear,
  Coplanar,
  NotConverged,     // ε_i still changing after max_iterations (the pose is the last iterate)
  BehindCamera,     // the converged pose puts a model point at Z ≤ 0
  ImageDegenerate,  // the image points fix no pose (all on one spot, or on one line)
  InvalidInput,     // sizes differ, a coordinate is NaN or inf
};
const char *posit_status_name(PositStatus s);

struct PositOptions {
  int max_iterations = 100;
  // Stop when max_i |ε_i(k) − ε_i(k−1)| is below this (ε is dimensionless:
  // a relative depth; 1e-10 is far below what pixel noise resolves).
  double epsilon_tolerance = 1e-10;
  double planarity_ratio = kDefaultPlanarityRatio;
};

struct PositResult {
  PositStatus status = PositStatus::InvalidInput;
  cv::Matx33d rotation = cv::Matx33d::eye();  // R, X_cam = R·M + T (a rotation, det +1)
  cv::Vec3d translation_m{0, 0, 0};           // T, metres
  int iterations = 0;
  double min_depth_m = 0.0;  // smallest Z of a model point in the camera frame
};

// Scratch that POSIT reuses from call to call: keep one per stream and no
// heap allocation happens once it has grown to the largest point count.
struct PositWorkspace {
  std::vector<cv::Vec3d> centred_m;
  std::vector<double> epsilon;
};

// Pose of the model from its normalised image points (x_i, y_i) = ((u_i − cx)/fx,
// (v_i − cy)/fy). model_m[i] and image_normalized[i] are the same point.
// Returns result->status; the pose fields are finite for every status and are
// a usable pose only for Ok (and, as the best POSIT found, NotConverged).
PositStatus posit(const std::vector<cv::Point3d> &model_m,
                  const std::vector<cv::Point2d> &image_normalized, const PositOptions &options,
                  PositResult *result, PositWorkspace *workspace);

}  // namespace haptic::pose
