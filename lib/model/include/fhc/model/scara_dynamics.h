// Rigid-body dynamics and joint friction of a horizontal 2R SCARA (no gravity: the links
// move in the table plane), written in the identifiable base parameters (DESIGN §4):
//   p1 = m1·lc1² + I1 + m2·l1²,  p2 = m2·lc2² + I2,  p3 = m2·l1·lc2   [kg·m²]
//   Jr_j = Jm·N_j²  (rotor + gear inertia reflected through the gear ratio)
//   M11 = p1 + p2 + 2·p3·cos q2 + Jr1,  M12 = p2 + p3·cos q2,  M22 = p2 + Jr2
//   c1 = −p3·sin q2·(2·q̇1·q̇2 + q̇2²),  c2 = p3·sin q2·q̇1²
// so that M(q)·q̈ + c(q, q̇) = τ. The same equations with Jr = 0 describe the human arm's
// two segments (arm.h). Everything is templated on the scalar so Ceres can identify p and
// differentiate through the model.
#pragma once

#include <cmath>

#include "fhc/model/types.h"

namespace fhc::model {

/// Base inertial parameters [kg·m²].
template <typename T>
struct ScaraInertiaT {
  T p1 = T(0), p2 = T(0), p3 = T(0);
  T jr1 = T(0), jr2 = T(0);

  template <typename U>
  ScaraInertiaT<U> Cast() const {
    return {U(p1), U(p2), U(p3), U(jr1), U(jr2)};
  }
};
using ScaraInertia = ScaraInertiaT<double>;

/// Mass properties of one link (or arm segment).
struct LinkInertial {
  double mass = 0.0;     ///< [kg]
  double com = 0.0;      ///< [m] distance of the centre of mass from the proximal joint
  double inertia = 0.0;  ///< [kg·m²] about the centre of mass, normal to the table
};

/// Base parameters from physical link data; l1 is link 1's joint-to-joint length and
/// jr1/jr2 the reflected drive inertias (zero for the human arm).
ScaraInertia BaseParameters(const LinkInertial& link1, const LinkInertial& link2, double l1,
                            double jr1, double jr2);

/// M(q) [kg·m²] from cos q2.
template <typename T>
Mat2<T> MassMatrix(const ScaraInertiaT<T>& p, const T& c2) {
  Mat2<T> m;
  m(0, 1) = p.p2 + p.p3 * c2;
  m(1, 0) = m(0, 1);
  m(0, 0) = p.p1 + p.p2 + T(2) * p.p3 * c2 + p.jr1;
  m(1, 1) = p.p2 + p.jr2;
  return m;
}

template <typename T>
Mat2<T> MassMatrix(const ScaraInertiaT<T>& p, const Vec2<T>& q) {
  using std::cos;
  return MassMatrix(p, T(cos(q(1))));
}

/// Coriolis and centrifugal torques c(q, q̇) [N·m] from sin q2.
template <typename T>
Vec2<T> CoriolisTorque(const ScaraInertiaT<T>& p, const T& s2, const Vec2<T>& qd) {
  const T h = p.p3 * s2;
  return Vec2<T>(-h * (T(2) * qd(0) * qd(1) + qd(1) * qd(1)), h * qd(0) * qd(0));
}

template <typename T>
Vec2<T> CoriolisTorque(const ScaraInertiaT<T>& p, const Vec2<T>& q, const Vec2<T>& qd) {
  using std::sin;
  return CoriolisTorque(p, T(sin(q(1))), qd);
}

/// Inverse dynamics τ = M(q)·q̈ + c(q, q̇) [N·m].
template <typename T>
Vec2<T> InverseDynamics(const ScaraInertiaT<T>& p, const Vec2<T>& q, const Vec2<T>& qd,
                        const Vec2<T>& qdd) {
  return MassMatrix(p, q) * qdd + CoriolisTorque(p, q, qd);
}

/// Solve M·q̈ = rhs for the symmetric 2×2 M in closed form (no pivoting needed: M is SPD).
template <typename T>
Vec2<T> SolveMass(const Mat2<T>& m, const Vec2<T>& rhs) {
  const T inverse_det = T(1) / (m(0, 0) * m(1, 1) - m(0, 1) * m(0, 1));  // one division
  return Vec2<T>((m(1, 1) * rhs(0) - m(0, 1) * rhs(1)) * inverse_det,
                 (m(0, 0) * rhs(1) - m(0, 1) * rhs(0)) * inverse_det);
}

/// Kinetic energy ½·q̇ᵀ·M(q)·q̇ [J] (includes the rotors through Jr).
template <typename T>
T KineticEnergy(const ScaraInertiaT<T>& p, const Vec2<T>& q, const Vec2<T>& qd) {
  return T(0.5) * qd.dot(MassMatrix(p, q) * qd);
}

/// Joint friction [N·m], acting against the joint velocity:
///   τ_f = b·q̇ + (τc + (τs − τc)·exp(−(q̇/vs)²))·σ(q̇)
/// with the smooth sign σ of SmoothSign (exactly Coulomb's sign beyond the width v_ε).
/// τ_f·q̇ ≥ 0 for all q̇, so friction never adds energy. The Stribeck term is skipped
/// when τs = τc (default), which keeps the default model linear in its parameters for
/// identification.
template <typename T>
struct JointFrictionT {
  T viscous = T(0);             ///< b [N·m·s/rad]
  T coulomb = T(0);             ///< τc [N·m]
  T stribeck_peak = T(0);       ///< τs [N·m] break-away torque (τs = τc: no Stribeck effect)
  T stribeck_speed = T(0.05);   ///< vs [rad/s]
  T smoothing_speed = T(1e-3);  ///< v_ε [rad/s] width of the smoothed sign

  template <typename U>
  JointFrictionT<U> Cast() const {
    return {U(viscous), U(coulomb), U(stribeck_peak), U(stribeck_speed), U(smoothing_speed)};
  }
};
using JointFriction = JointFrictionT<double>;

/// C¹ smooth sign: the cubic x·(3 − x²)/2 with x = v/ε inside |v| < ε, ±1 outside. Odd,
/// monotone, exactly Coulomb's sign beyond ε (so friction is b·v + τc there, with no
/// smoothing bias) and free of sqrt. Its slope at 0 is 1.5/ε.
template <typename T>
T SmoothSign(const T& v, const T& epsilon) {
  if (v >= epsilon) return T(1);
  if (v <= -epsilon) return T(-1);
  const T x = v / epsilon;
  return T(0.5) * x * (T(3) - x * x);
}

/// C¹ smooth |x| (Huber): x²/(2ε) inside |x| < ε, |x| − ε/2 outside; ≥ 0, exactly 0 at 0.
template <typename T>
T SmoothAbs(const T& x, const T& epsilon) {
  if (x >= epsilon) return x - T(0.5) * epsilon;
  if (x <= -epsilon) return -x - T(0.5) * epsilon;
  return x * x / (T(2) * epsilon);
}

template <typename T>
T FrictionTorque(const JointFrictionT<T>& f, const T& qd) {
  using std::exp;
  T level = f.coulomb;
  if (f.stribeck_peak != f.coulomb) {
    const T ratio = qd / f.stribeck_speed;
    level += (f.stribeck_peak - f.coulomb) * exp(-ratio * ratio);
  }
  return f.viscous * qd + level * SmoothSign(qd, f.smoothing_speed);
}

}  // namespace fhc::model
