#include "spidar/device.h"

#include <algorithm>
#include <cctype>

namespace haptic::spidar {

std::optional<DeviceKind> device_kind_by_name(std::string_view name) {
  std::string n(name);
  std::transform(n.begin(), n.end(), n.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (n == "auto") return DeviceKind::kAuto;
  if (n == "usb") return DeviceKind::kUsb;
  if (n == "sim") return DeviceKind::kSim;
  return std::nullopt;
}

const char *device_kind_name(DeviceKind kind) noexcept {
  switch (kind) {
    case DeviceKind::kAuto:
      return "auto";
    case DeviceKind::kUsb:
      return "usb";
    case DeviceKind::kSim:
      return "sim";
  }
  return "auto";
}

namespace {

bool open_sim(const DeviceRequest &req, OpenedDevice *out, std::string *error) {
  SimConfig cfg = req.sim;
  if (!req.sim_hand_path.empty() && !load_hand_path_csv(req.sim_hand_path, &cfg.hand_path, error))
    return false;
  auto sim = std::make_unique<SimController>(std::move(cfg));
  out->sim = sim.get();
  out->transport = std::move(sim);
  out->simulated = true;
  return true;
}

}  // namespace

bool open_device(const DeviceRequest &req, OpenedDevice *out, std::string *error) {
  *out = OpenedDevice{};
  if (req.kind == DeviceKind::kSim) return open_sim(req, out, error);

  std::string usb_error;
  auto usb = UsbTransport::open(req.usb, &usb_error, req.usb_timeout_ms);
  if (usb) {
    out->transport = std::move(usb);
    return true;
  }
  if (req.kind == DeviceKind::kUsb) {
    if (error) *error = usb_error;
    return false;
  }
  // auto: the simulation, with one warning that says why.
  if (!open_sim(req, out, error)) return false;
  out->warning = usb_error + " Using the simulated SPIDAR-G instead.";
  return true;
}

}  // namespace haptic::spidar
