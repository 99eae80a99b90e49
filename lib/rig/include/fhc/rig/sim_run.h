// In-memory closed-loop runs on the simulated rig: the capture sequence (read → tick →
// write) without pacing, threads or files. Used by tests, replay (closed mode) and tuning;
// a captured sim session and a RunOnSim with the same configuration give the same records.
#pragma once

#include <functional>
#include <vector>

#include "fhc/experiment/control_setup.h"
#include "fhc/experiment/exercise.h"
#include "fhc/rig/control_loop.h"
#include "fhc/rig/sim_daq.h"
#include "fhc/session/record.h"

namespace fhc::rig {

/// The records of one run. truth columns are filled from the simulation.
struct SimRunResult {
  std::vector<session::TickRecord> records;
  long command_unreachable_ticks = 0;
  long desired_unreachable_ticks = 0;
};

/// Reset the plant to the exercise's start (arm posture, load events, arm attachment),
/// activate the device, and run `ticks` control ticks. `on_tick` (optional) sees every
/// record (e.g. for progress). The device is deactivated at the end.
SimRunResult RunOnSim(SimDaq& daq, ControlLoop& loop, const Eigen::Vector2d& arm_start, long ticks,
                      const std::function<void(const session::TickRecord&)>& on_tick = {});

/// Copy the simulation truth at the reading instant into a record's true_ columns.
void FillTruth(const model::RigTruth& truth, session::TickRecord& record) noexcept;

}  // namespace fhc::rig
