// An SH4 amp (USB 0x0CEC:0x0205) emulated under umockdev for the libusb
// transport's tests: umockdev provides the sysfs entry and the device node, and
// a "handle-ioctl" handler answers the usbdevfs ioctls libusb issues
// (SUBMITURB / REAPURBNDELAY / DISCARDURB for bulk and control URBs, claim,
// clear halt) with packets from the simulated controller. Knobs emulate
// unplug, stalls, a busy interface, timeouts and short IN transfers.
// Include in one test source; run it under umockdev-wrapper.
#pragma once

#include "spidar/sim_controller.h"

#include <gtest/gtest.h>
#include <libusb.h>
#include <linux/usbdevice_fs.h>
#include <sys/ioctl.h>
#include <umockdev.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <deque>
#include <mutex>
#include <string>

namespace haptic::spidar::fake_sh4 {

// Descriptors as sysfs shows them (bus-endian): device, one configuration
// with one vendor-specific interface and bulk endpoints 0x02 OUT / 0x86 IN of
// 512 bytes (USB 2.0 high speed).
constexpr const char *kDevice = R"(P: /devices/pci0000:00/0000:00:14.0/usb1/1-3
N: bus/usb/001/005
E: SUBSYSTEM=usb
E: DEVTYPE=usb_device
E: DEVNAME=/dev/bus/usb/001/005
E: BUSNUM=001
E: DEVNUM=005
E: PRODUCT=cec/205/100
A: busnum=1
A: devnum=5
A: speed=480
A: idVendor=0cec
A: idProduct=0205
A: serial=SPG-0042
A: bConfigurationValue=1
H: descriptors=12010002FF000040EC0C050200010102030109022000010100C0FA0904000002FF0000000705020200020007058602000200
)";
constexpr const char *kDevNode = "/dev/bus/usb/001/005";
constexpr const char *kSerial = "SPG-0042";

// The emulated controller behind the device node.
struct FakeSh4 {
  SimController sim;
  std::mutex mutex;
  std::deque<gulong> reapable;  // client addresses of completed URBs
  gulong held_in = 0;           // an IN URB left unanswered (timeout emulation)
  Packet last_out{};
  std::atomic<bool> unplugged{false};
  std::atomic<bool> stall_in_once{false};
  std::atomic<bool> hold_in{false};
  std::atomic<bool> busy{false};
  std::atomic<int> short_in_bytes{0};  // > 0: IN URBs carry only this many bytes
  std::atomic<int> short_in_every{1};  // ... on every n-th IN URB
  std::atomic<int> short_sent{0};
  int in_count = 0;
  std::atomic<int> clear_halts{0};
  std::atomic<int> bulk_out{0};
  std::atomic<int> bulk_in{0};

  FakeSh4() : sim(sim_config()) {}
  static SimConfig sim_config() {
    SimConfig c;
    c.hand_stiffness_n_m = 2000;
    c.hand_damping_n_s_m = 20;
    return c;
  }
};

// String descriptor `index` (0: language IDs) for a GET_DESCRIPTOR control URB.
int string_descriptor(int index, uint8_t *out, int max) {
  uint8_t d[64];
  int n = 0;
  if (index == 0) {
    const uint8_t langs[] = {4, 3, 0x09, 0x04};
    std::memcpy(d, langs, sizeof langs);
    n = sizeof langs;
  } else {
    const char *s = index == 1 ? "Tokyo Tech" : index == 2 ? "SPIDAR-G SH4 amp" : kSerial;
    const int len = static_cast<int>(std::strlen(s));
    d[0] = static_cast<uint8_t>(2 + 2 * len);
    d[1] = 3;
    for (int i = 0; i < len; ++i) {
      d[2 + 2 * i] = static_cast<uint8_t>(s[i]);
      d[3 + 2 * i] = 0;
    }
    n = 2 + 2 * len;
  }
  n = std::min(n, max);
  std::memcpy(out, d, static_cast<std::size_t>(n));
  return n;
}

void complete(UMockdevIoctlClient *client, long result, int err) {
  umockdev_ioctl_client_complete(client, result, err);
}

// SUBMITURB: the URB struct and its buffer are copied from the client
// (resolve), answered, and copied back when the ioctl completes; the URB's
// client address is queued for the next REAPURBNDELAY.
void submit_urb(FakeSh4 *dev, UMockdevIoctlClient *client, UMockdevIoctlData *arg) {
  UMockdevIoctlData *urb_data = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), nullptr);
  if (!urb_data) return complete(client, -1, EFAULT);
  auto *urb = reinterpret_cast<usbdevfs_urb *>(urb_data->data);
  UMockdevIoctlData *buf = nullptr;
  if (urb->buffer_length > 0)
    buf = umockdev_ioctl_data_resolve(urb_data, offsetof(usbdevfs_urb, buffer),
                                      static_cast<gsize>(urb->buffer_length), nullptr);
  uint8_t *bytes = buf ? buf->data : nullptr;
  bool queue = true;
  urb->status = 0;
  urb->actual_length = 0;
  if (urb->type == USBDEVFS_URB_TYPE_CONTROL && bytes && urb->buffer_length >= 8) {
    const int request_type = bytes[0], request = bytes[1];
    const int value = bytes[2] | (bytes[3] << 8);
    const int length = bytes[6] | (bytes[7] << 8);
    if (request_type == 0x80 && request == 6 && (value >> 8) == 3)  // GET_DESCRIPTOR string
      urb->actual_length =
          string_descriptor(value & 0xFF, bytes + 8, std::min(length, urb->buffer_length - 8));
    else
      urb->status = -EPIPE;  // the device stalls requests it does not know
  } else if (urb->type == USBDEVFS_URB_TYPE_BULK && urb->endpoint == kEndpointOut && bytes) {
    std::lock_guard<std::mutex> lock(dev->mutex);
    const int n = std::min<int>(urb->buffer_length, static_cast<int>(kPacketBytes));
    dev->last_out.fill(0);
    std::memcpy(dev->last_out.data(), bytes, static_cast<std::size_t>(n));
    urb->actual_length = urb->buffer_length;
    ++dev->bulk_out;
  } else if (urb->type == USBDEVFS_URB_TYPE_BULK && urb->endpoint == kEndpointIn && bytes) {
    if (dev->stall_in_once.exchange(false)) {
      urb->status = -EPIPE;
    } else if (dev->hold_in.load()) {
      std::lock_guard<std::mutex> lock(dev->mutex);
      dev->held_in = urb_data->client_addr;
      queue = false;
    } else {
      Packet out, in;
      {
        std::lock_guard<std::mutex> lock(dev->mutex);
        out = dev->last_out;
      }
      dev->sim.exchange(out, &in);
      int n = std::min<int>(urb->buffer_length, static_cast<int>(kPacketBytes));
      const int short_bytes = dev->short_in_bytes.load();
      if (short_bytes > 0 && ++dev->in_count % std::max(1, dev->short_in_every.load()) == 0) {
        n = std::min(n, short_bytes);
        ++dev->short_sent;
      }
      std::memcpy(bytes, in.data(), static_cast<std::size_t>(n));
      urb->actual_length = n;
      ++dev->bulk_in;
    }
  } else {
    urb->status = -EPIPE;
  }
  if (queue) {
    std::lock_guard<std::mutex> lock(dev->mutex);
    dev->reapable.push_back(urb_data->client_addr);
  }
  complete(client, 0, 0);
  if (buf) g_object_unref(buf);
  g_object_unref(urb_data);
}

// REAPURB(NDELAY): writes the address of a completed URB into the client's
// pointer, or EAGAIN when none is ready.
void reap_urb(FakeSh4 *dev, UMockdevIoctlClient *client, UMockdevIoctlData *arg) {
  gulong addr = 0;
  {
    std::lock_guard<std::mutex> lock(dev->mutex);
    if (!dev->reapable.empty()) {
      addr = dev->reapable.front();
      dev->reapable.pop_front();
    }
  }
  if (addr == 0) return complete(client, -1, EAGAIN);
  UMockdevIoctlData *ptr = umockdev_ioctl_data_resolve(arg, 0, sizeof(void *), nullptr);
  if (!ptr) return complete(client, -1, EFAULT);
  std::memcpy(ptr->data, &addr, sizeof addr);
  complete(client, 0, 0);
  g_object_unref(ptr);
}

// DISCARDURB (libusb cancels a timed-out transfer): the held URB completes
// with -ENOENT, as the kernel does for a killed URB.
void discard_urb(FakeSh4 *dev, UMockdevIoctlClient *client, UMockdevIoctlData *arg) {
  gulong addr = 0;
  std::memcpy(&addr, arg->data, sizeof addr);
  {
    std::lock_guard<std::mutex> lock(dev->mutex);
    if (addr == 0 || addr != dev->held_in) return complete(client, -1, EINVAL);
    dev->held_in = 0;
  }
  UMockdevIoctlData *urb_data = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), nullptr);
  if (!urb_data) return complete(client, -1, EFAULT);
  auto *urb = reinterpret_cast<usbdevfs_urb *>(urb_data->data);
  urb->status = -ENOENT;
  urb->actual_length = 0;
  {
    std::lock_guard<std::mutex> lock(dev->mutex);
    dev->reapable.push_back(addr);
  }
  complete(client, 0, 0);
  g_object_unref(urb_data);
}

gboolean on_ioctl(UMockdevIoctlBase *, UMockdevIoctlClient *client, gpointer user_data) {
  auto *dev = static_cast<FakeSh4 *>(user_data);
  const gulong request = umockdev_ioctl_client_get_request(client);
  UMockdevIoctlData *arg = umockdev_ioctl_client_get_arg(client);
  // Unplugged: like the kernel, URBs that completed before stay reapable and
  // everything else fails with ENODEV. (The kernel also flags POLLERR on the
  // descriptor, which umockdev cannot; libusb relies on it only for URBs
  // still in flight, which this emulation never has at unplug.)
  if (dev->unplugged.load()) {
    bool reapable = false;
    {
      std::lock_guard<std::mutex> lock(dev->mutex);
      reapable = !dev->reapable.empty();
    }
    if (reapable && (request == USBDEVFS_REAPURB || request == USBDEVFS_REAPURBNDELAY))
      reap_urb(dev, client, arg);
    else
      complete(client, -1, ENODEV);
    return TRUE;
  }
  switch (request) {
    case USBDEVFS_SUBMITURB:
      submit_urb(dev, client, arg);
      break;
    case USBDEVFS_REAPURB:
    case USBDEVFS_REAPURBNDELAY:
      reap_urb(dev, client, arg);
      break;
    case USBDEVFS_DISCARDURB:
      discard_urb(dev, client, arg);
      break;
    case USBDEVFS_CLAIMINTERFACE:
      complete(client, dev->busy.load() ? -1 : 0, dev->busy.load() ? EBUSY : 0);
      break;
    case USBDEVFS_RELEASEINTERFACE:
      complete(client, 0, 0);
      break;
    case USBDEVFS_CLEAR_HALT:
      ++dev->clear_halts;
      complete(client, 0, 0);
      break;
    default:
      complete(client, -1, ENOTTY);  // GET_CAPABILITIES and the rest: not here
      break;
  }
  return TRUE;
}

class FakeSh4UsbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // The testbed first, then ask whether the preload library is active.
    testbed_ = umockdev_testbed_new();
    if (!umockdev_in_mock_environment()) GTEST_SKIP() << "not under umockdev-wrapper";
    GError *error = nullptr;
    ASSERT_TRUE(umockdev_testbed_add_from_string(testbed_, kDevice, &error))
        << (error ? error->message : "");
    syspath_ = "/sys/devices/pci0000:00/0000:00:14.0/usb1/1-3";
    handler_ = umockdev_ioctl_base_new();
    g_signal_connect(handler_, "handle-ioctl", G_CALLBACK(on_ioctl), &dev_);
    ASSERT_TRUE(umockdev_testbed_attach_ioctl(testbed_, kDevNode, handler_, &error))
        << (error ? error->message : "");
  }
  void TearDown() override {
    if (handler_) {
      umockdev_testbed_detach_ioctl(testbed_, kDevNode, nullptr);
      g_object_unref(handler_);
    }
    if (testbed_) g_object_unref(testbed_);
  }
  // As the kernel does on unplug: open file descriptors answer ENODEV at
  // once; the sysfs entry goes away (after the servo has seen ENODEV: removing
  // it under an open descriptor makes umockdev's emulated ioctls block).
  void unplug() { dev_.unplugged = true; }
  void remove_device() { umockdev_testbed_remove_device(testbed_, syspath_.c_str()); }

  UMockdevTestbed *testbed_ = nullptr;
  UMockdevIoctlBase *handler_ = nullptr;
  std::string syspath_;
  FakeSh4 dev_;
};

}  // namespace haptic::spidar::fake_sh4
