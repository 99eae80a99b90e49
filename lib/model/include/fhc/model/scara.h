// Kinematics of one horizontal 2R SCARA in the common table frame (DESIGN §3).
//
// Joint angles q = (q1, q2) [rad]: q1 is link 1's angle from the base's x axis, q2 is link
// 2's angle relative to link 1. The base sits at (x, y) in the table frame, rotated by θ.
// With φ1 = θ + q1 and φ12 = θ + q1 + q2 (absolute link angles in the table frame):
//   x = b + l1·(cos φ1, sin φ1) + l2·(cos φ12, sin φ12)
//   J = ∂x/∂q = [ −l1 sin φ1 − l2 sin φ12   −l2 sin φ12 ]
//               [  l1 cos φ1 + l2 cos φ12    l2 cos φ12 ]
// The geometry is double (it is measured, not identified); the joint angles are templated
// so Ceres can differentiate through FK.
#pragma once

#include <cmath>

#include "fhc/model/trig.h"
#include "fhc/model/types.h"

namespace fhc::model {

/// Pose of a robot base in the table frame.
struct BasePose {
  double x = 0.0;      ///< [m]
  double y = 0.0;      ///< [m]
  double theta = 0.0;  ///< [rad] rotation of the base x axis from the table x axis
};

/// Link lengths, base pose and joint limits of one SCARA (lab values: DefaultRigParams()).
struct ScaraGeometry {
  double l1 = 0.0;  ///< [m] joint 1 to joint 2
  double l2 = 0.0;  ///< [m] joint 2 to the cuff (end-effector) centre
  BasePose base;
  Vector2 q_min{-2.4, -2.6};  ///< [rad] mechanical stops (hard limits of the simulated rig)
  Vector2 q_max{2.4, 2.6};    ///< [rad]
};

/// Sines and cosines of the absolute link angles, computed once per evaluation and shared
/// by FK, Jacobian and dynamics (the plant evaluates them 16 times per control period).
template <typename T>
struct ScaraTrig {
  T s1, c1;    ///< sin/cos φ1 = θ + q1
  T s12, c12;  ///< sin/cos φ12 = θ + q1 + q2
  T s2, c2;    ///< sin/cos q2 (relative elbow angle; enters M and the Coriolis terms)
};

/// From sin/cos of φ1 and q2; φ12 by angle addition instead of two more transcendentals.
template <typename T>
ScaraTrig<T> MakeScaraTrig(const T& s1, const T& c1, const T& s2, const T& c2) {
  return {s1, c1, s1 * c2 + c1 * s2, c1 * c2 - s1 * s2, s2, c2};
}

template <typename T>
ScaraTrig<T> ComputeTrig(double base_theta, const Vec2<T>& q) {
  T s1, c1, s2, c2;
  SinCos2(T(q(0) + T(base_theta)), T(q(1)), s1, c1, s2, c2);
  return MakeScaraTrig(s1, c1, s2, c2);
}

template <typename T>
Vec2<T> ForwardKinematics(const ScaraGeometry& g, const ScaraTrig<T>& t) {
  return Vec2<T>(T(g.base.x) + T(g.l1) * t.c1 + T(g.l2) * t.c12,
                 T(g.base.y) + T(g.l1) * t.s1 + T(g.l2) * t.s12);
}

/// Cuff position in the table frame [m].
template <typename T>
Vec2<T> ForwardKinematics(const ScaraGeometry& g, const Vec2<T>& q) {
  return ForwardKinematics(g, ComputeTrig(g.base.theta, q));
}

template <typename T>
Mat2<T> Jacobian(const ScaraGeometry& g, const ScaraTrig<T>& t) {
  Mat2<T> j;
  j(0, 1) = -T(g.l2) * t.s12;
  j(1, 1) = T(g.l2) * t.c12;
  j(0, 0) = -T(g.l1) * t.s1 + j(0, 1);
  j(1, 0) = T(g.l1) * t.c1 + j(1, 1);
  return j;
}

/// ∂x/∂q in the table frame [m/rad]. Its determinant is l1·l2·sin q2, so the arm is
/// singular when stretched or folded (q2 = 0, ±π).
template <typename T>
Mat2<T> Jacobian(const ScaraGeometry& g, const Vec2<T>& q) {
  return Jacobian(g, ComputeTrig(g.base.theta, q));
}

/// Which of the two IK solutions: the sign of q2.
enum class Elbow { kPositive, kNegative };

enum class IkStatus {
  kOk,
  kOutOfReach,          ///< |x − base| outside [|l1 − l2|, l1 + l2]
  kOutsideJointLimits,  ///< the chosen elbow's solution violates q_min/q_max
};

struct IkResult {
  IkStatus status = IkStatus::kOutOfReach;
  Vector2 q = Vector2::Zero();  ///< valid only when ok(); otherwise zeros, never NaN
  bool ok() const noexcept { return status == IkStatus::kOk; }
};

/// True when q lies inside [q_min, q_max] (inclusive).
bool WithinJointLimits(const ScaraGeometry& g, const Vector2& q) noexcept;

/// Analytic IK (law of cosines): cos q2 = (r² − l1² − l2²)/(2·l1·l2) with r the distance
/// from the base; q1 = atan2(p) − atan2(l2 sin q2, l1 + l2 cos q2) with p the target in
/// base coordinates. q1 is wrapped to (−π, π]. Real-time safe (noexcept, no allocation);
/// points outside the annulus or solutions outside the joint limits are refused with a
/// status, never returned as NaN.
IkResult InverseKinematics(const ScaraGeometry& g, const Vector2& x, Elbow elbow) noexcept;

}  // namespace fhc::model
