#include "fhc/rig/supervisor.h"

#include <cmath>

namespace fhc::rig {
namespace {
std::size_t U(int i) { return static_cast<std::size_t>(i); }
}  // namespace

std::string_view TripCauseName(TripCause cause) noexcept {
  switch (cause) {
    case TripCause::kNone:
      return "none";
    case TripCause::kInterrupt:
      return "interrupt";
    case TripCause::kDaqFault:
      return "daq_fault";
    case TripCause::kAdcRail:
      return "adc_rail";
    case TripCause::kSensorJump:
      return "sensor_jump";
    case TripCause::kSensorFrozen:
      return "sensor_frozen";
    case TripCause::kJointRange:
      return "joint_range";
    case TripCause::kJointSpeed:
      return "joint_speed";
    case TripCause::kMotorVoltage:
      return "motor_voltage";
    case TripCause::kTwist:
      return "twist";
    case TripCause::kOverrunBurst:
      return "overrun_burst";
    case TripCause::kCommandUnreachable:
      return "command_unreachable";
    case TripCause::kDesiredUnreachable:
      return "desired_unreachable";
    case TripCause::kIoError:
      return "io_error";
  }
  return "unknown";
}

SafetySupervisor::SafetySupervisor(const experiment::SafetyLimits& limits,
                                   const experiment::ControlSetup& setup,
                                   const daq::DaqChannelMap& channels)
    : limits_(limits),
      period_(1.0 / setup.rate_hz),
      frozen_ticks_(std::lround(limits.frozen_time * setup.rate_hz)),
      geometry_(setup.geometry) {
  if (limits_.speed_window > kMaxWindow) limits_.speed_window = kMaxWindow;
  if (limits_.speed_window < 1) limits_.speed_window = 1;
  if (frozen_ticks_ < 1) frozen_ticks_ = 1;
  for (int k = 0; k < daq::kNumJoints; ++k) {
    const model::ScaraGeometry& g = setup.geometry[U(k / 2)];
    q_low_[U(k)] = g.q_min[k % 2] + limits.joint_margin;
    q_high_[U(k)] = g.q_max[k % 2] - limits.joint_margin;
    max_count_[U(k)] = daq::MaxCount(channels.joints[U(k)]);
  }
  Reset();
}

void SafetySupervisor::Reset() noexcept {
  ticks_seen_ = 0;
  trip_ = {};
  frozen_run_.fill(0);
  previous_volts_.fill(0.0);
  previous_counts_.fill(0);
}

void SafetySupervisor::Latch(TripCause cause, const session::TickRecord& r, int joint, double value,
                             double limit) noexcept {
  trip_ = Trip{};
  trip_.cause = cause;
  trip_.tick = static_cast<long>(r.tick);
  trip_.t = r.t;
  trip_.joint = joint;
  trip_.value = value;
  trip_.limit = limit;
}

bool SafetySupervisor::CheckReach(const TickStatus& status, const session::TickRecord& r) noexcept {
  if (!status.command_unreachable && !status.desired_unreachable) return false;
  const TripCause cause =
      status.command_unreachable ? TripCause::kCommandUnreachable : TripCause::kDesiredUnreachable;
  const int robot = status.robot >= 1 && status.robot <= 2 ? status.robot : 1;
  const model::ScaraGeometry& g = geometry_[U(robot - 1)];
  const double distance = std::hypot(status.point.x() - g.base.x, status.point.y() - g.base.y);
  const double inner = std::abs(g.l1 - g.l2);
  const bool out_of_reach = status.ik == model::IkStatus::kOutOfReach;
  const double limit = out_of_reach && distance < inner ? inner : g.l1 + g.l2;
  Latch(cause, r, -1, distance, limit);
  trip_.robot = robot;
  trip_.x = status.point.x();
  trip_.y = status.point.y();
  trip_.reason = out_of_reach ? "out of reach" : "outside the joint limits";
  return true;
}

namespace {

// What one check found: the cause (kNone: it passed), the joint and the values to latch.
// The checks below are tried in Check in the order of supervisor.h's list.
struct Finding {
  TripCause cause = TripCause::kNone;
  int joint = -1;
  double value = 0.0;
  double limit = 0.0;
};
using JointValues = std::array<double, daq::kNumJoints>;
template <std::size_t N>
using AngleHistory = std::array<std::array<double, N>, daq::kNumJoints>;

bool Passed(const Finding& f) noexcept { return f.cause == TripCause::kNone; }

// interrupt, io_error, daq_fault.
Finding CheckLoopInput(const SupervisorInput& in) noexcept {
  if (in.stop_signal != 0)
    return {TripCause::kInterrupt, -1, static_cast<double>(in.stop_signal), 0};
  if (in.output_failed) return {TripCause::kIoError, -1, 0, 0};
  if (in.read_status != daq::DaqStatus::kOk && in.read_status != daq::DaqStatus::kClamped) {
    return {TripCause::kDaqFault, -1, static_cast<double>(in.read_status), 0};
  }
  return {};
}

// adc_rail: a count within rail_margin of 0 or of the channel's full scale.
Finding CheckAdcRails(const daq::DaqReading& reading,
                      const std::array<std::int32_t, daq::kNumJoints>& max_count,
                      int rail_margin) noexcept {
  for (int j = 0; j < daq::kNumJoints; ++j) {
    const std::int32_t c = reading.counts[U(j)];
    if (c <= rail_margin) {
      return {TripCause::kAdcRail, j, static_cast<double>(c), static_cast<double>(rail_margin)};
    }
    if (c >= max_count[U(j)] - rail_margin) {
      return {TripCause::kAdcRail, j, static_cast<double>(c),
              static_cast<double>(max_count[U(j)] - rail_margin)};
    }
  }
  return {};
}

// sensor_jump: |q_k − q_{k−1}| against the previous tick's slot of the ring.
template <std::size_t N>
Finding CheckSensorJump(const JointValues& q, const AngleHistory<N>& history, int prev_slot,
                        double max_angle_step) noexcept {
  for (int j = 0; j < daq::kNumJoints; ++j) {
    const double step = std::abs(q[U(j)] - history[U(j)][U(prev_slot)]);
    if (!(step <= max_angle_step)) return {TripCause::kSensorJump, j, step, max_angle_step};
  }
  return {};
}

// sensor_frozen: the run of identical counts while driven, in seconds.
Finding CheckFrozen(const std::array<long, daq::kNumJoints>& frozen_run, long frozen_ticks,
                    double period, double frozen_time) noexcept {
  for (int j = 0; j < daq::kNumJoints; ++j) {
    if (frozen_run[U(j)] >= frozen_ticks) {
      return {TripCause::kSensorFrozen, j, static_cast<double>(frozen_run[U(j)]) * period,
              frozen_time};
    }
  }
  return {};
}

// joint_range.
Finding CheckJointRange(const JointValues& q, const JointValues& q_low,
                        const JointValues& q_high) noexcept {
  for (int j = 0; j < daq::kNumJoints; ++j) {
    if (!(q[U(j)] >= q_low[U(j)])) return {TripCause::kJointRange, j, q[U(j)], q_low[U(j)]};
    if (!(q[U(j)] <= q_high[U(j)])) return {TripCause::kJointRange, j, q[U(j)], q_high[U(j)]};
  }
  return {};
}

// joint_speed: |q_k − q_{k−n}| / (n·Δt), n = min(k, speed_window), from the ring of
// `slots` angles (k > 0).
template <std::size_t N>
Finding CheckJointSpeed(const JointValues& q, const AngleHistory<N>& history, long k, int slots,
                        int speed_window, double period, double max_joint_speed) noexcept {
  const long n = k < speed_window ? k : speed_window;
  const int then_slot = static_cast<int>((k - n) % slots);
  for (int j = 0; j < daq::kNumJoints; ++j) {
    const double speed =
        std::abs(q[U(j)] - history[U(j)][U(then_slot)]) / (static_cast<double>(n) * period);
    if (speed > max_joint_speed) return {TripCause::kJointSpeed, j, speed, max_joint_speed};
  }
  return {};
}

// motor_voltage: also trips on a command that is not finite.
Finding CheckMotorVoltage(const JointValues& u, double max_motor_volts) noexcept {
  for (int j = 0; j < daq::kNumJoints; ++j) {
    if (!(std::abs(u[U(j)]) <= max_motor_volts)) {
      return {TripCause::kMotorVoltage, j, u[U(j)], max_motor_volts};
    }
  }
  return {};
}

// twist: |e_A| (eqs. 5–6); overrun_burst.
Finding CheckTwistAndOverruns(const session::TickRecord& r, const SupervisorInput& in,
                              const experiment::SafetyLimits& limits) noexcept {
  const double twist = std::hypot(r.coord.e_a[0], r.coord.e_a[1]);
  if (!(twist <= limits.twist_limit)) return {TripCause::kTwist, -1, twist, limits.twist_limit};
  if (in.consecutive_overruns >= limits.max_consecutive_overruns) {
    return {TripCause::kOverrunBurst, -1, static_cast<double>(in.consecutive_overruns),
            static_cast<double>(limits.max_consecutive_overruns)};
  }
  return {};
}

}  // namespace

bool SafetySupervisor::Check(const SupervisorInput& in) noexcept {
  if (tripped()) return true;
  const session::TickRecord& r = *in.record;
  const daq::DaqReading& reading = *in.reading;
  const long k = ticks_seen_++;
  const int slots = kMaxWindow + 1;
  const int now_slot = static_cast<int>(k % slots);
  std::array<double, daq::kNumJoints> q{}, u{};
  for (int j = 0; j < daq::kNumJoints; ++j) {
    q[U(j)] = r.robot[U(j / 2)].q[U(j % 2)];
    u[U(j)] = r.robot[U(j / 2)].u[U(j % 2)];
    q_history_[U(j)][U(now_slot)] = q[U(j)];
  }
  // Keep the frozen-sensor run lengths current even on a tick that trips on something else.
  for (int j = 0; j < daq::kNumJoints; ++j) {
    const bool same = k > 0 && reading.counts[U(j)] == previous_counts_[U(j)];
    const bool driven = std::abs(previous_volts_[U(j)]) > limits_.frozen_min_volts;
    frozen_run_[U(j)] = (same && driven) ? frozen_run_[U(j)] + 1 : 0;
    previous_counts_[U(j)] = reading.counts[U(j)];
    previous_volts_[U(j)] = u[U(j)];
  }

  Finding f = CheckLoopInput(in);
  if (Passed(f)) f = CheckAdcRails(reading, max_count_, limits_.rail_margin_counts);
  if (Passed(f) && k > 0) {
    const int prev_slot = static_cast<int>((k - 1) % slots);
    f = CheckSensorJump(q, q_history_, prev_slot, limits_.max_angle_step);
  }
  if (Passed(f)) f = CheckFrozen(frozen_run_, frozen_ticks_, period_, limits_.frozen_time);
  if (Passed(f)) f = CheckJointRange(q, q_low_, q_high_);
  if (Passed(f) && k > 0) {
    f = CheckJointSpeed(q, q_history_, k, slots, limits_.speed_window, period_,
                        limits_.max_joint_speed);
  }
  if (Passed(f) && in.status != nullptr && CheckReach(*in.status, r)) return true;
  if (Passed(f)) f = CheckMotorVoltage(u, limits_.max_motor_volts);
  if (Passed(f)) f = CheckTwistAndOverruns(r, in, limits_);
  if (Passed(f)) return false;
  Latch(f.cause, r, f.joint, f.value, f.limit);
  return true;
}

}  // namespace fhc::rig
