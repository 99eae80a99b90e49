// The load-time check of a taught trajectory against the robots that are to follow it: every
// sample, not only the first, must be a cuff position each robot can reach (its link lengths
// and elbow), with joint angles inside the supervisor's software range of motion and joint
// speeds below its speed limit — else the run would drive the motors at full voltage
// towards a stale reference until some later trip.
#pragma once

#include <string>

#include "fhc/control/trajectory.h"
#include "fhc/experiment/control_setup.h"

namespace fhc::experiment {

/// Limits the check applies (SafetyLimits' joint_margin and max_joint_speed).
struct TrajectoryLimits {
  double joint_margin = 0.1;     ///< [rad] inside each joint's stops (q_min, q_max)
  double max_joint_speed = 3.0;  ///< [rad/s] |q̇| the trajectory may ask of any joint
};

/// Checks every row of a CSV trajectory (Trajectory::source_rows) and every sample at the
/// control rate (the spline between rows, and the joint speeds J⁻¹ẋ it asks for), robot r
/// against setup.geometry[r] with setup.controller[r].elbow. Throws fhc::Error(kConfig)
/// naming `source` (the CSV file for a CSV), the first offending row — its line and time for
/// a CSV (for a sample between rows: the nearest row), the time otherwise — and why.
void CheckTrajectory(const control::Trajectory& trajectory, const ControlSetup& setup,
                     const TrajectoryLimits& limits, const std::string& source);

}  // namespace fhc::experiment
