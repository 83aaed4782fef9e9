// SPIDAR-G benchmarks (src/spidar/README.md, "Servo loop"): tension QP and pose solve
// times, and the 1 kHz servo against the simulated controller for N seconds:
// achieved rate, period error p50/p99/max, overruns, latency from
// set_target() to the first exchange carrying it, minor page faults.
//   bench-spidar [--seconds S] [--qp-weights accurate|spec]
#include "spidar/kinematics.h"
#include "spidar/servo.h"
#include "spidar/sim_controller.h"
#include "spidar/tension_distribution.h"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

using namespace haptic::spidar;
using haptic::rotation_exp;

namespace {

int64_t now_ns() {
  return Servo::now_ns();
}

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

struct Summary {
  double median_ns, p99_ns, max_ns;
};

Summary summarise(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v[static_cast<std::size_t>(0.99 * (v.size() - 1))], v.back()};
}

// Times one call at a time (clock_gettime ~20 ns is part of each number).
void bench_qp() {
  const Kinematics kin(g6x3_frame());
  TensionDistribution qp(0.3, 20.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 200000;
  std::vector<double> warm, cold;
  warm.reserve(n);
  cold.reserve(n / 10);
  Pose pose;
  StringGeometry g;
  cv::Vec3d f(0, 0, 0), tau(0, 0, 0);
  volatile double sink = 0;
  for (int i = 0; i < n; ++i) {
    // A servo-like sequence: the pose drifts and the target ramps slowly,
    // with a jump every 33 ticks (a new video frame).
    const double t = i * 1e-3;
    pose.position_m =
        cv::Vec3d(0.02 * std::sin(t), 0.02 * std::cos(0.7 * t), 0.01 * std::sin(1.3 * t));
    pose.orientation = rotation_exp(cv::Vec3d(0.2 * std::sin(0.5 * t), 0, 0.1));
    kin.geometry(pose, &g);
    if (i % 33 == 0) {
      f = cv::Vec3d(8 * u(rng), 8 * u(rng), 8 * u(rng));
      tau = cv::Vec3d(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng));
    }
    const int64_t t0 = now_ns();
    const TensionResult r = qp.solve(g.a, f, tau);
    const int64_t t1 = now_ns();
    sink = sink + r.tension_n[0];
    warm.push_back(static_cast<double>(t1 - t0));
    if (i % 10 == 0) {
      qp.reset();
      const int64_t c0 = now_ns();
      const TensionResult rc = qp.solve(g.a, f, tau);
      const int64_t c1 = now_ns();
      sink = sink + rc.tension_n[0];
      cold.push_back(static_cast<double>(c1 - c0));
    }
  }
  const Summary w = summarise(warm), c = summarise(cold);
  std::printf(
      "qp_solve_warm_median_us %.3f\nqp_solve_warm_p99_us %.3f\nqp_solve_warm_max_us %.3f\n",
      w.median_ns / 1e3, w.p99_ns / 1e3, w.max_ns / 1e3);
  std::printf("qp_solve_cold_median_us %.3f\nqp_solve_cold_p99_us %.3f\n", c.median_ns / 1e3,
              c.p99_ns / 1e3);
}

void bench_pose() {
  Kinematics kin(g6x3_frame());
  const EncoderCounts zero{};
  kin.calibrate(zero);
  const int n = 200000;
  std::vector<double> times;
  times.reserve(n);
  Pose est;
  double worst_m = 0;
  for (int i = 0; i < n; ++i) {
    const double t = i * 1e-3;
    Pose truth;
    truth.position_m =
        cv::Vec3d(0.02 * std::sin(2 * t), 0.02 * std::cos(1.4 * t), 0.01 * std::sin(3 * t));
    truth.orientation = rotation_exp(cv::Vec3d(0, 0.3 * std::sin(t), 0.1));
    StringLengths l;
    kin.lengths_from_counts(kin.counts_from_lengths(kin.string_lengths(truth), zero), &l);
    const int64_t t0 = now_ns();
    kin.solve_pose(l, &est, 2);
    const int64_t t1 = now_ns();
    times.push_back(static_cast<double>(t1 - t0));
    if (i > 1000) worst_m = std::max(worst_m, cv::norm(est.position_m - truth.position_m));
  }
  const Summary s = summarise(times);
  std::printf(
      "pose_solve_2iter_median_us %.3f\npose_solve_2iter_p99_us %.3f\npose_solve_2iter_max_us "
      "%.3f\n",
      s.median_ns / 1e3, s.p99_ns / 1e3, s.max_ns / 1e3);
  std::printf("pose_tracking_worst_error_mm %.4f\n", worst_m * 1e3);
}

void bench_servo(double seconds, bool spec_weights) {
  SimConfig sim;
  sim.hand_stiffness_n_m = 2000;
  sim.hand_damping_n_s_m = 20;
  ServoConfig cfg;  // TensionWeights::accurate() unless --qp-weights spec
  cfg.smoothing_ms = 33;
  if (spec_weights) cfg.weights = TensionWeights::spec();
  Servo servo(std::make_unique<SimController>(sim), cfg);
  std::string error;
  if (!servo.start(&error)) {
    std::printf("servo_start_failed %s\n", error.c_str());
    std::exit(1);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // settle, first faults
  const ServoStats before = servo.stats();
  const long faults0 = minor_faults();
  const int64_t t0 = now_ns();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  // Targets at 30 Hz, as from a 30 fps video.
  int64_t next = t0;
  while (now_ns() - t0 < static_cast<int64_t>(seconds * 1e9)) {
    servo.set_target(cv::Vec3d(5 * u(rng), 5 * u(rng), 5 * u(rng)), cv::Vec3d(0, 0, 0), now_ns());
    next += 33'333'333;
    timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
  const long faults1 = minor_faults();
  const ServoStats s = servo.stats();
  const double window_s = (now_ns() - t0) / 1e9;
  servo.stop();
  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  std::printf("machine_load_average_1min %.2f\n", load[0]);
  std::printf("servo_seconds %.2f\n", window_s);
  std::printf("servo_realtime %s (errno %d)\n", s.realtime ? "SCHED_FIFO" : "no", s.realtime_errno);
  std::printf("servo_ticks %llu\n", static_cast<unsigned long long>(s.ticks));
  std::printf("servo_rate_window_hz %.3f\n",
              static_cast<double>(s.ticks - before.ticks) / window_s);
  std::printf("servo_rate_whole_run_hz %.3f\n", s.rate_hz);
  std::printf(
      "servo_period_error_p50_us %.1f\nservo_period_error_p99_us %.1f\nservo_period_error_max_us "
      "%.1f\n",
      s.period_error_p50_ns / 1e3, s.period_error_p99_ns / 1e3, s.period_error_max_ns / 1e3);
  std::printf("servo_overruns %llu\n", static_cast<unsigned long long>(s.overruns));
  std::printf("servo_latency_p50_us %.1f\nservo_latency_max_us %.1f\n", s.latency_p50_ns / 1e3,
              s.latency_max_ns / 1e3);
  std::printf("servo_shaping_ms %.1f (latency to full force = latency + shaping)\n",
              cfg.smoothing_ms);
  std::printf("servo_qp_weights %s\n", spec_weights ? "spec" : "accurate");
  std::printf("servo_qp_force_residual_max_n %.3f\n", s.qp_force_residual_max_n);
  std::printf("servo_minor_page_faults_during_run %ld\n", faults1 - faults0);
}

}  // namespace

int main(int argc, char **argv) {
  double seconds = 10;
  bool spec_weights = false;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--seconds") == 0) seconds = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--qp-weights") == 0)
      spec_weights = std::strcmp(argv[i + 1], "spec") == 0;
  }
  bench_qp();
  bench_pose();
  bench_servo(seconds, spec_weights);
  return 0;
}
