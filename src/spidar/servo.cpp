#include "spidar/servo.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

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
bool finite(const cv::Vec3d &v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// The SH4 amp echoes the DA values of the OUT packet in bytes 0-15 of its
// answer (SPEC). An answer that does not is garbage (line noise, another
// device, a confused controller): its encoder counts are not to be trusted,
// and one such packet let into the 16-bit extension would move the pose by
// up to half a metre.
// SPEC does not say whether the echo is of this packet or of the one the
// amp last applied, so either is accepted: real hardware must not be taken
// for garbage whenever the tensions change.
bool echoes(const Packet &out, const InReport &in, const DaValues *previous = nullptr) noexcept {
  DaValues sent;
  if (!parse_out(out, &sent)) return false;
  return sent == in.da_echo || (previous && *previous == in.da_echo);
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
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

Servo::Servo(std::unique_ptr<Transport> transport, const ServoConfig &cfg)
    : transport_(std::move(transport)),
      cfg_(cfg),
      kin_(cfg.frame),
      qp_(cfg.tension_min_n, cfg.tension_max_n, cfg.weights),
      velocity_(cfg.velocity_cutoff_hz),
      hist_(std::make_unique<Histograms>()) {}

Servo::~Servo() {
  stop();
}

void Servo::encode_tensions(const Tensions &t) noexcept {
  DaValues da;
  for (int i = 0; i < kStrings; ++i) da[i] = tension_to_da(t[i], cfg_.frame.volts_per_newton);
  encode_out(da, &out_);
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

  // One exchange at minimum tension to read where the encoders stand.
  Tensions tmin;
  tmin.fill(cfg_.tension_min_n);
  encode_tensions(tmin);
  TransportStatus st = TransportStatus::kTimeout;
  for (int attempt = 0; attempt < 5 && st != TransportStatus::kOk; ++attempt) {
    st = transport_->exchange(out_, &in_);
    if (st == TransportStatus::kNoDevice) break;
    if (st != TransportStatus::kOk) transport_->reset();
  }
  if (st != TransportStatus::kOk)
    return say("The SPIDAR-G did not answer at start (" + std::string(transport_status_name(st)) +
               "): " + transport_->error_message());
  InReport r;
  parse_in(in_, &r);
  if (!echoes(out_, r))
    return say(
        "The SPIDAR-G's first answer makes no sense (its DA echo is not what was sent): "
        "is this an SH4 amp (0x0CEC:0x0205)? Replug it.");
  encoders_.reset(r.encoder);
  // SPEC calibration: the grip is held at the centre when the servo starts.
  kin_.calibrate(encoders_.counts());
  pose_ = Pose{};
  const int64_t t0 = now_ns();
  velocity_.reset();
  velocity_.update(pose_, t0);
  GripPod g{};
  put(pose_.position_m, g.position_m);
  std::memcpy(g.orientation, pose_.orientation.val, sizeof g.orientation);
  g.stamp_ns = t0;
  g.valid = true;
  grip_.store(g);
  qp_.reset();
  {
    std::lock_guard<std::mutex> lock(failure_mutex_);
    failure_.reset();
  }
  stop_requested_.store(false);
  for (auto &b : hist_->period) b.store(0, std::memory_order_relaxed);
  for (auto &b : hist_->latency) b.store(0, std::memory_order_relaxed);
  // Targets handed in from here on are new to the thread, even before it runs.
  start_seq_ = target_.load().seq;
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
  cv::Vec3d f = force_n, tau = torque_nm;
  bool clamped = false;
  // Clamp by scaling the vector, direction kept (CHAI3D, HAPI).
  const double fn = cv::norm(f);
  if (fn > cfg_.fmax_n) {
    f *= cfg_.fmax_n / fn;
    clamped = true;
  }
  const double tn = cv::norm(tau);
  if (tn > cfg_.taumax_nm) {
    tau = tn > 0 ? cv::Vec3d(tau * (cfg_.taumax_nm / tn)) : cv::Vec3d(0, 0, 0);
    clamped = true;
  }
  if (clamped) clamped_.fetch_add(1, std::memory_order_relaxed);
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

void Servo::run() noexcept {
  if (cfg_.try_realtime) {
    sched_param sp{};
    sp.sched_priority = std::clamp(cfg_.realtime_priority, sched_get_priority_min(SCHED_FIFO),
                                   sched_get_priority_max(SCHED_FIFO));
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    realtime_.store(rc == 0);
    realtime_errno_.store(rc);
  } else {
    realtime_errno_.store(EPERM);
  }

  const auto period_ns = static_cast<int64_t>(std::llround(1e9 / cfg_.rate_hz));
  const auto smoothing_ns = static_cast<int64_t>(std::llround(cfg_.smoothing_ms * 1e6));
  const auto watchdog_ns = static_cast<int64_t>(std::llround(cfg_.watchdog_ms * 1e6));
  const auto watchdog_ramp_ns = std::max<int64_t>(smoothing_ns, 50'000'000);
  const auto stop_ramp_ns = static_cast<int64_t>(std::llround(cfg_.stop_ramp_ms * 1e6));

  StatsPod st{};
  Tensions tmin;
  tmin.fill(cfg_.tension_min_n);
  Tensions tensions = tmin;
  cv::Vec3d start_f(0, 0, 0), start_t(0, 0, 0), goal_f(0, 0, 0), goal_t(0, 0, 0);
  cv::Vec3d shaped_f(0, 0, 0), shaped_t(0, 0, 0);
  int64_t ramp_start_ns = now_ns();
  int64_t ramp_ns = smoothing_ns;
  uint64_t last_seq = start_seq_;
  int64_t last_fresh_ns = ramp_start_ns;
  int64_t pending_handed_ns = 0;
  bool watchdog = false;
  int consecutive_errors = 0;
  bool stopping = false;
  int64_t stop_start_ns = 0;
  Tensions stop_from = tmin;
  StringGeometry geometry;
  kin_.geometry(pose_, &geometry);
  DaValues previous_da{};  // the DA values of the last packet sent
  bool have_previous_da = false;

  int64_t deadline = now_ns();
  int64_t prev_wake = 0;
  for (;;) {
    deadline += period_ns;
    timespec ts{static_cast<time_t>(deadline / 1'000'000'000),
                static_cast<long>(deadline % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const int64_t wake = now_ns();
    if (prev_wake != 0) {
      const int64_t err = std::abs((wake - prev_wake) - period_ns);
      Histograms::add(hist_->period, err);
      st.period_error_max_ns = std::max(st.period_error_max_ns, err);
    } else {
      st.first_wake_ns = wake;
    }
    prev_wake = wake;
    st.last_wake_ns = wake;
    ++st.ticks;

    if (stop_requested_.load(std::memory_order_acquire) && !stopping) {
      stopping = true;
      stop_start_ns = wake;
      stop_from = tensions;
    }
    if (stopping) {
      // Ramp every string to minimum tension, then leave it there on the wire.
      const double f =
          stop_ramp_ns > 0 ? std::min(1.0, double(wake - stop_start_ns) / stop_ramp_ns) : 1.0;
      for (int i = 0; i < kStrings; ++i) tensions[i] = stop_from[i] + f * (tmin[i] - stop_from[i]);
      encode_tensions(tensions);
      const bool ok = transport_->exchange(out_, &in_) == TransportStatus::kOk;
      for (int i = 0; i < kStrings; ++i) st.tension_n[i] = tensions[i];
      stats_.store(st);
      if (f >= 1.0 || !ok) break;
      continue;
    }

    // Target hand-off and shaping (linear ramp over smoothing_ms, so the
    // 25-60 Hz steps between video frames are not felt).
    // Bounded read: if the streaming thread is mid-write, keep last tick's.
    Target t{};
    t.seq = last_seq;
    target_.try_load(&t);
    if (t.seq != last_seq) {
      last_seq = t.seq;
      start_f = shaped_f;
      start_t = shaped_t;
      goal_f = vec(t.force_n);
      goal_t = vec(t.torque_nm);
      ramp_start_ns = wake;
      ramp_ns = smoothing_ns;
      last_fresh_ns = wake;
      watchdog = false;
      pending_handed_ns = t.handed_ns;
    } else if (!watchdog && wake - last_fresh_ns > watchdog_ns) {
      // Watchdog: no fresh target; ramp to zero force.
      watchdog = true;
      if (cv::norm(goal_f) > 0 || cv::norm(goal_t) > 0) ++st.watchdog_trips;
      start_f = shaped_f;
      start_t = shaped_t;
      goal_f = goal_t = cv::Vec3d(0, 0, 0);
      ramp_start_ns = wake;
      ramp_ns = watchdog_ramp_ns;
    }
    const double a = ramp_ns > 0 ? std::min(1.0, double(wake - ramp_start_ns) / ramp_ns) : 1.0;
    shaped_f = start_f + a * (goal_f - start_f);
    shaped_t = start_t + a * (goal_t - start_t);

    // Tension distribution at the latest pose, then DA into the OUT packet.
    const TensionResult qr = qp_.solve(geometry.a, shaped_f, shaped_t);
    if (!qr.ok) ++st.qp_failures;
    tensions = qr.tension_n;
    encode_tensions(tensions);

    const int64_t ex_start = now_ns();
    if (pending_handed_ns != 0) {
      const int64_t lat = ex_start - pending_handed_ns;
      Histograms::add(hist_->latency, lat);
      st.latency_last_ns = lat;
      st.latency_max_ns = std::max(st.latency_max_ns, lat);
      pending_handed_ns = 0;
    }
    TransportStatus status = transport_->exchange(out_, &in_);
    InReport r;
    DaValues this_da;
    bool garbage = false;
    if (status == TransportStatus::kOk) {
      parse_in(in_, &r);
      garbage = !echoes(out_, r, have_previous_da ? &previous_da : nullptr);
      if (garbage) status = TransportStatus::kIoError;  // dropped: the pose stays the last good one
    }
    have_previous_da = parse_out(out_, &this_da);
    previous_da = this_da;
    if (status == TransportStatus::kOk) {
      consecutive_errors = 0;
      StringLengths lengths;
      kin_.lengths_from_counts(encoders_.update(r.encoder), &lengths);
      const int64_t read_ns = now_ns();
      const Pose before = pose_;
      const PoseSolveResult pr = kin_.solve_pose(lengths, &pose_, cfg_.pose_iterations, &geometry);
      st.pose_residual_m = pr.rms_residual_m;
      if (!pr.ok) {
        // Never let a failed solve poison the pose: keep the last good one.
        pose_ = before;
        kin_.geometry(pose_, &geometry);
      }
      velocity_.update(pose_, read_ns);
      GripPod g{};
      put(pose_.position_m, g.position_m);
      std::memcpy(g.orientation, pose_.orientation.val, sizeof g.orientation);
      put(velocity_.linear_m_s(), g.velocity_m_s);
      put(velocity_.angular_rad_s(), g.angular_velocity_rad_s);
      g.stamp_ns = read_ns;
      g.valid = true;
      grip_.store(g);
    } else {
      ++st.transport_errors;
      ++consecutive_errors;
      if (status == TransportStatus::kNoDevice ||
          consecutive_errors >= cfg_.max_consecutive_errors) {
        std::string m =
            status == TransportStatus::kNoDevice ? transport_->error_message()
            : garbage
                ? "The SPIDAR-G's answers make no sense (" + std::to_string(consecutive_errors) +
                      " in a row whose DA echo is not what was sent): is this an SH4 amp "
                      "(0x0CEC:0x0205)? Replug it."
                : "The SPIDAR-G stopped answering (" + std::to_string(consecutive_errors) +
                      " failed exchanges in a row, last: " + transport_status_name(status) +
                      "): " + transport_->error_message();
        fail(std::move(m));
        break;
      }
      if (consecutive_errors % 3 == 0) transport_->reset();
    }

    st.qp_force_residual_n = qr.force_residual_n;
    st.qp_torque_residual_nm = qr.torque_residual_nm;
    st.qp_force_residual_max_n = std::max(st.qp_force_residual_max_n, qr.force_residual_n);
    st.saturated_strings = qr.saturated();
    if (qr.at_max_mask) ++st.saturated_ticks;
    st.watchdog_active = watchdog;
    put(shaped_f, st.target_force_n);
    put(shaped_t, st.target_torque_nm);
    put(qr.force_n, st.applied_force_n);
    put(qr.torque_nm, st.applied_torque_nm);
    for (int i = 0; i < kStrings; ++i) st.tension_n[i] = tensions[i];

    const int64_t end = now_ns();
    if (end > deadline + period_ns) ++st.overruns;
    // Far behind (suspended, debugger): restart the schedule from now
    // instead of racing to catch up.
    if (end - deadline > 10 * period_ns) deadline = end;
    stats_.store(st);
  }

  if (failure()) {
    // Best effort: leave minimum tension if the device still listens.
    encode_tensions(tmin);
    transport_->exchange(out_, &in_);
    for (int i = 0; i < kStrings; ++i) st.tension_n[i] = tmin[i];
    stats_.store(st);
  }
  running_.store(false, std::memory_order_release);
}

}  // namespace haptic::spidar
