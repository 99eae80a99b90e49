// The planar human upper limb held by the two robots (paper Fig. 1 and §5; DESIGN §4).
//
// Fixed shoulder at s (table frame); generalized coordinates θ = (θs, θe) [rad]: θs is the
// upper arm's angle from the table x axis, θe the elbow angle relative to the upper arm
// (positive = flexion, counter-clockwise seen from above for a right arm). Robot 2's cuff
// sits on the upper arm at distance a2 from the shoulder, robot 1's on the forearm at
// distance a1 from the elbow:
//   c2(θ) = s + a2·(cos θs, sin θs)
//   c1(θ) = s + l_u·(cos θs, sin θs) + a1·(cos(θs+θe), sin(θs+θe))
// The two segments are a 2R chain, so their inertia is the SCARA's M(θ) with Jr = 0.
//
// Everything the arm does to the robots derives from one potential (plus dampers):
//   V(θ, x1, x2) = ½k1·|x1 − c1(θ)|² + ½k2·|x2 − c2(θ)|²        (cuff tissue springs)
//                + Σj ½κj·(θj − θj,rest)² − Σj τj,add·θj           (torsion springs, loads)
//   F_i = −∂V/∂x_i − d_i·(ẋ_i − ċ_i)              force on robot i's end-effector [N]
//   Q   = −∂V/∂θ + Σi J_ci(θ)ᵀ·d_i·(ẋ_i − ċ_i) − β∘θ̇   generalized force on the arm [N·m]
// so the robots are coupled only through the arm and the forces on both end-effectors are
// consistent. Load events switch κj or τj,add at given times (the paper's sudden load change
// by torsion springs in the arm joints).
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "fhc/model/scara_dynamics.h"
#include "fhc/model/trig.h"
#include "fhc/model/types.h"

namespace fhc::model {

enum class ArmJoint : int { kShoulder = 0, kElbow = 1 };

/// Indices of the cuffs, matching the robots: the paper's robot 1 holds the forearm.
inline constexpr int kForearmCuff = 0;   ///< robot 1
inline constexpr int kUpperArmCuff = 1;  ///< robot 2

/// Values of the default test model: DefaultRigParams() (rig_defaults.cpp).
struct ArmParams {
  Vector2 shoulder = Vector2::Zero();  ///< [m] fixed shoulder joint in the table frame
  double upper_arm_length = 0.0;       ///< l_u [m] shoulder to elbow
  double forearm_length = 0.0;         ///< l_f [m] elbow to wrist (used for drawing/limits)
  LinkInertial upper_arm;              ///< mass properties, com from the shoulder
  LinkInertial forearm;                ///< forearm + hand, com from the elbow
  double upper_arm_cuff = 0.0;         ///< a2 [m] robot 2's cuff, from the shoulder
  double forearm_cuff = 0.0;           ///< a1 [m] robot 1's cuff, from the elbow
  /// Tissue + cuff padding, indexed by cuff (kForearmCuff, kUpperArmCuff).
  std::array<double, 2> tissue_stiffness{};   ///< k_i [N/m]
  std::array<double, 2> tissue_damping{};     ///< d_i [N·s/m]
  Vector2 joint_stiffness = Vector2::Zero();  ///< κ [N·m/rad] torsion springs (s, e)
  Vector2 joint_rest = Vector2::Zero();       ///< [rad] spring rest angles = rest posture
  Vector2 joint_damping = Vector2::Zero();    ///< β [N·m·s/rad] joint viscosity
};

/// Joint loading in force at a given time: torsion stiffness and an added constant torque.
struct ArmLoad {
  Vector2 stiffness = Vector2::Zero();     ///< κ [N·m/rad]
  Vector2 added_torque = Vector2::Zero();  ///< τ_add [N·m], positive = toward +θ
};

enum class LoadEventKind {
  kStiffness,  ///< from `time` on, the joint's torsion stiffness is `value` [N·m/rad]
  kTorque,     ///< from `time` on, the joint's added torque is `value` [N·m] (0 removes it)
};

struct LoadEvent {
  double time = 0.0;  ///< [s] takes effect at exactly this time
  ArmJoint joint = ArmJoint::kElbow;
  LoadEventKind kind = LoadEventKind::kStiffness;
  double value = 0.0;
};

/// The load before any event.
inline ArmLoad InitialLoad(const ArmParams& arm) { return {arm.joint_stiffness, Vector2::Zero()}; }

inline void ApplyLoadEvent(const LoadEvent& event, ArmLoad& load) noexcept {
  const int j = static_cast<int>(event.joint);
  if (event.kind == LoadEventKind::kStiffness) {
    load.stiffness(j) = event.value;
  } else {
    load.added_torque(j) = event.value;
  }
}

/// The load in force at time t: every event with time ≤ t applied in order. Events must be
/// sorted by time (ValidateArm checks).
ArmLoad LoadAt(const ArmParams& arm, const std::vector<LoadEvent>& events, double t);

/// Throws fhc::Error(kConfig) naming the bad field: non-positive lengths or masses, cuffs
/// off their segments, negative stiffness/damping, unsorted or non-finite events.
void ValidateArm(const ArmParams& arm, const std::vector<LoadEvent>& events);

/// Inertial base parameters of the two segments (the SCARA form with Jr = 0).
ScaraInertia ArmInertia(const ArmParams& arm);

/// Sines/cosines of θs, θe and θs + θe.
template <typename T>
struct ArmTrig {
  T ss, cs, se, ce, sse, cse;
};

/// From sin/cos of θs and θe; θs + θe by angle addition.
template <typename T>
ArmTrig<T> MakeArmTrig(const T& ss, const T& cs, const T& se, const T& ce) {
  return {ss, cs, se, ce, ss * ce + cs * se, cs * ce - ss * se};
}

template <typename T>
ArmTrig<T> ComputeArmTrig(const Vec2<T>& theta) {
  T ss, cs, se, ce;
  SinCos2(T(theta(0)), T(theta(1)), ss, cs, se, ce);
  return MakeArmTrig(ss, cs, se, ce);
}

/// Cuff positions [m] in the table frame, indexed kForearmCuff / kUpperArmCuff.
template <typename T>
std::array<Vec2<T>, 2> CuffPositions(const ArmParams& arm, const ArmTrig<T>& t) {
  const Vec2<T> s = arm.shoulder.cast<T>();
  const T lu(arm.upper_arm_length), a1(arm.forearm_cuff), a2(arm.upper_arm_cuff);
  return {Vec2<T>(s(0) + lu * t.cs + a1 * t.cse, s(1) + lu * t.ss + a1 * t.sse),
          Vec2<T>(s(0) + a2 * t.cs, s(1) + a2 * t.ss)};
}

template <typename T>
std::array<Vec2<T>, 2> CuffPositions(const ArmParams& arm, const Vec2<T>& theta) {
  return CuffPositions(arm, ComputeArmTrig(theta));
}

/// Cuff Jacobians ∂c_i/∂θ [m/rad], indexed like CuffPositions.
template <typename T>
std::array<Mat2<T>, 2> CuffJacobians(const ArmParams& arm, const ArmTrig<T>& t) {
  const T lu(arm.upper_arm_length), a1(arm.forearm_cuff), a2(arm.upper_arm_cuff);
  Mat2<T> forearm;
  forearm << -lu * t.ss - a1 * t.sse, -a1 * t.sse, lu * t.cs + a1 * t.cse, a1 * t.cse;
  Mat2<T> upper;
  upper << -a2 * t.ss, T(0), a2 * t.cs, T(0);
  return {forearm, upper};
}

/// Cuff velocities ċ_i = J_ci(θ)·θ̇ [m/s] (what the exercise generator needs besides the
/// positions).
template <typename T>
std::array<Vec2<T>, 2> CuffVelocities(const ArmParams& arm, const Vec2<T>& theta,
                                      const Vec2<T>& theta_dot) {
  const auto j = CuffJacobians(arm, ComputeArmTrig(theta));
  return {j[0] * theta_dot, j[1] * theta_dot};
}

/// The arm potential V(θ, x1, x2) [J] of the header comment.
template <typename T>
T ArmPotential(const ArmParams& arm, const ArmLoad& load, const Vec2<T>& theta, const Vec2<T>& x1,
               const Vec2<T>& x2) {
  const auto c = CuffPositions(arm, theta);
  const Vec2<T> d1 = x1 - c[kForearmCuff];
  const Vec2<T> d2 = x2 - c[kUpperArmCuff];
  T v = T(0.5 * arm.tissue_stiffness[kForearmCuff]) * d1.squaredNorm() +
        T(0.5 * arm.tissue_stiffness[kUpperArmCuff]) * d2.squaredNorm();
  for (int j = 0; j < 2; ++j) {
    const T dev = theta(j) - T(arm.joint_rest(j));
    v += T(0.5 * load.stiffness(j)) * dev * dev - T(load.added_torque(j)) * theta(j);
  }
  return v;
}

/// Forces of the arm interaction.
template <typename T>
struct ArmWrench {
  std::array<Vec2<T>, 2> cuff_force;  ///< F_i on robot i's end-effector [N] (robot index)
  Vec2<T> joint_torque;               ///< Q, generalized force on the arm joints [N·m]
};

/// F_i and Q of the header comment. x/v are the robots' end-effector positions and
/// velocities indexed by robot (0 = robot 1 on the forearm, 1 = robot 2 on the upper arm).
template <typename T>
ArmWrench<T> ArmInteraction(const ArmParams& arm, const ArmLoad& load, const ArmTrig<T>& t,
                            const Vec2<T>& theta, const Vec2<T>& theta_dot,
                            const std::array<Vec2<T>, 2>& x, const std::array<Vec2<T>, 2>& v) {
  const auto c = CuffPositions(arm, t);
  const auto jc = CuffJacobians(arm, t);
  ArmWrench<T> w;
  w.joint_torque = Vec2<T>::Zero();
  for (int i = 0; i < 2; ++i) {
    const Vec2<T> cd = jc[i] * theta_dot;
    w.cuff_force[i] =
        T(-arm.tissue_stiffness[i]) * (x[i] - c[i]) - T(arm.tissue_damping[i]) * (v[i] - cd);
    // The cuff pushes the arm with the reaction −F_i at c_i.
    w.joint_torque -= jc[i].transpose() * w.cuff_force[i];
  }
  for (int j = 0; j < 2; ++j) {
    w.joint_torque(j) += -T(load.stiffness(j)) * (theta(j) - T(arm.joint_rest(j))) +
                         T(load.added_torque(j)) - T(arm.joint_damping(j)) * theta_dot(j);
  }
  return w;
}

template <typename T>
ArmWrench<T> ArmInteraction(const ArmParams& arm, const ArmLoad& load, const Vec2<T>& theta,
                            const Vec2<T>& theta_dot, const std::array<Vec2<T>, 2>& x,
                            const std::array<Vec2<T>, 2>& v) {
  return ArmInteraction(arm, load, ComputeArmTrig(theta), theta, theta_dot, x, v);
}

}  // namespace fhc::model
