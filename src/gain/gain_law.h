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
  // lines; image motion reaches the laws in px/s of a frame this tall
  // (image_motion_to_law below); 0 = px/s of the frame at hand.
  int reference_height_px = 480;
};

// Image motion in px/s of the frame at hand → px/s of a frame
// reference_height_px lines tall: the factor reference_height_px /
// frame_height_px. The same scene moves twice as many px/s in a frame twice
// as tall, so without it the arctan law of eq. (7) gives a 4K copy of a film
// about three times the force of its 480-line copy (α·V grows with the
// height). The thesis chose α = 0.01 s/px by feel at 200 and 400 px/s
// (3.1.4, Fig. 12) without naming its frame size; 480 lines (VGA, the
// usual camera and SD video of its time) is the default, where the factor is
// exactly 1 and α keeps the thesis's meaning.
// The factor is 1 (raw px/s) when reference_height_px is 0 (or negative) or
// the frame height is unknown (≤ 0). Pose motion (m/s) is not image motion
// and is never scaled. The linear law (eq. (3)–(5)) is scale-free: the
// factor cancels in V / Vmax(T) while the frame height stays the same.
double image_motion_to_law(int reference_height_px, int frame_height_px);

// Vector gain controller with the state the linear law needs: separate
// running maxima for linear and angular velocity (eq. (40) and (41)).
//
// Confidence (GstHapticMotionMeta.confidence, 0..1; src/motion/flow_velocity.h
// says how the robust estimator sets it) scales what is felt, linearly:
//   arctan  F = c · (2·Fmax/π)·atan(α·|V|) · V/|V|
//   linear  F = c · (Fmax / Vmax(T))·V, with Vmax(T) the running maximum of
//           c·|V| (eq. (5) fed the trusted speed), so |F| ≤ Fmax still and a
//           velocity not trusted cannot raise Vmax(T) and mute what follows.
// The force, not the velocity, is scaled: on the arctan law's flat top a
// junk velocity of 2000 px/s at c = 0.1 gives 0.1·0.97·Fmax, where
// atan(α·c·V) would still give 0.70·Fmax. c = 1 is the thesis's law; c = 0
// (or NaN) renders nothing. Out-of-range values are clamped to 0..1.
class GainController {
 public:
  // Linear velocity (any unit per second) → force in N; |result| ≤ fmax_n.
  cv::Vec3d force(const cv::Vec3d &v, const GainSettings &s, double confidence = 1.0);
  // Angular velocity (deg/s for the arctan law's β) → torque in N·m;
  // |result| ≤ tau_max_nm.
  cv::Vec3d torque(const cv::Vec3d &w, const GainSettings &s, double confidence = 1.0);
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
