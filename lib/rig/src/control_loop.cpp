#include "fhc/rig/control_loop.h"

#include <algorithm>
#include <string>

#include "fhc/core/status.h"

namespace fhc::rig {

namespace {
std::size_t U(int i) { return static_cast<std::size_t>(i); }
}  // namespace

std::shared_ptr<const ControlLoop::DesiredMotion> ControlLoop::MakeDesiredMotion(
    const experiment::ControlSetup& setup, const control::Trajectory& trajectory) {
  // One entry per stored sample of the trajectory and one for the final pose at rest; a
  // trajectory evaluated tick by tick (stored() == 0, a CSV) gets its joint motion in Step.
  const long stored = trajectory.stored();
  auto desired = std::make_shared<DesiredMotion>();
  for (int r = 0; r < 2; ++r) {
    if (stored == 0) break;
    desired->joint[U(r)].resize(static_cast<std::size_t>(stored + 1));
    desired->reachable[U(r)].resize(static_cast<std::size_t>(stored + 1));
    for (long k = 0; k <= stored; ++k) {
      const control::CuffTarget c = trajectory.At(k < stored ? k : trajectory.size());
      desired->reachable[U(r)][static_cast<std::size_t>(k)] = control::DesiredJointMotion(
          setup.geometry[U(r)], setup.controller[U(r)].elbow, r == 0 ? c.x1 : c.x2,
          r == 0 ? c.v1 : c.v2, r == 0 ? c.a1 : c.a2,
          desired->joint[U(r)][static_cast<std::size_t>(k)]);
    }
  }
  return desired;
}

ControlLoop::ControlLoop(const experiment::ControlSetup& setup,
                         const control::Trajectory& trajectory)
    : ControlLoop(setup, trajectory, nullptr) {}

ControlLoop::ControlLoop(const experiment::ControlSetup& setup,
                         const control::Trajectory& trajectory,
                         std::shared_ptr<const DesiredMotion> desired)
    : setup_(setup),
      trajectory_(&trajectory),
      robots_{control::RobotController(setup.geometry[0], setup.controller[0]),
              control::RobotController(setup.geometry[1], setup.controller[1])},
      coordinator_(setup.coordinator, setup.coordinator_params,
                   experiment::CoordinatorTimingFor(setup)) {
  if (!(setup.rate_hz > 0.0)) throw Error(ExitCode::kConfig, "control loop: rate must be > 0 Hz");
  if (trajectory.empty()) throw Error(ExitCode::kConfig, "control loop: empty trajectory");
  if (std::abs(trajectory.rate_hz() - setup.rate_hz) > 1e-9 * setup.rate_hz) {
    throw Error(ExitCode::kConfig,
                "control loop: trajectory sampled at " + std::to_string(trajectory.rate_hz()) +
                    " Hz but the loop runs at " + std::to_string(setup.rate_hz) + " Hz");
  }
  // Built here unless given (the delegating constructor passes none).
  if (desired == nullptr) desired = MakeDesiredMotion(setup, trajectory);
  const long stored = trajectory.stored();
  const std::size_t rows = stored == 0 ? 0 : static_cast<std::size_t>(stored + 1);
  for (int r = 0; r < 2; ++r) {
    if (desired->joint[U(r)].size() != rows || desired->reachable[U(r)].size() != rows) {
      throw Error(ExitCode::kSoftware, "control loop: the desired motion table has " +
                                           std::to_string(desired->joint[U(r)].size()) +
                                           " rows for robot " + std::to_string(r + 1) +
                                           ", the trajectory needs " + std::to_string(rows));
    }
  }
  desired_ = std::move(desired);
}

std::array<Eigen::Vector2d, 2> CalibratedAngles(const experiment::ControlSetup& setup,
                                                const daq::DaqReading& reading) noexcept {
  std::array<Eigen::Vector2d, 2> q;
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) {
      q[U(r)][j] = model::CountsToAngle(setup.calibration[U(r)][U(j)],
                                        reading.counts[U(daq::JointIndex(r + 1, j + 1))]);
    }
  }
  return q;
}

std::array<Eigen::Vector2d, 2> ControlLoop::Calibrate(
    const daq::DaqReading& reading) const noexcept {
  return CalibratedAngles(setup_, reading);
}

void ControlLoop::Reset(const daq::DaqReading& reading) noexcept {
  const std::array<Eigen::Vector2d, 2> q = Calibrate(reading);
  for (int r = 0; r < 2; ++r) robots_[U(r)].Reset(q[U(r)]);
  coordinator_.Reset();
  tick_ = 0;
}

void ControlLoop::NoteUnreachable(int r, const control::RobotControlOutput& o,
                                  const Eigen::Vector2d& desired,
                                  TickStatus& status) const noexcept {
  // The command's own IK status comes with the output (a failed desired point overrides
  // `o.status`); only a failed desired point is solved again, to name why.
  const model::ScaraGeometry& g = setup_.geometry[U(r)];
  const model::Elbow elbow = setup_.controller[U(r)].elbow;
  const model::IkStatus command_ik = o.command_ik;
  const bool command_bad = command_ik != model::IkStatus::kOk;
  const bool desired_bad = o.status == control::RobotControlStatus::kDesiredUnreachable;
  status.command_unreachable |= command_bad;
  status.desired_unreachable |= desired_bad;
  if (status.robot != 0 || !(command_bad || desired_bad)) return;
  status.robot = r + 1;
  status.point = command_bad ? o.command : desired;
  status.ik = command_bad ? command_ik : model::InverseKinematics(g, desired, elbow).status;
}

daq::DaqCommand ControlLoop::Step(const daq::DaqReading& reading, session::TickRecord& record,
                                  TickStatus& status) noexcept {
  const double ts = period();
  const control::CuffTarget target = trajectory_->At(tick_);
  const std::array<Eigen::Vector2d, 2> q = Calibrate(reading);
  // The controllers' own geometry (copies of setup_.geometry), so x is exactly what their
  // Step would compute and is passed on to them.
  const std::array<Eigen::Vector2d, 2> x = {model::ForwardKinematics(robots_[0].geometry(), q[0]),
                                            model::ForwardKinematics(robots_[1].geometry(), q[1])};
  // Coordinator on the measured cuff positions against the taught ones (paper eqs. 1, 5, 6).
  coord::CoordinatorOutput c = coordinator_.Step(x[0], x[1], target.x1, target.x2);
  if (override_ != nullptr) {
    // Offline oracle: its R replaces the coordinator's, zero outside its span.
    const long i = tick_ - override_->first_tick;
    const bool inside = i >= 0 && static_cast<std::size_t>(i) < override_->r.size();
    c.r1 = inside ? override_->r[static_cast<std::size_t>(i)][0] : Eigen::Vector2d::Zero();
    c.r2 = inside ? override_->r[static_cast<std::size_t>(i)][1] : Eigen::Vector2d::Zero();
  }

  // The precomputed joint motion of this tick's stored sample (the held one past the
  // stored samples, the rest pose past the end), or computed now from the target.
  const long stored = trajectory_->stored();
  const std::size_t row =
      static_cast<std::size_t>(tick_ >= trajectory_->size() ? stored : std::min(tick_, stored - 1));
  std::array<std::array<control::JointTarget, 2>, 2> now;
  auto joint_targets = [&](int r) -> const std::array<control::JointTarget, 2>* {
    if (stored == 0) {
      const bool ok = control::DesiredJointMotion(
          setup_.geometry[U(r)], setup_.controller[U(r)].elbow, r == 0 ? target.x1 : target.x2,
          r == 0 ? target.v1 : target.v2, r == 0 ? target.a1 : target.a2, now[U(r)]);
      return ok ? &now[U(r)] : nullptr;
    }
    return desired_->reachable[U(r)][row] ? &desired_->joint[U(r)][row] : nullptr;
  };
  const control::RobotControlOutput out1 =
      robots_[0].Step(target.x1, joint_targets(0), c.r1, q[0], x[0], ts);
  const control::RobotControlOutput out2 =
      robots_[1].Step(target.x2, joint_targets(1), c.r2, q[1], x[1], ts);

  status = {};
  daq::DaqCommand command;
  record.t = static_cast<double>(tick_) * ts;
  record.tick = tick_;
  const control::RobotControlOutput* outs[2] = {&out1, &out2};
  const Eigen::Vector2d* desired[2] = {&target.x1, &target.x2};
  for (int r = 0; r < 2; ++r) {
    const control::RobotControlOutput& o = *outs[r];
    session::RobotRecord& rr = record.robot[U(r)];
    for (int j = 0; j < 2; ++j) {
      rr.q[U(j)] = q[U(r)][j];
      rr.counts[U(j)] = reading.counts[U(daq::JointIndex(r + 1, j + 1))];
      rr.qref[U(j)] = o.q_ref[j];
      rr.u[U(j)] = o.voltage[j];
      rr.x[U(j)] = o.x[j];
      rr.xd[U(j)] = (*desired[r])[j];
      rr.xref[U(j)] = o.x_ref[j];
      command.motor_volts[U(daq::JointIndex(r + 1, j + 1))] = o.voltage[j];
    }
    NoteUnreachable(r, o, *desired[r], status);
  }
  for (int a = 0; a < 2; ++a) {
    record.coord.e_a[U(a)] = c.e_a[a];
    record.coord.r1[U(a)] = c.r1[a];
    record.coord.r2[U(a)] = c.r2[a];
    record.coord.engaged[U(a)] = c.engaged[U(a)] ? 1 : 0;
  }
  ++tick_;
  return command;
}

}  // namespace fhc::rig
