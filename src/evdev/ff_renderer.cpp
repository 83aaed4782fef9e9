#include "evdev/ff_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace haptic::evdev {

using Clock = std::chrono::steady_clock;

FfRenderer::FfRenderer(std::unique_ptr<FfDevice> device, const FfRendererConfig &config)
    : device_(std::move(device)), config_(config) {}

FfRenderer::~FfRenderer() {
  stop();
}

bool FfRenderer::start(FfError *error) {
  if (!device_->set_gain(static_cast<int>(std::lround(config_.gain * 0xFFFF)), error)) return false;
  if (!device_->set_autocenter(0, error)) return false;
  quit_ = false;
  worker_ = std::thread([this] { run(); });
  started_ = true;
  return true;
}

void FfRenderer::set_target(const double force_n[3], int64_t pts_ns) {
  const double magnitude =
      std::sqrt(force_n[0] * force_n[0] + force_n[1] * force_n[1] + force_n[2] * force_n[2]);
  std::lock_guard<std::mutex> lock(mutex_);
  // Rumble's weak motor: how fast |F| changes, full at fmax per weak_tau_s.
  double weak = 0;
  if (magnitude > 0 && last_pts_ns_ >= 0 && pts_ns > last_pts_ns_) {
    const double dt_s = (pts_ns - last_pts_ns_) * 1e-9;
    weak = std::fabs(magnitude - last_magnitude_n_) / config_.fmax_n * config_.weak_tau_s / dt_s;
  }
  weak_ = std::clamp(weak, 0.0, 1.0);
  last_magnitude_n_ = magnitude;
  last_pts_ns_ = magnitude > 0 ? pts_ns : -1;
  for (int i = 0; i < 3; ++i) target_n_[i] = force_n[i];
  pending_ = true;
  ++stats_.targets;
  wake_.notify_one();
}

void FfRenderer::set_update_rate(double hz) {
  std::lock_guard<std::mutex> lock(mutex_);
  config_.update_rate_hz = hz;
}

void FfRenderer::set_level_step(int step) {
  std::lock_guard<std::mutex> lock(mutex_);
  config_.level_step = step;
}

void FfRenderer::set_gain(double gain) {
  std::lock_guard<std::mutex> lock(mutex_);
  config_.gain = gain;
  gain_pending_ = true;
  wake_.notify_one();
}

std::optional<FfError> FfRenderer::failure() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failure_;
}

FfStats FfRenderer::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

ff_effect FfRenderer::effect_for(const double f[3], double weak) const {
  switch (config_.mode) {
    case FfMode::kWheel:
      return wheel_effect(f[0], config_.fmax_n);
    case FfMode::kRumble:
      return rumble_effect(std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]), config_.fmax_n,
                           weak);
    case FfMode::kConstant:
      break;
  }
  return constant_effect(f[0], f[1], config_.fmax_n);
}

// The worker: wait for a new target; a non-zero one waits out the update
// period since the last upload (the newest target wins), a zero one is
// applied at once. All device I/O happens here, with mutex_ released.
void FfRenderer::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  Clock::time_point last_upload{};
  bool uploaded_any = false;
  ff_effect uploaded{};
  while (true) {
    wake_.wait(lock, [&] { return quit_ || pending_ || gain_pending_; });
    if (quit_) break;
    const auto is_zero = [&] { return effect_is_zero(effect_for(target_n_, weak_)); };
    if (pending_ && uploaded_any && !is_zero()) {
      const auto period = std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(1.0 / std::max(config_.update_rate_hz, 1e-3)));
      wake_.wait_until(lock, last_upload + period, [&] { return quit_ || is_zero(); });
      if (quit_) break;
    }
    const bool do_target = pending_, do_gain = gain_pending_;
    const ff_effect next = effect_for(target_n_, weak_);
    const int step = config_.level_step;
    const int gain = static_cast<int>(std::lround(std::clamp(config_.gain, 0.0, 1.0) * 0xFFFF));
    pending_ = gain_pending_ = false;
    lock.unlock();

    FfError error;
    bool ok = true, did_upload = false, did_play = false, did_stop = false, small = false;
    Clock::time_point now = Clock::now();
    if (do_gain) ok = device_->set_gain(gain, &error);
    if (ok && do_target) {
      if (effect_is_zero(next)) {
        if (device_->playing()) ok = did_stop = device_->play(false, &error);
      } else {
        if (!uploaded_any || effect_differs(next, uploaded, step)) {
          now = Clock::now();
          ok = did_upload = device_->upload(next, &error);
        } else {
          small = true;
        }
        if (ok && !device_->playing()) ok = did_play = device_->play(true, &error);
      }
    }

    lock.lock();
    if (!ok) {
      failure_ = error;
      break;
    }
    if (did_upload) {
      if (uploaded_any) {
        const int64_t dt =
            std::chrono::duration_cast<std::chrono::nanoseconds>(now - last_upload).count();
        if (stats_.min_upload_interval_ns < 0 || dt < stats_.min_upload_interval_ns)
          stats_.min_upload_interval_ns = dt;
      }
      uploaded = next;
      uploaded_any = true;
      last_upload = now;
      ++stats_.uploads;
      stats_.last_direction = next.direction;
      stats_.last_level =
          next.type == FF_RUMBLE ? next.u.rumble.strong_magnitude : next.u.constant.level;
      stats_.last_weak = next.type == FF_RUMBLE ? next.u.rumble.weak_magnitude : 0;
      stats_.effect_id = device_->effect_id();
    }
    if (did_play) ++stats_.plays;
    if (did_stop) ++stats_.stops;
    if (small) ++stats_.small_changes;
    stats_.playing = device_->playing();
  }
}

void FfRenderer::stop() {
  if (started_) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
      wake_.notify_one();
    }
    worker_.join();
    started_ = false;
  }
  if (!device_ || device_->failed_unplugged()) return;
  FfError error;
  const bool was_playing = device_->playing();
  device_->erase(&error);  // stops it first
  device_->restore();
  std::lock_guard<std::mutex> lock(mutex_);
  if (was_playing && !device_->playing()) ++stats_.stops;
  stats_.playing = device_->playing();
  stats_.effect_id = device_->effect_id();
}

}  // namespace haptic::evdev
