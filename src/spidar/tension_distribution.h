// Force and torque to eight string tensions: the box-constrained QP of
// src/spidar/README.md, "Tension QP", solved by a primal active-set method on
// the 8x8 normal matrix, warm-started from the previous tick.
#pragma once

#include "spidar/kinematics.h"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>

namespace haptic::spidar {

using Tensions = std::array<double, kStrings>;  // N

// Weights of: minimise λt·|F − Σ t_i u_i|² + λr·|τ − Σ t_i m_i|² + s·|t|².
// Note: with s = 0.3 the optimum trades wrench accuracy for low tension, so a
// feasible wrench is not reproduced exactly (about 10 % short in force at the
// centre of a G6X3 and far more in torque, whose moment arms are ~2 cm); the
// shortfall is reported as the residual. A small s (e.g. 1e-6) reproduces
// every feasible wrench.
struct TensionWeights {
  double lambda_t = 1.0;  // force term, 1/N²
  double lambda_r = 6.0;  // torque term, 1/(N·m)²
  double s = 0.3;         // tension regulariser, 1/N²

  // Springhead's weights (the member defaults above).
  static constexpr TensionWeights spec() { return {1.0, 6.0, 0.3}; }
  // Springhead's λt, λr with a regulariser small enough that every feasible wrench
  // comes back (to µN): at the G6X3 centre spec() gives 4.05 N for
  // a 5 N push and no torque at all for 0.05 N·m. ServoConfig{}'s choice.
  static constexpr TensionWeights accurate() { return {1.0, 6.0, 1e-6}; }
};

struct TensionResult {
  Tensions tension_n{};
  cv::Vec3d force_n{0, 0, 0};     // Σ t_i u_i actually produced
  cv::Vec3d torque_nm{0, 0, 0};   // Σ t_i m_i actually produced
  double force_residual_n = 0;    // |F_target − force_n|
  double torque_residual_nm = 0;  // |τ_target − torque_nm|
  uint8_t at_max_mask = 0;        // bit i: string i at tension_max (saturated)
  uint8_t at_min_mask = 0;        // bit i: string i at tension_min
  int iterations = 0;             // active-set changes taken
  bool ok = false;  // false: the solver gave up (tensions left at the last feasible point)
  int saturated() const noexcept;  // number of strings at tension_max
};

class TensionDistribution {
 public:
  TensionDistribution(double tension_min_n, double tension_max_n, TensionWeights w = {});

  // Tensions for the wrench (force_n, torque_nm) at the grip pose whose
  // structure matrix is `a`. Always within [min, max]. No allocation.
  TensionResult solve(const StructureMatrix &a, const cv::Vec3d &force_n,
                      const cv::Vec3d &torque_nm) noexcept;
  // Forgets the warm start (next solve starts from minimum tension).
  void reset() noexcept;

  double tension_min_n() const noexcept { return tmin_; }
  double tension_max_n() const noexcept { return tmax_; }
  const TensionWeights &weights() const noexcept { return w_; }

 private:
  double tmin_;
  double tmax_;
  TensionWeights w_;
  cv::Vec<double, kStrings> warm_;
};

}  // namespace haptic::spidar
