// Luma (one 8-bit plane, CV_8UC1) from raw video that has no luma plane of
// its own, into a buffer the caller keeps between frames: the tracker of
// feature_tracker.h (thesis 3.1.1, 3.1.2) works on intensity only.
//
// The functions take raw pointers and strides (bytes), so they know nothing
// of GStreamer: the element hands in the address of each component of the
// first pixel and the pixel and row strides of its frame. `luma` is
// (re)allocated only when the size changes; in steady state nothing is
// allocated.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>

namespace haptic {

// One byte of every pixel: the Y of packed 4:2:2 (YUY2, UYVY, YVYU), or the
// high byte of 16-bit grey (GRAY16_LE: first + 1, GRAY16_BE: first), which
// is the 16-bit value scaled to 8 bits with the low byte truncated.
void luma_from_packed(const uint8_t *first, int pixel_stride, int row_stride, cv::Size size_px,
                      cv::Mat &luma);

// Luma of R'G'B' by the BT.601 weights, Y' = 0.299 R' + 0.587 G' + 0.114 B'
// (ITU-R BT.601, the weights JPEG and OpenCV's cv::cvtColor RGB2GRAY use),
// full range: R' = G' = B' = v gives Y' = v exactly. Fixed point in 1/256:
// (77 R + 150 G + 29 B + 128) >> 8. `r`, `g`, `b` point at the components of
// the first pixel, so any channel order (RGB, BGR, RGBx, xRGB, ARGB, ...)
// is the same call; alpha and padding bytes are not read.
void luma_from_rgb(const uint8_t *r, const uint8_t *g, const uint8_t *b, int pixel_stride,
                   int row_stride, cv::Size size_px, cv::Mat &luma);

}  // namespace haptic
