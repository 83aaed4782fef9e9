// Frame or region velocity from feature tracks (thesis 3.1.3, 3.2.3).
//
//   eq. (1)/(9):  v_i = (p_i(t+Δt) − p_i(t)) / Δt           px/s
//   eq. (2)/(10): V = (1/N) Σ v_i over the N features that moved
//
// "Moved" means a displacement of at least min_displacement_px between the two
// frames; features that stayed put (a static background behind a moving
// object) do not dilute the object's velocity. The median estimator (per
// component) is offered beside the thesis's mean for robustness to outliers.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <vector>

namespace haptic {

enum class VelocityEstimator { Mean, Median };

// flowvelocity's properties, with their defaults.
struct FlowVelocitySettings {
  // A feature moved when it went at least this far between two frames (px):
  // a quarter pixel is above LK's sub-pixel noise on a static background.
  double min_displacement_px = 0.25;
  VelocityEstimator estimator = VelocityEstimator::Mean;  // the thesis's eq. (2)/(10)
};

// One feature's positions in two consecutive frames (image px).
struct MotionSample {
  cv::Point2f prev_px, cur_px;
};

struct FlowVelocityResult {
  cv::Vec2d velocity_px_s{0.0, 0.0};  // image frame: x right, y down
  int n_moved = 0;                    // N of eq. (2)/(10)
  int n_samples = 0;                  // followed features, moved or not
  bool valid = false;  // false when there is nothing to measure (no samples or Δt unknown)
};

class FlowVelocity {
 public:
  // samples: features followed from the previous frame; dt_ns > 0.
  FlowVelocityResult estimate(const std::vector<MotionSample> &samples, int64_t dt_ns,
                              double min_displacement_px, VelocityEstimator estimator);
  FlowVelocityResult estimate(const std::vector<MotionSample> &samples, int64_t dt_ns,
                              const FlowVelocitySettings &s) {
    return estimate(samples, dt_ns, s.min_displacement_px, s.estimator);
  }

 private:
  std::vector<double> vx_, vy_;  // scratch for the median, kept between frames
};

}  // namespace haptic
