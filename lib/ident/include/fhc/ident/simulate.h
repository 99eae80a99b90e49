// Forward simulation of one robot on its identified model, shared by the output-error cost
// (on ceres::Jet) and by validation (on double), so the fit and its check integrate the same
// equations the same way.
//
// Convention of a session (capture loop: read → compute → write): the command u_k logged
// in tick k is held by the DAQ over [t_k, t_k + h), and the angles logged in tick k were
// read at t_k, before u_k was written. Integrating the state from t_k with u_k therefore
// predicts the angles of tick k + 1.
//
// The state includes the motor currents when the structure has an inductance: each new
// command starts a transient of time constant L/R, a tenth of a period for the lab drives,
// which ETDRK4 (model/etdrk4.h) propagates exactly, as the simulated rig does.
#pragma once

#include "fhc/ident/parameters.h"
#include "fhc/model/etdrk4.h"
#include "fhc/model/robot.h"

namespace fhc::ident {

/// Joint angles [rad], speeds [rad/s] and motor currents [A] of one robot (currents of
/// drives with L = 0 are algebraic and kept at 0 here).
template <typename T>
struct JointState {
  model::Vec2<T> q = model::Vec2<T>::Zero();
  model::Vec2<T> qd = model::Vec2<T>::Zero();
  model::Vec2<T> current = model::Vec2<T>::Zero();
};

/// The fixed-step integrator of one robot's joints: `substeps` ETDRK4 steps per control
/// period with the electrical poles R/L of the structure (no θ dependence: R and L are
/// taken from the config).
struct JointIntegrator {
  JointIntegrator(const RobotStructure& s, double period, int steps)
      : substeps(steps),
        coefficients(period / steps, {model::ElectricalPole(s.inductance[0], s.resistance[0]),
                                      model::ElectricalPole(s.inductance[1], s.resistance[1])}) {}

  int substeps;
  model::EtdRk4Coefficients<6, 4, 5> coefficients;  ///< the two motor currents; .h = substep
};

/// The currents a drive carries at the start of a period in which command `u_prev` [V] was
/// held before: its steady value at speed `qd`, to within e^(−h·R/L) (1e-4 for the lab
/// drives) of the true one.
template <typename T>
model::Vec2<T> HeldCurrent(const model::RobotModelT<T>& m, const model::Vec2<T>& u_prev,
                           const model::Vec2<T>& qd) {
  model::Vec2<T> i = model::Vec2<T>::Zero();
  for (int j = 0; j < 2; ++j) {
    const model::DriveT<T>& d = m.drive[j];
    if (d.inductance > T(0))
      i(j) = model::AlgebraicCurrent(d, model::AmplifierOutput(d, u_prev(j)), qd(j));
  }
  return i;
}

/// Advance `x` by one control period holding DAQ command `u` [V] on
/// M(q)·q̈ + c = τ_drive − τ_f (no external load: arm detached during identification runs).
template <typename T>
void StepJoints(const model::RobotModelT<T>& m, const model::Vec2<T>& u,
                const JointIntegrator& integrator, JointState<T>& x) {
  using std::cos;
  using std::sin;
  using Vec6 = Eigen::Matrix<T, 6, 1>;
  const model::Vec2<T> volts(model::AmplifierOutput(m.drive[0], u(0)),
                             model::AmplifierOutput(m.drive[1], u(1)));
  const model::Vec2<T> no_load = model::Vec2<T>::Zero();
  auto f = [&](const Vec6& y, Vec6& dy) {
    model::RobotStateT<T> s;
    s.q = y.template segment<2>(0);
    s.qd = y.template segment<2>(2);
    s.current = y.template segment<2>(4);
    const model::RobotStateT<T> ds = model::RobotStateDerivative(
        m, T(cos(s.q(1))), T(sin(s.q(1))), s, volts, no_load, true,
        static_cast<model::Vec2<T>*>(nullptr), model::CurrentRate::kForcing);
    dy << ds.q, ds.qd, ds.current;
  };
  Vec6 y;
  y << x.q, x.qd, x.current;
  for (int k = 0; k < integrator.substeps; ++k)
    model::EtdRk4Step(f, integrator.coefficients, integrator.coefficients.h, y);
  x.q = y.template segment<2>(0);
  x.qd = y.template segment<2>(2);
  x.current = y.template segment<2>(4);
}

}  // namespace fhc::ident
