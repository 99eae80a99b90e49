// Forward simulation of one robot on its identified model, shared by the output-error cost
// (on ceres::Jet) and by validation (on double), so the fit and its check integrate the same
// equations the same way.
//
// Convention of a session (capture loop: read → compute → write): the command u_k logged
// in tick k is held by the DAQ over [t_k, t_k + h), and the angles logged in tick k were
// read at t_k, before u_k was written. Integrating the state from t_k with u_k therefore
// predicts the angles of tick k + 1.
#pragma once

#include "fhc/model/robot.h"

namespace fhc::ident {

/// Joint angles [rad] and speeds [rad/s] of one robot (the currents are algebraic: L = 0).
template <typename T>
struct JointState {
  model::Vec2<T> q = model::Vec2<T>::Zero();
  model::Vec2<T> qd = model::Vec2<T>::Zero();
};

/// Advance `x` by one control period `period` [s] holding DAQ command `u` [V], with
/// `substeps` classic RK4 steps on M(q)·q̈ + c = τ_drive − τ_f (no external load: arm
/// detached during identification runs).
template <typename T>
void StepJoints(const model::RobotModelT<T>& m, const model::Vec2<T>& u, double period,
                int substeps, JointState<T>& x) {
  using std::cos;
  using std::sin;
  const model::Vec2<T> volts(model::AmplifierOutput(m.drive[0], u(0)),
                             model::AmplifierOutput(m.drive[1], u(1)));
  const model::Vec2<T> no_load = model::Vec2<T>::Zero();
  const T h = T(period / substeps);
  const T half = T(0.5) * h;
  auto acceleration = [&](const model::Vec2<T>& q, const model::Vec2<T>& qd) {
    model::RobotStateT<T> s;
    s.q = q;
    s.qd = qd;
    const T c2 = cos(q(1));
    const T s2 = sin(q(1));
    return model::RobotStateDerivative(m, c2, s2, s, volts, no_load, true).qd;
  };
  for (int k = 0; k < substeps; ++k) {
    const model::Vec2<T> a1 = acceleration(x.q, x.qd);
    const model::Vec2<T> v2 = x.qd + half * a1;
    const model::Vec2<T> a2 = acceleration(x.q + half * x.qd, v2);
    const model::Vec2<T> v3 = x.qd + half * a2;
    const model::Vec2<T> a3 = acceleration(x.q + half * v2, v3);
    const model::Vec2<T> v4 = x.qd + h * a3;
    const model::Vec2<T> a4 = acceleration(x.q + h * v3, v4);
    x.q += (h / T(6)) * (x.qd + T(2) * v2 + T(2) * v3 + v4);
    x.qd += (h / T(6)) * (a1 + T(2) * a2 + T(2) * a3 + a4);
  }
}

}  // namespace fhc::ident
