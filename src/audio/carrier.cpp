#include "audio/carrier.h"

#include <algorithm>
#include <cmath>

namespace haptic::audio {

void channel_amplitudes(const double f[3], double fmax_n, int channels, double out[3]) {
  const double scale = fmax_n > 0 ? 1.0 / fmax_n : 0.0;
  auto sat = [](double a) { return std::clamp(a, 0.0, 1.0); };
  const double m = sat(std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) * scale);
  out[0] = out[1] = out[2] = 0;
  if (channels <= 1) {
    out[0] = m;
  } else if (channels == 2) {
    out[0] = f[0] <= 0 ? m : 0.0;  // left
    out[1] = f[0] >= 0 ? m : 0.0;  // right
  } else {
    for (int i = 0; i < 3; ++i) out[i] = sat(std::fabs(f[i]) * scale);
  }
}

CarrierSynth::CarrierSynth(int rate_hz, int channels, double frequency_hz)
    : rate_hz_(rate_hz), channels_(std::clamp(channels, 1, 3)), frequency_hz_(frequency_hz) {}

void CarrierSynth::reset() {
  phase_ = 0;
  amplitude_[0] = amplitude_[1] = amplitude_[2] = 0;
}

template <typename T, typename Conv>
void CarrierSynth::render(T *out, int frames, const double target[3], Conv conv) {
  if (frames <= 0) return;
  const double step = frequency_hz_ / rate_hz_;
  double slope[3];
  for (int c = 0; c < channels_; ++c) slope[c] = (target[c] - amplitude_[c]) / frames;
  for (int i = 0; i < frames; ++i) {
    const double s = std::sin(2 * M_PI * phase_);
    phase_ += step;
    if (phase_ >= 1) phase_ -= 1;
    for (int c = 0; c < channels_; ++c) *out++ = conv((amplitude_[c] + slope[c] * (i + 1)) * s);
  }
  for (int c = 0; c < channels_; ++c) amplitude_[c] = target[c];
}

void CarrierSynth::render_f32(float *out, int frames, const double target[3]) {
  render(out, frames, target, [](double v) { return static_cast<float>(v); });
}

void CarrierSynth::render_s16(int16_t *out, int frames, const double target[3]) {
  render(out, frames, target, [](double v) {
    return static_cast<int16_t>(std::lround(std::clamp(v, -1.0, 1.0) * 32767.0));
  });
}

}  // namespace haptic::audio
