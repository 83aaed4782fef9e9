#include "spidar/usb_transport.h"

#include <libusb.h>
#include <unistd.h>

#include <sstream>

namespace haptic::spidar {
namespace {

constexpr int kInterface = 0;
// An IN report must reach the PIO bits (bytes 48-49).
constexpr int kMinInBytes = 50;

std::string where(int bus, int address) {
  std::ostringstream s;
  s << "USB 0x0CEC:0x0205 on bus " << bus << " address " << address;
  return s.str();
}

TransportStatus status_of(int r) noexcept {
  switch (r) {
    case LIBUSB_SUCCESS:
      return TransportStatus::kOk;
    case LIBUSB_ERROR_TIMEOUT:
      return TransportStatus::kTimeout;
    case LIBUSB_ERROR_NO_DEVICE:
      return TransportStatus::kNoDevice;
    default:
      return TransportStatus::kIoError;
  }
}

std::string read_serial(libusb_device_handle *h, const libusb_device_descriptor &d) {
  if (d.iSerialNumber == 0) return {};
  unsigned char buf[128];
  const int n = libusb_get_string_descriptor_ascii(h, d.iSerialNumber, buf, sizeof buf);
  return n > 0 ? std::string(reinterpret_cast<char *>(buf), static_cast<std::size_t>(n))
               : std::string();
}

std::string init_failure(int r) {
  std::string m =
      std::string("Cannot use USB on this machine (libusb: ") + libusb_error_name(r) + ")";
  if (access("/dev/bus/usb", F_OK) != 0)
    m += ": /dev/bus/usb is missing, as in a container or VM without USB access, so no SPIDAR-G "
         "can be reached; pass the device through or use the simulated device.";
  else
    m += ": check that usbfs is mounted at /dev/bus/usb, or use the simulated device.";
  return m;
}

}  // namespace

std::string usb_error_sentence(int e, unsigned timeout_ms) {
  switch (e) {
    case LIBUSB_SUCCESS:
      return "The SPIDAR-G works.";
    case LIBUSB_ERROR_ACCESS:
      return "Permission denied on the SPIDAR-G USB device: install the udev rule 70-spidar.rules "
             "(copy it to /etc/udev/rules.d/, run 'sudo udevadm control --reload-rules && sudo "
             "udevadm trigger', then replug the device) or run as root.";
    case LIBUSB_ERROR_BUSY:
      return "The SPIDAR-G is in use by another program (its USB interface is claimed): close "
             "the other program (another pipeline, a Springhead application) and try again.";
    case LIBUSB_ERROR_NO_DEVICE:
      return "The SPIDAR-G was unplugged or lost power: reconnect it and restart the pipeline.";
    case LIBUSB_ERROR_NOT_FOUND:
      return "No SPIDAR-G (USB 0x0CEC:0x0205) is connected: plug it in, check with 'lsusb -d "
             "0cec:0205', or use the simulated device.";
    case LIBUSB_ERROR_TIMEOUT: {
      std::ostringstream s;
      s << "The SPIDAR-G did not answer within " << timeout_ms
        << " ms: check that its amplifier is powered and the USB cable is seated.";
      return s.str();
    }
    case LIBUSB_ERROR_PIPE:
      return "The SPIDAR-G rejected a transfer (endpoint stalled) and clearing it did not help: "
             "replug the device.";
    case LIBUSB_ERROR_OVERFLOW:
      return "The SPIDAR-G sent more data than a 512-byte packet: is this really an SH4 amp "
             "(0x0CEC:0x0205)?";
    default:
      return std::string("USB error talking to the SPIDAR-G (") + libusb_error_name(e) +
             "): replug the device; if it persists, check 'dmesg' for USB errors.";
  }
}

std::vector<UsbDeviceInfo> UsbTransport::list(std::string *error) {
  std::vector<UsbDeviceInfo> found;
  libusb_context *ctx = nullptr;
  const int r = libusb_init(&ctx);
  if (r != 0) {
    if (error) *error = init_failure(r);
    return found;
  }
  libusb_device **devs = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &devs);
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d;
    if (libusb_get_device_descriptor(devs[i], &d) != 0 || d.idVendor != kVendorId) continue;
    if (d.idProduct != kProductId && d.idProduct != kProductIdSimple) continue;
    UsbDeviceInfo info;
    info.bus = libusb_get_bus_number(devs[i]);
    info.address = libusb_get_device_address(devs[i]);
    info.vendor_id = d.idVendor;
    info.product_id = d.idProduct;
    libusb_device_handle *h = nullptr;
    if (libusb_open(devs[i], &h) == 0) {
      info.serial = read_serial(h, d);
      libusb_close(h);
    }
    found.push_back(info);
  }
  if (n >= 0) libusb_free_device_list(devs, 1);
  libusb_exit(ctx);
  return found;
}

std::unique_ptr<UsbTransport> UsbTransport::open(const UsbSelector &sel, std::string *error,
                                                 unsigned timeout_ms) {
  auto say = [&](const std::string &m) -> std::unique_ptr<UsbTransport> {
    if (error) *error = m;
    return nullptr;
  };
  std::unique_ptr<UsbTransport> t(new UsbTransport());
  t->timeout_ms_ = timeout_ms;
  int r = libusb_init(&t->ctx_);
  if (r != 0) {
    t->ctx_ = nullptr;
    return say(init_failure(r));
  }
  libusb_device **devs = nullptr;
  const ssize_t n = libusb_get_device_list(t->ctx_, &devs);
  if (n < 0) return say(usb_error_sentence(static_cast<int>(n), timeout_ms));
  int last_failure = LIBUSB_ERROR_NOT_FOUND;
  bool saw_simple_board = false;
  std::string failure_where;
  for (ssize_t i = 0; i < n && !t->handle_; ++i) {
    libusb_device_descriptor d;
    if (libusb_get_device_descriptor(devs[i], &d) != 0 || d.idVendor != sel.vendor_id) continue;
    if (d.idVendor == kVendorId && d.idProduct == kProductIdSimple) saw_simple_board = true;
    if (d.idProduct != sel.product_id) continue;
    const int bus = libusb_get_bus_number(devs[i]);
    const int address = libusb_get_device_address(devs[i]);
    if ((sel.bus >= 0 && bus != sel.bus) || (sel.address >= 0 && address != sel.address)) continue;
    libusb_device_handle *h = nullptr;
    r = libusb_open(devs[i], &h);
    if (r != 0) {
      last_failure = r;
      failure_where = where(bus, address);
      continue;
    }
    const std::string serial = read_serial(h, d);
    if (!sel.serial.empty() && serial != sel.serial) {
      libusb_close(h);
      continue;
    }
    r = libusb_claim_interface(h, kInterface);
    if (r != 0) {
      last_failure = r;
      failure_where = where(bus, address);
      libusb_close(h);
      continue;
    }
    t->handle_ = h;
    t->bus_ = bus;
    t->address_ = address;
    t->serial_ = serial;
  }
  libusb_free_device_list(devs, 1);
  if (!t->handle_) {
    std::string m = usb_error_sentence(last_failure, timeout_ms);
    if (!failure_where.empty()) m = "(" + failure_where + ") " + m;
    if (last_failure == LIBUSB_ERROR_NOT_FOUND) {
      std::ostringstream s;
      // Name only what was asked: usb-bus=3 alone is "on bus 3", no address.
      std::string place;
      if (sel.bus >= 0) place += " on bus " + std::to_string(sel.bus);
      if (sel.address >= 0) place += " at address " + std::to_string(sel.address);
      if (!sel.serial.empty())
        s << " None" << place << " has serial number '" << sel.serial << "'.";
      else if (!place.empty())
        s << " None is" << place << ".";
      if (saw_simple_board)
        s << " An older SPIDAR 'Simple' board (0x0CEC:0x0203) is attached; it speaks another "
             "protocol and is not supported.";
      m += s.str();
    }
    return say(m);
  }
  // Start from clean pipes (src/spidar/README.md, "Protocol": reset).
  t->reset();
  return t;
}

UsbTransport::~UsbTransport() {
  if (handle_) {
    libusb_release_interface(handle_, kInterface);
    libusb_close(handle_);
  }
  if (ctx_) libusb_exit(ctx_);
}

TransportStatus UsbTransport::exchange(const Packet &out, Packet *in) noexcept {
  int done = 0;
  // libusb takes a non-const buffer for both directions; OUT data is only read.
  auto *out_bytes = const_cast<unsigned char *>(out.data());
  int r = libusb_bulk_transfer(handle_, kEndpointOut, out_bytes, static_cast<int>(kPacketBytes),
                               &done, timeout_ms_);
  if (r == LIBUSB_ERROR_PIPE && libusb_clear_halt(handle_, kEndpointOut) == 0) {
    stalls_cleared_.fetch_add(1, std::memory_order_relaxed);
    r = libusb_bulk_transfer(handle_, kEndpointOut, out_bytes, static_cast<int>(kPacketBytes),
                             &done, timeout_ms_);
  }
  if (r != 0) {
    last_error_.store(r, std::memory_order_relaxed);
    return status_of(r);
  }
  done = 0;
  r = libusb_bulk_transfer(handle_, kEndpointIn, in->data(), static_cast<int>(kPacketBytes), &done,
                           timeout_ms_);
  if (r == LIBUSB_ERROR_PIPE && libusb_clear_halt(handle_, kEndpointIn) == 0) {
    stalls_cleared_.fetch_add(1, std::memory_order_relaxed);
    r = libusb_bulk_transfer(handle_, kEndpointIn, in->data(), static_cast<int>(kPacketBytes),
                             &done, timeout_ms_);
  }
  if (r != 0) {
    last_error_.store(r, std::memory_order_relaxed);
    return status_of(r);
  }
  if (done < kMinInBytes) {
    short_reads_.fetch_add(1, std::memory_order_relaxed);
    last_error_.store(LIBUSB_ERROR_IO, std::memory_order_relaxed);
    return TransportStatus::kIoError;
  }
  for (std::size_t i = static_cast<std::size_t>(done); i < kPacketBytes; ++i) (*in)[i] = 0;
  return TransportStatus::kOk;
}

void UsbTransport::reset() noexcept {
  if (!handle_) return;
  libusb_clear_halt(handle_, kEndpointOut);
  libusb_clear_halt(handle_, kEndpointIn);
}

std::string UsbTransport::error_message() const {
  const int e = last_error_.load();
  if (e == LIBUSB_ERROR_IO && short_reads_.load() > 0)
    return "The SPIDAR-G sent a short IN packet (under 50 bytes): is this really an SH4 amp "
           "(0x0CEC:0x0205)? Replug it.";
  return usb_error_sentence(e, timeout_ms_);
}

std::string UsbTransport::description() const {
  std::string d = "SPIDAR-G SH4 amp on " + where(bus_, address_);
  if (!serial_.empty()) d += ", serial " + serial_;
  return d;
}

}  // namespace haptic::spidar
