// Frame or region velocity from feature tracks (thesis 3.1.3, 3.2.3).
//
//   eq. (1)/(9):  v_i = (p_i(t+Δt) − p_i(t)) / Δt           px/s
//   eq. (2)/(10): V = (1/N) Σ v_i over the N features that moved
//
// "Moved" means a displacement of at least min_displacement_px between the two
// frames; features that stayed put (a static background behind a moving
// object) do not dilute the object's velocity. The median estimator (per
// component) is offered beside the thesis's mean for robustness to outliers.
//
// The robust estimator (the default) fits a similarity motion model
// (rotation, scale, translation: x' = a·x − b·y + tx, y' = b·x + a·y + ty)
// to the moved features by RANSAC (Fischler and Bolles 1981; the model of
// OpenCV's cv::estimateAffinePartial2D, written here so that no call
// allocates), two features a hypothesis, inliers within
// inlier_threshold_px of the model, the model refitted to its inliers by
// least squares. V is the model's displacement at the inliers' centroid over
// Δt: for a pure translation exactly eq. (2)/(10) over the inliers, the
// outliers (a track that slid onto another object, a wrong LK match) left
// out. It also says how far to trust V (FlowVelocityResult::confidence,
// below), which the other two estimators leave at 1.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <vector>

namespace haptic {

enum class VelocityEstimator { Mean, Median, Robust };

// flowvelocity's properties, with their defaults.
struct FlowVelocitySettings {
  // A feature moved when it went at least this far between two frames (px):
  // a quarter pixel is above LK's sub-pixel noise on a static background.
  double min_displacement_px = 0.25;
  VelocityEstimator estimator = VelocityEstimator::Robust;  // Mean: the thesis's eq. (2)/(10)
  // Robust: a feature is an inlier when the model predicts its displacement
  // to within this (px between two frames).
  double inlier_threshold_px = 2.0;
  // Robust: this many inliers (or more) give full confidence; fewer scale it
  // down (see confidence below).
  int confident_inliers = 12;
};

// One feature's positions in two consecutive frames (image px).
struct MotionSample {
  cv::Point2f prev_px, cur_px;
};

struct FlowVelocityResult {
  cv::Vec2d velocity_px_s{0.0, 0.0};  // image frame: x right, y down
  int n_moved = 0;                    // N of eq. (2)/(10)
  int n_samples = 0;                  // followed features, moved or not
  int n_inliers = 0;                  // robust: the moved features the model explains
  double residual_rms_px = 0.0;       // robust: RMS of the inliers' residuals (px), for the log
  // How far to trust V, 0..1 (GstHapticMotionMeta.confidence). Mean and
  // median: 1. Robust, with n the inliers of the m moved features,
  // n0 = kMinRobustSamples − 1, n1 = confident_inliers:
  //   c = clamp((n − n0) / (n1 − n0), 0, 1) · clamp((n / m) / kConfidentInlierShare, 0, 1)
  // Count: two features always agree with some similarity, three only by
  // chance, so a handful of surviving tracks (the static, low-texture region
  // where 4 of 50 features "moved" by LK noise) gives little force; n1 and
  // more give all of it. Spread: when most moving features spread away
  // from the model (the region holds no one motion: LK slid on a texture
  // without corners, or several things move), V is the motion of a few of
  // them only. Nothing moved: V = 0 with confidence 1.
  double confidence = 1.0;
  bool valid = false;  // false when there is nothing to measure (no samples or Δt unknown)
};

// Robust: fewer moved features than this give no model: V is their median
// and the confidence 0.
constexpr int kMinRobustSamples = 3;
// Robust: when at least this share of the moved features are inliers, the
// spread costs no confidence (half of them: the majority's motion).
constexpr double kConfidentInlierShare = 0.5;

class FlowVelocity {
 public:
  // samples: features followed from the previous frame; dt_ns > 0.
  FlowVelocityResult estimate(const std::vector<MotionSample> &samples, int64_t dt_ns,
                              double min_displacement_px, VelocityEstimator estimator);
  // The robust estimator uses inlier_threshold_px and confident_inliers of
  // `s` (the overload above: their defaults).
  FlowVelocityResult estimate(const std::vector<MotionSample> &samples, int64_t dt_ns,
                              const FlowVelocitySettings &s);

 private:
  void robust(FlowVelocityResult &r, double dt_s, const FlowVelocitySettings &s);

  std::vector<double> vx_, vy_;         // scratch for the median, kept between frames
  std::vector<cv::Point2d> from_, to_;  // robust: the moved features, kept
  std::vector<uchar> inlier_, best_inlier_;
};

}  // namespace haptic
