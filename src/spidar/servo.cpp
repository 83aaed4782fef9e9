#include "spidar/servo.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

#include "geometry/vec.h"

namespace haptic::spidar {

// Fixed-bin histograms for percentiles without allocation in the loop.
struct Servo::Histograms {
  static constexpr int kPeriodBins = 10000;   // 1 µs bins up to 10 ms
  static constexpr int kLatencyBins = 50000;  // 1 µs bins up to 50 ms
  std::array<std::atomic<uint32_t>, kPeriodBins + 1> period{};
  std::array<std::atomic<uint32_t>, kLatencyBins + 1> latency{};

  template <std::size_t N>
  static void add(std::array<std::atomic<uint32_t>, N> &h, int64_t ns) noexcept {
    const int64_t bin = std::clamp<int64_t>(ns / 1000, 0, static_cast<int64_t>(N) - 1);
    h[bin].fetch_add(1, std::memory_order_relaxed);
  }
  // Upper edge (ns) of the bin holding the q-quantile; 0 when empty.
  template <std::size_t N>
  static int64_t quantile(const std::array<std::atomic<uint32_t>, N> &h, double q) noexcept {
    uint64_t total = 0;
    for (const auto &b : h) total += b.load(std::memory_order_relaxed);
    if (total == 0) return 0;
    const auto want = static_cast<uint64_t>(std::ceil(q * static_cast<double>(total)));
    uint64_t seen = 0;
    for (std::size_t i = 0; i < N; ++i) {
      seen += h[i].load(std::memory_order_relaxed);
      if (seen >= want) return static_cast<int64_t>(i + 1) * 1000;
    }
    return static_cast<int64_t>(N) * 1000;
  }
};

namespace {

cv::Vec3d vec(const double *d) {
  return cv::Vec3d(d[0], d[1], d[2]);
}
void put(const cv::Vec3d &v, double *d) {
  d[0] = v[0];
  d[1] = v[1];
  d[2] = v[2];
}
}  // namespace

ServoConfig ServoConfig::for_frame(const FramePreset &frame) {
  ServoConfig c;
  c.frame = frame;
  c.tension_min_n = frame.tension_min_n;
  c.tension_max_n = frame.tension_max_n;
  return c;
}

int64_t Servo::now_ns() noexcept {
  return monotonic_now_ns();
}

Servo::Servo(std::unique_ptr<Transport> transport, const ServoConfig &cfg)
    : transport_(std::move(transport)),
      cfg_(cfg),
      tick_(*transport_, cfg_),
      hist_(std::make_unique<Histograms>()) {}

Servo::~Servo() {
  stop();
}

bool Servo::start(std::string *error) {
  auto say = [&](const std::string &m) {
    if (error) *error = m;
    return false;
  };
  if (thread_.joinable()) return say("The SPIDAR-G servo is already running.");
  std::ostringstream why;
  const FramePreset &f = cfg_.frame;
  if (!(cfg_.rate_hz >= 100 && cfg_.rate_hz <= 10000))
    why << "servo rate " << cfg_.rate_hz << " Hz is outside 100-10000 Hz";
  else if (!(cfg_.tension_min_n >= f.tension_min_n && cfg_.tension_max_n <= f.tension_max_n &&
             cfg_.tension_min_n < cfg_.tension_max_n))
    why << "string tensions " << cfg_.tension_min_n << "-" << cfg_.tension_max_n
        << " N must lie within the " << f.name << " limits " << f.tension_min_n << "-"
        << f.tension_max_n << " N, minimum below maximum";
  else if (!(cfg_.fmax_n > 0 && cfg_.taumax_nm >= 0 && std::isfinite(cfg_.fmax_n) &&
             std::isfinite(cfg_.taumax_nm)))
    why << "fmax must be > 0 N and taumax >= 0 N·m";
  else if (!(cfg_.smoothing_ms >= 0 && cfg_.watchdog_ms > 0 && cfg_.pose_iterations >= 1))
    why << "smoothing must be >= 0 ms, watchdog > 0 ms and pose iterations >= 1";
  if (!why.str().empty()) return say("Invalid SPIDAR-G settings: " + why.str() + ".");

  if (!tick_.calibrate(error)) return false;
  publish_grip();
  {
    std::lock_guard<std::mutex> lock(failure_mutex_);
    failure_.reset();
  }
  stop_requested_.store(false);
  for (auto &b : hist_->period) b.store(0, std::memory_order_relaxed);
  for (auto &b : hist_->latency) b.store(0, std::memory_order_relaxed);
  // Targets handed in from here on are new to the thread, even before it runs.
  last_seq_ = target_.load().seq;
  pending_handed_ns_ = 0;
  st_ = StatsPod{};
  running_.store(true, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
  return true;
}

void Servo::publish_target(const Target &t) noexcept {
  while (target_writer_.test_and_set(std::memory_order_acquire)) {
  }
  Target v = t;
  v.seq = ++target_seq_;
  target_.store(v);
  target_writer_.clear(std::memory_order_release);
}

void Servo::set_target(const cv::Vec3d &force_n, const cv::Vec3d &torque_nm,
                       int64_t stamp_ns) noexcept {
  if (!finite(force_n) || !finite(torque_nm)) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  bool force_clamped = false, torque_clamped = false;
  const cv::Vec3d f = clamp_magnitude(force_n, cfg_.fmax_n, &force_clamped);
  const cv::Vec3d tau = clamp_magnitude(torque_nm, cfg_.taumax_nm, &torque_clamped);
  if (force_clamped || torque_clamped) clamped_.fetch_add(1, std::memory_order_relaxed);
  Target t{};
  put(f, t.force_n);
  put(tau, t.torque_nm);
  t.stamp_ns = stamp_ns;
  t.handed_ns = now_ns();
  publish_target(t);
  accepted_.fetch_add(1, std::memory_order_relaxed);
}

void Servo::set_zero() noexcept {
  Target t{};
  t.handed_ns = now_ns();
  publish_target(t);
}

GripState Servo::grip() const noexcept {
  const GripPod g = grip_.load();
  GripState s;
  s.position_m = vec(g.position_m);
  std::memcpy(s.orientation.val, g.orientation, sizeof g.orientation);
  s.velocity_m_s = vec(g.velocity_m_s);
  s.angular_velocity_rad_s = vec(g.angular_velocity_rad_s);
  s.stamp_ns = g.stamp_ns;
  s.valid = g.valid;
  return s;
}

ServoStats Servo::stats() const {
  const StatsPod p = stats_.load();
  ServoStats s;
  s.running = running();
  s.realtime = realtime_.load();
  s.realtime_errno = realtime_errno_.load();
  s.ticks = p.ticks;
  if (p.ticks > 1 && p.last_wake_ns > p.first_wake_ns)
    s.rate_hz = static_cast<double>(p.ticks - 1) * 1e9 /
                static_cast<double>(p.last_wake_ns - p.first_wake_ns);
  s.period_error_p50_ns = Histograms::quantile(hist_->period, 0.50);
  s.period_error_p99_ns = Histograms::quantile(hist_->period, 0.99);
  s.period_error_max_ns = p.period_error_max_ns;
  s.overruns = p.overruns;
  s.accepted_targets = accepted_.load();
  s.rejected_targets = rejected_.load();
  s.clamped_targets = clamped_.load();
  s.transport_errors = p.transport_errors;
  s.qp_force_residual_n = p.qp_force_residual_n;
  s.qp_torque_residual_nm = p.qp_torque_residual_nm;
  s.qp_force_residual_max_n = p.qp_force_residual_max_n;
  s.saturated_strings = p.saturated_strings;
  s.saturated_ticks = p.saturated_ticks;
  s.qp_failures = p.qp_failures;
  s.latency_last_ns = p.latency_last_ns;
  s.latency_p50_ns = Histograms::quantile(hist_->latency, 0.50);
  s.latency_max_ns = p.latency_max_ns;
  s.watchdog_active = p.watchdog_active;
  s.watchdog_trips = p.watchdog_trips;
  s.pose_residual_m = p.pose_residual_m;
  s.target_force_n = vec(p.target_force_n);
  s.target_torque_nm = vec(p.target_torque_nm);
  s.applied_force_n = vec(p.applied_force_n);
  s.applied_torque_nm = vec(p.applied_torque_nm);
  for (int i = 0; i < kStrings; ++i) s.tension_n[i] = p.tension_n[i];
  return s;
}

std::optional<std::string> Servo::failure() const {
  std::lock_guard<std::mutex> lock(failure_mutex_);
  return failure_;
}

void Servo::fail(std::string message) {
  std::lock_guard<std::mutex> lock(failure_mutex_);
  if (!failure_) failure_ = std::move(message);
}

void Servo::stop() {
  stop_requested_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  running_.store(false, std::memory_order_release);
}

void Servo::request_realtime() noexcept {
  if (!cfg_.try_realtime) {
    realtime_errno_.store(EPERM);
    return;
  }
  sched_param sp{};
  sp.sched_priority = std::clamp(cfg_.realtime_priority, sched_get_priority_min(SCHED_FIFO),
                                 sched_get_priority_max(SCHED_FIFO));
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  realtime_.store(rc == 0);
  realtime_errno_.store(rc);
}

void Servo::take_fresh_target(TargetShaper &shaper, int64_t wake_ns) noexcept {
  // Bounded read: if the streaming thread is mid-write, keep last tick's.
  Target t{};
  t.seq = last_seq_;
  target_.try_load(&t);
  if (t.seq == last_seq_) return;
  last_seq_ = t.seq;
  shaper.take(Wrench{vec(t.force_n), vec(t.torque_nm)}, wake_ns);
  pending_handed_ns_ = t.handed_ns;
}

void Servo::publish_grip() noexcept {
  const Pose &pose = tick_.pose();
  GripPod g{};
  put(pose.position_m, g.position_m);
  std::memcpy(g.orientation, pose.orientation.val, sizeof g.orientation);
  put(tick_.velocity().linear_m_s(), g.velocity_m_s);
  put(tick_.velocity().angular_rad_s(), g.angular_velocity_rad_s);
  g.stamp_ns = tick_.pose_stamp_ns();
  g.valid = true;
  grip_.store(g);
}

void Servo::record(const TickResult &r, const TargetShaper &shaper) noexcept {
  StatsPod &st = st_;
  if (pending_handed_ns_ != 0) {
    // set_target() to the start of the exchange that carried it.
    const int64_t lat = r.exchange_start_ns - pending_handed_ns_;
    Histograms::add(hist_->latency, lat);
    st.latency_last_ns = lat;
    st.latency_max_ns = std::max(st.latency_max_ns, lat);
    pending_handed_ns_ = 0;
  }
  if (!r.qp.ok) ++st.qp_failures;
  if (r.status == TransportStatus::kOk)
    st.pose_residual_m = r.pose_residual_m;
  else
    ++st.transport_errors;
  st.qp_force_residual_n = r.qp.force_residual_n;
  st.qp_torque_residual_nm = r.qp.torque_residual_nm;
  st.qp_force_residual_max_n = std::max(st.qp_force_residual_max_n, r.qp.force_residual_n);
  st.saturated_strings = r.qp.saturated();
  if (r.qp.at_max_mask) ++st.saturated_ticks;
  st.watchdog_active = shaper.watchdog_active();
  st.watchdog_trips = shaper.watchdog_trips();
  put(shaper.shaped().force_n, st.target_force_n);
  put(shaper.shaped().torque_nm, st.target_torque_nm);
  put(r.qp.force_n, st.applied_force_n);
  put(r.qp.torque_nm, st.applied_torque_nm);
  for (int i = 0; i < kStrings; ++i) st.tension_n[i] = r.qp.tension_n[i];
}

void Servo::run() noexcept {
  request_realtime();
  TickSchedule schedule(static_cast<int64_t>(std::llround(1e9 / cfg_.rate_hz)), now_ns());
  TargetShaper shaper(cfg_.smoothing_ms, cfg_.watchdog_ms);
  shaper.reset(now_ns());
  StopRamp stop_ramp(cfg_.stop_ramp_ms, cfg_.tension_min_n);
  for (;;) {
    sleep_until_ns(schedule.next_deadline());
    const int64_t wake = now_ns();
    const int64_t period_error = schedule.woke(wake);
    if (period_error >= 0) {
      Histograms::add(hist_->period, period_error);
      st_.period_error_max_ns = std::max(st_.period_error_max_ns, period_error);
    }
    st_.first_wake_ns = schedule.first_wake_ns();
    st_.last_wake_ns = wake;
    ++st_.ticks;

    if (stop_requested_.load(std::memory_order_acquire) && !stop_ramp.active())
      stop_ramp.begin(tick_.tensions(), wake);
    if (stop_ramp.active()) {
      bool done = false;
      const bool sent = tick_.send(stop_ramp.at(wake, &done));
      for (int i = 0; i < kStrings; ++i) st_.tension_n[i] = tick_.tensions()[i];
      stats_.store(st_);
      if (done || !sent) break;
      continue;
    }

    take_fresh_target(shaper, wake);
    const TickResult &r = tick_.run(shaper.at(wake));
    if (r.status == TransportStatus::kOk) publish_grip();
    record(r, shaper);
    if (r.give_up) {
      fail(tick_.failure_message());
      break;
    }
    if (schedule.finished(now_ns())) ++st_.overruns;
    stats_.store(st_);
  }

  if (failure()) {
    // Best effort: leave minimum tension if the device still listens.
    Tensions tmin;
    tmin.fill(cfg_.tension_min_n);
    tick_.send(tmin);
    for (int i = 0; i < kStrings; ++i) st_.tension_n[i] = tmin[i];
    stats_.store(st_);
  }
  running_.store(false, std::memory_order_release);
}

}  // namespace haptic::spidar
