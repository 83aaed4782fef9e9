#include "spidar/sim_controller.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace haptic::spidar {

bool load_hand_path_csv(const std::string &path, std::vector<HandPathPoint> *points,
                        std::string *error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = "Cannot read the hand path file '" + path + "'.";
    return false;
  }
  points->clear();
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream row(line);
    HandPathPoint p;
    if (!(row >> p.t_s >> p.position_m[0] >> p.position_m[1] >> p.position_m[2])) {
      if (points->empty() && line_no == 1) continue;  // header "t_s,x_m,y_m,z_m"
      if (error)
        *error = path + ":" + std::to_string(line_no) + ": expected 't_s,x_m,y_m,z_m' numbers.";
      return false;
    }
    if (!points->empty() && p.t_s <= points->back().t_s) {
      if (error) *error = path + ":" + std::to_string(line_no) + ": times must increase.";
      return false;
    }
    points->push_back(p);
  }
  if (points->empty()) {
    if (error) *error = "The hand path file '" + path + "' has no rows of t_s,x_m,y_m,z_m.";
    return false;
  }
  return true;
}

SimController::SimController(SimConfig cfg) : cfg_(std::move(cfg)), kin_(cfg_.frame) {
  cfg_.substeps = std::max(1, cfg_.substeps);
  state_.grip = cfg_.hand_rest;
  if (!cfg_.hand_path.empty()) state_.grip.position_m = cfg_.hand_path.front().position_m;
  state_.hand_position_m = state_.grip.position_m;
  // The encoders read encoder_at_start with the grip at its starting pose.
  const EncoderCounts zero{};
  const EncoderCounts offset = kin_.counts_from_lengths(kin_.string_lengths(state_.grip), zero);
  for (int i = 0; i < kStrings; ++i)
    counts_at_centre_[i] = static_cast<int32_t>(cfg_.encoder_at_start[i]) - offset[i];
  // Power-on: no DA output, strings slack at zero tension.
  state_.da.fill(0);
  state_.tension_n.fill(0);
}

std::string SimController::error_message() const {
  std::lock_guard<std::mutex> lock(mutex_);
  switch (last_status_) {
    case TransportStatus::kNoDevice:
      return "The simulated SPIDAR-G was unplugged (test hook).";
    case TransportStatus::kTimeout:
      return "The simulated SPIDAR-G did not answer (injected timeout).";
    case TransportStatus::kIoError:
      return "The simulated SPIDAR-G reported an I/O error (injected).";
    case TransportStatus::kOk:
      break;
  }
  return "The simulated SPIDAR-G works.";
}

std::string SimController::description() const {
  return "simulated SPIDAR-G (" + cfg_.frame.name + ") on the SH4 wire protocol";
}

SimSnapshot SimController::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

void SimController::set_unplugged(bool unplugged) {
  std::lock_guard<std::mutex> lock(mutex_);
  unplugged_ = unplugged;
}

void SimController::fail_next_exchanges(int n, TransportStatus status) {
  std::lock_guard<std::mutex> lock(mutex_);
  fail_count_ = n;
  fail_status_ = status;
}

void SimController::set_hand_rest(const Pose &pose) {
  std::lock_guard<std::mutex> lock(mutex_);
  cfg_.hand_rest = pose;
}

void SimController::set_hand_stiffness(double k_n_m, double c_n_s_m) {
  std::lock_guard<std::mutex> lock(mutex_);
  cfg_.hand_stiffness_n_m = k_n_m;
  cfg_.hand_damping_n_s_m = c_n_s_m;
}

void SimController::advance(const DaValues &da, double dt_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  apply_da_locked(da);
  run_locked(dt_s);
}

void SimController::apply_da_locked(const DaValues &da) {
  state_.da = da;
  for (int i = 0; i < kStrings; ++i) {
    // DA -> volts -> newtons; a motor can only pull its string.
    state_.tension_n[i] = std::max(0.0, da_to_tension(da[i], cfg_.frame.volts_per_newton));
  }
}

void SimController::hand_target_locked(double t_s, cv::Vec3d *p, cv::Vec3d *v) const {
  const auto &path = cfg_.hand_path;
  if (path.empty()) {
    *p = cfg_.hand_rest.position_m;
    *v = cv::Vec3d(0, 0, 0);
    return;
  }
  if (t_s <= path.front().t_s || path.size() == 1) {
    *p = path.front().position_m;
    *v = cv::Vec3d(0, 0, 0);
    return;
  }
  if (t_s >= path.back().t_s) {
    *p = path.back().position_m;
    *v = cv::Vec3d(0, 0, 0);
    return;
  }
  const auto it = std::upper_bound(path.begin(), path.end(), t_s,
                                   [](double t, const HandPathPoint &q) { return t < q.t_s; });
  const HandPathPoint &b = *it;
  const HandPathPoint &a = *(it - 1);
  const double dt = b.t_s - a.t_s;
  const double f = (t_s - a.t_s) / dt;
  *p = a.position_m + f * (b.position_m - a.position_m);
  *v = (b.position_m - a.position_m) / dt;
}

void SimController::step_locked(double h) {
  // String wrench at the current pose with the tensions held for the tick.
  StringGeometry g;
  kin_.geometry(state_.grip, &g);
  cv::Vec3d f(0, 0, 0), tau(0, 0, 0);
  for (int i = 0; i < kStrings; ++i) {
    f += state_.tension_n[i] * cv::Vec3d(g.a(i, 0), g.a(i, 1), g.a(i, 2));
    tau += state_.tension_n[i] * cv::Vec3d(g.a(i, 3), g.a(i, 4), g.a(i, 5));
  }
  force_sum_n_ += f * h;
  torque_sum_nm_ += tau * h;

  cv::Vec3d ph, vh;
  hand_target_locked(state_.time_s, &ph, &vh);
  state_.hand_position_m = ph;
  // Backward Euler on the hand's spring-damper, explicit in the string force:
  //   m(v⁺ − v)/h = F + k(p_h − p − h v⁺) + c(v_h − v⁺),  p⁺ = p + h v⁺.
  // Unconditionally stable for any k, c, h (the string force's own stiffness,
  // t/L ≈ 250 N/m per string at 20 N, is tiny against the hand's).
  const double m = cfg_.grip_mass_kg;
  const double k = cfg_.hand_stiffness_n_m;
  const double c = cfg_.hand_damping_n_s_m;
  const cv::Vec3d &p = state_.grip.position_m;
  const cv::Vec3d v_next =
      (m / h * state_.velocity_m_s + f + k * (ph - p) + c * vh) / (m / h + k * h + c);
  state_.velocity_m_s = v_next;
  state_.grip.position_m = p + h * v_next;

  // The same for rotation about the hand's rest orientation (world-frame error e).
  const double inertia = cfg_.grip_inertia_kg_m2;
  const double kr = cfg_.hand_rot_stiffness_nm_rad;
  const double cr = cfg_.hand_rot_damping_nm_s_rad;
  const cv::Vec3d e = rotation_log(state_.grip.orientation * cfg_.hand_rest.orientation.t());
  const cv::Vec3d w_next =
      (inertia / h * state_.angular_velocity_rad_s + tau - kr * e) / (inertia / h + kr * h + cr);
  state_.angular_velocity_rad_s = w_next;
  nearest_rotation(rotation_exp(h * w_next) * state_.grip.orientation, &state_.grip.orientation);
  state_.time_s += h;
}

void SimController::run_locked(double dt_s) {
  force_sum_n_ = cv::Vec3d(0, 0, 0);
  torque_sum_nm_ = cv::Vec3d(0, 0, 0);
  const int n = std::max(1, static_cast<int>(std::ceil(dt_s / cfg_.tick_s * cfg_.substeps - 1e-9)));
  const double h = dt_s / n;
  for (int s = 0; s < n; ++s) step_locked(h);
  state_.string_force_n = force_sum_n_ / dt_s;
  state_.string_torque_nm = torque_sum_nm_ / dt_s;
}

TransportStatus SimController::exchange(const Packet &out, Packet *in) noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  if (unplugged_) return last_status_ = TransportStatus::kNoDevice;
  if (fail_count_ > 0) {
    --fail_count_;
    return last_status_ = fail_status_;
  }
  DaValues da;
  if (parse_out(out, &da))
    apply_da_locked(da);
  else
    ++state_.bad_packets;  // the controller ignores packets it does not know
  run_locked(cfg_.tick_s);
  ++state_.exchanges;

  InReport report;
  report.da_echo = state_.da;
  const EncoderCounts counts =
      kin_.counts_from_lengths(kin_.string_lengths(state_.grip), counts_at_centre_);
  for (int i = 0; i < kStrings; ++i) report.encoder[i] = static_cast<uint16_t>(counts[i] & 0xFFFF);
  // A/D: the 21.11 V supply on every channel (the SH4 board's channel map is
  // not known (README, "Protocol"); the servo does not read them).
  report.adc.fill(static_cast<uint16_t>(std::lround(21.11 / kAdVoltsFull * kAdDigits)));
  report.pio = 0;
  encode_in(report, in);
  return last_status_ = TransportStatus::kOk;
}

}  // namespace haptic::spidar
