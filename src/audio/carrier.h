// Force to sound for the actuators an audio output drives (bass shakers,
// voice coils, haptic vests): a sine carrier whose amplitude follows
// |F|/fmax, ramped linearly across each block so that a new frame's force is
// never a step (a click). Plain C++, no GStreamer. src/audio/README.md.
#pragma once

#include <cstdint>

namespace haptic::audio {

// The amplitude (0..1 of full scale) of each output channel for a force
// (N, device frame x right, y up, z toward the user):
//   1 channel:  |F| / fmax;
//   2 channels: |F| / fmax on the right when fx > 0, on the left when fx < 0,
//               on both when fx = 0;
//   3 channels: |fx|, |fy|, |fz| / fmax, one per axis.
// Saturates at 1.
void channel_amplitudes(const double force_n[3], double fmax_n, int channels, double out[3]);

class CarrierSynth {
 public:
  // rate_hz > 0, 1 <= channels <= 3, frequency_hz in (0, rate/2).
  CarrierSynth(int rate_hz, int channels, double frequency_hz);

  // Silence: amplitude 0 and phase 0 (the first sample after is 0).
  void reset();
  // The carrier keeps its phase: a frequency change does not click.
  void set_frequency(double frequency_hz) { frequency_hz_ = frequency_hz; }

  // `frames` interleaved frames whose amplitude ramps from the current one to
  // `target` (per channel, 0..1), reaching it on the last frame.
  void render_f32(float *out, int frames, const double target[3]);
  void render_s16(int16_t *out, int frames, const double target[3]);

  double amplitude(int channel) const { return amplitude_[channel]; }
  int channels() const { return channels_; }
  int rate_hz() const { return rate_hz_; }

 private:
  template <typename T, typename Conv>
  void render(T *out, int frames, const double target[3], Conv conv);

  int rate_hz_;
  int channels_;
  double frequency_hz_;
  double phase_ = 0;  // cycles, 0..1
  double amplitude_[3] = {0, 0, 0};
};

}  // namespace haptic::audio
