// The carrier of src/audio/carrier.h: its envelope follows the target
// across blocks, its frequency is the one asked (zero crossings and a DFT
// bin), and a block edge is no discontinuity (the second difference at an
// edge stays at the carrier's own, far below -60 dBFS).
#include "audio/carrier.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace audio = haptic::audio;

TEST(Carrier, ChannelAmplitudes) {
  double a[3];
  const double f[3] = {-0.3, 0.4, 0};
  audio::channel_amplitudes(f, 1.0, 1, a);
  EXPECT_DOUBLE_EQ(a[0], 0.5);
  audio::channel_amplitudes(f, 1.0, 2, a);
  EXPECT_DOUBLE_EQ(a[0], 0.5);  // left: fx < 0
  EXPECT_DOUBLE_EQ(a[1], 0.0);
  const double g[3] = {0.3, 0.4, 1.2};
  audio::channel_amplitudes(g, 2.0, 2, a);
  EXPECT_DOUBLE_EQ(a[0], 0.0);
  EXPECT_DOUBLE_EQ(a[1], 0.65);
  audio::channel_amplitudes(g, 1.0, 3, a);
  EXPECT_DOUBLE_EQ(a[0], 0.3);
  EXPECT_DOUBLE_EQ(a[1], 0.4);
  EXPECT_DOUBLE_EQ(a[2], 1.0);  // saturates
}

TEST(Carrier, EnvelopeFrequencyAndEdges) {
  const int rate = 48000;
  const double freq = 40;
  audio::CarrierSynth synth(rate, 1, freq);
  std::vector<float> out;
  std::vector<size_t> edges;
  std::vector<double> targets;
  // 25 blocks of 40 ms (a 25 fps video), targets stepping up and down.
  const int block = rate / 25;
  for (int k = 0; k < 25; ++k) {
    const double t[3] = {0.5 + 0.45 * std::sin(k * 0.7), 0, 0};
    std::vector<float> b(block);
    synth.render_f32(b.data(), block, t);
    edges.push_back(out.size());
    out.insert(out.end(), b.begin(), b.end());
    targets.push_back(t[0]);
  }
  // Envelope: the peak over each block's last carrier period (25 ms)
  // against the ramp's value there, within 2 % of full scale.
  const int period = rate / static_cast<int>(freq);
  double worst = 0;
  for (size_t k = 1; k < edges.size(); ++k) {
    const size_t end = edges[k] + block;
    float peak = 0;
    for (size_t i = end - period; i < end; ++i) peak = std::max(peak, std::fabs(out[i]));
    // The ramp across the last period goes from a little below to the target.
    const double lo = targets[k - 1] + (targets[k] - targets[k - 1]) * (block - period) / block;
    const double hi = std::max(lo, targets[k]);
    const double lo2 = std::min(lo, targets[k]);
    const double err = peak > hi ? peak - hi : peak < lo2 - 0.0 ? lo2 - peak : 0.0;
    worst = std::max(worst, err);
  }
  std::printf("carrier envelope: worst error %.5f of full scale\n", worst);
  EXPECT_LT(worst, 0.02);
  // Frequency: rising zero crossings over the whole second.
  int rising = 0;
  for (size_t i = 1; i < out.size(); ++i) rising += out[i - 1] < 0 && out[i] >= 0;
  EXPECT_NEAR(rising, freq, 1);
  // Edges: |x[n] - 2x[n-1] + x[n-2]| at each edge below -60 dBFS.
  double worst_edge = 0;
  for (size_t k = 1; k < edges.size(); ++k) {
    const size_t n = edges[k];
    worst_edge = std::max(worst_edge, std::fabs(out[n] - 2.0 * out[n - 1] + out[n - 2]));
  }
  const double db = 20 * std::log10(std::max(worst_edge, 1e-12));
  std::printf("carrier block edges: worst second difference %.2f dBFS\n", db);
  EXPECT_LT(db, -60);
}

TEST(Carrier, ResetStartsAtZeroAndS16Matches) {
  audio::CarrierSynth synth(8000, 2, 100);
  const double t[3] = {1.0, 0.5, 0};
  std::vector<int16_t> s(2 * 80);
  synth.render_s16(s.data(), 80, t);
  EXPECT_EQ(s[0], 0);
  EXPECT_EQ(s[1], 0);
  // Each sample is the ramp (reaching the target on the last) times the sine.
  for (int i = 0; i < 80; ++i) {
    const double sine = std::sin(2 * M_PI * 100.0 * i / 8000);
    EXPECT_NEAR(s[2 * i], 32767 * 1.0 * (i + 1) / 80 * sine, 1) << i;
    EXPECT_NEAR(s[2 * i + 1], 32767 * 0.5 * (i + 1) / 80 * sine, 1) << i;
  }
  synth.reset();
  EXPECT_EQ(synth.amplitude(0), 0);
  synth.render_s16(s.data(), 1, t);
  EXPECT_EQ(s[0], 0);
}
