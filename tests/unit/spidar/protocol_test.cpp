// Wire protocol and frame presets against the byte layout and constants of
// src/spidar/README.md ("Protocol", "Frame geometry").
#include "spidar/frame_preset.h"
#include "spidar/protocol.h"

#include <gtest/gtest.h>

#include <cmath>

namespace haptic::spidar {
namespace {

TEST(Protocol, OutPacketBytesExactlyAsSpec) {
  const DaValues da = {0, 1, -1, 415, -32768, 32767, 0x1234, 3032};
  Packet out;
  out.fill(0xAA);
  encode_out(da, &out);
  EXPECT_EQ(out[0], 0x01);
  EXPECT_EQ(out[1], 0x0E);
  const uint8_t expected[16] = {0x00, 0x00, 0x01, 0x00, 0xFF, 0xFF, 0x9F, 0x01,
                                0x00, 0x80, 0xFF, 0x7F, 0x34, 0x12, 0xD8, 0x0B};
  for (int k = 0; k < 16; ++k) EXPECT_EQ(out[2 + k], expected[k]) << "byte " << 2 + k;
  for (size_t k = 18; k < kPacketBytes; ++k) ASSERT_EQ(out[k], 0) << "byte " << k;
  DaValues back{};
  ASSERT_TRUE(parse_out(out, &back));
  EXPECT_EQ(back, da);
  out[1] = 0x0D;
  EXPECT_FALSE(parse_out(out, &back));
}

TEST(Protocol, InPacketLayout) {
  InReport r;
  r.da_echo = {1, 2, 3, 4, 5, 6, 7, -8};
  r.encoder = {0x0102, 0xFFFF, 0, 1, 2, 3, 4, 0x8000};
  r.adc = {4095, 0, 1, 2, 3, 4, 5, 2048};
  r.pio = 0xBEEF;
  Packet in;
  encode_in(r, &in);
  EXPECT_EQ(in[0], 1);
  EXPECT_EQ(in[14], 0xF8);  // -8 LE
  EXPECT_EQ(in[15], 0xFF);
  EXPECT_EQ(in[16], 0x02);  // encoder 0 LE at 16
  EXPECT_EQ(in[17], 0x01);
  EXPECT_EQ(in[30], 0x00);  // encoder 7 = 0x8000
  EXPECT_EQ(in[31], 0x80);
  EXPECT_EQ(in[32], 0xFF);  // adc 0 = 4095
  EXPECT_EQ(in[33], 0x0F);
  EXPECT_EQ(in[48], 0xEF);
  EXPECT_EQ(in[49], 0xBE);
  InReport back;
  parse_in(in, &back);
  EXPECT_EQ(back.da_echo, r.da_echo);
  EXPECT_EQ(back.encoder, r.encoder);
  EXPECT_EQ(back.adc, r.adc);
  EXPECT_EQ(back.pio, r.pio);
  EXPECT_NEAR(adc_to_volts(4096 / 2), 12.0, 1e-12);
}

TEST(Protocol, DaConversions) {
  EXPECT_EQ(volts_to_da(1.0), 415);
  EXPECT_EQ(volts_to_da(-1.0), -415);
  EXPECT_EQ(volts_to_da(1000.0), 32767);
  EXPECT_EQ(volts_to_da(-1000.0), -32768);
  EXPECT_EQ(volts_to_da(NAN), 0);
  const double vpn = g6x3_frame().volts_per_newton;
  // 20 N · 0.365296803653 V/N · 415 /V = 3031.96
  EXPECT_EQ(tension_to_da(20.0, vpn), 3032);
  EXPECT_EQ(tension_to_da(0.3, vpn), 45);  // 45.48
  EXPECT_NEAR(da_to_tension(tension_to_da(7.0, vpn), vpn), 7.0, 0.5 / 415 / vpn);
}

TEST(Protocol, EncoderWrapForward) {
  EncoderExtender e;
  EncoderCounts16 raw{};
  raw.fill(0xFFF0);
  e.reset(raw);
  const int32_t start = e.counts()[0];
  raw.fill(0x0010);  // +0x20 across the wrap
  e.update(raw);
  EXPECT_EQ(e.counts()[0] - start, 0x20);
}

TEST(Protocol, EncoderWrapBackward) {
  EncoderExtender e;
  EncoderCounts16 raw{};
  raw.fill(0x0010);
  e.reset(raw);
  const int32_t start = e.counts()[3];
  raw.fill(0xFFF0);  // -0x20 across the wrap
  e.update(raw);
  EXPECT_EQ(e.counts()[3] - start, -0x20);
}

TEST(Protocol, EncoderFollowsManyWrapsBothWays) {
  // True 32-bit counts ramp up by 30000 pulses per sample over several wraps
  // and come back, string 1 opposite; only the low 16 bits reach the extender.
  EncoderExtender e;
  int64_t truth[kStrings] = {0, 0, 0, 0, 0, 0, 0, 0};
  auto sample = [&]() {
    EncoderCounts16 raw;
    for (int i = 0; i < kStrings; ++i) raw[i] = static_cast<uint16_t>(truth[i] & 0xFFFF);
    return raw;
  };
  e.reset(sample());
  const EncoderCounts base = e.counts();
  for (int step = 0; step < 200; ++step) {
    const int64_t d = step < 100 ? 30000 : -30000;
    for (int i = 0; i < kStrings; ++i) truth[i] += (i % 2 ? -d : d) + i;
    e.update(sample());
    for (int i = 0; i < kStrings; ++i)
      ASSERT_EQ(static_cast<int64_t>(e.counts()[i]) - base[i], truth[i]) << "step " << step;
  }
}

TEST(DaEchoCheck, TakesThisPacketOrThePacketBeforeNothingElse) {
  DaEchoCheck check;
  const DaValues a = {1, 2, 3, 4, 5, 6, 7, 8};
  const DaValues b = {1, 2, 3, 4, 5, 6, 7, 9};
  const DaValues c = {-1, 2, 3, 4, 5, 6, 7, 8};
  EXPECT_TRUE(check.answers(a, a));
  EXPECT_FALSE(check.answers(a, b));  // nothing was sent before
  check.sent(a);
  EXPECT_TRUE(check.answers(b, b));
  EXPECT_TRUE(check.answers(b, a));   // the amp may echo what it last applied
  EXPECT_FALSE(check.answers(b, c));  // garbage
  check.sent(b);
  EXPECT_FALSE(check.answers(c, a));  // two packets back is too old
  check.reset();
  EXPECT_FALSE(check.answers(c, b));
  EXPECT_TRUE(check.answers(c, c));
}

TEST(FramePreset, G6X3Constants) {
  const FramePreset f = g6x3_frame();
  EXPECT_EQ(f.name, "g6x3");
  EXPECT_DOUBLE_EQ(f.volts_per_newton, 0.365296803653);
  EXPECT_DOUBLE_EQ(f.tension_min_n, 0.3);
  EXPECT_DOUBLE_EQ(f.tension_max_n, 20.0);
  for (int i = 0; i < kStrings; ++i) {
    const double sign = (i >= 2 && i <= 5) ? -1 : 1;
    EXPECT_DOUBLE_EQ(f.metres_per_pulse[i], sign * 1.66555e-5) << i;
    // The -45° turn about y keeps y and the distance from the centre.
    EXPECT_NEAR(cv::norm(f.motor_m[i]), std::sqrt(0.06 * 0.06 * 2 + 0.076 * 0.076), 1e-12);
    EXPECT_NEAR(std::abs(f.motor_m[i][1]), 0.076, 1e-12);
    EXPECT_NEAR(cv::norm(f.attach_m[i]), 0.0225, 1e-12);
  }
  // Motor 0 at (−PX, −PY, +PZ) turned by −45° about y: x' = c·x + s·z with s = −sin45.
  const double h = std::sqrt(0.5);
  EXPECT_NEAR(f.motor_m[0][0], h * -0.06 - h * 0.06, 1e-12);
  EXPECT_NEAR(f.motor_m[0][2], h * -0.06 + h * 0.06, 1e-12);
  EXPECT_NEAR(f.attach_m[0][0], -0.0225 * h, 1e-12);
  EXPECT_NEAR(f.attach_m[0][2], -0.0225 * h, 1e-12);
}

TEST(FramePreset, ByName) {
  EXPECT_EQ(frame_preset_by_name("G6X3")->name, "g6x3");
  EXPECT_EQ(frame_preset_by_name("spidar-g6x3")->name, "g6x3");
  EXPECT_EQ(frame_preset_by_name("x5")->name, "x5");
  EXPECT_EQ(frame_preset_by_name("X4")->name, "x4");
  EXPECT_FALSE(frame_preset_by_name("g7").has_value());
  for (const auto &n : frame_preset_names()) EXPECT_TRUE(frame_preset_by_name(n).has_value());
  const FramePreset x5 = x5_frame();
  EXPECT_DOUBLE_EQ(x5.tension_max_n, 6.0);
  EXPECT_DOUBLE_EQ(x5.volts_per_newton, 0.091);
  EXPECT_DOUBLE_EQ(x5.half_size_m[1], 0.0735);
  const FramePreset x4 = x4_frame();
  EXPECT_DOUBLE_EQ(x4.tension_min_n, 0.2);
  EXPECT_DOUBLE_EQ(x4.metres_per_pulse[2], -3.485e-5);
}

}  // namespace
}  // namespace haptic::spidar
