#include "features/lk_pyramid.h"

#include <algorithm>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/video/tracking.hpp>

namespace haptic {

int LkPyramid::build(const cv::Mat &gray, int win_px, int levels) {
  CV_Assert(gray.type() == CV_8UC1);
  win_px_ = win_px;
  levels_ = cv::buildOpticalFlowPyramid(gray, images_, cv::Size(win_px, win_px), levels, false,
                                        cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  const size_t n = static_cast<size_t>(levels_) + 1;
  deriv_bufs_.resize(n);
  derivs_.resize(n);
  interleaved_.resize(2 * n);
  done_.resize(n);
  blocks_x_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const cv::Size sz = images_[i].size();
    const cv::Size padded(sz.width + 2 * win_px, sz.height + 2 * win_px);
    cv::Mat &buf = deriv_bufs_[i];
    if (buf.size() != padded || buf.type() != CV_16SC2) {
      // Zero once: the border stays 0 (nothing below writes outside the
      // image area), as cv::buildOpticalFlowPyramid's constant border.
      buf.create(padded, CV_16SC2);
      buf.setTo(cv::Scalar::all(0));
    }
    derivs_[i] = buf(cv::Rect(win_px, win_px, sz.width, sz.height));
    blocks_x_[i] = (sz.width + kBlockPx - 1) / kBlockPx;
    done_[i].assign(static_cast<size_t>(blocks_x_[i]) * ((sz.height + kBlockPx - 1) / kBlockPx), 0);
    interleaved_[2 * i] = images_[i];
    interleaved_[2 * i + 1] = derivs_[i];
  }
  return levels_;
}

// The Scharr pair of OpenCV's LK (lkpyramid.cpp, calcScharrDeriv): the
// vertical smoothing [3 10 3] and difference [-1 0 1], then the horizontal
// difference and smoothing, here in one pass per pixel:
//   Ix = 3·(r0[x+1] − r0[x−1] + r2[x+1] − r2[x−1]) + 10·(r1[x+1] − r1[x−1])
//   Iy = 3·(r2[x−1] − r0[x−1] + r2[x+1] − r0[x+1]) + 10·(r2[x] − r0[x])
// (|I·| ≤ 16·255: 16 bits). The level image is a view with a reflected
// border of at least one window (≥ 5 px), so the neighbours of x = 0 or
// y = 0 are the reflected ones calcScharrDeriv uses.
void LkPyramid::scharr_block(int level, int bx, int by) {
  const cv::Mat &img = images_[level];
  cv::Mat &d = derivs_[level];
  const int x0 = bx * kBlockPx, x1 = std::min(x0 + kBlockPx, img.cols);
  const int y0 = by * kBlockPx, y1 = std::min(y0 + kBlockPx, img.rows);
  for (int y = y0; y < y1; ++y) {
    const uchar *r0 = img.ptr<uchar>(y - 1), *r1 = img.ptr<uchar>(y), *r2 = img.ptr<uchar>(y + 1);
    short *out = d.ptr<short>(y);
    int x = x0;
#if CV_SIMD128
    if (x1 - x0 == kBlockPx) {  // reads x0 − 1 … x0 + 8: inside the border
      auto load = [](const uchar *p) { return cv::v_reinterpret_as_s16(cv::v_load_expand(p)); };
      const cv::v_int16x8 three = cv::v_setall_s16(3), ten = cv::v_setall_s16(10);
      const cv::v_int16x8 a0 = load(r0 + x - 1), b0 = load(r0 + x), c0 = load(r0 + x + 1);
      const cv::v_int16x8 a1 = load(r1 + x - 1), c1 = load(r1 + x + 1);
      const cv::v_int16x8 a2 = load(r2 + x - 1), b2 = load(r2 + x), c2 = load(r2 + x + 1);
      const cv::v_int16x8 ix = three * ((c0 - a0) + (c2 - a2)) + ten * (c1 - a1);
      const cv::v_int16x8 iy = three * ((a2 - a0) + (c2 - c0)) + ten * (b2 - b0);
      cv::v_int16x8 lo, hi;
      cv::v_zip(ix, iy, lo, hi);  // Ix0 Iy0 Ix1 Iy1 …, as CV_16SC2
      cv::v_store(out + 2 * x, lo);
      cv::v_store(out + 2 * x + 8, hi);
      continue;
    }
#endif
    for (; x < x1; ++x) {
      const int ix =
          3 * (r0[x + 1] - r0[x - 1] + r2[x + 1] - r2[x - 1]) + 10 * (r1[x + 1] - r1[x - 1]);
      const int iy = 3 * (r2[x - 1] - r0[x - 1] + r2[x + 1] - r0[x + 1]) + 10 * (r2[x] - r0[x]);
      out[2 * x] = static_cast<short>(ix);
      out[2 * x + 1] = static_cast<short>(iy);
    }
  }
}

void LkPyramid::add_derivatives(const std::vector<cv::Point2f> &points_px) {
  if (levels_ < 0 || points_px.empty()) return;
  const int win = win_px_;
  const float half_win = (win - 1) * 0.5f;
  for (int level = 0; level <= levels_; ++level) {
    const int cols = images_[level].cols, rows = images_[level].rows;
    const int bw = blocks_x_[level];
    uchar *done = done_[level].data();
    const float scale = static_cast<float>(1.0 / (1 << level));
    for (const cv::Point2f &p : points_px) {
      // LK reads win + 1 px from floor(p·2^-level − halfWin) (bilinear);
      // one more pixel each side absorbs the float rounding of positions
      // that were moved between crops.
      const cv::Point2f q = p * scale - cv::Point2f(half_win, half_win);
      if (!(q.x > -2.0f * win && q.y > -2.0f * win && q.x < cols + win && q.y < rows + win))
        continue;  // LK does not track from there (or the point is not finite)
      const int ix = cvFloor(q.x) - 1, iy = cvFloor(q.y) - 1;
      const int x0 = std::max(ix, 0), x1 = std::min(ix + win + 3, cols);
      const int y0 = std::max(iy, 0), y1 = std::min(iy + win + 3, rows);
      if (x0 >= x1 || y0 >= y1) continue;
      for (int by = y0 / kBlockPx; by <= (y1 - 1) / kBlockPx; ++by)
        for (int bx = x0 / kBlockPx; bx <= (x1 - 1) / kBlockPx; ++bx)
          if (!done[by * bw + bx]) {
            scharr_block(level, bx, by);
            done[by * bw + bx] = 1;
          }
    }
  }
}

}  // namespace haptic
