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

#include "fake_sh4_usb.h"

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

using fake_sh4::kDevNode;
using fake_sh4::kSerial;
using FakeSh4 = fake_sh4::FakeSh4;
class UsbTransportTest : public fake_sh4::FakeSh4UsbTest {};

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

TEST_F(UsbTransportTest, NoMatchNamesOnlyWhatWasAsked) {
  std::string error;
  UsbSelector sel;
  sel.bus = 3;  // spidarsink device=usb usb-bus=3
  EXPECT_FALSE(UsbTransport::open(sel, &error));
  EXPECT_NE(error.find("None is on bus 3."), std::string::npos) << error;
  EXPECT_EQ(error.find("address"), std::string::npos) << error;
  EXPECT_EQ(error.find("-1"), std::string::npos) << error;
  EXPECT_EQ(error.find("serial"), std::string::npos) << error;

  sel = UsbSelector{};
  sel.address = 9;
  EXPECT_FALSE(UsbTransport::open(sel, &error));
  EXPECT_NE(error.find("None is at address 9."), std::string::npos) << error;
  EXPECT_EQ(error.find("bus -1"), std::string::npos) << error;

  sel.bus = 1;
  EXPECT_FALSE(UsbTransport::open(sel, &error));
  EXPECT_NE(error.find("None is on bus 1 at address 9."), std::string::npos) << error;

  sel.address = -1;
  sel.serial = "SPG-0099";
  EXPECT_FALSE(UsbTransport::open(sel, &error));
  EXPECT_NE(error.find("None on bus 1 has serial number 'SPG-0099'."), std::string::npos) << error;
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
