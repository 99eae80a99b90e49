// Geared DC drive of one joint: voltage amplifier → brushed DC motor → planetary gear head
// (paper §5: 224:1 on link 1, 111:1 on link 2). At the joint, with motor current i [A] and
// joint speed q̇ [rad/s]:
//   amplifier   V = sat(G·u, ±V_max)                (u: DAQ output [V])
//   armature    L·di/dt = V − R·i − Kt·N·q̇          (back-EMF constant = Kt in SI units)
//   L = 0       i = (V − Kt·N·q̇)/R                  (current algebraic)
//   gear        τ = N·Kt·i − (1 − η)·N·Kt·|i|·σ(q̇)
// The gear loss is mesh friction proportional to the transmitted torque and always opposes
// the motion, so τ = η·N·Kt·i when the motor drives the load (DESIGN §4's contract) and
// (2 − η)·N·Kt·i when the load back-drives the motor (first-order equal to the textbook
// 1/η); either way the gear dissipates (1 − η)·N·Kt·|i|·|q̇| ≥ 0 and never creates energy.
// |i| and sign(q̇) are smoothed (SmoothAbs, SmoothSign: C¹, exact beyond i_ε and v_ε) so
// Jets and the ETDRK4 integrator see a continuous-slope model.
#pragma once

#include <cmath>

#include "fhc/core/math.h"
#include "fhc/model/scara_dynamics.h"

namespace fhc::model {

template <typename T>
struct DriveT {
  T torque_constant = T(0);  ///< Kt [N·m/A] (= back-EMF constant [V·s/rad])
  T resistance = T(1);       ///< R [Ω] terminal resistance
  T inductance = T(0);       ///< L [H]; 0 makes the current algebraic
  T gear_ratio = T(1);       ///< N, motor turns per joint turn
  T efficiency = T(1);       ///< η ∈ (0, 1] of the gear head when driving
  T amplifier_gain = T(1);   ///< G [V/V] DAQ output → motor terminal voltage
  T voltage_limit = T(24);   ///< V_max [V] amplifier saturation
  /// i_ε [A] width of the smoothed |i|: the loss is biased by at most (1 − η)·N·Kt·i_ε/2
  /// (7e-6 N·m for the lab drive), far below the joint friction.
  T current_smoothing = T(1e-5);
  /// v_ε [rad/s] width of the smoothed sign(q̇) in the gear loss. Near standstill the loss
  /// acts as a damper 1.5·(1 − η)·N·Kt·|i|/v_ε; 0.05 rad/s keeps that pole inside RK4's
  /// stability region at 1 kHz × 4 substeps up to the stall current (≈ 11 A).
  T speed_smoothing = T(0.05);

  template <typename U>
  DriveT<U> Cast() const {
    return {U(torque_constant), U(resistance),        U(inductance),
            U(gear_ratio),      U(efficiency),        U(amplifier_gain),
            U(voltage_limit),   U(current_smoothing), U(speed_smoothing)};
  }
};
using Drive = DriveT<double>;

/// Motor terminal voltage [V] for a DAQ command u [V].
template <typename T>
T AmplifierOutput(const DriveT<T>& d, const T& command) {
  return Saturate(T(d.amplifier_gain * command), d.voltage_limit);
}

/// Back-EMF Kt·N·q̇ [V] for joint speed q̇.
template <typename T>
T BackEmf(const DriveT<T>& d, const T& qd) {
  return d.torque_constant * d.gear_ratio * qd;
}

/// Current when L = 0 (or in steady state) [A].
template <typename T>
T AlgebraicCurrent(const DriveT<T>& d, const T& volts, const T& qd) {
  return (volts - BackEmf(d, qd)) / d.resistance;
}

/// di/dt [A/s]; requires L > 0.
template <typename T>
T CurrentDerivative(const DriveT<T>& d, const T& volts, const T& current, const T& qd) {
  return (volts - d.resistance * current - BackEmf(d, qd)) / d.inductance;
}

/// The electrical pole R/L [1/s] of an integrated current; 0 for L = 0 (algebraic current).
inline double ElectricalPole(double inductance, double resistance) {
  return inductance > 0.0 ? resistance / inductance : 0.0;
}

/// For a current relaxing with τ = L/R towards a new steady value over an interval h: the
/// fraction of the interval's mean current still carried by its start value,
/// (τ/h)·(1 − e^(−h/τ)); 0 for L = 0.
inline double CurrentLagWeight(double inductance, double resistance, double h) {
  if (!(inductance > 0.0)) return 0.0;
  const double tau = inductance / resistance;
  return -tau / h * std::expm1(-h / tau);
}

/// Joint torque delivered by the gear [N·m].
template <typename T>
T DriveTorque(const DriveT<T>& d, const T& current, const T& qd) {
  const T ideal = d.gear_ratio * d.torque_constant * current;
  // Smooth |i| is exactly 0 at i = 0: an idle drive adds no drag.
  const T abs_current = SmoothAbs(current, d.current_smoothing);
  const T loss = (T(1) - d.efficiency) * d.gear_ratio * d.torque_constant * abs_current *
                 SmoothSign(qd, d.speed_smoothing);
  return ideal - loss;
}

}  // namespace fhc::model
