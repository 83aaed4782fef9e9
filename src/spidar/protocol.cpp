#include "spidar/protocol.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace haptic::spidar {
namespace {

void put_u16(uint8_t *p, uint16_t v) noexcept {
  p[0] = static_cast<uint8_t>(v & 0xFF);
  p[1] = static_cast<uint8_t>(v >> 8);
}

uint16_t get_u16(const uint8_t *p) noexcept {
  return static_cast<uint16_t>(p[0] | (static_cast<uint16_t>(p[1]) << 8));
}

constexpr std::size_t kOutDaOffset = 2;
constexpr std::size_t kInDaOffset = 0;
constexpr std::size_t kInEncoderOffset = 16;
constexpr std::size_t kInAdcOffset = 32;
constexpr std::size_t kInPioOffset = 48;

}  // namespace

void encode_out(const DaValues &da, Packet *out) noexcept {
  out->fill(0);
  (*out)[0] = kOpAllData;
  (*out)[1] = kOpSubcode;
  for (int i = 0; i < kStrings; ++i)
    put_u16(out->data() + kOutDaOffset + 2 * i, static_cast<uint16_t>(da[i]));
}

bool parse_out(const Packet &out, DaValues *da) noexcept {
  if (out[0] != kOpAllData || out[1] != kOpSubcode) return false;
  for (int i = 0; i < kStrings; ++i)
    (*da)[i] = static_cast<int16_t>(get_u16(out.data() + kOutDaOffset + 2 * i));
  return true;
}

void encode_in(const InReport &r, Packet *in) noexcept {
  in->fill(0);
  for (int i = 0; i < kStrings; ++i) {
    put_u16(in->data() + kInDaOffset + 2 * i, static_cast<uint16_t>(r.da_echo[i]));
    put_u16(in->data() + kInEncoderOffset + 2 * i, r.encoder[i]);
    put_u16(in->data() + kInAdcOffset + 2 * i, r.adc[i]);
  }
  put_u16(in->data() + kInPioOffset, r.pio);
}

void parse_in(const Packet &in, InReport *r) noexcept {
  for (int i = 0; i < kStrings; ++i) {
    r->da_echo[i] = static_cast<int16_t>(get_u16(in.data() + kInDaOffset + 2 * i));
    r->encoder[i] = get_u16(in.data() + kInEncoderOffset + 2 * i);
    r->adc[i] = get_u16(in.data() + kInAdcOffset + 2 * i);
  }
  r->pio = get_u16(in.data() + kInPioOffset);
}

int16_t volts_to_da(double volts) noexcept {
  if (std::isnan(volts)) return 0;
  const double d = std::round(volts * kDaDigitsPerVolt);
  const double lo = std::numeric_limits<int16_t>::min();
  const double hi = std::numeric_limits<int16_t>::max();
  return static_cast<int16_t>(std::clamp(d, lo, hi));
}

double da_to_volts(int16_t da) noexcept {
  return da / kDaDigitsPerVolt;
}

int16_t tension_to_da(double tension_n, double volts_per_newton) noexcept {
  return volts_to_da(tension_n * volts_per_newton);
}

double da_to_tension(int16_t da, double volts_per_newton) noexcept {
  return da_to_volts(da) / volts_per_newton;
}

double adc_to_volts(uint16_t adc) noexcept {
  return adc * (kAdVoltsFull / kAdDigits);
}

void EncoderExtender::reset(const EncoderCounts16 &raw) noexcept {
  last_ = raw;
  for (int i = 0; i < kStrings; ++i) counts_[i] = static_cast<int16_t>(raw[i]);
  primed_ = true;
}

const EncoderCounts &EncoderExtender::update(const EncoderCounts16 &raw) noexcept {
  if (!primed_) {
    reset(raw);
    return counts_;
  }
  for (int i = 0; i < kStrings; ++i) {
    // Modular difference read as int16: -0x8000..0x7FFF pulses.
    const auto step = static_cast<int16_t>(static_cast<uint16_t>(raw[i] - last_[i]));
    counts_[i] += step;
    last_[i] = raw[i];
  }
  return counts_;
}

}  // namespace haptic::spidar
