#include "spidar/servo_tick.h"

#include "spidar/tick_schedule.h"

namespace haptic::spidar {

ServoTick::ServoTick(Transport &transport, const ServoConfig &cfg)
    : transport_(transport),
      volts_per_newton_(cfg.frame.volts_per_newton),
      tension_min_n_(cfg.tension_min_n),
      pose_iterations_(cfg.pose_iterations),
      max_consecutive_errors_(cfg.max_consecutive_errors),
      kin_(cfg.frame),
      qp_(cfg.tension_min_n, cfg.tension_max_n, cfg.weights),
      velocity_(cfg.velocity_cutoff_hz) {
  tensions_.fill(tension_min_n_);
  kin_.geometry(pose_, &geometry_);
}

TransportStatus ServoTick::exchange(const Tensions &tensions, bool check_echo,
                                    int64_t *start_ns) noexcept {
  tensions_ = tensions;
  DaValues da;
  for (int i = 0; i < kStrings; ++i) da[i] = tension_to_da(tensions[i], volts_per_newton_);
  encode_out(da, &out_);
  if (start_ns) *start_ns = monotonic_now_ns();
  TransportStatus status = transport_.exchange(out_, &in_);
  garbage_ = false;
  if (status == TransportStatus::kOk && check_echo) {
    parse_in(in_, &report_);
    garbage_ = !echo_.answers(da, report_.da_echo);
    if (garbage_) status = TransportStatus::kIoError;  // dropped: the pose stays the last good one
  }
  echo_.sent(da);
  return status;
}

bool ServoTick::calibrate(std::string *error) {
  auto say = [&](const std::string &m) {
    if (error) *error = m;
    return false;
  };
  Tensions tmin;
  tmin.fill(tension_min_n_);
  echo_.reset();
  TransportStatus st = TransportStatus::kTimeout;
  for (int attempt = 0; attempt < 5 && st != TransportStatus::kOk; ++attempt) {
    st = exchange(tmin, true, nullptr);
    if (st == TransportStatus::kNoDevice || garbage_) break;
    if (st != TransportStatus::kOk) transport_.reset();
  }
  if (garbage_)
    return say(
        "The SPIDAR-G's first answer makes no sense (its DA echo is not what was sent): "
        "is this an SH4 amp (0x0CEC:0x0205)? Replug it.");
  if (st != TransportStatus::kOk)
    return say("The SPIDAR-G did not answer at start (" + std::string(transport_status_name(st)) +
               "): " + transport_.error_message());
  encoders_.reset(report_.encoder);
  // The grip is held at the centre when the servo starts (README, "Kinematics").
  kin_.calibrate(encoders_.counts());
  pose_ = Pose{};
  kin_.geometry(pose_, &geometry_);
  pose_stamp_ns_ = monotonic_now_ns();
  velocity_.reset();
  velocity_.update(pose_, pose_stamp_ns_);
  qp_.reset();
  consecutive_errors_ = 0;
  return true;
}

const TickResult &ServoTick::run(const Wrench &target) noexcept {
  TickResult &r = result_;
  // Tension distribution at the latest pose, then DA into the OUT packet.
  r.qp = qp_.solve(geometry_.a, target.force_n, target.torque_nm);
  r.status = exchange(r.qp.tension_n, true, &r.exchange_start_ns);
  r.garbage = garbage_;
  r.give_up = false;
  if (r.status == TransportStatus::kOk) {
    consecutive_errors_ = 0;
    StringLengths lengths;
    kin_.lengths_from_counts(encoders_.update(report_.encoder), &lengths);
    r.read_ns = monotonic_now_ns();
    const Pose before = pose_;
    const PoseSolveResult pr = kin_.solve_pose(lengths, &pose_, pose_iterations_, &geometry_);
    r.pose_residual_m = pr.rms_residual_m;
    if (!pr.ok) {
      // Never let a failed solve poison the pose: keep the last good one.
      pose_ = before;
      kin_.geometry(pose_, &geometry_);
    }
    velocity_.update(pose_, r.read_ns);
    pose_stamp_ns_ = r.read_ns;
    return r;
  }
  ++consecutive_errors_;
  r.give_up =
      r.status == TransportStatus::kNoDevice || consecutive_errors_ >= max_consecutive_errors_;
  if (!r.give_up && consecutive_errors_ % 3 == 0) transport_.reset();
  return r;
}

bool ServoTick::send(const Tensions &tensions) noexcept {
  // The answer is not read: a garbage one must not cut the stop ramp short.
  return exchange(tensions, false, nullptr) == TransportStatus::kOk;
}

std::string ServoTick::failure_message() const {
  const TickResult &r = result_;
  if (r.status == TransportStatus::kNoDevice) return transport_.error_message();
  if (r.garbage)
    return "The SPIDAR-G's answers make no sense (" + std::to_string(consecutive_errors_) +
           " in a row whose DA echo is not what was sent): is this an SH4 amp "
           "(0x0CEC:0x0205)? Replug it.";
  return "The SPIDAR-G stopped answering (" + std::to_string(consecutive_errors_) +
         " failed exchanges in a row, last: " + transport_status_name(r.status) +
         "): " + transport_.error_message();
}

}  // namespace haptic::spidar
