// The identifiable parameter set of one robot (DESIGN §4) and its map onto the
// rig model that simulation uses (model::RobotModelT).
//
// In steady current (or with L = 0) each joint j obeys, with DAQ command u_j [V] and joint
// speed q̇_j [rad/s]:
//   M(q)·q̈ + c(q, q̇) + b_j·q̇_j + τc_j·σ(q̇_j)
//       = k_j·(u_j − e_j·q̇_j)·[1 − (1 − η_j)·σ(i_j)·σ(q̇_j)]
// where (drive.h) k_j = N·Kt·G/R [N·m/V] is the ideal stall torque per DAQ volt ("drive
// gain"), e_j = Kt·N/G [V·s/rad] the back-EMF expressed in DAQ volts, η_j the gear head's
// efficiency (torque η·k when the motor drives, (2 − η)·k when it is back-driven) and
// i_j ∝ u_j − e_j·q̇_j the motor current. M and c are those of scara_dynamics.h in
// P1 = p1 + Jr1, p2, p3, Jr2 (Jr1 only ever appears added to p1). The current itself lags
// each new command by L/R (0.11 ms for the lab motors, against a 1 ms period): the
// simulation that output error and validation run (simulate.h) integrates it, with L and
// R from the config like the gear ratio; equation error takes it as algebraic.
//
// Scale: multiplying every torque-like parameter (P1, p2, p3, Jr2, b, τc, k) by one factor
// leaves the map from volts to angles unchanged, so one of them must be fixed. fhc fixes
// k1, joint 1's drive gain, from the rig config (N·Kt·G/R from the motor data sheet, the
// gear ratio and the amplifier gain), because it is the one torque scale a lab knows
// without dismantling the robot, and because whatever error it has rescales every other
// torque parameter by the same factor and leaves replay and tuning (which only map volts to
// angles) exactly as good. Fixing another torque parameter (--fix p3=...) frees k1.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <string_view>

#include "fhc/model/robot.h"

namespace fhc::ident {

/// Index of each identified parameter in the parameter vector θ.
enum Param : int {
  kP1 = 0,       ///< p1 + Jr1 [kg·m²]
  kP2,           ///< p2 [kg·m²]
  kP3,           ///< p3 [kg·m²]
  kJr2,          ///< Jr2 [kg·m²]
  kViscous1,     ///< b1 [N·m·s/rad]
  kViscous2,     ///< b2 [N·m·s/rad]
  kCoulomb1,     ///< τc1 [N·m]
  kCoulomb2,     ///< τc2 [N·m]
  kGain1,        ///< k1 [N·m/V]
  kGain2,        ///< k2 [N·m/V]
  kBackEmf1,     ///< e1 [V·s/rad]
  kBackEmf2,     ///< e2 [V·s/rad]
  kEfficiency1,  ///< η1 [1]
  kEfficiency2,  ///< η2 [1]
  kNumParams
};

using ParamVector = std::array<double, kNumParams>;

struct ParamInfo {
  std::string_view name;  ///< as used in plant.yaml and --fix
  std::string_view unit;
  std::string_view meaning;
  bool torque_scaled;  ///< scales with the overall torque scale (see the header comment)
  double lower;        ///< physical lower bound used by the fit
  double upper;        ///< physical upper bound used by the fit
};

/// Name, unit, meaning and bounds of every parameter, in Param order.
const std::array<ParamInfo, kNumParams>& ParamTable();
/// The index of a parameter named `name`, or −1.
int FindParam(std::string_view name);

/// What the fit takes from the rig config and never estimates: the gear ratio and winding
/// resistance (only the combinations k and e enter the volts → angles map in steady current,
/// so R is just the convention that turns them back into Kt and G), the inductance (its
/// only effect, the current's lag L/R of a tenth of a period, is far too small to estimate
/// but not to ignore: it biases Coulomb friction by 5–13 % when dropped), the saturation,
/// and the widths of the smoothed signs, which are properties of the simulated model, not
/// of the robot.
struct RobotStructure {
  std::array<double, 2> gear_ratio{};
  std::array<double, 2> resistance{};
  std::array<double, 2> inductance{};  ///< [H]; 0: algebraic current
  std::array<double, 2> voltage_limit{};
  std::array<double, 2> current_smoothing{};
  std::array<double, 2> speed_smoothing{};     ///< gear-loss sign width [rad/s]
  std::array<double, 2> friction_smoothing{};  ///< Coulomb sign width [rad/s]
};

/// The structure of a physical robot description (a rig config's robot).
RobotStructure StructureOf(const model::RobotParams& robot);

/// θ of a rig model: what identification should recover when the data come from a
/// simulation of `model` (its Stribeck terms have no counterpart in θ).
ParamVector ParamsOf(const model::RobotModel& model);

/// The rig model described by θ (the structure's inductance, no Stribeck effect).
/// Templated so Ceres differentiates through it: Kt = √(k·R·e)/N and G = √(k·R/e) invert
/// k = N·Kt·G/R and e = Kt·N/G for the structure's R and N.
template <typename T>
model::RobotModelT<T> ToRobotModel(const T* theta, const RobotStructure& s) {
  using std::sqrt;
  model::RobotModelT<T> m;
  m.inertia.p1 = theta[kP1];
  m.inertia.jr1 = T(0);
  m.inertia.p2 = theta[kP2];
  m.inertia.p3 = theta[kP3];
  m.inertia.jr2 = theta[kJr2];
  for (int j = 0; j < 2; ++j) {
    model::JointFrictionT<T>& f = m.friction[j];
    f.viscous = theta[kViscous1 + j];
    f.coulomb = theta[kCoulomb1 + j];
    f.stribeck_peak = f.coulomb;  // equal peak = no Stribeck term (scara_dynamics.h)
    f.smoothing_speed = T(s.friction_smoothing[j]);
    model::DriveT<T>& d = m.drive[j];
    const T k = theta[kGain1 + j];
    const T e = theta[kBackEmf1 + j];
    const T r = T(s.resistance[j]);
    d.gear_ratio = T(s.gear_ratio[j]);
    d.resistance = r;
    d.inductance = T(s.inductance[j]);
    d.torque_constant = sqrt(k * r * e) / d.gear_ratio;
    d.amplifier_gain = sqrt(k * r / e);
    d.efficiency = theta[kEfficiency1 + j];
    d.voltage_limit = T(s.voltage_limit[j]);
    d.current_smoothing = T(s.current_smoothing[j]);
    d.speed_smoothing = T(s.speed_smoothing[j]);
  }
  return m;
}

inline model::RobotModel ToRobotModel(const ParamVector& theta, const RobotStructure& s) {
  return ToRobotModel<double>(theta.data(), s);
}

}  // namespace fhc::ident
