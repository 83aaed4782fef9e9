#include "features/shi_tomasi.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace haptic {

namespace {

// A w×h view of a backing store that grows but never shrinks.
cv::Mat view_of(cv::Mat &store, int h, int w, int type) {
  if (store.empty() || store.rows < h || store.cols < w || store.type() != type)
    store.create(std::max(h, store.rows), std::max(w, store.cols), type);
  return store(cv::Rect(0, 0, w, h));
}

}  // namespace

int ShiTomasiDetector::detect(const cv::Mat &gray, const cv::Rect &roi_in, const ShiTomasiParams &p,
                              const std::vector<cv::Point2f> &keep_away,
                              std::vector<cv::Point2f> &out) {
  CV_Assert(gray.type() == CV_8UC1);
  const cv::Rect roi = roi_in & cv::Rect(0, 0, gray.cols, gray.rows);
  const int block = std::max(3, p.block_size_px | 1);
  if (p.max_corners <= 0 || roi.width < block + 2 || roi.height < block + 2) return 0;
  const int w = roi.width, h = roi.height;
  const cv::Mat src = gray(roi);

  cv::Mat dx = view_of(dx_, h, w, CV_32F), dy = view_of(dy_, h, w, CV_32F);
  cv::Sobel(src, dx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(src, dy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);

  // Gradient covariance (Ix², IxIy, Iy²) per pixel, then summed over the block.
  cv::Mat cov = view_of(cov_, h, w, CV_32FC3), cov_sum = view_of(cov_sum_, h, w, CV_32FC3);
  for (int y = 0; y < h; ++y) {
    const float *gx = dx.ptr<float>(y), *gy = dy.ptr<float>(y);
    float *c = cov.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      c[3 * x] = gx[x] * gx[x];
      c[3 * x + 1] = gx[x] * gy[x];
      c[3 * x + 2] = gy[x] * gy[x];
    }
  }
  cv::boxFilter(cov, cov_sum, -1, cv::Size(block, block), cv::Point(-1, -1), false,
                cv::BORDER_REPLICATE);

  // Minimum eigenvalue of [[a b][b c]] (Shi & Tomasi 1994).
  cv::Mat eig = view_of(eig_, h, w, CV_32F);
  float max_value = 0.0f;
  for (int y = 0; y < h; ++y) {
    const float *c = cov_sum.ptr<float>(y);
    float *e = eig.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const float a = c[3 * x], b = c[3 * x + 1], cc = c[3 * x + 2];
      const float half_trace = 0.5f * (a + cc), half_diff = 0.5f * (a - cc);
      const float lmin = half_trace - std::sqrt(half_diff * half_diff + b * b);
      e[x] = lmin;
      max_value = std::max(max_value, lmin);
    }
  }
  const float threshold = std::max(static_cast<float>(p.quality_level) * max_value,
                                   static_cast<float>(p.min_eigenvalue));
  if (max_value < threshold) return 0;

  cv::Mat eig_max = view_of(eig_max_, h, w, CV_32F);
  cv::dilate(eig, eig_max, cv::Mat());  // 3×3 non-maximum suppression
  candidates_.clear();
  // Skip a one-pixel rim: the replicated border makes its eigenvalues unreliable.
  for (int y = 1; y + 1 < h; ++y) {
    const float *e = eig.ptr<float>(y), *m = eig_max.ptr<float>(y);
    for (int x = 1; x + 1 < w; ++x)
      if (e[x] >= threshold && e[x] == m[x]) candidates_.push_back({e[x], x, y});
  }
  std::sort(candidates_.begin(), candidates_.end(),
            [](const Candidate &a, const Candidate &b) { return a.value > b.value; });

  // Minimum distance through a grid of cells of side d/√2: at most one
  // accepted point per cell, and any point closer than d lies within two cells.
  const double d = p.min_distance_px;
  const int before = static_cast<int>(out.size());
  if (d <= 0.0) {
    for (const Candidate &c : candidates_) {
      if (static_cast<int>(out.size()) - before >= p.max_corners) break;
      out.emplace_back(static_cast<float>(c.x + roi.x), static_cast<float>(c.y + roi.y));
    }
    return static_cast<int>(out.size()) - before;
  }
  const double cell = d / std::sqrt(2.0);
  const int gw = static_cast<int>(std::ceil(w / cell)) + 1;
  const int gh = static_cast<int>(std::ceil(h / cell)) + 1;
  grid_.assign(static_cast<size_t>(gw) * gh, -1);
  placed_.clear();
  const double d2 = d * d;
  auto cell_of = [&](double x, double y, int &cx, int &cy) {
    cx = static_cast<int>(x / cell);
    cy = static_cast<int>(y / cell);
    return cx >= 0 && cy >= 0 && cx < gw && cy < gh;
  };
  auto is_free = [&](double x, double y) {
    int cx, cy;
    cell_of(x, y, cx, cy);
    for (int j = std::max(0, cy - 2); j <= std::min(gh - 1, cy + 2); ++j)
      for (int i = std::max(0, cx - 2); i <= std::min(gw - 1, cx + 2); ++i) {
        const int k = grid_[static_cast<size_t>(j) * gw + i];
        if (k >= 0) {
          const double ex = placed_[k].x - x, ey = placed_[k].y - y;
          if (ex * ex + ey * ey < d2) return false;
        }
      }
    return true;
  };
  auto place = [&](double x, double y) {
    int cx, cy;
    if (!cell_of(x, y, cx, cy)) return;
    grid_[static_cast<size_t>(cy) * gw + cx] = static_cast<int>(placed_.size());
    placed_.emplace_back(static_cast<float>(x), static_cast<float>(y));
  };
  for (const cv::Point2f &q : keep_away) {
    const double x = q.x - roi.x, y = q.y - roi.y;
    int cx, cy;
    if (x >= 0.0 && y >= 0.0 && x < w && y < h && cell_of(x, y, cx, cy) &&
        grid_[static_cast<size_t>(cy) * gw + cx] < 0)
      place(x, y);
  }
  for (const Candidate &c : candidates_) {
    if (static_cast<int>(out.size()) - before >= p.max_corners) break;
    if (!is_free(c.x, c.y)) continue;
    place(c.x, c.y);
    out.emplace_back(static_cast<float>(c.x + roi.x), static_cast<float>(c.y + roi.y));
  }
  return static_cast<int>(out.size()) - before;
}

}  // namespace haptic
