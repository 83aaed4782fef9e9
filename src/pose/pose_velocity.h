// Linear and angular velocity of the object from its pose in two frames,
// thesis 3.3.2.
//
// Linear: V = ΔT / Δt, ΔT = T(t + Δt) − T(t), eq. (32)/(33), camera frame, m/s.
//
// Angular, two ways (AngularVelocityMode):
//   RelativeRotation (default): ω = log(R(t + Δt)·R(t)ᵀ) / Δt, the rotation
//     vector of the relative rotation, camera frame, rad/s. Exact for a
//     constant angular velocity over Δt, and free of the Euler angles'
//     singularities: continuous through θy = ±90° and θz = ±180°.
//   EulerDifference: the thesis's eq. (34)/(35), Δθ / Δt of the Euler angles
//     of eq. (25)/(28)/(31), each Δθ unwrapped into (−π, π] and the angle
//     branch chosen continuously (see euler_from_rotation). Because the
//     thesis's Rx, Ry, Rz (eq. (16)-(18)) are frame rotations, Rx(θ) turns
//     vectors by −θ, the reported rate is −Δθ/Δt: that way both modes agree
//     near the identity orientation (and a gain controller does not push the
//     other way when the mode is switched). Away from it the Euler rates are
//     not the angular velocity, and near θy = ±90° they blow up: that is the
//     method, kept for comparison with the thesis.
//
// From how many poses (src/pose/README.md, "Velocity you can feel"): with
// window_frames = 2 the velocity is the difference of the last two poses
// above; with N > 2 it is the slope of a causal least-squares fit over the
// last N poses (a quadratic in time, a line when N < 4 or lag_frames is the
// window's centre), read lag_frames frames before the newest pose. The
// rotations enter as log(R(t_k)·R(t_newest)ᵀ), the Euler angles (Euler mode)
// and T as they are, so for a constant ω and V the fit is exact, and for a
// ω that varies the estimate is ω(t − lag); the noise is that of the
// difference times the factor derived in the README (0.22 for N = 10, lag 1.5).
//
// Then the optional 1€ stage (options' linear_filter, angular_filter).
//
// Δt comes from the caller's time stamps (ns). The state that outlives a
// frame, the last poses, lives here; reset() forgets it.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "pose/one_euro_filter.h"

namespace haptic::pose {

enum class AngularVelocityMode { RelativeRotation, EulerDifference };

enum class VelocityStatus {
  Ok,
  NoPrevious,    // first pose since reset(): nothing to difference against
  ZeroInterval,  // Δt = 0 (a repeated time stamp): no velocity, previous pose kept
  TimeWentBack,  // Δt < 0: restarted from this pose
  GapTooLong,    // Δt > max_gap_ns: restarted from this pose
};
const char *velocity_status_name(VelocityStatus s);

struct PoseVelocityOptions {
  AngularVelocityMode angular = AngularVelocityMode::RelativeRotation;
  // Poses further apart than this are not differenced (the object may have
  // done anything in between); 0.5 s is 15 frames at 30 fps.
  int64_t max_gap_ns = 500000000;
  // The local fit (see above): poses fitted (2..kMaxVelocityWindow; 2 is the
  // two-pose difference) and where the slope is read, in frame intervals
  // before the newest pose (0..(N − 1)/2; the centre gives a line).
  int window_frames = 10;
  double lag_frames = 1.5;
  // Then optionally a 1€ filter on each (one_euro_filter.h); a min cut-off of
  // 0 passes the velocity through, the default: the fit alone meets the
  // targets (README "Velocity you can feel"). Reset at every restart.
  OneEuroOptions linear_filter{0.0, 0.0, 1.0};   // Hz, Hz·s²/m
  OneEuroOptions angular_filter{0.0, 0.0, 1.0};  // Hz, Hz·s²/rad
};
constexpr int kMaxVelocityWindow = 32;

struct PoseVelocity {
  VelocityStatus status = VelocityStatus::NoPrevious;
  bool valid() const { return status == VelocityStatus::Ok; }
  cv::Vec3d linear_m_s{0, 0, 0};     // eq. (32); zero when not valid
  cv::Vec3d angular_rad_s{0, 0, 0};  // see AngularVelocityMode; zero when not valid
  int64_t dt_ns = 0;                 // Δt since the previous pose
  int n_fitted = 0;                  // poses the velocity is fitted over (2: a difference)
  double rotation_angle_rad = 0.0;   // |log(R(t+Δt)·R(t)ᵀ)|, whichever the mode
};

class PoseVelocityEstimator {
 public:
  explicit PoseVelocityEstimator(const PoseVelocityOptions &options = PoseVelocityOptions())
      : options_(options) {}

  const PoseVelocityOptions &options() const { return options_; }
  // Takes effect at the next update; switching the angular mode needs no reset.
  void set_options(const PoseVelocityOptions &options) { options_ = options; }
  void reset();

  // The pose (R a rotation, T in m; precondition: finite) at time_ns.
  // Returns the velocity over [previous pose, this one]; never NaN or inf.
  const PoseVelocity &update(const cv::Matx33d &rotation, const cv::Vec3d &translation_m,
                             int64_t time_ns);

  const PoseVelocity &last() const { return velocity_; }
  bool has_previous() const { return have_previous_; }
  // Euler angles of the last pose accepted, continuous across updates (not
  // wrapped: θz may pass 180°). Zero before the first update.
  const cv::Vec3d &continuous_euler_rad() const { return euler_rad_; }

 private:
  struct Sample {
    cv::Matx33d rotation;
    cv::Vec3d translation_m, euler_rad;
    int64_t time_ns;
  };
  void store(const cv::Matx33d &rotation, const cv::Vec3d &translation_m, int64_t time_ns,
             const cv::Vec3d &euler_rad);
  const Sample &sample(int age) const {  // 0: the newest
    return history_[size_t((head_ + kMaxVelocityWindow - age) % kMaxVelocityWindow)];
  }
  void fit(int n, const cv::Vec3d &relative_newest, PoseVelocity *v) const;
  // The velocity before the 1€ stage (the difference or the fit).
  PoseVelocity &measure(const cv::Matx33d &rotation, const cv::Vec3d &translation_m,
                        int64_t time_ns);

  PoseVelocityOptions options_;
  bool have_previous_ = false;
  cv::Matx33d rotation_ = cv::Matx33d::eye();
  cv::Vec3d translation_m_{0, 0, 0};
  cv::Vec3d euler_rad_{0, 0, 0};
  int64_t time_ns_ = 0;
  // The last poses, a ring (no allocation): history_[head_] is the newest.
  Sample history_[kMaxVelocityWindow];
  int head_ = 0, n_history_ = 0;
  PoseVelocity velocity_;
  OneEuroFilter3 linear_filter_, angular_filter_;
};

}  // namespace haptic::pose
