// The thread that drives an FfDevice: the streaming side hands it the
// latest force (a brief lock, no I/O), and the worker uploads the effect at
// most update_rate_hz times a second, only when it changed by more than a
// level step, and stops it at once when the force goes to zero.
// src/evdev/README.md, "Timing".
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "evdev/ff_device.h"
#include "evdev/ff_effect.h"

namespace haptic::evdev {

struct FfRendererConfig {
  FfMode mode = FfMode::kConstant;
  double fmax_n = 1.0;          // |F| that gives the full level
  double update_rate_hz = 100;  // uploads per second, at most
  int level_step = 1;           // 16-bit units: smaller changes are not sent
  double gain = 1.0;            // FF_GAIN, 0..1
  double weak_tau_s = 0.1;  // rumble: |F| changing by fmax in this time drives the weak motor fully
};

struct FfStats {
  uint64_t targets = 0;                 // forces handed in
  uint64_t uploads = 0;                 // EVIOCSFF calls
  uint64_t plays = 0;                   // EV_FF play writes
  uint64_t stops = 0;                   // EV_FF stop writes
  uint64_t small_changes = 0;           // targets not sent: within the level step
  int64_t min_upload_interval_ns = -1;  // shortest time between two uploads
  int last_level = 0;                   // constant: level; rumble: strong magnitude
  int last_weak = 0;                    // rumble: weak magnitude
  int last_direction = 0;               // the uploaded direction word
  bool playing = false;
  int effect_id = -1;
};

class FfRenderer {
 public:
  FfRenderer(std::unique_ptr<FfDevice> device, const FfRendererConfig &config);
  ~FfRenderer();  // stop()
  FfRenderer(const FfRenderer &) = delete;
  FfRenderer &operator=(const FfRenderer &) = delete;

  // Sets the gain, turns autocentre off and starts the worker.
  bool start(FfError *error);
  // The force (N, device frame) of the frame at pts_ns (-1: unknown). Any
  // thread; never blocks on the device.
  void set_target(const double force_n[3], int64_t pts_ns);
  // Changeable while running.
  void set_update_rate(double hz);
  void set_level_step(int step);
  void set_gain(double gain);

  // The device failure that stopped the worker (unplug), if any.
  std::optional<FfError> failure() const;
  FfStats stats() const;
  const FfCapabilities &caps() const { return device_->caps(); }
  const std::string &path() const { return device_->path(); }

  // Joins the worker, stops and erases the effect, restores gain and
  // autocentre (nothing when the device is gone). Idempotent.
  void stop();

 private:
  void run();
  ff_effect effect_for(const double f[3], double weak) const;

  std::unique_ptr<FfDevice> device_;
  FfRendererConfig config_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  // Under mutex_: the slot the streaming side writes, the worker's stats.
  double target_n_[3] = {0, 0, 0};
  double weak_ = 0;
  double last_magnitude_n_ = 0;
  int64_t last_pts_ns_ = -1;
  bool pending_ = false, gain_pending_ = false, quit_ = false;
  std::optional<FfError> failure_;
  FfStats stats_;
  std::thread worker_;
  bool started_ = false;
};

}  // namespace haptic::evdev
