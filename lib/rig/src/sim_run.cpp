#include "fhc/rig/sim_run.h"

#include "fhc/experiment/capture_config.h"

namespace fhc::rig {
namespace {
std::size_t U(int i) { return static_cast<std::size_t>(i); }
}  // namespace

void FillTruth(const model::RigTruth& truth, session::TickRecord& record) noexcept {
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) {
      record.truth.q[U(r)][U(j)] = truth.q[U(r)][j];
      record.truth.tau[U(r)][U(j)] = truth.load_torque[U(r)][j];
    }
  }
  record.truth.arm_q = {truth.arm_q[0], truth.arm_q[1]};
}

SimRunResult RunOnSim(SimDaq& daq, ControlLoop& loop, const Eigen::Vector2d& arm_start, long ticks,
                      const std::function<void(const session::TickRecord&)>& on_tick) {
  daq.plant().Reset(arm_start);
  if (daq.state() == daq::DaqState::kUnconfigured) {
    daq::DaqConfig config;
    config.channels = experiment::SimChannelMap(daq.plant().params());
    daq.Configure(config);
  }
  if (daq.state() != daq::DaqState::kActive) daq.Activate();
  SimRunResult result;
  result.records.resize(static_cast<std::size_t>(ticks));
  daq::DaqReading reading;
  for (long k = 0; k < ticks; ++k) {
    daq.Read(reading);
    if (k == 0) loop.Reset(reading);
    session::TickRecord& record = result.records[static_cast<std::size_t>(k)];
    TickStatus status;
    const daq::DaqCommand command = loop.Step(reading, record, status);
    FillTruth(daq.plant().truth(), record);
    result.command_unreachable_ticks += status.command_unreachable;
    result.desired_unreachable_ticks += status.desired_unreachable;
    daq.Write(command);
    if (on_tick) on_tick(record);
  }
  daq.Deactivate();
  return result;
}

}  // namespace fhc::rig
