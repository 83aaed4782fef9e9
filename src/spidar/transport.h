// The link to a SPIDAR-G controller: per servo tick, one 512-byte OUT packet
// is written and one 512-byte IN packet read (src/spidar/README.md,
// "Protocol"). Implemented by the libusb transport and the simulated controller.
#pragma once

#include "spidar/protocol.h"

#include <string>

namespace haptic::spidar {

enum class TransportStatus {
  kOk,
  kTimeout,   // the controller did not answer within the transfer timeout
  kNoDevice,  // the controller is gone (unplugged, powered off)
  kIoError,   // any other transfer failure (stall that would not clear, overflow, ...)
};

const char *transport_status_name(TransportStatus s) noexcept;

class Transport {
 public:
  virtual ~Transport() = default;
  // Writes `out`, then reads one IN packet into *in. Called from the servo
  // thread at the servo rate: must not allocate or take locks shared with the
  // streaming thread.
  virtual TransportStatus exchange(const Packet &out, Packet *in) noexcept = 0;
  // Recovers the pipes after errors (README, "Protocol": reset).
  virtual void reset() noexcept {}
  // A sentence a user can act on that explains the last failed exchange.
  virtual std::string error_message() const = 0;
  // What is on the other end, for logs ("SPIDAR-G on USB bus 1 address 4").
  virtual std::string description() const = 0;
};

inline const char *transport_status_name(TransportStatus s) noexcept {
  switch (s) {
    case TransportStatus::kOk:
      return "ok";
    case TransportStatus::kTimeout:
      return "timeout";
    case TransportStatus::kNoDevice:
      return "no device";
    case TransportStatus::kIoError:
      return "I/O error";
  }
  return "unknown";
}

}  // namespace haptic::spidar
