// Shi-Tomasi "good features to track" (thesis 3.1.1) on preallocated buffers.
//
// cv::goodFeaturesToTrack allocates a full-frame eigenvalue image, two
// gradient images and a covariance image on every call; on these machines the
// page faults of that churn cost more than the arithmetic. This detector keeps
// every buffer between calls (sized for the largest region seen) and selects
// corners the same way: minimum eigenvalue of the 2×2 gradient covariance over
// a block, relative quality threshold, 3×3 non-maximum suppression, strongest
// first, at least min_distance apart and from already tracked points.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace haptic {

struct ShiTomasiParams {
  int max_corners = 200;
  double quality_level = 0.01;  // fraction of the strongest corner's eigenvalue
  double min_distance_px = 10.0;
  int block_size_px = 3;  // covariance window
  // Absolute floor on the minimum eigenvalue (3×3 Sobel units): a corner of
  // about one grey level of contrast. Keeps a flat frame from yielding corners
  // on rounding noise, where a purely relative threshold would.
  double min_eigenvalue = 25.0;
};

class ShiTomasiDetector {
 public:
  // Detects corners in gray(roi) (CV_8UC1; any stride), appending them to
  // `out` in full-frame px, strongest first, at most p.max_corners. Points in
  // `keep_away` (full-frame px) block corners closer than min_distance.
  // Returns the number appended. No allocation once buffers have grown to the
  // largest roi seen.
  int detect(const cv::Mat &gray, const cv::Rect &roi, const ShiTomasiParams &p,
             const std::vector<cv::Point2f> &keep_away, std::vector<cv::Point2f> &out);

 private:
  struct Candidate {
    float value;
    int x, y;
  };
  cv::Mat dx_, dy_, cov_, cov_sum_, eig_, eig_max_;  // backing stores, grown only
  std::vector<Candidate> candidates_;
  std::vector<int> grid_;  // cell → index into placed_, -1 if empty
  std::vector<cv::Point2f> placed_;
};

}  // namespace haptic
