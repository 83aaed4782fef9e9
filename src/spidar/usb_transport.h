// The libusb transport to a SPIDAR-G SH4 amp (USB 0x0CEC:0x0205): finds the
// device by VID/PID (and optionally bus/address or serial number), claims
// interface 0, and per tick writes one 512-byte bulk OUT packet to endpoint
// 0x02 and reads one 512-byte bulk IN packet from 0x86 with short timeouts.
// Stalls are cleared and retried once; errors become sentences a user can
// act on (src/spidar/README.md, "Linux access").
#pragma once

#include "spidar/transport.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct libusb_context;
struct libusb_device_handle;

namespace haptic::spidar {

struct UsbSelector {
  uint16_t vendor_id = kVendorId;
  uint16_t product_id = kProductId;
  int bus = -1;        // USB bus number, -1: any
  int address = -1;    // device address on that bus, -1: any
  std::string serial;  // iSerialNumber, empty: any
};

struct UsbDeviceInfo {
  int bus = 0;
  int address = 0;
  uint16_t vendor_id = 0;
  uint16_t product_id = 0;
  std::string serial;  // empty when it cannot be read (no permission)
};

// A sentence for a libusb error code that says what to do about it
// (ACCESS: udev rule or root; BUSY: another program; NO_DEVICE: replug; ...).
std::string usb_error_sentence(int libusb_error, unsigned timeout_ms = 10);

class UsbTransport final : public Transport {
 public:
  static constexpr unsigned kDefaultTimeoutMs = 10;

  // Opens the first device matching `sel`. nullptr with a sentence in *error
  // when none matches or it cannot be opened or claimed.
  static std::unique_ptr<UsbTransport> open(const UsbSelector &sel, std::string *error,
                                            unsigned timeout_ms = kDefaultTimeoutMs);
  // SPIDAR-G controllers attached now (both the SH4 amp and the older board,
  // so that a user with the unsupported 0x0203 board can be told so).
  static std::vector<UsbDeviceInfo> list(std::string *error = nullptr);

  ~UsbTransport() override;
  UsbTransport(const UsbTransport &) = delete;
  UsbTransport &operator=(const UsbTransport &) = delete;

  // libusb's synchronous bulk transfers allocate a small transfer object per
  // call inside libusb; nothing else allocates here.
  TransportStatus exchange(const Packet &out, Packet *in) noexcept override;
  void reset() noexcept override;  // clears halt on both endpoints
  std::string error_message() const override;
  std::string description() const override;

  uint64_t stalls_cleared() const noexcept { return stalls_cleared_.load(); }
  int bus() const noexcept { return bus_; }
  int address() const noexcept { return address_; }
  const std::string &serial() const noexcept { return serial_; }

 private:
  UsbTransport() = default;

  libusb_context *ctx_ = nullptr;
  libusb_device_handle *handle_ = nullptr;
  unsigned timeout_ms_ = kDefaultTimeoutMs;
  int bus_ = 0;
  int address_ = 0;
  std::string serial_;
  std::atomic<int> last_error_{0};
  std::atomic<int> short_reads_{0};
  std::atomic<uint64_t> stalls_cleared_{0};
};

}  // namespace haptic::spidar
