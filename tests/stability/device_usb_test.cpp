// Stability catalogue, device room, the case only a USB transfer can make:
// short IN packets, from the libusb transport against a
// umockdev-emulated SH4 amp (tests/common/fake_sh4_usb.h), with its knob that
// cuts IN transfers short. Runs under umockdev-wrapper (see meson.build).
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
#include <cmath>
#include <cstddef>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

namespace haptic::spidar {
namespace {

using namespace std::chrono_literals;

using FakeSh4 = fake_sh4::FakeSh4;
class Device : public fake_sh4::FakeSh4UsbTest {};

// Every 10th IN transfer cut to 20 bytes (the encoder counts missing): the
// servo rides them out as failed exchanges, the reported grip stays the true
// one; every transfer short: the servo stops with a sentence that says what
// arrived and what to do.
TEST_F(Device, ShortInPackets) {
  std::string error;
  auto t = UsbTransport::open(UsbSelector{}, &error);
  ASSERT_TRUE(t) << error;
  ServoConfig cfg;
  cfg.try_realtime = false;
  cfg.max_consecutive_errors = 20;
  Servo servo(std::move(t), cfg);
  ASSERT_TRUE(servo.start(&error)) << error;
  dev_.short_in_every = 10;
  dev_.short_in_bytes = 20;
  double worst = 0;
  const auto end = std::chrono::steady_clock::now() + 600ms;
  while (std::chrono::steady_clock::now() < end) {
    servo.set_target(cv::Vec3d(2, 1, 0), cv::Vec3d(0, 0, 0), Servo::now_ns());
    const GripState g = servo.grip();
    const SimSnapshot sim = dev_.sim.snapshot();
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(std::isfinite(g.position_m[i]));
    worst = std::max(worst, cv::norm(g.position_m - sim.grip.position_m));
    for (double v : servo.stats().tension_n) {
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, cfg.tension_max_n);
    }
    std::this_thread::sleep_for(10ms);
  }
  const ServoStats s = servo.stats();
  EXPECT_TRUE(servo.running());
  EXPECT_FALSE(servo.failure().has_value()) << *servo.failure();
  EXPECT_GT(dev_.short_sent.load(), 5) << "the case is not exercised";
  EXPECT_GE(s.transport_errors, static_cast<uint64_t>(dev_.short_sent.load()) - 1);
  EXPECT_LT(worst, 5e-4) << "short packets moved the reported grip";
  dev_.short_in_every = 1;
  for (int i = 0; i < 400 && servo.running(); ++i) std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(servo.running());
  ASSERT_TRUE(servo.failure().has_value());
  EXPECT_NE(servo.failure()->find("short IN packet"), std::string::npos) << *servo.failure();
  EXPECT_NE(servo.failure()->find("Replug"), std::string::npos) << *servo.failure();
  servo.stop();
}

}  // namespace
}  // namespace haptic::spidar
