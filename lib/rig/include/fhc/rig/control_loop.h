// The per-tick control algorithm of the rig, shared by capture (hardware or sim, paced) and
// by every in-memory run (replay, tuning, tests), so a captured session and an in-memory run
// are the same computation (DESIGN §7):
//     read counts → calibrate → FK → coordinator → both robot controllers → command
// The safety supervisor and the pacing live outside, in the capture loop.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <vector>

#include "fhc/control/robot_controller.h"
#include "fhc/control/trajectory.h"
#include "fhc/coord/coordinator.h"
#include "fhc/daq/daq_device.h"
#include "fhc/experiment/control_setup.h"
#include "fhc/model/scara.h"
#include "fhc/model/sensor.h"
#include "fhc/session/record.h"

namespace fhc::rig {

/// Status of one tick, for the supervisor (SupervisorInput::status): a command the joint
/// controllers cannot follow (IK failed) means the robot is being driven towards its last
/// valid joint reference instead of the command, i.e. the loop is no longer doing what it
/// was asked to.
struct TickStatus {
  bool command_unreachable = false;  ///< a robot's IMC command left its workspace
  bool desired_unreachable = false;  ///< the taught trajectory left a robot's workspace
  /// The first robot (1 or 2) whose point failed, 0: none; the point (the IMC command, or
  /// the desired cuff position when only that failed) [m] and why IK refused it.
  int robot = 0;
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
  model::IkStatus ik = model::IkStatus::kOk;
};

/// Measured joint angles [robot] from a reading, with the controllers' calibration (the one
/// implementation of this step: the control loop and teach-in both use it). noexcept.
std::array<Eigen::Vector2d, 2> CalibratedAngles(const experiment::ControlSetup& setup,
                                                const daq::DaqReading& reading) noexcept;

/// An external compensation replacing the coordinator's output, for offline studies only
/// (the optimal-control oracle, fhc/oracle/oracle.h): at tick k in [first_tick, first_tick +
/// r.size()) the loop adds r[k − first_tick] = {R1, R2} [m] to the robots' references exactly
/// where the coordinator's R1, R2 of tick k would go (same tick, same information delay);
/// outside that span R1 = R2 = 0. The coordinator still runs (its e_A and switch state are
/// recorded); only its R is replaced. The loop does not own the data.
struct CompensationOverride {
  long first_tick = 0;
  std::span<const std::array<Eigen::Vector2d, 2>> r;
};

class ControlLoop {
 public:
  /// control::DesiredJointMotion of a trajectory per robot, computed once: entry k for the
  /// trajectory's stored sample k, the last entry for ticks past the end (at rest);
  /// reachable false where IK failed. Empty for a trajectory without stored samples (a
  /// CSV, evaluated tick by tick). It depends on the trajectory and on the setup's geometry
  /// and elbows only, not on the coordinator or the controller tuning, so the runs of one
  /// exercise that differ in those share one (immutable: threads may share it).
  struct DesiredMotion {
    std::array<std::vector<std::array<control::JointTarget, 2>>, 2> joint;
    std::array<std::vector<char>, 2> reachable;
  };
  /// The table of `trajectory` for `setup`'s geometry and elbows (allocates; not real-time).
  static std::shared_ptr<const DesiredMotion> MakeDesiredMotion(
      const experiment::ControlSetup& setup, const control::Trajectory& trajectory);

  /// Validates and builds everything (throws fhc::Error(kConfig)). The trajectory must
  /// outlive the loop and be sampled at setup.rate_hz.
  ControlLoop(const experiment::ControlSetup& setup, const control::Trajectory& trajectory);
  /// The same with the trajectory's desired motion built beforehand by MakeDesiredMotion for
  /// this trajectory and a setup of the same geometry and elbows (a run of a prepared
  /// exercise, rig::CapturePlan): the loop is the one the constructor above builds. A table
  /// whose size does not fit the trajectory is an internal error (kSoftware).
  ControlLoop(const experiment::ControlSetup& setup, const control::Trajectory& trajectory,
              std::shared_ptr<const DesiredMotion> desired);

  /// Start at tick 0 from a first reading: controllers at rest at the measured posture,
  /// coordinator disengaged. Learned weights are kept (Reset between repetitions).
  void Reset(const daq::DaqReading& reading) noexcept;

  /// One control tick: fills `record` (everything but the loop timings and sim truth) and
  /// returns the motor voltages. noexcept, allocation-free.
  daq::DaqCommand Step(const daq::DaqReading& reading, session::TickRecord& record,
                       TickStatus& status) noexcept;

  long tick() const noexcept { return tick_; }
  double period() const noexcept { return 1.0 / setup_.rate_hz; }
  const experiment::ControlSetup& setup() const noexcept { return setup_; }
  control::RobotController& robot(int r) noexcept { return robots_[static_cast<std::size_t>(r)]; }
  const control::RobotController& robot(int r) const noexcept {
    return robots_[static_cast<std::size_t>(r)];
  }
  coord::Coordinator& coordinator() noexcept { return coordinator_; }
  const control::Trajectory& trajectory() const noexcept { return *trajectory_; }

  /// Fault injection (the capture's sim.faults.command_offset): from the next Step on, robot
  /// r's (0-based) IMC command carries `offset` [m] (RobotController::SetCommandOffset).
  void SetCommandOffset(int r, const Eigen::Vector2d& offset) noexcept {
    robots_[static_cast<std::size_t>(r)].SetCommandOffset(offset);
  }

  /// Measured joint angles [robot] from a reading (calibration applied).
  std::array<Eigen::Vector2d, 2> Calibrate(const daq::DaqReading& reading) const noexcept;

  /// Offline only: from the next Step on, the compensation comes from `override` (nullptr:
  /// the coordinator's again). `override` must outlive its use; a copy of the loop shares it.
  void SetCompensationOverride(const CompensationOverride* override) noexcept {
    override_ = override;
  }

 private:
  void NoteUnreachable(int r, const control::RobotControlOutput& o, const Eigen::Vector2d& desired,
                       TickStatus& status) const noexcept;

  experiment::ControlSetup setup_;
  const control::Trajectory* trajectory_;
  std::array<control::RobotController, 2> robots_;
  coord::Coordinator coordinator_;
  // The trajectory's desired joint motion (DesiredMotion). Shared and constant, so a copy
  // of the loop (a snapshot of its state) does not copy it.
  std::shared_ptr<const DesiredMotion> desired_;
  const CompensationOverride* override_ = nullptr;
  long tick_ = 0;
};

}  // namespace fhc::rig
