// The safety supervisor (DESIGN §7): checked every
// tick between the controllers and the DAQ write. A patient's arm is in the loop, so any
// implausible or dangerous condition stops the robots: the trip latches, the capture writes
// 0 V on every motor in that same tick, logs the cause with its values and closes the
// session (status safety_stop, exit code 3; interrupted, 130, for a stop signal; io_error,
// 74, when the session can no longer be written).
//
// Checks, in the order they are tried (the first that fires is the cause):
//   interrupt       a stop signal arrived (SIGINT, SIGTERM, SIGHUP, …: the signal thread's
//                   flag; value is the signal number)
//   io_error        the session writer failed (full disk, file-size limit, EIO): a run
//                   that is no longer recorded does not go on
//   daq_fault       the DAQ read failed (the backend has already written 0 V)
//   adc_rail        a reading within rail_margin_counts of 0 or full scale
//   sensor_jump     |q_k − q_{k−1}| > max_angle_step
//   sensor_frozen   identical counts for frozen_time while the joint was driven
//                   (|u| > frozen_min_volts in the previous tick)
//   joint_range     q outside [q_min + margin, q_max − margin] (the controllers' geometry)
//   joint_speed     |q_k − q_{k−n}| / (n·Δt) > max_joint_speed, n = min(k, speed_window)
//   command_unreachable  a robot's IMC command has no inverse kinematics (out of reach or
//                   outside the joint limits): the joint controllers would hold a stale
//                   reference while the Cartesian loop winds up (ControlLoop's TickStatus)
//   desired_unreachable  the taught point itself has no inverse kinematics (a trajectory
//                   that passed the load-time check never does this)
//   motor_voltage   |u| > max_motor_volts or u not finite
//   twist           |e_A| = √(e_Ax² + e_Ay²) > twist_limit (eqs. 5–6)
//   overrun_burst   max_consecutive_overruns deadlines missed in a row
// Check is noexcept and allocation-free.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "fhc/daq/daq_device.h"
#include "fhc/experiment/capture_config.h"
#include "fhc/rig/control_loop.h"
#include "fhc/session/record.h"

namespace fhc::rig {

/// Trip causes; the value is the `fault` column of samples.csv (0 = none).
enum class TripCause : std::int64_t {
  kNone = 0,
  kInterrupt = 1,
  kDaqFault = 2,
  kAdcRail = 3,
  kSensorJump = 4,
  kSensorFrozen = 5,
  kJointRange = 6,
  kJointSpeed = 7,
  kMotorVoltage = 8,
  kTwist = 9,
  kOverrunBurst = 10,
  kCommandUnreachable = 11,
  kDesiredUnreachable = 12,
  kIoError = 13,
};
/// "interrupt", "adc_rail", … (as in session.yaml and the README).
std::string_view TripCauseName(TripCause cause) noexcept;

/// What tripped, with the values that made it trip.
struct Trip {
  TripCause cause = TripCause::kNone;
  long tick = -1;
  double t = 0.0;    ///< [s]
  int joint = -1;    ///< joint index 0..3 (robot 1 joint 1 … robot 2 joint 2), −1: none
  double value = 0;  ///< the offending quantity (SI; counts for adc_rail; signal number)
  double limit = 0;  ///< the limit it broke (same unit)
  /// command_unreachable / desired_unreachable only: the robot (1, 2), the point [m, table
  /// frame] and why IK refused it ("out of reach", "outside the joint limits"). value is
  /// the point's distance from the robot's base, limit the reach bound (l1 + l2, or
  /// |l1 − l2| for a point inside the inner dead zone; l1 + l2 for a joint-limit refusal).
  int robot = 0;
  double x = 0, y = 0;
  std::string_view reason;  ///< a string literal (no allocation in the tick)
};

/// One tick's evidence. The record is the one ControlLoop::Step filled (q, u, e_A).
struct SupervisorInput {
  const daq::DaqReading* reading = nullptr;
  const session::TickRecord* record = nullptr;
  daq::DaqStatus read_status = daq::DaqStatus::kOk;
  int consecutive_overruns = 0;
  int stop_signal = 0;         ///< the signal number that asked to stop, 0: none
  bool output_failed = false;  ///< the session writer has failed (SessionWriter::failed)
  /// ControlLoop::Step's status of this tick; nullptr when no controller ran (teach-in).
  const TickStatus* status = nullptr;
};

class SafetySupervisor {
 public:
  /// Joint ranges from the controllers' geometry, rails from the channel map's ADC bits.
  SafetySupervisor(const experiment::SafetyLimits& limits, const experiment::ControlSetup& setup,
                   const daq::DaqChannelMap& channels);

  /// Forget the history (a new run starts at tick 0). Clears a latched trip.
  void Reset() noexcept;

  /// Check one tick; true when tripped (now or earlier: the trip latches).
  bool Check(const SupervisorInput& in) noexcept;

  bool tripped() const noexcept { return trip_.cause != TripCause::kNone; }
  const Trip& trip() const noexcept { return trip_; }

 private:
  static constexpr int kMaxWindow = 100;  // SafetyLimits::speed_window's upper bound
  void Latch(TripCause cause, const session::TickRecord& r, int joint, double value,
             double limit) noexcept;
  // command_unreachable / desired_unreachable from the tick status (kNone: none).
  bool CheckReach(const TickStatus& status, const session::TickRecord& r) noexcept;

  experiment::SafetyLimits limits_;
  double period_;
  long frozen_ticks_;
  std::array<double, daq::kNumJoints> q_low_{}, q_high_{};
  std::array<std::int32_t, daq::kNumJoints> max_count_{};
  std::array<model::ScaraGeometry, 2> geometry_{};
  // History: the last kMaxWindow + 1 angles per joint (ring), previous counts and volts.
  std::array<std::array<double, kMaxWindow + 1>, daq::kNumJoints> q_history_{};
  std::array<std::int32_t, daq::kNumJoints> previous_counts_{};
  std::array<double, daq::kNumJoints> previous_volts_{};
  std::array<long, daq::kNumJoints> frozen_run_{};
  long ticks_seen_ = 0;
  Trip trip_;
};

}  // namespace fhc::rig
