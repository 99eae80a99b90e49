// External load torque from a log and a fitted robot model, for closed-mode replay
// of sessions without simulated truth. Inverting each robot's joint equation (robot.h)
//   τ_load = M(q)·q̈ + c(q, q̇) + τ_f(q̇) − τ_drive(V, q̇)
// with q, q̇, q̈ from the zero-phase low-passed measured angles at the middle of each hold
// interval (as the equation-error fit forms them) and V the amplifier output of the
// logged command, gives the torque the patient's arm applied at the robot's joints, period
// by period. fhc-replay feeds it to the fitted plant as an exogenous load
// (model::RigParams::joint_torque_profile) with the arm model detached: the replayed arm
// pushes as the real one did at each instant, whatever the counterfactual coordinator
// changes — a first-order account that ignores how the arm would have reacted.
#pragma once

#include <vector>

#include "fhc/ident/data.h"
#include "fhc/model/robot.h"

namespace fhc::ident {

struct LoadTorqueOptions {
  /// [Hz] zero-phase low-pass of the angles before differentiation. 20 Hz passes the
  /// sudden load change within ~20 ms while keeping the 14-bit quantisation noise of q̈ at
  /// ~1e-2 N·m on the default rig.
  double cutoff = 20.0;
  /// [rad/s] width of the Coulomb sign in the estimate (the model's own is ~1e-3). A joint
  /// slower than this is within the differentiated angles' noise, and its static friction
  /// is anywhere in ±τc: the estimate fades the Coulomb term out there instead of
  /// flipping it with the noise, so near standstill the load may err by up to τc.
  double friction_speed = 0.02;
};

/// τ_load [N·m] of robot `series.robot` during each period k of `series` (u in DAQ volts,
/// see ToDaqVolts; drives with L = 0 are assumed, as identification does). The first and
/// last periods, which lack a central difference, repeat their neighbours. Throws
/// fhc::Error(kDataError) for fewer than 8 samples and kConfig for a bad cut-off.
std::vector<model::Vector2> EstimateLoadTorque(const RobotSeries& series,
                                               const model::RobotModel& model,
                                               const LoadTorqueOptions& options = {});

}  // namespace fhc::ident
