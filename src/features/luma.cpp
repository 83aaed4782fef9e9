#include "features/luma.h"

namespace haptic {

void luma_from_packed(const uint8_t *first, int pixel_stride, int row_stride, cv::Size size,
                      cv::Mat &luma) {
  luma.create(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y) {
    const uint8_t *s = first + static_cast<ptrdiff_t>(y) * row_stride;
    uint8_t *d = luma.ptr<uint8_t>(y);
    for (int x = 0; x < size.width; ++x) d[x] = s[static_cast<ptrdiff_t>(x) * pixel_stride];
  }
}

void luma_from_rgb(const uint8_t *r, const uint8_t *g, const uint8_t *b, int pixel_stride,
                   int row_stride, cv::Size size, cv::Mat &luma) {
  // BT.601 in 1/256: 0.299, 0.587, 0.114 → 77, 150, 29 (they sum to 256,
  // so grey stays grey).
  constexpr unsigned kR = 77, kG = 150, kB = 29;
  luma.create(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y) {
    const ptrdiff_t row = static_cast<ptrdiff_t>(y) * row_stride;
    uint8_t *d = luma.ptr<uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      const ptrdiff_t o = row + static_cast<ptrdiff_t>(x) * pixel_stride;
      d[x] = static_cast<uint8_t>((kR * r[o] + kG * g[o] + kB * b[o] + 128) >> 8);
    }
  }
}

}  // namespace haptic
