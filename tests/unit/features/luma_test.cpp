// Luma from packed and RGB layouts (src/features/luma.h) against pixel
// values worked out by hand from the BT.601 weights.
#include "features/luma.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace {

struct Order {
  const char *name;
  int pixel_stride;  // bytes
  int r, g, b;       // byte offset of each component in a pixel
};

// The channel orders of GStreamer's 8-bit RGB formats.
const Order kOrders[] = {
    {"RGB", 3, 0, 1, 2},  {"BGR", 3, 2, 1, 0},  {"RGBx", 4, 0, 1, 2}, {"BGRx", 4, 2, 1, 0},
    {"xRGB", 4, 1, 2, 3}, {"xBGR", 4, 3, 2, 1}, {"RGBA", 4, 0, 1, 2}, {"BGRA", 4, 2, 1, 0},
    {"ARGB", 4, 1, 2, 3}, {"ABGR", 4, 3, 2, 1},
};

// (R, G, B) and its luma: 0.299 R + 0.587 G + 0.114 B in 1/256.
struct Pixel {
  uint8_t r, g, b, y;
};
const Pixel kPixels[] = {
    {255, 0, 0, 77},                                           // (77·255 + 128) >> 8 = 77
    {0, 255, 0, 149},                                          // (150·255 + 128) >> 8 = 149
    {0, 0, 255, 29},                                           // (29·255 + 128) >> 8 = 29
    {255, 255, 255, 255}, {0, 0, 0, 0}, {100, 100, 100, 100},  // grey stays grey
    {10, 200, 60, 127},  // (770 + 30000 + 1740 + 128) >> 8 = 127
};

class LumaFromRgb : public ::testing::TestWithParam<Order> {};

TEST_P(LumaFromRgb, EveryChannelOrderGivesTheBt601Luma) {
  const Order o = GetParam();
  constexpr int kW = static_cast<int>(sizeof(kPixels) / sizeof(kPixels[0])), kH = 3;
  const int row_stride = kW * o.pixel_stride + 5;  // padded rows
  // Alpha and padding bytes hold 0xEE: they must not reach the luma.
  std::vector<uint8_t> data(static_cast<size_t>(row_stride) * kH, 0xEE);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      uint8_t *p = data.data() + y * row_stride + x * o.pixel_stride;
      p[o.r] = kPixels[x].r;
      p[o.g] = kPixels[x].g;
      p[o.b] = kPixels[x].b;
    }
  cv::Mat luma;
  const uint8_t *d = data.data();
  haptic::luma_from_rgb(d + o.r, d + o.g, d + o.b, o.pixel_stride, row_stride, cv::Size(kW, kH),
                        luma);
  ASSERT_EQ(luma.type(), CV_8UC1);
  ASSERT_EQ(luma.size(), cv::Size(kW, kH));
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const Pixel &p = kPixels[x];
      const double bt601 = 0.299 * p.r + 0.587 * p.g + 0.114 * p.b;
      EXPECT_NEAR(luma.at<uint8_t>(y, x), bt601, 1.0) << o.name << " pixel " << x;
      EXPECT_EQ(luma.at<uint8_t>(y, x), p.y) << o.name << " pixel " << x;
    }
  // Kept buffer: a second frame of the same size reuses it.
  const uint8_t *before = luma.data;
  haptic::luma_from_rgb(d + o.r, d + o.g, d + o.b, o.pixel_stride, row_stride, cv::Size(kW, kH),
                        luma);
  EXPECT_EQ(luma.data, before);
}

INSTANTIATE_TEST_SUITE_P(Orders, LumaFromRgb, ::testing::ValuesIn(kOrders),
                         [](const auto &info) { return std::string(info.param.name); });

TEST(LumaFromPacked, Gray16TakesTheHighByteInEitherByteOrder) {
  const std::array<uint16_t, 4> values = {0x0000, 0x12FF, 0x8000, 0xFFFF};
  std::vector<uint8_t> le, be;
  for (uint16_t v : values) {
    le.push_back(static_cast<uint8_t>(v & 0xFF));
    le.push_back(static_cast<uint8_t>(v >> 8));
    be.push_back(static_cast<uint8_t>(v >> 8));
    be.push_back(static_cast<uint8_t>(v & 0xFF));
  }
  cv::Mat from_le, from_be;
  haptic::luma_from_packed(le.data() + 1, 2, static_cast<int>(le.size()), cv::Size(4, 1), from_le);
  haptic::luma_from_packed(be.data(), 2, static_cast<int>(be.size()), cv::Size(4, 1), from_be);
  const uint8_t want[] = {0x00, 0x12, 0x80, 0xFF};
  for (int x = 0; x < 4; ++x) {
    EXPECT_EQ(from_le.at<uint8_t>(0, x), want[x]) << "LE pixel " << x;
    EXPECT_EQ(from_be.at<uint8_t>(0, x), want[x]) << "BE pixel " << x;
  }
}

TEST(LumaFromPacked, Yuy2TakesEveryOtherByte) {
  // Y0 U Y1 V: luma at bytes 0 and 2.
  const uint8_t yuy2[] = {10, 128, 20, 128, 30, 128, 40, 128, 50, 128, 60, 128, 70, 128, 80, 128};
  cv::Mat luma;
  haptic::luma_from_packed(yuy2, 2, 8, cv::Size(4, 2), luma);
  const uint8_t want[2][4] = {{10, 20, 30, 40}, {50, 60, 70, 80}};
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) EXPECT_EQ(luma.at<uint8_t>(y, x), want[y][x]);
}

}  // namespace
