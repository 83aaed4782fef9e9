#include "pose/pose_estimator.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

#include "pose/euler.h"

namespace haptic::pose {

// --- the estimator ---------------------------------------------------------------

const char *pose_method_name(PoseMethod m) {
  switch (m) {
    case PoseMethod::Posit:
      return "posit";
    case PoseMethod::Epnp:
      return "epnp";
    case PoseMethod::Sqpnp:
      return "sqpnp";
    case PoseMethod::Iterative:
      return "iterative";
    case PoseMethod::Ippe:
      return "ippe";
  }
  return "?";
}

const char *pose_status_name(PoseStatus s) {
  switch (s) {
    case PoseStatus::Ok:
      return "ok";
    case PoseStatus::TooFewPoints:
      return "fewer than 4 tracked model points";
    case PoseStatus::Coincident:
      return "the tracked model points coincide";
    case PoseStatus::Collinear:
      return "the tracked model points are collinear";
    case PoseStatus::BehindCamera:
      return "the pose puts a model point behind the camera";
    case PoseStatus::SolverFailed:
      return "the solver found no pose";
  }
  return "?";
}

PoseEstimator::PoseEstimator(const std::vector<cv::Point3d> &model_m,
                             const CameraIntrinsics &camera, const PoseEstimatorOptions &options)
    : model_m_(model_m),
      camera_(camera),
      camera_matrix_(camera.matrix()),
      options_(options),
      used_(model_m.size(), 0) {
  frame_model_m_.reserve(model_m.size());
  frame_image_px_.reserve(model_m.size());
  frame_image_normalized_.reserve(model_m.size());
}

void PoseEstimator::reset() {
  have_previous_ = false;
  estimate_ = PoseEstimate();
}

void PoseEstimator::begin_frame() {
  std::fill(used_.begin(), used_.end(), 0);
  frame_model_m_.clear();
  frame_image_px_.clear();
  frame_image_normalized_.clear();
}

bool PoseEstimator::add_point(int row, cv::Point2d p) {
  if (row < 0 || size_t(row) >= model_m_.size() || used_[row] || !std::isfinite(p.x) ||
      !std::isfinite(p.y))
    return false;
  used_[row] = 1;
  frame_model_m_.push_back(model_m_[row]);
  frame_image_px_.push_back(p);
  frame_image_normalized_.emplace_back((p.x - camera_.principal_point_px.x) / camera_.fx_px,
                                       (p.y - camera_.principal_point_px.y) / camera_.fy_px);
  return true;
}

bool PoseEstimator::solve_pnp(PoseMethod method) {
  int flags = cv::SOLVEPNP_SQPNP;
  bool guess = false;
  switch (method) {
    case PoseMethod::Epnp:
      flags = cv::SOLVEPNP_EPNP;
      break;
    case PoseMethod::Sqpnp:
      flags = cv::SOLVEPNP_SQPNP;
      break;
    case PoseMethod::Iterative:
      flags = cv::SOLVEPNP_ITERATIVE;
      guess = have_previous_;  // start from the last frame's pose
      break;
    case PoseMethod::Ippe:
      flags = cv::SOLVEPNP_IPPE;
      break;
    case PoseMethod::Posit:
      return false;
  }
  cv::Vec3d rvec, tvec;
  if (guess) {
    cv::Rodrigues(previous_rotation_, rvec);
    tvec = previous_tvec_m_;
  }
  bool ok = false;
  try {
    ok = cv::solvePnP(frame_model_m_, frame_image_px_, camera_matrix_, cv::noArray(), rvec, tvec,
                      guess, flags);
  } catch (const cv::Exception &) {
    ok = false;  // e.g. IPPE on points that are not planar enough for its own test
  }
  if (!ok) return false;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(rvec[i]) || !std::isfinite(tvec[i])) return false;
  cv::Rodrigues(rvec, estimate_.rotation);
  estimate_.translation_m = tvec;
  estimate_.method_used = method;
  return true;
}

// Which solvers to try, in order, for a method and the points' geometry. The
// first that yields a finite pose with every used point in front of the
// camera wins. Measured with OpenCV 4.6 on the cube's faces (tests/pose):
// SQPnP and EPnP return wrong poses (10°-140° off, px of reprojection error)
// for exactly coplanar points where IPPE and the iterative solver are exact,
// so coplanar points go to IPPE whatever the method but iterative. SQPnP
// fails outright on a cube a couple of px wide (30 m away): the iterative
// solver is the last resort.
int PoseEstimator::solver_chain(PoseMethod method, bool coplanar, PoseMethod chain[3]) {
  int n = 0;
  if (coplanar) {
    if (method == PoseMethod::Iterative) {
      chain[n++] = PoseMethod::Iterative;
      chain[n++] = PoseMethod::Ippe;
    } else {
      chain[n++] = PoseMethod::Ippe;
      chain[n++] = PoseMethod::Iterative;
    }
    return n;
  }
  switch (method) {
    case PoseMethod::Posit:
      chain[n++] = PoseMethod::Posit;
      chain[n++] = PoseMethod::Sqpnp;
      chain[n++] = PoseMethod::Iterative;
      break;
    case PoseMethod::Iterative:
      chain[n++] = PoseMethod::Iterative;
      chain[n++] = PoseMethod::Sqpnp;
      break;
    case PoseMethod::Ippe:  // for planar points only
      chain[n++] = PoseMethod::Sqpnp;
      chain[n++] = PoseMethod::Iterative;
      break;
    case PoseMethod::Epnp:
    case PoseMethod::Sqpnp:
      chain[n++] = method;
      chain[n++] = PoseMethod::Iterative;
      break;
  }
  return n;
}

bool PoseEstimator::attempt(PoseMethod method) {
  PoseEstimate &e = estimate_;
  e.method_used = method;
  e.refined = false;
  bool solved = false;
  if (method == PoseMethod::Posit) {
    e.posit_status = posit(frame_model_m_, frame_image_normalized_, options_.posit, &posit_result_,
                           &posit_workspace_);
    if (e.posit_status == PositStatus::Ok) {
      e.rotation = posit_result_.rotation;
      e.translation_m = posit_result_.translation_m;
      solved = true;
    }
  } else {
    solved = solve_pnp(method);
  }
  if (!solved) {
    e.status = PoseStatus::SolverFailed;
    return false;
  }
  if (options_.refine) {
    cv::Vec3d rvec, tvec = e.translation_m;
    cv::Rodrigues(e.rotation, rvec);
    try {
      cv::solvePnPRefineLM(frame_model_m_, frame_image_px_, camera_matrix_, cv::noArray(), rvec,
                           tvec);
      bool finite = true;
      for (int i = 0; i < 3; ++i)
        finite = finite && std::isfinite(rvec[i]) && std::isfinite(tvec[i]);
      if (finite) {
        cv::Rodrigues(rvec, e.rotation);
        e.translation_m = tvec;
        e.refined = true;
      }
    } catch (const cv::Exception &) {
      // keep the unrefined pose
    }
  }
  evaluate();
  return e.status == PoseStatus::Ok;
}

const PoseEstimate &PoseEstimator::estimate() {
  PoseEstimate &e = estimate_;
  e = PoseEstimate();
  e.n_points = int(frame_model_m_.size());
  e.method_used = options_.method;
  e.geometry = classify_point_geometry(frame_model_m_, options_.posit.planarity_ratio);
  switch (e.geometry) {
    case PointGeometry::TooFew:
      e.status = PoseStatus::TooFewPoints;
      return e;
    case PointGeometry::Coincident:
      e.status = PoseStatus::Coincident;
      return e;
    case PointGeometry::Collinear:
      e.status = PoseStatus::Collinear;
      return e;
    case PointGeometry::General:
    case PointGeometry::Coplanar:
      break;
  }
  if (options_.method == PoseMethod::Posit && e.geometry == PointGeometry::Coplanar)
    e.posit_status = PositStatus::Coplanar;

  PoseMethod chain[3];
  const int n = solver_chain(options_.method, e.geometry == PointGeometry::Coplanar, chain);
  PoseStatus worst = PoseStatus::SolverFailed;
  for (int i = 0; i < n; ++i) {
    if (attempt(chain[i])) break;
    if (e.status == PoseStatus::BehindCamera) worst = PoseStatus::BehindCamera;
  }
  e.fallback = e.method_used != options_.method;
  if (e.status != PoseStatus::Ok) {
    e.status = worst;  // a pose behind the camera says more than "no pose"
    e.rotation = cv::Matx33d::eye();
    e.translation_m = cv::Vec3d(0, 0, 0);
    e.reprojection_error_px = 0.0;
    e.method_used = options_.method;
    e.fallback = false;
  }
  return e;
}

// Depth of every used point, reprojection error, finiteness; remembers a good pose.
void PoseEstimator::evaluate() {
  PoseEstimate &e = estimate_;
  const cv::Matx33d &r = e.rotation;
  const cv::Vec3d &t = e.translation_m;
  double min_z = 1e300, sum_sq = 0.0;
  for (size_t i = 0; i < frame_model_m_.size(); ++i) {
    const cv::Vec3d x = r * cv::Vec3d(frame_model_m_[i]) + t;
    min_z = std::min(min_z, x[2]);
    if (x[2] > 0.0) {
      const double u = camera_.fx_px * x[0] / x[2] + camera_.principal_point_px.x;
      const double v = camera_.fy_px * x[1] / x[2] + camera_.principal_point_px.y;
      sum_sq += (u - frame_image_px_[i].x) * (u - frame_image_px_[i].x) +
                (v - frame_image_px_[i].y) * (v - frame_image_px_[i].y);
    }
  }
  const double rms = std::sqrt(sum_sq / double(frame_model_m_.size()));
  bool finite = std::isfinite(rms) && std::isfinite(min_z);
  for (int i = 0; i < 9; ++i) finite = finite && std::isfinite(r.val[i]);
  for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(t[i]);
  if (!finite) {
    e.status = PoseStatus::SolverFailed;
    e.min_depth_m = 0.0;
    return;
  }
  e.min_depth_m = min_z;
  if (!(min_z > 0.0)) {
    e.status = PoseStatus::BehindCamera;
    return;
  }
  e.status = PoseStatus::Ok;
  e.reprojection_error_px = rms;
  previous_rotation_ = r;  // the iterative method's start (as rvec only when used)
  previous_tvec_m_ = t;
  have_previous_ = true;
}

}  // namespace haptic::pose
