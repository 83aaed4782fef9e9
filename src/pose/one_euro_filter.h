// The 1€ filter (Casiez, Roussel, Vogel, "1€ Filter: A Simple Speed-based
// Low-pass Filter for Noisy Input in Interactive Systems", CHI 2012): a
// first-order low-pass whose cut-off rises with the signal's speed, so that a
// slow signal is smoothed (jitter removed) and a fast one follows with little
// lag. Per sample, with Te the interval (s):
//   α(fc)  = 1 / (1 + τ/Te),  τ = 1 / (2π fc)                (the paper's eq. (2))
//   dx̂    = low-pass at d_cutoff of (x − x̂_prev)/Te          (the derivative)
//   fc     = min_cutoff + β·|dx̂|                               (eq. (4))
//   x̂     = α(fc)·x + (1 − α(fc))·x̂_prev
// OneEuroFilter3 filters a 3-vector (a linear or angular velocity) with one
// cut-off from the vector's rate of change |dx̂| (so its direction is not
// bent component by component).
//
// Units: min_cutoff_hz and d_cutoff_hz in Hz; beta in Hz per (unit of x / s):
// for an angular velocity in rad/s, β is in Hz·s²/rad.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace haptic::pose {

struct OneEuroOptions {
  double min_cutoff_hz = 1.0;  // the cut-off at rest: lower smooths more, lags more
  double beta = 0.0;           // how fast the cut-off rises with speed; 0: a fixed low-pass
  double d_cutoff_hz = 1.0;    // the derivative's own low-pass (the paper's 1 Hz)
};

// One first-order low-pass step's α for cut-off fc (Hz) and interval te (s).
double one_euro_alpha(double cutoff_hz, double te_s);

class OneEuroFilter3 {
 public:
  explicit OneEuroFilter3(const OneEuroOptions &options = OneEuroOptions()) : options_(options) {}
  const OneEuroOptions &options() const { return options_; }
  void set_options(const OneEuroOptions &options) { options_ = options; }
  void reset() { have_previous_ = false; }
  bool has_previous() const { return have_previous_; }

  // x at an interval te_s after the previous sample (ignored for the first;
  // te_s ≤ 0 or not finite returns the previous output unchanged). Returns
  // the filtered value; never NaN when x is finite.
  cv::Vec3d filter(const cv::Vec3d &x, double te_s);
  const cv::Vec3d &value() const { return x_hat_; }

 private:
  OneEuroOptions options_;
  bool have_previous_ = false;
  cv::Vec3d x_hat_{0, 0, 0}, dx_hat_{0, 0, 0};
};

}  // namespace haptic::pose
