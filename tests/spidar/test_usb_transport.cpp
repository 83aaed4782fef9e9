// The libusb transport against an emulated SH4 amp: umockdev provides the
// sysfs entry and device node of a USB device 0x0CEC:0x0205, and a custom
// "handle-ioctl" handler answers the usbdevfs ioctls libusb issues
// (SUBMITURB / REAPURBNDELAY / DISCARDURB for bulk and control URBs, claim,
// clear halt) with packets from the simulated controller. Runs under
// umockdev-wrapper (see meson.build). Unplug, stalls, busy and timeouts are
// emulated here too.
#include "spidar/device.h"
#include "spidar/servo.h"
#include "spidar/sim_controller.h"
#include "spidar/usb_transport.h"

#include <gtest/gtest.h>
#include <libusb.h>
#include <linux/usbdevice_fs.h>
#include <sys/ioctl.h>
#include <umockdev.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

namespace haptic::spidar {
namespace {

using namespace std::chrono_literals;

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
      const int n = std::min<int>(urb->buffer_length, static_cast<int>(kPacketBytes));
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

class UsbTransportTest : public ::testing::Test {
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

TEST_F(UsbTransportTest, OpensAndExchangesTheRealBytes) {
  std::string error;
  auto t = UsbTransport::open(UsbSelector{}, &error);
  ASSERT_TRUE(t) << error;
  EXPECT_EQ(t->bus(), 1);
  EXPECT_EQ(t->address(), 5);
  EXPECT_EQ(t->serial(), kSerial);
  EXPECT_NE(t->description().find("bus 1 address 5"), std::string::npos) << t->description();
  DaValues da = {100, 200, 300, 400, 500, 600, 700, -800};
  Packet out, in;
  encode_out(da, &out);
  for (int i = 0; i < 50; ++i) ASSERT_EQ(t->exchange(out, &in), TransportStatus::kOk) << i;
  InReport r;
  parse_in(in, &r);
  EXPECT_EQ(r.da_echo, da);
  EXPECT_EQ(dev_.sim.snapshot().exchanges, 50u);
  EXPECT_EQ(dev_.sim.snapshot().da, da);
  EXPECT_EQ(dev_.bulk_out.load(), 50);
  EXPECT_EQ(UsbTransport::list().size(), 1u);
}

TEST_F(UsbTransportTest, AutoPicksTheAttachedController) {
  DeviceRequest req;
  OpenedDevice dev;
  std::string error;
  ASSERT_TRUE(open_device(req, &dev, &error)) << error;
  EXPECT_FALSE(dev.simulated);
  EXPECT_TRUE(dev.warning.empty()) << dev.warning;
  EXPECT_NE(dev.transport->description().find("serial SPG-0042"), std::string::npos);
}

TEST_F(UsbTransportTest, AutoWithUnusableControllerWarnsAndSimulates) {
  dev_.busy = true;
  DeviceRequest req;
  OpenedDevice dev;
  std::string error;
  ASSERT_TRUE(open_device(req, &dev, &error)) << error;
  EXPECT_TRUE(dev.simulated);
  EXPECT_NE(dev.warning.find("in use by another program"), std::string::npos) << dev.warning;
}

TEST_F(UsbTransportTest, ServoRunsOverUsb) {
  std::string error;
  auto t = UsbTransport::open(UsbSelector{}, &error);
  ASSERT_TRUE(t) << error;
  ServoConfig cfg;
  cfg.smoothing_ms = 10;
  cfg.try_realtime = false;
  Servo servo(std::move(t), cfg);
  ASSERT_TRUE(servo.start(&error)) << error;
  const auto end = std::chrono::steady_clock::now() + 600ms;
  while (std::chrono::steady_clock::now() < end) {
    servo.set_target(cv::Vec3d(2, 1, 0), cv::Vec3d(0, 0, 0), Servo::now_ns());
    std::this_thread::sleep_for(20ms);
  }
  const ServoStats s = servo.stats();
  const SimSnapshot sim = dev_.sim.snapshot();
  servo.stop();
  EXPECT_FALSE(servo.failure().has_value());
  EXPECT_GT(s.ticks, 100u);
  // Through umockdev's socket round trips the loop may run slower than 1 kHz.
  RecordProperty("usb_rate_hz", std::to_string(s.rate_hz));
  EXPECT_LT(cv::norm(sim.string_force_n - cv::Vec3d(2, 1, 0)), s.qp_force_residual_n + 0.1);
  const int16_t da_min = tension_to_da(cfg.tension_min_n, cfg.frame.volts_per_newton);
  for (int i = 0; i < kStrings; ++i) EXPECT_EQ(dev_.sim.snapshot().da[i], da_min);
}

TEST_F(UsbTransportTest, SelectsBySerialAndAddress) {
  std::string error;
  UsbSelector by_serial;
  by_serial.serial = kSerial;
  EXPECT_TRUE(UsbTransport::open(by_serial, &error)) << error;
  by_serial.serial = "nope";
  EXPECT_FALSE(UsbTransport::open(by_serial, &error));
  EXPECT_NE(error.find("serial number 'nope'"), std::string::npos) << error;
  UsbSelector by_address;
  by_address.bus = 1;
  by_address.address = 5;
  EXPECT_TRUE(UsbTransport::open(by_address, &error)) << error;
  by_address.address = 6;
  EXPECT_FALSE(UsbTransport::open(by_address, &error));
  EXPECT_NE(error.find("No SPIDAR-G"), std::string::npos) << error;
}

TEST_F(UsbTransportTest, StallIsClearedAndRetried) {
  std::string error;
  auto t = UsbTransport::open(UsbSelector{}, &error);
  ASSERT_TRUE(t) << error;
  const int halts_before = dev_.clear_halts.load();
  dev_.stall_in_once = true;
  Packet out{}, in;
  encode_out(DaValues{}, &out);
  EXPECT_EQ(t->exchange(out, &in), TransportStatus::kOk);
  EXPECT_EQ(t->stalls_cleared(), 1u);
  EXPECT_EQ(dev_.clear_halts.load(), halts_before + 1);
}

TEST_F(UsbTransportTest, TimeoutIsReportedAndRecovers) {
  std::string error;
  auto t = UsbTransport::open(UsbSelector{}, &error, 20);
  ASSERT_TRUE(t) << error;
  Packet out{}, in;
  encode_out(DaValues{}, &out);
  dev_.hold_in = true;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(t->exchange(out, &in), TransportStatus::kTimeout);
  const auto took = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(took, 15ms);
  EXPECT_LT(took, 500ms);
  EXPECT_NE(t->error_message().find("did not answer within 20 ms"), std::string::npos)
      << t->error_message();
  dev_.hold_in = false;
  EXPECT_EQ(t->exchange(out, &in), TransportStatus::kOk);
}

TEST_F(UsbTransportTest, RepeatedTimeoutsFailTheServo) {
  std::string error;
  auto t = UsbTransport::open(UsbSelector{}, &error, 5);
  ASSERT_TRUE(t) << error;
  ServoConfig cfg;
  cfg.try_realtime = false;
  cfg.max_consecutive_errors = 10;
  Servo servo(std::move(t), cfg);
  ASSERT_TRUE(servo.start(&error)) << error;
  std::this_thread::sleep_for(50ms);
  dev_.hold_in = true;
  for (int i = 0; i < 200 && servo.running(); ++i) std::this_thread::sleep_for(10ms);
  EXPECT_FALSE(servo.running());
  ASSERT_TRUE(servo.failure().has_value());
  EXPECT_NE(servo.failure()->find("stopped answering"), std::string::npos) << *servo.failure();
  EXPECT_NE(servo.failure()->find("amplifier is powered"), std::string::npos) << *servo.failure();
  dev_.hold_in = false;
  servo.stop();
}

TEST_F(UsbTransportTest, BusyInterfaceSaysAnotherProgramHasIt) {
  dev_.busy = true;
  std::string error;
  EXPECT_FALSE(UsbTransport::open(UsbSelector{}, &error));
  EXPECT_NE(error.find("in use by another program"), std::string::npos) << error;
}

TEST_F(UsbTransportTest, UnplugIsDetected) {
  std::string error;
  auto t = UsbTransport::open(UsbSelector{}, &error);
  ASSERT_TRUE(t) << error;
  ServoConfig cfg;
  cfg.try_realtime = false;
  Servo servo(std::move(t), cfg);
  ASSERT_TRUE(servo.start(&error)) << error;
  std::this_thread::sleep_for(50ms);
  unplug();
  for (int i = 0; i < 200 && servo.running(); ++i) std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(servo.running()) << servo.stats().ticks << " ticks, "
                                << servo.stats().transport_errors << " errors, "
                                << dev_.sim.snapshot().exchanges << " sim exchanges";
  ASSERT_TRUE(servo.failure().has_value());
  EXPECT_NE(servo.failure()->find("unplugged"), std::string::npos) << *servo.failure();
  servo.stop();
  remove_device();
  EXPECT_FALSE(UsbTransport::open(UsbSelector{}, &error));
  EXPECT_NE(error.find("No SPIDAR-G"), std::string::npos) << error;
}

TEST(UsbErrorSentence, SaysWhatToDo) {
  EXPECT_NE(usb_error_sentence(LIBUSB_ERROR_ACCESS).find("70-spidar.rules"), std::string::npos);
  EXPECT_NE(usb_error_sentence(LIBUSB_ERROR_ACCESS).find("root"), std::string::npos);
  EXPECT_NE(usb_error_sentence(LIBUSB_ERROR_BUSY).find("another program"), std::string::npos);
  EXPECT_NE(usb_error_sentence(LIBUSB_ERROR_NO_DEVICE).find("reconnect"), std::string::npos);
  EXPECT_NE(usb_error_sentence(LIBUSB_ERROR_TIMEOUT, 7).find("7 ms"), std::string::npos);
  EXPECT_NE(usb_error_sentence(LIBUSB_ERROR_NOT_FOUND).find("0cec:0205"), std::string::npos);
}

}  // namespace
}  // namespace haptic::spidar
