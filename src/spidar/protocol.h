// Wire protocol of the SPIDAR-G "SH4 amp" USB controller (0x0CEC:0x0205):
// one 512-byte bulk OUT packet then one 512-byte bulk IN packet per tick.
// src/spidar/README.md, "Protocol".
#pragma once

#include "spidar/frame_preset.h"

#include <array>
#include <cstddef>
#include <cstdint>

namespace haptic::spidar {

inline constexpr uint16_t kVendorId = 0x0CEC;
inline constexpr uint16_t kProductId = 0x0205;        // SH4 amp
inline constexpr uint16_t kProductIdSimple = 0x0203;  // older board, other protocol: not supported
inline constexpr uint8_t kEndpointOut = 0x02;
inline constexpr uint8_t kEndpointIn = 0x86;
inline constexpr std::size_t kPacketBytes = 512;

inline constexpr uint8_t kOpAllData = 0x01;  // OUT byte 0: all-data update
inline constexpr uint8_t kOpSubcode = 0x0E;  // OUT byte 1
inline constexpr double kDaDigitsPerVolt = 415.0;
inline constexpr double kAdVoltsFull = 24.0;  // A/D: 24 V over 4096 digits
inline constexpr double kAdDigits = 4096.0;

using Packet = std::array<uint8_t, kPacketBytes>;
using DaValues = std::array<int16_t, kStrings>;
using EncoderCounts16 = std::array<uint16_t, kStrings>;
using EncoderCounts = std::array<int32_t, kStrings>;

// The fields of an IN packet. Byte offsets (all little-endian): 0-15 DA echo
// (int16), 16-31 encoder counts (uint16), 32-47 A/D (uint16), 48-49 PIO bits.
struct InReport {
  DaValues da_echo{};
  EncoderCounts16 encoder{};
  std::array<uint16_t, kStrings> adc{};
  uint16_t pio = 0;
};

// Fills `out` with an all-data update: 0x01, 0x0E, eight int16 LE DA values,
// zeros after byte 17.
void encode_out(const DaValues &da, Packet *out) noexcept;
// Reads the DA values of an OUT packet. False when the opcodes are not
// 0x01/0x0E (the simulated controller ignores such packets).
bool parse_out(const Packet &out, DaValues *da) noexcept;

// Encodes / decodes the IN layout above; the rest of the packet is zero.
void encode_in(const InReport &report, Packet *in) noexcept;
void parse_in(const Packet &in, InReport *report) noexcept;

// Volts <-> DA digits (415 digits per volt), rounded to nearest and saturated
// to the int16 range.
int16_t volts_to_da(double volts) noexcept;
double da_to_volts(int16_t da) noexcept;
// String tension (N) <-> DA digits through the frame's volts per newton.
int16_t tension_to_da(double tension_n, double volts_per_newton) noexcept;
double da_to_tension(int16_t da, double volts_per_newton) noexcept;
// A/D digits to volts (24 V / 4096).
double adc_to_volts(uint16_t adc) noexcept;

// Extends the controller's 16-bit wrapping encoder counts to 32 bits by
// differencing consecutive samples: a step is taken as the int16 difference,
// so any true motion below 0x8000 pulses between two samples is followed in
// either direction across the wrap at ±0x8000 (README, "Protocol").
class EncoderExtender {
 public:
  // The first sample: counts start at the raw value read as int16.
  void reset(const EncoderCounts16 &raw) noexcept;
  // Takes the next sample, returns the extended counts.
  const EncoderCounts &update(const EncoderCounts16 &raw) noexcept;
  const EncoderCounts &counts() const noexcept { return counts_; }
  bool primed() const noexcept { return primed_; }

 private:
  EncoderCounts16 last_{};
  EncoderCounts counts_{};
  bool primed_ = false;
};

// The DA echo check (src/spidar/README.md, "Protocol"). The SH4 amp echoes
// DA values in bytes 0-15 of its answer. An answer that echoes neither the
// packet just sent nor the one before it is garbage (line noise, another
// device, a confused controller): its encoder counts are not to be trusted,
// and one such packet let into the 16-bit extension would move the pose by up
// to half a metre. Which of the two packets the amp echoes (this one, or the
// one it last applied) is not known, so either is accepted: real hardware must
// not be taken for garbage whenever the tensions change.
class DaEchoCheck {
 public:
  // Forgets the packet before (after a restart nothing was sent before).
  void reset() noexcept { have_previous_ = false; }
  // Whether `echo` answers `sent`, the DA values of the packet just sent.
  bool answers(const DaValues &sent, const DaValues &echo) const noexcept {
    return echo == sent || (have_previous_ && echo == previous_);
  }
  // `sent` went out: it is the packet before for the next exchange.
  void sent(const DaValues &sent) noexcept {
    previous_ = sent;
    have_previous_ = true;
  }

 private:
  DaValues previous_{};
  bool have_previous_ = false;
};

}  // namespace haptic::spidar
