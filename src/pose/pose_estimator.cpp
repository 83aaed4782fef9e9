#include "pose/pose_estimator.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

#include "pose/euler.h"
#include "pose/pnp_refine.h"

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
    case PoseStatus::Jumped:
      return "the pose jumped further than the motion allows";
  }
  return "?";
}

PoseEstimator::PoseEstimator(const std::vector<cv::Point3d> &model_m,
                             const CameraIntrinsics &camera, const PoseEstimatorOptions &options)
    : model_m_(model_m),
      camera_(camera),
      camera_matrix_(camera.matrix()),
      options_(options),
      used_(model_m.size(), 0),
      rejected_(model_m.size(), 0),
      residual_px_(model_m.size(), 0.0),
      added_px_(model_m.size()) {
  frame_rows_.reserve(model_m.size());
  keep_.reserve(model_m.size());
  frame_residual_px_.reserve(model_m.size());
  sorted_px_.reserve(model_m.size());
  frame_model_m_.reserve(model_m.size());
  frame_image_px_.reserve(model_m.size());
  frame_image_normalized_.reserve(model_m.size());
}

void PoseEstimator::reset() {
  have_previous_ = false;
  ippe_cost_ours_ = ippe_cost_other_ = 0.0;
  have_previous2_ = false;
  consecutive_jumps_ = 0;
  n_history_ = 0;
  estimate_ = PoseEstimate();
}

// The rotation the last accepted ones continue to this frame: the slope of a
// least-squares line through log(R_k·R_newestᵀ) against the frame index k
// (a constant angular velocity, src/pose/README.md "Outliers, continuity"),
// carried from the newest over the frames since. The newest alone when
// there are fewer than 3.
constexpr int64_t kMaxExtrapolationFrames = 15;
constexpr double kPredictionSigmaRad = 5.0 / 57.29577951308232;

cv::Matx33d PoseEstimator::predicted_rotation() const {
  const cv::Matx33d &newest = history_rotation_[history_head_];
  const int64_t f0 = history_frame_[history_head_];
  if (n_history_ < 3 || frame_index_ - f0 > kMaxExtrapolationFrames) return previous_rotation_;
  cv::Vec3d y[kHistory];
  double tau[kHistory], mean = 0.0;
  for (int a = 0; a < n_history_; ++a) {
    const int i = (history_head_ + kHistory - a) % kHistory;
    y[a] = rotation_log(history_rotation_[i] * newest.t());
    tau[a] = double(history_frame_[i] - f0);
    mean += tau[a];
  }
  mean /= double(n_history_);
  double den = 0.0;
  cv::Vec3d num(0, 0, 0), y_mean(0, 0, 0);
  for (int a = 0; a < n_history_; ++a) {
    den += (tau[a] - mean) * (tau[a] - mean);
    num += (tau[a] - mean) * y[a];
    y_mean += y[a];
  }
  if (!(den > 0.0)) return newest;
  y_mean *= 1.0 / double(n_history_);
  // The line at this frame: its mean plus its slope, not the newest pose
  // plus the slope (one noisy or mirrored pose does not steer it).
  const cv::Vec3d at = y_mean + num * ((double(frame_index_ - f0) - mean) / den);
  return haptic::rotation_exp(at) * newest;
}

void PoseEstimator::begin_frame() {
  ++frame_index_;
  std::fill(used_.begin(), used_.end(), 0);
  frame_model_m_.clear();
  frame_rows_.clear();
  ippe_updated_ = false;
  ippe_next_ours_ = ippe_cost_ours_;
  ippe_next_other_ = ippe_cost_other_;
  frame_image_px_.clear();
  frame_image_normalized_.clear();
}

bool PoseEstimator::add_point(int row, cv::Point2d p) {
  if (row < 0 || size_t(row) >= model_m_.size() || used_[row] || !std::isfinite(p.x) ||
      !std::isfinite(p.y))
    return false;
  used_[row] = 1;
  added_px_[size_t(row)] = p;
  frame_rows_.push_back(row);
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
  ippe_confident_ = true;
  if (method == PoseMethod::Iterative && resolve_from_current_) {
    // The gate's re-solve on fewer points: from this frame's pose, a few
    // steps away, not from the last frame's (README.md, "Cost").
    cv::Rodrigues(estimate_.rotation, rvec);
    tvec = estimate_.translation_m;
    guess = true;
  } else if (guess) {
    cv::Rodrigues(previous_rotation_, rvec);
    tvec = previous_tvec_m_;
  }
  if (method == PoseMethod::Ippe) {
    // Both of IPPE's solutions; the one nearest the last pose, unless the
    // other reprojects clearly better (README.md, "Outliers, continuity").
    cv::Mat errors;
    int n = 0;
    try {
      n = cv::solvePnPGeneric(frame_model_m_, frame_image_px_, camera_matrix_, cv::noArray(),
                              generic_rvecs_, generic_tvecs_, false, cv::SOLVEPNP_IPPE,
                              cv::noArray(), cv::noArray(), errors);
    } catch (const cv::Exception &) {
      n = 0;
    }
    if (n <= 0) return false;
    auto rms = [&errors](int i) { return errors.empty() ? 0.0 : errors.at<double>(i); };
    int best = 0;
    for (int i = 1; i < n; ++i)
      if (rms(i) < rms(best)) best = i;
    if (have_previous_ && n >= 2) {
      // Two hypotheses: ours and the other one. Ours is the candidate that
      // best fits both the motion so far (its angle from the rotation the
      // last clearly chosen poses predict, over 5°, squared) and this
      // frame's points (its squared residuals over σ²): through a
      // fronto-parallel view, where the two candidates meet and their
      // residuals cannot tell them apart, the object keeps turning the way
      // it turned, the mirror turns back. Their sums of squared residuals
      // are accumulated with a ~5-frame memory (0.8 a frame); we switch to
      // the other when it has been better by more than 9σ² (σ² from this
      // frame's better one). README.md, "Outliers, continuity".
      int nearest = 0, nearest_previous = 0;
      double nearest_score = 1e300, previous_angle = 1e300;
      const cv::Matx33d predicted = predicted_rotation();
      const double m = double(frame_model_m_.size());
      const double sigma2_frame = std::max(0.01, rms(best) * rms(best));
      for (int i = 0; i < n; ++i) {
        cv::Matx33d r;
        cv::Rodrigues(generic_rvecs_[size_t(i)], r);
        const double a = cv::norm(rotation_log(r * predicted.t())) / kPredictionSigmaRad;
        const double score = a * a + m * rms(i) * rms(i) / sigma2_frame;
        if (score < nearest_score) nearest_score = score, nearest = i;
        const double p = cv::norm(rotation_log(r * previous_rotation_.t()));
        if (p < previous_angle) previous_angle = p, nearest_previous = i;
      }
      const int other = nearest == 0 ? 1 : 0;
      constexpr double kMemory = 0.8;
      // Once per frame (the outlier gate may solve again on fewer points).
      double ours = ippe_cost_ours_, theirs = ippe_cost_other_;
      if (!ippe_updated_) {
        ours = kMemory * ippe_cost_ours_ + m * rms(nearest) * rms(nearest);
        theirs = kMemory * ippe_cost_other_ + m * rms(other) * rms(other);
      }
      const double sigma2 = std::max(0.01, rms(best) * rms(best));
      best = nearest;
      if (theirs < ours - 9.0 * sigma2) {
        best = other;
        std::swap(ours, theirs);
        estimate_.branch_switch = true;
      }
      // Leaving the branch of the last pose for the other is a switch
      // between the two solutions, not a jump.
      if (best != nearest_previous) estimate_.branch_switch = true;
      ippe_next_ours_ = ours, ippe_next_other_ = theirs;
      ippe_updated_ = true;
      // Whether this frame's residuals alone would choose the same: only
      // such poses teach the prediction (README.md, "Outliers, continuity").
      const int rest = best == 0 ? 1 : 0;
      ippe_confident_ = m * (rms(rest) * rms(rest) - rms(best) * rms(best)) > 4.0 * sigma2;
    } else {
      ippe_cost_ours_ = ippe_cost_other_ = 0.0;
    }
    ippe_best_ = best, ippe_n_ = n;
    for (int i = 0; i < 3; ++i) {
      rvec[i] = generic_rvecs_[size_t(best)].at<double>(i);
      tvec[i] = generic_tvecs_[size_t(best)].at<double>(i);
    }
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(rvec[i]) || !std::isfinite(tvec[i])) return false;
    cv::Rodrigues(rvec, estimate_.rotation);
    estimate_.translation_m = tvec;
    estimate_.method_used = method;
    return true;
  }
  if (method == PoseMethod::Iterative && guess) {
    // From a guess, the iterative method is Levenberg-Marquardt on the
    // reprojection error: ours (pnp_refine.h), the same minimum without
    // cv::solvePnP's ~180 heap allocations a call (README.md, "Cost").
    cv::Matx33d r = resolve_from_current_ ? estimate_.rotation : previous_rotation_;
    cv::Vec3d t = resolve_from_current_ ? estimate_.translation_m : previous_tvec_m_;
    if (refine_pnp_lm(frame_model_m_, frame_image_px_, camera_, &r, &t).ok) {
      estimate_.rotation = r;
      estimate_.translation_m = t;
      estimate_.method_used = method;
      if (estimate_.geometry == PointGeometry::Coplanar) check_iterative_branch();
      return true;
    }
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
  if (guess && estimate_.geometry == PointGeometry::Coplanar) check_iterative_branch();
  return true;
}

// Coplanar points, iterative method: Levenberg-Marquardt from the last pose
// follows the branch it is on, also the mirror one once it has slid there
// through a fronto-parallel view, and stays. IPPE's two solutions say which
// branch this frame is on: when its choice (by prediction and residuals, as
// for the ippe method) is clear this frame and the LM pose lies nearer the
// other solution, LM starts again from IPPE's choice (README.md, "Outliers,
// continuity"). Otherwise the LM pose stands.
void PoseEstimator::check_iterative_branch() {
  const cv::Matx33d r_lm = estimate_.rotation;
  const cv::Vec3d t_lm = estimate_.translation_m;
  const bool solved = solve_pnp(PoseMethod::Ippe);
  estimate_.method_used = PoseMethod::Iterative;
  bool mirrored = false;
  if (solved && ippe_n_ >= 2 && ippe_confident_) {
    cv::Matx33d other;
    cv::Rodrigues(generic_rvecs_[size_t(1 - ippe_best_)], other);
    mirrored = cv::norm(rotation_log(r_lm * other.t())) <
               cv::norm(rotation_log(r_lm * estimate_.rotation.t()));
  }
  if (!mirrored) {
    estimate_.rotation = r_lm;
    estimate_.translation_m = t_lm;
    estimate_.branch_switch = false;
    return;
  }
  // LM from IPPE's choice (pnp_refine.h); if it fails, IPPE's choice itself.
  cv::Matx33d r = estimate_.rotation;
  cv::Vec3d t = estimate_.translation_m;
  if (refine_pnp_lm(frame_model_m_, frame_image_px_, camera_, &r, &t).ok) {
    estimate_.rotation = r;
    estimate_.translation_m = t;
  }
  estimate_.branch_switch = true;  // back from the mirror: not a jump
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

// The method's chain on this frame's points (their geometry decides it).
bool PoseEstimator::solve_chain(PoseStatus *worst) {
  PoseEstimate &e = estimate_;
  e.n_points = int(frame_model_m_.size());
  e.geometry = classify_point_geometry(frame_model_m_, options_.posit.planarity_ratio);
  switch (e.geometry) {
    case PointGeometry::TooFew:
      e.status = PoseStatus::TooFewPoints;
      return false;
    case PointGeometry::Coincident:
      e.status = PoseStatus::Coincident;
      return false;
    case PointGeometry::Collinear:
      e.status = PoseStatus::Collinear;
      return false;
    case PointGeometry::General:
    case PointGeometry::Coplanar:
      break;
  }
  e.posit_status = PositStatus::Ok;
  if (options_.method == PoseMethod::Posit && e.geometry == PointGeometry::Coplanar)
    e.posit_status = PositStatus::Coplanar;
  PoseMethod chain[3];
  const int n = solver_chain(options_.method, e.geometry == PointGeometry::Coplanar, chain);
  *worst = PoseStatus::SolverFailed;
  for (int i = 0; i < n; ++i) {
    if (attempt(chain[i])) return true;
    if (e.status == PoseStatus::BehindCamera) *worst = PoseStatus::BehindCamera;
  }
  e.status = *worst;  // a pose behind the camera says more than "no pose"
  return false;
}

// Residual (px) of every frame point under the current pose.
void PoseEstimator::compute_residuals() {
  frame_residual_px_.resize(frame_model_m_.size());
  for (size_t i = 0; i < frame_model_m_.size(); ++i) {
    cv::Point2d p;
    frame_residual_px_[i] = project(frame_rows_[i], estimate_.rotation, estimate_.translation_m, &p)
                                ? cv::norm(p - frame_image_px_[i])
                                : 1e300;
  }
}

// Keeps the frame points with keep[i]; the others are rejected.
void PoseEstimator::compact(const std::vector<unsigned char> &keep) {
  size_t j = 0;
  for (size_t i = 0; i < frame_model_m_.size(); ++i) {
    if (!keep[i]) {
      rejected_[size_t(frame_rows_[i])] = 1;
      ++estimate_.n_rejected;
      continue;
    }
    frame_rows_[j] = frame_rows_[i];
    frame_model_m_[j] = frame_model_m_[i];
    frame_image_px_[j] = frame_image_px_[i];
    frame_image_normalized_[j] = frame_image_normalized_[i];
    ++j;
  }
  frame_rows_.resize(j);
  frame_model_m_.resize(j);
  frame_image_px_.resize(j);
  frame_image_normalized_.resize(j);
}

// The outlier gate (see the header): true with a pose solved only from
// points within max_residual_px of their reprojection.
bool PoseEstimator::gate_outliers() {
  PoseEstimate &e = estimate_;
  PoseStatus worst = PoseStatus::SolverFailed;
  double limit = options_.max_residual_px;
  for (int round = 0; round < 4; ++round) {
    compute_residuals();
    if (round == 0) {
      // The median residual of the all-points pose: what the tracks' noise is.
      sorted_px_ = frame_residual_px_;
      std::nth_element(sorted_px_.begin(), sorted_px_.begin() + long(sorted_px_.size() / 2),
                       sorted_px_.end());
      const double median = sorted_px_.empty() ? 0.0 : sorted_px_[sorted_px_.size() / 2];
      limit =
          std::min(options_.max_residual_px,
                   std::max(options_.min_residual_px, options_.residual_median_factor * median));
      e.gate_px = limit;
    }
    size_t over = 0;
    for (double r : frame_residual_px_) over += r > limit;
    if (over == 0) return true;
    keep_.assign(frame_model_m_.size(), 0);
    size_t kept = 0;
    cv::Matx33d ransac_rotation = cv::Matx33d::eye();
    cv::Vec3d ransac_tvec_m(0, 0, 0);
    bool ransac_now = false;  // RANSAC's pose is this round's start
    if (round == 0 && frame_model_m_.size() >= 6 && over * 20 > frame_model_m_.size()) {
      // Many outliers bias the all-points pose: let RANSAC find the inliers.
      // A few (at most 5 % of the points, most frames) barely move a
      // least-squares pose from ~170 points: they are dropped and the method
      // solves again, without RANSAC's cost (README.md, "Cost").
      cv::Vec3d rvec, tvec;
      try {
        if (cv::solvePnPRansac(frame_model_m_, frame_image_px_, camera_matrix_, cv::noArray(), rvec,
                               tvec, false, 100, float(limit), 0.99, ransac_inliers_,
                               cv::SOLVEPNP_AP3P)) {
          for (int i : ransac_inliers_)
            if (i >= 0 && size_t(i) < keep_.size()) keep_[size_t(i)] = 1, ++kept;
          e.ransac = kept >= 4;
          if (e.ransac) {
            cv::Rodrigues(rvec, ransac_rotation);
            ransac_tvec_m = tvec;
            for (int i = 0; i < 9; ++i)
              e.ransac = e.ransac && std::isfinite(ransac_rotation.val[i]);
            for (int i = 0; i < 3; ++i) e.ransac = e.ransac && std::isfinite(tvec[i]);
            ransac_now = e.ransac;
          }
        }
      } catch (const cv::Exception &) {
        kept = 0;
      }
    }
    if (kept < 4) {
      keep_.assign(frame_model_m_.size(), 0);
      kept = 0;
      for (size_t i = 0; i < frame_residual_px_.size(); ++i)
        if (frame_residual_px_[i] <= limit) keep_[i] = 1, ++kept;
    }
    compact(keep_);
    if (options_.method == PoseMethod::Iterative && e.method_used == PoseMethod::Iterative &&
        frame_model_m_.size() >= 4) {
      // The iterative method's re-solve on the kept points: Levenberg-
      // Marquardt from this frame's pose (RANSAC's when it ran), our own
      // (pnp_refine.h), as cv::solvePnP's iterative method does from a
      // guess, without its ~180 heap allocations (README.md, "Cost").
      cv::Matx33d r = ransac_now ? ransac_rotation : e.rotation;
      cv::Vec3d t = ransac_now ? ransac_tvec_m : e.translation_m;
      e.n_points = int(frame_model_m_.size());
      e.geometry = classify_point_geometry(frame_model_m_, options_.posit.planarity_ratio);
      if ((e.geometry == PointGeometry::General || e.geometry == PointGeometry::Coplanar) &&
          refine_pnp_lm(frame_model_m_, frame_image_px_, camera_, &r, &t).ok) {
        e.rotation = r;
        e.translation_m = t;
        evaluate();
        if (e.status == PoseStatus::Ok) continue;
      }
    }
    resolve_from_current_ = true;
    const bool solved = solve_chain(&worst);
    resolve_from_current_ = false;
    if (!solved) return false;
  }
  compute_residuals();
  for (double r : frame_residual_px_)
    if (r > limit) {
      e.status = PoseStatus::SolverFailed;
      return false;
    }
  return true;
}

bool PoseEstimator::project(int row, const cv::Matx33d &r, const cv::Vec3d &t_m,
                            cv::Point2d *px) const {
  if (row < 0 || size_t(row) >= model_m_.size()) return false;
  const cv::Vec3d x = r * cv::Vec3d(model_m_[size_t(row)]) + t_m;
  if (!(x[2] > 0.0)) return false;
  px->x = camera_.fx_px * x[0] / x[2] + camera_.principal_point_px.x;
  px->y = camera_.fy_px * x[1] / x[2] + camera_.principal_point_px.y;
  return true;
}

const PoseEstimate &PoseEstimator::estimate() {
  PoseEstimate &e = estimate_;
  e = PoseEstimate();
  e.method_used = options_.method;
  std::fill(rejected_.begin(), rejected_.end(), 0);
  std::fill(residual_px_.begin(), residual_px_.end(), 0.0);
  PoseStatus worst = PoseStatus::SolverFailed;
  bool ok = solve_chain(&worst);
  if (ok && options_.max_residual_px > 0.0) ok = gate_outliers();
  if (ok) {
    // Residuals of every row offered this frame under the pose: what a
    // caller marks lost (rejected rows) and where it looks for them again.
    e.max_residual_px = 0.0;
    for (size_t i = 0; i < frame_rows_.size(); ++i) {
      cv::Point2d p;
      const double r = project(frame_rows_[i], e.rotation, e.translation_m, &p)
                           ? cv::norm(p - frame_image_px_[i])
                           : 0.0;
      e.max_residual_px = std::max(e.max_residual_px, r);
    }
    for (size_t row = 0; row < model_m_.size(); ++row) {
      cv::Point2d p;
      if (used_[row] && project(int(row), e.rotation, e.translation_m, &p))
        residual_px_[row] = cv::norm(p - added_px_[row]);
    }
    if (have_previous_) {
      e.rotation_jump_rad = cv::norm(rotation_log(e.rotation * previous_rotation_.t()));
      const double moved = cv::norm(e.translation_m - previous_tvec_m_);
      const bool jumped =
          (options_.max_rotation_jump_rad > 0.0 &&
           e.rotation_jump_rad > options_.max_rotation_jump_rad) ||
          (options_.max_translation_jump_ratio > 0.0 &&
           moved > options_.max_translation_jump_ratio * cv::norm(previous_tvec_m_));
      if (jumped && !e.branch_switch &&
          ++consecutive_jumps_ < std::max(1, options_.jump_relock_frames)) {
        e.status = PoseStatus::Jumped;
        ok = false;
      }
    }
  } else {
    e.status = e.status == PoseStatus::Ok ? worst : e.status;
  }
  e.fallback = e.method_used != options_.method;
  if (!ok) {
    e.rotation = cv::Matx33d::eye();
    e.translation_m = cv::Vec3d(0, 0, 0);
    e.reprojection_error_px = 0.0;
    e.method_used = options_.method;
    e.fallback = false;
    return e;
  }
  consecutive_jumps_ = 0;
  ippe_cost_ours_ = ippe_next_ours_;  // the costs move on with the accepted pose only
  ippe_cost_other_ = ippe_next_other_;
  previous2_rotation_ = previous_rotation_;
  have_previous2_ = have_previous_;
  previous_rotation_ = e.rotation;  // the iterative method's start, the jump test's reference
  previous_tvec_m_ = e.translation_m;
  have_previous_ = true;
  if (ippe_confident_) {
    history_head_ = (history_head_ + 1) % kHistory;
    history_rotation_[history_head_] = e.rotation;
    history_frame_[history_head_] = frame_index_;
    n_history_ = std::min(n_history_ + 1, kHistory);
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
}

}  // namespace haptic::pose
