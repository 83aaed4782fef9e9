// device=auto|usb|sim selection. This machine has no SH4 amp (often no USB
// at all), so auto must fall back to the simulation with one warning and
// usb must fail with a sentence a user can act on. (auto picking a real
// controller is tested against the umockdev device in test_usb_transport.)
#include "spidar/device.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

namespace haptic::spidar {
namespace {

TEST(Device, Names) {
  EXPECT_EQ(device_kind_by_name("AUTO"), DeviceKind::kAuto);
  EXPECT_EQ(device_kind_by_name("usb"), DeviceKind::kUsb);
  EXPECT_EQ(device_kind_by_name("sim"), DeviceKind::kSim);
  EXPECT_FALSE(device_kind_by_name("record").has_value());
  EXPECT_STREQ(device_kind_name(DeviceKind::kSim), "sim");
}

TEST(Device, SimWithHandPath) {
  const std::string path = ::testing::TempDir() + "device_hand.csv";
  {
    std::ofstream f(path);
    f << "t_s,x_m,y_m,z_m\n0,0.01,0,0\n1,0.01,0.01,0\n";
  }
  DeviceRequest req;
  req.kind = DeviceKind::kSim;
  req.sim_hand_path = path;
  OpenedDevice dev;
  std::string error;
  ASSERT_TRUE(open_device(req, &dev, &error)) << error;
  EXPECT_TRUE(dev.simulated);
  ASSERT_NE(dev.sim, nullptr);
  EXPECT_NEAR(dev.sim->snapshot().grip.position_m[0], 0.01, 1e-12);  // starts where the path does
  EXPECT_TRUE(dev.warning.empty());
  req.sim_hand_path = path + ".missing";
  EXPECT_FALSE(open_device(req, &dev, &error));
  EXPECT_NE(error.find("hand path"), std::string::npos) << error;
  std::remove(path.c_str());
}

TEST(Device, UsbWithoutControllerFailsClearly) {
  if (!UsbTransport::list().empty()) GTEST_SKIP() << "a SPIDAR-G is attached";
  DeviceRequest req;
  req.kind = DeviceKind::kUsb;
  OpenedDevice dev;
  std::string error;
  EXPECT_FALSE(open_device(req, &dev, &error));
  EXPECT_TRUE(error.find("No SPIDAR-G") != std::string::npos ||
              error.find("Cannot use USB on this machine") != std::string::npos)
      << error;
  EXPECT_NE(error.find("simulated"), std::string::npos) << error;
}

TEST(Device, AutoFallsBackToSimWithOneWarning) {
  if (!UsbTransport::list().empty()) GTEST_SKIP() << "a SPIDAR-G is attached";
  DeviceRequest req;
  OpenedDevice dev;
  std::string error;
  ASSERT_TRUE(open_device(req, &dev, &error)) << error;
  EXPECT_TRUE(dev.simulated);
  EXPECT_NE(dev.warning.find("Using the simulated SPIDAR-G"), std::string::npos) << dev.warning;
  Packet out{}, in;
  encode_out(DaValues{}, &out);
  EXPECT_EQ(dev.transport->exchange(out, &in), TransportStatus::kOk);
}

}  // namespace
}  // namespace haptic::spidar
