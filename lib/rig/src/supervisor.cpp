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
  }
  return "unknown";
}

SafetySupervisor::SafetySupervisor(const experiment::SafetyLimits& limits,
                                   const experiment::ControlSetup& setup,
                                   const daq::DaqChannelMap& channels)
    : limits_(limits),
      period_(1.0 / setup.rate_hz),
      frozen_ticks_(std::lround(limits.frozen_time * setup.rate_hz)) {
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
  trip_ = {cause, static_cast<long>(r.tick), r.t, joint, value, limit};
}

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

  if (in.stop_signal != 0) {
    Latch(TripCause::kInterrupt, r, -1, in.stop_signal, 0);
    return true;
  }
  if (in.read_status != daq::DaqStatus::kOk && in.read_status != daq::DaqStatus::kClamped) {
    Latch(TripCause::kDaqFault, r, -1, static_cast<double>(in.read_status), 0);
    return true;
  }
  for (int j = 0; j < daq::kNumJoints; ++j) {
    const std::int32_t c = reading.counts[U(j)];
    if (c <= limits_.rail_margin_counts) {
      Latch(TripCause::kAdcRail, r, j, c, limits_.rail_margin_counts);
      return true;
    }
    if (c >= max_count_[U(j)] - limits_.rail_margin_counts) {
      Latch(TripCause::kAdcRail, r, j, c, max_count_[U(j)] - limits_.rail_margin_counts);
      return true;
    }
  }
  if (k > 0) {
    const int prev_slot = static_cast<int>((k - 1) % slots);
    for (int j = 0; j < daq::kNumJoints; ++j) {
      const double step = std::abs(q[U(j)] - q_history_[U(j)][U(prev_slot)]);
      if (!(step <= limits_.max_angle_step)) {
        Latch(TripCause::kSensorJump, r, j, step, limits_.max_angle_step);
        return true;
      }
    }
  }
  for (int j = 0; j < daq::kNumJoints; ++j) {
    if (frozen_run_[U(j)] >= frozen_ticks_) {
      Latch(TripCause::kSensorFrozen, r, j, static_cast<double>(frozen_run_[U(j)]) * period_,
            limits_.frozen_time);
      return true;
    }
  }
  for (int j = 0; j < daq::kNumJoints; ++j) {
    if (!(q[U(j)] >= q_low_[U(j)])) {
      Latch(TripCause::kJointRange, r, j, q[U(j)], q_low_[U(j)]);
      return true;
    }
    if (!(q[U(j)] <= q_high_[U(j)])) {
      Latch(TripCause::kJointRange, r, j, q[U(j)], q_high_[U(j)]);
      return true;
    }
  }
  if (k > 0) {
    const long n = k < limits_.speed_window ? k : limits_.speed_window;
    const int then_slot = static_cast<int>((k - n) % slots);
    for (int j = 0; j < daq::kNumJoints; ++j) {
      const double speed =
          std::abs(q[U(j)] - q_history_[U(j)][U(then_slot)]) / (static_cast<double>(n) * period_);
      if (speed > limits_.max_joint_speed) {
        Latch(TripCause::kJointSpeed, r, j, speed, limits_.max_joint_speed);
        return true;
      }
    }
  }
  for (int j = 0; j < daq::kNumJoints; ++j) {
    if (!(std::abs(u[U(j)]) <= limits_.max_motor_volts)) {
      Latch(TripCause::kMotorVoltage, r, j, u[U(j)], limits_.max_motor_volts);
      return true;
    }
  }
  const double twist = std::hypot(r.coord.e_a[0], r.coord.e_a[1]);
  if (!(twist <= limits_.twist_limit)) {
    Latch(TripCause::kTwist, r, -1, twist, limits_.twist_limit);
    return true;
  }
  if (in.consecutive_overruns >= limits_.max_consecutive_overruns) {
    Latch(TripCause::kOverrunBurst, r, -1, in.consecutive_overruns,
          limits_.max_consecutive_overruns);
    return true;
  }
  return false;
}

}  // namespace fhc::rig
