// Choosing the SPIDAR-G transport the way spidarsink's `device` property
// asks: `usb` (a real SH4 amp, error when absent), `sim` (the simulated
// controller, optionally with a scripted hand path) or `auto` (USB when a
// SPIDAR-G is attached, else the simulation with one warning). Keeps the
// element thin (STYLE: elements call into src/).
#pragma once

#include "spidar/sim_controller.h"
#include "spidar/transport.h"
#include "spidar/usb_transport.h"

#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace haptic::spidar {

enum class DeviceKind { kAuto, kUsb, kSim };

// "auto", "usb", "sim" (case-insensitive); std::nullopt otherwise.
std::optional<DeviceKind> device_kind_by_name(std::string_view name);
const char *device_kind_name(DeviceKind kind) noexcept;

struct DeviceRequest {
  DeviceKind kind = DeviceKind::kAuto;
  UsbSelector usb;  // which controller, for usb/auto
  unsigned usb_timeout_ms = UsbTransport::kDefaultTimeoutMs;
  SimConfig sim;              // the simulation, for sim/auto
  std::string sim_hand_path;  // CSV t_s,x_m,y_m,z_m; empty: hand at rest
};

struct OpenedDevice {
  std::unique_ptr<Transport> transport;
  bool simulated = false;
  SimController *sim = nullptr;  // the simulation when simulated (owned by transport)
  std::string warning;           // set when auto fell back to the simulation
};

// Opens what `req` asks for. False with a sentence in *error (device=usb and
// none usable, unreadable hand path file).
bool open_device(const DeviceRequest &req, OpenedDevice *out, std::string *error);

}  // namespace haptic::spidar
