// A Lucas-Kanade image pyramid whose Scharr derivatives are computed only
// where cv::calcOpticalFlowPyrLK reads them (src/features/README.md, "What a
// frame costs").
//
// cv::buildOpticalFlowPyramid with derivatives computes the Scharr gradient
// of every pixel of every level; LK reads it only in the window around each
// point it tracks from (the "previous" pyramid's points). Here the image
// levels are OpenCV's own (pyrDown, a border of one window, reflected) and
// the derivative of a level is written only in the windows of the points
// given to add_derivatives(), with the values OpenCV would have there: the
// same 3-tap Scharr pair on the reflected border, 0 outside the image (the
// derivative border of cv::buildOpticalFlowPyramid's default). Tracking
// from with_derivatives() therefore gives the results of the full pyramid,
// to the bit (tests/unit/features/lk_pyramid_test.cpp).
//
// Every buffer is kept: after the first frame of a size nothing allocates.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace haptic {

class LkPyramid {
 public:
  // The image levels of `gray` (CV_8UC1, not retained) for windows of
  // `win_px`, up to `levels` above the base (fewer when the image is too
  // small, as cv::buildOpticalFlowPyramid decides). Returns the levels built.
  // The derivatives of the previous content are no longer valid.
  int build(const cv::Mat &gray, int win_px, int levels);

  // Writes the derivatives every level needs to track from these points
  // (px of level 0) with a window of win_px, as given to build().
  void add_derivatives(const std::vector<cv::Point2f> &points_px);

  // Image levels only: the "next" pyramid of cv::calcOpticalFlowPyrLK.
  const std::vector<cv::Mat> &images() const { return images_; }
  // Image and derivative per level: the "previous" pyramid. Only the windows
  // of the points given to add_derivatives() since build() hold derivatives.
  const std::vector<cv::Mat> &with_derivatives() const { return interleaved_; }
  int levels() const { return levels_; }

 private:
  // The derivatives of one block of kBlockPx × kBlockPx pixels (fewer at
  // the right and bottom edges) of a level.
  void scharr_block(int level, int bx, int by);

  static constexpr int kBlockPx = 8;  // one 128-bit vector of 16-bit values per block row
  std::vector<cv::Mat> images_;       // level i: a view inside a padded buffer
  std::vector<cv::Mat> deriv_bufs_;   // level i: CV_16SC2, padded like the image
  std::vector<cv::Mat> derivs_;       // views of deriv_bufs_ on the image area
  std::vector<cv::Mat> interleaved_;  // image 0, derivative 0, image 1, ...
  // Per level, one byte per block: its derivatives are written (since build()).
  std::vector<std::vector<uchar>> done_;
  std::vector<int> blocks_x_;  // blocks per row of each level
  int win_px_ = 0;
  int levels_ = -1;
};

}  // namespace haptic
