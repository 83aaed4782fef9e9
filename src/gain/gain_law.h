// Gain laws: image or object motion → force and torque (thesis 3.1.4, 3.3.3).
//
//   linear  eq. (3)–(5), (36)–(41): F = k·V, k = Fmax / Vmax(T), where Vmax(T)
//           is the running maximum of |V| seen so far (reset on flush/seek).
//   arctan  eq. (7), (12), (44), (45): F = (2·Fmax/π)·atan(α·V), the
//           nonlinear F = f(V) of eq. (6), (11), (42), (43) with f = atan.
//
// The thesis writes both laws for a scalar V. For a vector we apply them to
// the magnitude and keep the direction (default), so the felt direction is the
// seen direction and |F| < Fmax always; `per_axis` applies the scalar law to
// each component instead (the result is then clamped to |F| ≤ Fmax by scaling
// the vector, direction kept).
#pragma once

#include <opencv2/core.hpp>

#include "geometry/vec.h"

#include <cmath>

namespace haptic {

enum class GainLaw { Linear, Arctan };

// eq. (7)/(12)/(44)/(45), scalar: (2·fmax/π)·atan(alpha·v). Odd, through the
// origin, |result| < fmax. alpha in 1/(unit of v), e.g. s/px.
double arctan_gain(double v, double fmax, double alpha);

// eq. (3)/(4)/(36)–(39), scalar: (fmax / vmax)·v; zero when vmax is zero
// (no motion seen yet), never NaN.
double linear_gain(double v, double fmax, double vmax);

// eq. (5)/(40)/(41): Vmax(T) = max{ |V(t)| : 0 ≤ t ≤ T }.
class RunningVmax {
 public:
  // Feeds |V(t)| (non-finite values are ignored); returns Vmax(T).
  double update(double speed);
  double value() const { return vmax_; }
  void reset() { vmax_ = 0.0; }

 private:
  double vmax_ = 0.0;
};

// The gain settings and the one place their defaults live (gaincontrol's
// properties start from GainSettings{}). Pose motion reaches the laws in
// mm/s and deg/s (kPoseLinearToLaw, kPoseAngularToLaw below), so α is s/px
// for image motion and s/mm for pose motion, and β is s/deg.
struct GainSettings {
  GainLaw law = GainLaw::Arctan;
  bool per_axis = false;     // arctan per component instead of on the magnitude
  double fmax_n = 2.0;       // N, Fmax
  double alpha = 0.01;       // s/px (image motion) or s/mm (pose motion), α of eq. (7)/(44)
  double tau_max_nm = 0.05;  // N·m, τmax of eq. (39)/(45)
  double beta = 0.01;        // s/deg, β of eq. (45)
};

// Vector gain controller with the state the linear law needs: separate
// running maxima for linear and angular velocity (eq. (40) and (41)).
class GainController {
 public:
  // Linear velocity (any unit per second) → force in N; |result| ≤ fmax_n.
  cv::Vec3d force(const cv::Vec3d &v, const GainSettings &s);
  // Angular velocity (deg/s for the arctan law's β) → torque in N·m;
  // |result| ≤ tau_max_nm.
  cv::Vec3d torque(const cv::Vec3d &w, const GainSettings &s);
  void reset();
  double vmax() const { return vmax_.value(); }
  double wmax() const { return wmax_.value(); }

 private:
  RunningVmax vmax_, wmax_;
};

// Image or camera frame (x right, y down, z away from the viewer) to the
// device frame (x right, y up, z toward the user): a half turn about x,
// (x, y, z) → (x, −y, −z). A proper rotation, so it maps angular velocity
// the same way. Image y maps to device −y, thesis eq. (8b)
// (src/spidar/README.md, "Frame geometry").
inline cv::Vec3d camera_to_device(const cv::Vec3d &v) {
  return {v[0], -v[1], -v[2]};
}

// Units the laws see for object motion from a pose (6DOF). The thesis keeps
// α = β = 0.01 for 6DOF (3.3.3) as for image motion in px/s; with motion in
// m/s and rad/s that would render almost nothing (0.05 m/s → 0.03 % of Fmax).
// The thesis's device and POSIT worked in mm and degrees, so the laws are fed
// mm/s and deg/s: 0.05 m/s → 50 mm/s → atan(0.5), 30 % of Fmax, and
// 0.5 rad/s → 28.6 deg/s → 18 % of τmax. The linear law is scale-free.
constexpr double kPoseLinearToLaw = 1000.0;         // m/s → mm/s
constexpr double kPoseAngularToLaw = 180.0 / M_PI;  // rad/s → deg/s

// clamp_magnitude (|F| ≤ Fmax by scaling, direction kept) is in
// src/geometry/vec.h.

}  // namespace haptic
