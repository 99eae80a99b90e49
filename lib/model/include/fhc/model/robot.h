// One robot of the rig: SCARA links + two geared DC drives + joint friction, and its state
// equation (DESIGN §4). Per joint j:
//   M(q)·q̈ + c(q, q̇) = τ_drive,j(i_j, q̇_j) − τ_f,j(q̇_j) + τ_load,j,   τ_load = Jᵀ·F
// with F the force the arm's cuff exerts on the end-effector [N] and the drive and
// friction laws of drive.h / scara_dynamics.h. RobotModelT<T> is what identification
// estimates; RobotParams is the physical description the simulated rig is built from.
#pragma once

#include <array>

#include "fhc/model/drive.h"
#include "fhc/model/scara.h"
#include "fhc/model/scara_dynamics.h"

namespace fhc::model {

/// Dynamic model of one robot (everything identification may estimate).
template <typename T>
struct RobotModelT {
  ScaraInertiaT<T> inertia;
  std::array<JointFrictionT<T>, 2> friction;
  std::array<DriveT<T>, 2> drive;

  template <typename U>
  RobotModelT<U> Cast() const {
    return {inertia.template Cast<U>(),
            {friction[0].template Cast<U>(), friction[1].template Cast<U>()},
            {drive[0].template Cast<U>(), drive[1].template Cast<U>()}};
  }
};
using RobotModel = RobotModelT<double>;

/// Physical description of one robot (what a lab would measure or read off data sheets).
struct RobotParams {
  ScaraGeometry geometry;
  std::array<LinkInertial, 2> link;
  std::array<double, 2> rotor_inertia{};  ///< Jm [kg·m²] motor rotor + gear input stage
  std::array<Drive, 2> drive;
  std::array<JointFriction, 2> friction;
  Elbow elbow = Elbow::kPositive;  ///< working configuration (IK branch at reset)
};

/// The dynamic model of a physical robot: base parameters with Jr_j = Jm_j·N_j².
RobotModel MakeRobotModel(const RobotParams& robot);

/// State of one robot: joint angles [rad], joint speeds [rad/s], motor currents [A].
template <typename T>
struct RobotStateT {
  Vec2<T> q = Vec2<T>::Zero();
  Vec2<T> qd = Vec2<T>::Zero();
  Vec2<T> current = Vec2<T>::Zero();
};
using RobotState = RobotStateT<double>;

/// What RobotStateDerivative reports as the derivative of an integrated (L > 0) current.
enum class CurrentRate {
  kFull,     ///< di/dt = (V − R·i − e·q̇)/L
  kForcing,  ///< (V − e·q̇)/L: di/dt without its linear term −(R/L)·i, which an exponential
             ///< integrator (etdrk4.h) applies exactly
};

/// Time derivative of the robot state for motor terminal voltages `volts` [V] (already
/// amplified and saturated) and joint load torques `load` [N·m]. With drives_enabled false
/// the amplifier outputs are open circuits (teach-in: the robots are moved by hand): no
/// current flows and the motors deliver no torque; the caller keeps `current` at zero.
/// (0 V with the amplifier enabled is different: the motor is shorted through R and brakes
/// dynamically.) For a drive with L = 0 the current is algebraic, its derivative is
/// reported as zero and `current` in the state is ignored. `current_out` (if given)
/// receives the current actually flowing. `rate` chooses what dx.current holds for L > 0.
template <typename T>
RobotStateT<T> RobotStateDerivative(const RobotModelT<T>& m, const T& c2, const T& s2,
                                    const RobotStateT<T>& x, const Vec2<T>& volts,
                                    const Vec2<T>& load, bool drives_enabled,
                                    Vec2<T>* current_out = nullptr,
                                    CurrentRate rate = CurrentRate::kFull) {
  RobotStateT<T> dx;
  dx.q = x.qd;
  Vec2<T> tau = load;
  Vec2<T> current = Vec2<T>::Zero();
  for (int j = 0; j < 2; ++j) {
    const DriveT<T>& d = m.drive[j];
    if (drives_enabled) {
      if (d.inductance > T(0)) {
        current(j) = x.current(j);
        dx.current(j) = rate == CurrentRate::kFull
                            ? CurrentDerivative(d, volts(j), x.current(j), x.qd(j))
                            : (volts(j) - BackEmf(d, x.qd(j))) / d.inductance;
      } else {
        current(j) = AlgebraicCurrent(d, volts(j), x.qd(j));
        dx.current(j) = T(0);
      }
      tau(j) += DriveTorque(d, current(j), x.qd(j));
    } else {
      dx.current(j) = T(0);
    }
    tau(j) -= FrictionTorque(m.friction[j], x.qd(j));
  }
  tau -= CoriolisTorque(m.inertia, s2, x.qd);
  dx.qd = SolveMass(MassMatrix(m.inertia, c2), tau);
  if (current_out != nullptr) *current_out = current;
  return dx;
}

/// Convenience overload computing sin/cos q2 itself.
template <typename T>
RobotStateT<T> RobotStateDerivative(const RobotModelT<T>& m, const RobotStateT<T>& x,
                                    const Vec2<T>& volts, const Vec2<T>& load,
                                    bool drives_enabled = true) {
  using std::cos;
  using std::sin;
  return RobotStateDerivative(m, T(cos(x.q(1))), T(sin(x.q(1))), x, volts, load, drives_enabled);
}

}  // namespace fhc::model
