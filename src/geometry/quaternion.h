// Unit quaternion (w, x, y, z) of a rotation matrix, for the pose the device
// sink hands upstream in the haptic-pointer event.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

namespace haptic {

// Shepperd's method: picks the largest of w, x, y, z to divide by, so it stays
// accurate near 180° turns. Returns w ≥ 0.
inline cv::Vec4d quaternion_from_matrix(const cv::Matx33d &r) {
  const double tr = r(0, 0) + r(1, 1) + r(2, 2);
  cv::Vec4d q;
  if (tr >= std::max({r(0, 0), r(1, 1), r(2, 2)})) {
    const double s = 2.0 * std::sqrt(std::max(0.0, 1.0 + tr));
    q = {0.25 * s, (r(2, 1) - r(1, 2)) / s, (r(0, 2) - r(2, 0)) / s, (r(1, 0) - r(0, 1)) / s};
  } else if (r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2)) {
    const double s = 2.0 * std::sqrt(std::max(0.0, 1.0 + r(0, 0) - r(1, 1) - r(2, 2)));
    q = {(r(2, 1) - r(1, 2)) / s, 0.25 * s, (r(0, 1) + r(1, 0)) / s, (r(0, 2) + r(2, 0)) / s};
  } else if (r(1, 1) >= r(2, 2)) {
    const double s = 2.0 * std::sqrt(std::max(0.0, 1.0 + r(1, 1) - r(0, 0) - r(2, 2)));
    q = {(r(0, 2) - r(2, 0)) / s, (r(0, 1) + r(1, 0)) / s, 0.25 * s, (r(1, 2) + r(2, 1)) / s};
  } else {
    const double s = 2.0 * std::sqrt(std::max(0.0, 1.0 + r(2, 2) - r(0, 0) - r(1, 1)));
    q = {(r(1, 0) - r(0, 1)) / s, (r(0, 2) + r(2, 0)) / s, (r(1, 2) + r(2, 1)) / s, 0.25 * s};
  }
  if (q[0] < 0) q = -q;
  const double n = cv::norm(q);
  return n > 0 ? q / n : cv::Vec4d(1, 0, 0, 0);
}

}  // namespace haptic
