// Small-vector facts the stages share: whether a vector or matrix is finite,
// and the clamp by norm that keeps a force's direction.
#pragma once

#include <opencv2/core.hpp>

#include <cmath>

namespace haptic {

// True when every entry is finite (no NaN, no ±inf). Takes cv::Vec too.
template <typename T, int M, int N>
bool finite(const cv::Matx<T, M, N> &m) noexcept {
  for (int i = 0; i < M * N; ++i)
    if (!std::isfinite(m.val[i])) return false;
  return true;
}

// v scaled down so that |v| ≤ limit, its direction kept, the way CHAI3D and
// HAPI clamp a force: a clamp per component would turn it. A non-finite v, or
// a limit that is not > 0, gives zero. *clamped (when given) says whether the
// result differs from v.
cv::Vec3d clamp_magnitude(const cv::Vec3d &v, double limit, bool *clamped = nullptr) noexcept;

}  // namespace haptic
