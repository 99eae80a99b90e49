#include "fhc/model/rig.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "fhc/core/status.h"

namespace fhc::model {
namespace {

// Indices into the state vector (rig.h): like quantities of the two robots side by side,
// (robot 1, robot 2) per pair, so each pair is one lane vector of EvaluateLanes.
constexpr int IdxQ(int r, int j) { return 2 * j + r; }
constexpr int IdxQd(int r, int j) { return 4 + 2 * j + r; }
constexpr int IdxI(int r, int j) { return 8 + 2 * j + r; }  // = 8 + the current's coefficient
constexpr int kArmQ = 12;
constexpr int kArmQd = 14;

Vector2 RobotQ(const RigPlant::StateVector& x, int r) {
  return Vector2(x(IdxQ(r, 0)), x(IdxQ(r, 1)));
}
Vector2 RobotQd(const RigPlant::StateVector& x, int r) {
  return Vector2(x(IdxQd(r, 0)), x(IdxQd(r, 1)));
}
Vector2 RobotCurrent(const RigPlant::StateVector& x, int r) {
  return Vector2(x(IdxI(r, 0)), x(IdxI(r, 1)));
}

std::string RobotKey(int r, const std::string& key) {
  return "robot" + std::to_string(r + 1) + "." + key;
}

void Require(bool ok, const std::string& key, double value, const char* requirement) {
  if (!ok) {
    throw Error(ExitCode::kConfig,
                key + " must be " + requirement + ", got " + std::to_string(value));
  }
}

// One joint's drive under `jn` ("joint1." …). With `finite` (model_override) the constants
// checked for finiteness there must be finite as well as in range.
void ValidateDrive(const Drive& d, int r, const std::string& jn, bool finite) {
  const auto ok = [finite](double v) { return !finite || std::isfinite(v); };
  Require(d.torque_constant > 0.0 && ok(d.torque_constant), RobotKey(r, jn + "torque_constant"),
          d.torque_constant, "> 0 N*m/A");
  Require(d.resistance > 0.0 && ok(d.resistance), RobotKey(r, jn + "resistance"), d.resistance,
          "> 0 ohm");
  Require(d.inductance >= 0.0 && ok(d.inductance), RobotKey(r, jn + "inductance"), d.inductance,
          ">= 0 H");
  Require(d.gear_ratio >= 1.0 && ok(d.gear_ratio), RobotKey(r, jn + "gear_ratio"), d.gear_ratio,
          ">= 1");
  Require(d.efficiency > 0.0 && d.efficiency <= 1.0, RobotKey(r, jn + "efficiency"), d.efficiency,
          "in (0, 1]");
  Require(d.amplifier_gain > 0.0 && ok(d.amplifier_gain), RobotKey(r, jn + "amplifier_gain"),
          d.amplifier_gain, "> 0");
  Require(d.voltage_limit > 0.0, RobotKey(r, jn + "voltage_limit"), d.voltage_limit, "> 0 V");
  Require(d.current_smoothing > 0.0, RobotKey(r, jn + "current_smoothing"), d.current_smoothing,
          "> 0 A");
  Require(d.speed_smoothing > 0.0, RobotKey(r, jn + "speed_smoothing"), d.speed_smoothing,
          "> 0 rad/s");
}

// One joint's friction under `jn`; `finite` as for ValidateDrive.
void ValidateFriction(const JointFriction& f, int r, const std::string& jn, bool finite) {
  const auto ok = [finite](double v) { return !finite || std::isfinite(v); };
  Require(f.viscous >= 0.0 && ok(f.viscous), RobotKey(r, jn + "viscous"), f.viscous,
          ">= 0 N*m*s/rad");
  Require(f.coulomb >= 0.0 && ok(f.coulomb), RobotKey(r, jn + "coulomb"), f.coulomb, ">= 0 N*m");
  Require(f.stribeck_peak >= 0.0, RobotKey(r, jn + "stribeck_peak"), f.stribeck_peak, ">= 0 N*m");
  Require(f.stribeck_speed > 0.0, RobotKey(r, jn + "stribeck_speed"), f.stribeck_speed,
          "> 0 rad/s");
  Require(f.smoothing_speed > 0.0, RobotKey(r, jn + "smoothing_speed"), f.smoothing_speed,
          "> 0 rad/s");
}

// Robot r's geometry, links and, per joint, drive, friction and sensor.
void ValidateRobot(const RigParams& p, int r) {
  const RobotParams& robot = p.robot[r];
  const ScaraGeometry& g = robot.geometry;
  Require(g.l1 > 0.0, RobotKey(r, "l1"), g.l1, "> 0 m");
  Require(g.l2 > 0.0, RobotKey(r, "l2"), g.l2, "> 0 m");
  for (int j = 0; j < 2; ++j) {
    const std::string jn = "joint" + std::to_string(j + 1) + ".";
    Require(g.q_min(j) < g.q_max(j), RobotKey(r, jn + "q_min"), g.q_min(j), "< q_max");
    Require(robot.link[j].mass > 0.0, RobotKey(r, jn + "link_mass"), robot.link[j].mass, "> 0 kg");
    Require(robot.link[j].inertia >= 0.0, RobotKey(r, jn + "link_inertia"), robot.link[j].inertia,
            ">= 0 kg*m^2");
    Require(robot.rotor_inertia[j] >= 0.0, RobotKey(r, jn + "rotor_inertia"),
            robot.rotor_inertia[j], ">= 0 kg*m^2");
    ValidateDrive(robot.drive[j], r, jn, false);
    ValidateFriction(robot.friction[j], r, jn, false);
    ValidateSensor(p.sensor[r][j], RobotKey(r, jn + "sensor").c_str());
  }
}

// Robot r's fitted model: a positive definite mass matrix, then drives and friction.
void ValidateModelOverride(const RobotModel& m, int r) {
  const std::string key = "model_override.";
  // M(c2) is affine in c2 = cos q2, so positive definiteness at c2 = ±1 holds for every q2
  // (the set of positive definite matrices is convex).
  for (const double c2 : {-1.0, 1.0}) {
    const Matrix2 mass = MassMatrix(m.inertia, c2);
    const double det = mass(0, 0) * mass(1, 1) - mass(0, 1) * mass(1, 0);
    Require(std::isfinite(det) && mass(0, 0) > 0.0 && det > 0.0,
            RobotKey(r, key + "inertia (det M at cos q2 = " + std::to_string(c2) + ")"), det,
            "> 0 (positive definite mass matrix)");
  }
  for (int j = 0; j < 2; ++j) {
    const std::string jn = key + "joint" + std::to_string(j + 1) + ".";
    ValidateDrive(m.drive[j], r, jn, true);
    ValidateFriction(m.friction[j], r, jn, true);
  }
}

// EvaluateLanes' constants (RigPlant::lane_): per robot, then per joint j at c + j.
enum LaneConstant : int {
  kLaneBaseX,
  kLaneBaseY,
  kLaneL1,
  kLaneL2,
  kLaneNegL1,
  kLaneNegL2,
  kLaneP1PlusP2,  // p1 + p2, as MassMatrix adds them first
  kLaneTwoP3,     // 2·p3 (exact)
  kLaneP2,
  kLaneP3,
  kLaneJr1,
  kLaneM22,                   // p2 + Jr2
  kLaneKtN,                   // Kt·N (back-EMF and ideal torque), joints at +0, +1
  kLaneLossK = kLaneKtN + 2,  // (1 − η)·N·Kt, evaluated left to right as DriveTorque does
  kLaneInductance = kLaneLossK + 2,
  kLaneCurrentEps = kLaneInductance + 2,
  kLaneDriveSpeedEps = kLaneCurrentEps + 2,
  kLaneViscous = kLaneDriveSpeedEps + 2,
  kLaneCoulomb = kLaneViscous + 2,
  kLaneFrictionSpeedEps = kLaneCoulomb + 2,
  kLaneBaseTheta = kLaneFrictionSpeedEps + 2,
  // The arm's (the same in both lanes unless said): lanes per cuff are {forearm cuff (robot
  // 1's), upper-arm cuff (robot 2's)}, lanes per arm joint {shoulder, elbow}.
  kArmShoulderX,
  kArmShoulderY,
  kArmLuA2,     // per cuff: {l_u, a2} (the cuff positions' terms in θs)
  kArmNegLuA2,  // per cuff: {−l_u, −a2}
  kArmA1,
  kArmNegA1,
  kArmNegStiffness,  // per cuff: −k_i
  kArmDamping,       // per cuff: d_i
  kArmRest,          // per joint
  kArmJointDamping,  // per joint: β
  kLaneCount
};

#if defined(__GNUC__)
// Two double lanes (SSE2 on x86-64): lane r is robot r + 1.
using V = trig_detail::V;
using VI = long long __attribute__((vector_size(16)));

// A pair of the state vector (16-byte aligned: Eigen aligns the fixed-size vector).
inline V LoadPair(const double* p) noexcept {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void StorePair(double* p, V v) noexcept { std::memcpy(p, &v, sizeof v); }
inline V Low(V v) noexcept { return V{v[0], v[0]}; }
inline V High(V v) noexcept { return V{v[1], v[1]}; }
inline V Swap(V v) noexcept { return V{v[1], v[0]}; }
// SinCos2 of the pair (the same bits, including its fallback beyond 1e5 rad).
inline void SinCosPair(V x, V& s, V& c) noexcept {
  if (trig_detail::SinCosLanesInRange(x)) {
    trig_detail::SinCosLanes(x, s, c);
    return;
  }
  double s0, c0, s1, c1;
  SinCos(x[0], s0, c0);
  SinCos(x[1], s1, c1);
  s = V{s0, s1};
  c = V{c0, c1};
}

inline V Load(const std::array<double, 2>& a) noexcept {
  V v;
  std::memcpy(&v, a.data(), sizeof v);
  return v;
}
constexpr V Splat(double a) noexcept { return V{a, a}; }
template <typename M>
inline V Select(M mask, V a, V b) noexcept {
  const VI m = std::bit_cast<VI>(mask);
  return std::bit_cast<V>((m & std::bit_cast<VI>(a)) | (~m & std::bit_cast<VI>(b)));
}
// SmoothSign and SmoothAbs (scara_dynamics.h) per lane, the same bits as the scalar branches
// (eps > 0). SmoothSign: v/eps ≥ 1 exactly when v ≥ eps and ≤ −1 exactly when v ≤ −eps (a
// correctly rounded division by eps > 0 is monotone and eps/eps = 1; a v just inside the band
// may round to ±1, and the cubic is exactly ±1 there), so the cubic of v/eps clamped to
// [−1, 1] is the scalar's three branches; maxpd/minpd pass a NaN in their second operand
// through, as the scalar's failed comparisons do. SmoothAbs: the branch x ≤ −eps, −x − ε/2,
// is |x| − ε/2, so one comparison of |x| selects (a NaN fails it, as there).
inline V SmoothSignLanes(V v, V eps) noexcept {
  V x = v / eps;
#if defined(__SSE2__)
  x = _mm_min_pd(Splat(1.0), _mm_max_pd(Splat(-1.0), x));
#else
  x = Select(x > Splat(1.0), Splat(1.0), Select(x < Splat(-1.0), Splat(-1.0), x));
#endif
  return (Splat(0.5) * x) * (Splat(3.0) - x * x);
}
inline V SmoothAbsLanes(V x, V eps) noexcept {
  const V half = Splat(0.5) * eps;
  constexpr long long kMagnitude = 0x7fffffffffffffffLL;
  const V magnitude = std::bit_cast<V>(std::bit_cast<VI>(x) & VI{kMagnitude, kMagnitude});
  return Select(magnitude >= eps, magnitude - half, x * x / (Splat(2.0) * eps));
}
#endif

}  // namespace

void ValidateRig(const RigParams& p) {
  Require(p.control_period > 0.0 && std::isfinite(p.control_period), "control_period",
          p.control_period, "> 0 s");
  Require(p.substeps >= 1 && p.substeps <= 1000, "substeps", p.substeps, "in 1..1000");
  for (int r = 0; r < kNumRobots; ++r) ValidateRobot(p, r);
  for (int r = 0; r < kNumRobots; ++r) {
    if (p.model_override[r]) ValidateModelOverride(*p.model_override[r], r);
  }
  for (int r = 0; r < kNumRobots; ++r) {
    const auto& profile = p.joint_torque_profile[r];
    for (std::size_t k = 0; k < profile.size(); ++k) {
      if (!profile[k].allFinite()) {
        throw Error(ExitCode::kConfig, RobotKey(r, "joint_torque_profile") + " period " +
                                           std::to_string(k) + " is not finite");
      }
    }
  }
  ValidateArm(p.arm, p.load_events);
}

RigPlant::RigPlant(RigParams params) : params_(std::move(params)) {
  ValidateRig(params_);
  for (int r = 0; r < kNumRobots; ++r) {
    models_[r] =
        params_.model_override[r] ? *params_.model_override[r] : MakeRobotModel(params_.robot[r]);
  }
  arm_inertia_ = ArmInertia(params_.arm);
  MakeLanes();
  Reset();
}

void RigPlant::MakeLanes() {
  static_assert(kLaneCount <= kLaneConstants);
#if defined(__GNUC__)
  lanes_ok_ = true;
#else
  lanes_ok_ = false;
#endif
  for (int r = 0; r < kNumRobots; ++r) {
    const ScaraGeometry& g = params_.robot[r].geometry;
    const RobotModel& m = models_[r];
    auto set = [&](int c, double v) { lane_[c][r] = v; };
    set(kLaneBaseX, g.base.x);
    set(kLaneBaseY, g.base.y);
    set(kLaneL1, g.l1);
    set(kLaneL2, g.l2);
    set(kLaneNegL1, -g.l1);
    set(kLaneNegL2, -g.l2);
    set(kLaneP1PlusP2, m.inertia.p1 + m.inertia.p2);
    set(kLaneTwoP3, 2.0 * m.inertia.p3);
    set(kLaneP2, m.inertia.p2);
    set(kLaneP3, m.inertia.p3);
    set(kLaneJr1, m.inertia.jr1);
    set(kLaneM22, m.inertia.p2 + m.inertia.jr2);
    for (int j = 0; j < 2; ++j) {
      const Drive& d = m.drive[j];
      const JointFriction& f = m.friction[j];
      set(kLaneKtN + j, d.torque_constant * d.gear_ratio);
      set(kLaneLossK + j, (1.0 - d.efficiency) * d.gear_ratio * d.torque_constant);
      set(kLaneInductance + j, d.inductance);
      set(kLaneCurrentEps + j, d.current_smoothing);
      set(kLaneDriveSpeedEps + j, d.speed_smoothing);
      set(kLaneViscous + j, f.viscous);
      set(kLaneCoulomb + j, f.coulomb);
      set(kLaneFrictionSpeedEps + j, f.smoothing_speed);
      if (!(d.inductance > 0.0) || f.stribeck_peak != f.coulomb) lanes_ok_ = false;
    }
    set(kLaneBaseTheta, g.base.theta);
  }
  const ArmParams& a = params_.arm;
  auto both = [&](int c, double v0, double v1) { lane_[c] = {v0, v1}; };
  both(kArmShoulderX, a.shoulder(0), a.shoulder(0));
  both(kArmShoulderY, a.shoulder(1), a.shoulder(1));
  both(kArmLuA2, a.upper_arm_length, a.upper_arm_cuff);
  both(kArmNegLuA2, -a.upper_arm_length, -a.upper_arm_cuff);
  both(kArmA1, a.forearm_cuff, a.forearm_cuff);
  both(kArmNegA1, -a.forearm_cuff, -a.forearm_cuff);
  both(kArmNegStiffness, -a.tissue_stiffness[kForearmCuff], -a.tissue_stiffness[kUpperArmCuff]);
  both(kArmDamping, a.tissue_damping[kForearmCuff], a.tissue_damping[kUpperArmCuff]);
  both(kArmRest, a.joint_rest(0), a.joint_rest(1));
  both(kArmJointDamping, a.joint_damping(0), a.joint_damping(1));
}

void RigPlant::Reset() { Reset(params_.arm.joint_rest); }

void RigPlant::Reset(const Vector2& arm_angles) {
  const auto cuffs = CuffPositions(params_.arm, arm_angles);
  RigState state;
  state.arm_q = arm_angles;
  for (int r = 0; r < kNumRobots; ++r) {
    // Robot r holds cuff r (kForearmCuff = robot 1, kUpperArmCuff = robot 2).
    const IkResult ik =
        InverseKinematics(params_.robot[r].geometry, cuffs[r], params_.robot[r].elbow);
    if (!ik.ok()) {
      throw Error(
          ExitCode::kConfig,
          "robot" + std::to_string(r + 1) + " cannot reach its cuff at (" +
              std::to_string(cuffs[r](0)) + ", " + std::to_string(cuffs[r](1)) +
              ") m for arm angles (" + std::to_string(arm_angles(0)) + ", " +
              std::to_string(arm_angles(1)) + ") rad: " +
              (ik.status == IkStatus::kOutOfReach ? "out of reach" : "outside the joint limits"));
    }
    state.robot[r].q = ik.q;
  }
  noise_.Seed(params_.seed);
  drives_enabled_ = true;
  substep_ = MakeCoefficients(params_.control_period / params_.substeps);
  tick_ = 0;
  SetState(state);
}

void RigPlant::SetState(const RigState& state) noexcept {
  time_ = state.time;
  for (int r = 0; r < kNumRobots; ++r) {
    for (int j = 0; j < 2; ++j) {
      x_(IdxQ(r, j)) = state.robot[r].q(j);
      x_(IdxQd(r, j)) = state.robot[r].qd(j);
      const bool integrated = drives_enabled_ && models_[r].drive[j].inductance > 0.0;
      x_(IdxI(r, j)) = integrated ? state.robot[r].current(j) : 0.0;
    }
  }
  x_.segment<2>(kArmQ) = state.arm_q;
  x_.segment<2>(kArmQd) = state.arm_qd;
  if (!params_.arm_attached) x_.segment<4>(kArmQ).setZero();
  load_ = InitialLoad(params_.arm);
  next_event_ = 0;
  ApplyEventsUpTo(time_);
  for (auto& v : motor_volts_) v.setZero();
  LoadExternalTorque();
  UpdateTruth();
}

void RigPlant::LoadExternalTorque() noexcept {
  for (int r = 0; r < kNumRobots; ++r) {
    const std::vector<Vector2>& profile = params_.joint_torque_profile[r];
    if (profile.empty()) {
      external_torque_[r].setZero();
    } else {
      const auto k = static_cast<std::size_t>(std::max<std::int64_t>(tick_, 0));
      external_torque_[r] = profile[std::min(k, profile.size() - 1)];
    }
  }
}

RigState RigPlant::State() const noexcept {
  RigState s;
  s.time = time_;
  for (int r = 0; r < kNumRobots; ++r) {
    s.robot[r].q = RobotQ(x_, r);
    s.robot[r].qd = RobotQd(x_, r);
    s.robot[r].current = RobotCurrent(x_, r);
  }
  s.arm_q = x_.segment<2>(kArmQ);
  s.arm_qd = x_.segment<2>(kArmQd);
  return s;
}

void RigPlant::SetDrivesEnabled(bool enabled) noexcept {
  drives_enabled_ = enabled;
  substep_ = MakeCoefficients(params_.control_period / params_.substeps);
  if (!enabled) {
    x_.segment<4>(IdxI(0, 0)).setZero();
  }
  UpdateTruth();
}

void RigPlant::ApplyEventsUpTo(double t) noexcept {
  const auto& events = params_.load_events;
  while (next_event_ < events.size() && events[next_event_].time <= t) {
    ApplyLoadEvent(events[next_event_], load_);
    ++next_event_;
  }
}

[[gnu::flatten]] void RigPlant::Evaluate(const StateVector& x, const RigCommand& volts,
                                         StateVector& dx, RigTruth* truth) const noexcept {
  if (lanes_ok_ && drives_enabled_) {
    EvaluateLanes(x, volts, dx, truth);
    return;
  }
  std::array<ScaraTrig<double>, kNumRobots> trig;
  std::array<Vector2, kNumRobots> position, velocity, load_torque;
  std::array<Matrix2, kNumRobots> jacobian;
  for (int r = 0; r < kNumRobots; ++r) {
    const ScaraGeometry& g = params_.robot[r].geometry;
    trig[r] = ComputeTrig<double>(g.base.theta, RobotQ(x, r));
    position[r] = ForwardKinematics(g, trig[r]);
    jacobian[r] = Jacobian(g, trig[r]);
    velocity[r] = jacobian[r] * RobotQd(x, r);
    load_torque[r] = external_torque_[r];
  }
  ArmWrench<double> wrench;
  wrench.cuff_force = {Vector2::Zero(), Vector2::Zero()};
  wrench.joint_torque.setZero();
  if (params_.arm_attached) {
    const Vector2 theta = x.segment<2>(kArmQ);
    const Vector2 theta_dot = x.segment<2>(kArmQd);
    const ArmTrig<double> at = ComputeArmTrig(theta);
    wrench = ArmInteraction(params_.arm, load_, at, theta, theta_dot, position, velocity);
    for (int r = 0; r < kNumRobots; ++r) {
      load_torque[r] += jacobian[r].transpose() * wrench.cuff_force[r];
    }
    // Arm: M_a(θ)·θ̈ + c_a(θ, θ̇) = Q.
    dx.segment<2>(kArmQ) = theta_dot;
    dx.segment<2>(kArmQd) =
        SolveMass(MassMatrix(arm_inertia_, at.ce),
                  Vector2(wrench.joint_torque - CoriolisTorque(arm_inertia_, at.se, theta_dot)));
  } else {
    dx.segment<4>(kArmQ).setZero();
  }
  for (int r = 0; r < kNumRobots; ++r) {
    RobotState s;
    s.q = RobotQ(x, r);
    s.qd = RobotQd(x, r);
    s.current = RobotCurrent(x, r);
    Vector2 current;
    // The currents' linear terms −(R/L)·i are applied by the exponential integrator.
    const RobotState ds =
        RobotStateDerivative(models_[r], trig[r].c2, trig[r].s2, s, volts[r], load_torque[r],
                             drives_enabled_, &current, CurrentRate::kForcing);
    for (int j = 0; j < 2; ++j) {
      dx(IdxQ(r, j)) = ds.q(j);
      dx(IdxQd(r, j)) = ds.qd(j);
      dx(IdxI(r, j)) = ds.current(j);
    }
    if (truth != nullptr) {
      truth->q[r] = s.q;
      truth->qd[r] = s.qd;
      truth->current[r] = current;
      truth->position[r] = position[r];
      truth->cuff_force[r] = wrench.cuff_force[r];
      truth->load_torque[r] = load_torque[r];
    }
  }
  if (truth != nullptr) {
    truth->arm_q = x.segment<2>(kArmQ);
    truth->arm_qd = x.segment<2>(kArmQd);
    truth->arm_joint_torque = wrench.joint_torque;
  }
}

// Evaluate's equations (ComputeTrig, ForwardKinematics, Jacobian, J·q̇, ArmInteraction, Jᵀ·F,
// the arm's M_a·θ̈ = Q − c_a and RobotStateDerivative with CurrentRate::kForcing, every drive
// enabled with L > 0, no Stribeck term) with the two robots in the two lanes, read from and
// written to the state vector's pairs directly; the arm's cuff terms run with the two cuffs
// in the lanes (cuff i is robot i's), its joint torques with the two joints in the lanes.
// Each expression keeps the scalar code's operations in its order (the same bits); a few
// lanes compute a term the scalar code does not have and are then replaced by the scalar's
// (the upper-arm cuff has no a1 terms, its Jacobian's second column is zero).
[[gnu::flatten]] void RigPlant::EvaluateLanes(const StateVector& x, const RigCommand& volts,
                                              StateVector& dx, RigTruth* truth) const noexcept {
#if defined(__GNUC__)
  const auto& k = lane_;
  const double* xp = x.data();
  const V q1 = LoadPair(xp + IdxQ(0, 0)) + Load(k[kLaneBaseTheta]);
  const V q2 = LoadPair(xp + IdxQ(0, 1));
  const V qd0 = LoadPair(xp + IdxQd(0, 0)), qd1 = LoadPair(xp + IdxQd(0, 1));
  const V theta = LoadPair(xp + kArmQ), theta_dot = LoadPair(xp + kArmQd);
  V S1, C1, S2, C2;
  SinCosPair(q1, S1, C1);
  SinCosPair(q2, S2, C2);
  const V S12 = S1 * C2 + C1 * S2;
  const V C12 = C1 * C2 - S1 * S2;
  const V px = (Load(k[kLaneBaseX]) + Load(k[kLaneL1]) * C1) + Load(k[kLaneL2]) * C12;
  const V py = (Load(k[kLaneBaseY]) + Load(k[kLaneL1]) * S1) + Load(k[kLaneL2]) * S12;
  const V j01 = Load(k[kLaneNegL2]) * S12;
  const V j11 = Load(k[kLaneL2]) * C12;
  const V j00 = Load(k[kLaneNegL1]) * S1 + j01;
  const V j10 = Load(k[kLaneL1]) * C1 + j11;
  const V vx = j00 * qd0 + j01 * qd1;
  const V vy = j10 * qd0 + j11 * qd1;
  V load0 = {external_torque_[0](0), external_torque_[1](0)};
  V load1 = {external_torque_[0](1), external_torque_[1](1)};
  V fx = Splat(0.0), fy = Splat(0.0), joint_torque = Splat(0.0);
  if (params_.arm_attached) {
    // ArmTrig: SA = {sin θs, sin θe}, CA = {cos θs, cos θe}; sin/cos(θs + θe) in both lanes.
    V SA, CA;
    SinCosPair(theta, SA, CA);
    const V sse = SA * Swap(CA) + CA * Swap(SA);
    const V cse = CA * Swap(CA) - SA * Swap(SA);
    const V ss = Low(SA), cs = Low(CA);
    // Per cuff: CuffPositions and CuffJacobians (the forearm cuff's a1 terms in lane 0 only).
    const V a1 = Load(k[kArmA1]);
    const V cx0 = Load(k[kArmShoulderX]) + Load(k[kArmLuA2]) * cs;
    const V cy0 = Load(k[kArmShoulderY]) + Load(k[kArmLuA2]) * ss;
    const V cx = V{(cx0 + a1 * cse)[0], cx0[1]};
    const V cy = V{(cy0 + a1 * sse)[0], cy0[1]};
    const V jc00_0 = Load(k[kArmNegLuA2]) * ss;
    const V jc00 = V{(jc00_0 - a1 * sse)[0], jc00_0[1]};
    const V jc01 = V{(Load(k[kArmNegA1]) * sse)[0], 0.0};
    const V jc10_0 = Load(k[kArmLuA2]) * cs;
    const V jc10 = V{(jc10_0 + a1 * cse)[0], jc10_0[1]};
    const V jc11 = V{(a1 * cse)[0], 0.0};
    const V ts = Low(theta_dot), te = High(theta_dot);
    const V cdx = jc00 * ts + jc01 * te;
    const V cdy = jc10 * ts + jc11 * te;
    const V neg_k = Load(k[kArmNegStiffness]), damping = Load(k[kArmDamping]);
    fx = neg_k * (px - cx) - damping * (vx - cdx);
    fy = neg_k * (py - cy) - damping * (vy - cdy);
    // Q = −Σ_i J_ciᵀ·F_i, cuff by cuff, then the joints' springs, loads and viscosity.
    const V forearm = V{jc00[0], jc01[0]} * Low(fx) + V{jc10[0], jc11[0]} * Low(fy);
    const V upper = V{jc00[1], jc01[1]} * High(fx) + V{jc10[1], jc11[1]} * High(fy);
    joint_torque = (Splat(0.0) - forearm) - upper;
    const V neg_kappa = -V{load_.stiffness(0), load_.stiffness(1)};
    const V added = {load_.added_torque(0), load_.added_torque(1)};
    joint_torque = joint_torque + ((neg_kappa * (theta - Load(k[kArmRest])) + added) -
                                   Load(k[kArmJointDamping]) * theta_dot);
    load0 = load0 + (j00 * fx + j10 * fy);
    load1 = load1 + (j01 * fx + j11 * fy);
    // Arm: M_a(θ)·θ̈ + c_a(θ, θ̇) = Q (MassMatrix, CoriolisTorque, SolveMass).
    const ScaraInertia& ai = arm_inertia_;
    const double se = SA[1], ce = CA[1], tds = theta_dot[0], tde = theta_dot[1];
    const double h = ai.p3 * se;
    const double rhs0 = joint_torque[0] - (-h) * (2.0 * tds * tde + tde * tde);
    const double rhs1 = joint_torque[1] - h * tds * tds;
    const double m01 = ai.p2 + ai.p3 * ce;
    const double m00 = ai.p1 + ai.p2 + 2.0 * ai.p3 * ce + ai.jr1;
    const double m11 = ai.p2 + ai.jr2;
    const double inverse_det = 1.0 / (m00 * m11 - m01 * m01);
    StorePair(dx.data() + kArmQ, theta_dot);
    StorePair(dx.data() + kArmQd,
              V{(m11 * rhs0 - m01 * rhs1) * inverse_det, (m00 * rhs1 - m01 * rhs0) * inverse_det});
  } else {
    dx.segment<4>(kArmQ).setZero();
  }
  // Per joint: forcing of the current, drive torque minus gear loss, friction.
  const V qd[2] = {qd0, qd1};
  const V load[2] = {load0, load1};
  V tau[2], current[2];
  for (int j = 0; j < 2; ++j) {
    current[j] = LoadPair(xp + IdxI(0, j));
    const V u = {volts[0](j), volts[1](j)};
    const V ktn = Load(k[kLaneKtN + j]);
    StorePair(dx.data() + IdxI(0, j), (u - ktn * qd[j]) / Load(k[kLaneInductance + j]));
    const V ideal = ktn * current[j];
    const V loss =
        (Load(k[kLaneLossK + j]) * SmoothAbsLanes(current[j], Load(k[kLaneCurrentEps + j]))) *
        SmoothSignLanes(qd[j], Load(k[kLaneDriveSpeedEps + j]));
    tau[j] = load[j] + (ideal - loss);
    tau[j] = tau[j] - (Load(k[kLaneViscous + j]) * qd[j] +
                       Load(k[kLaneCoulomb + j]) *
                           SmoothSignLanes(qd[j], Load(k[kLaneFrictionSpeedEps + j])));
  }
  // Coriolis and centrifugal torques, then M(q2)·q̈ = τ.
  const V h = Load(k[kLaneP3]) * S2;
  tau[0] = tau[0] - (-h) * ((Splat(2.0) * qd0) * qd1 + qd1 * qd1);
  tau[1] = tau[1] - (h * qd0) * qd0;
  const V m01 = Load(k[kLaneP2]) + Load(k[kLaneP3]) * C2;
  const V m00 = (Load(k[kLaneP1PlusP2]) + Load(k[kLaneTwoP3]) * C2) + Load(k[kLaneJr1]);
  const V m11 = Load(k[kLaneM22]);
  const V inverse_det = Splat(1.0) / (m00 * m11 - m01 * m01);
  StorePair(dx.data() + IdxQ(0, 0), qd0);
  StorePair(dx.data() + IdxQ(0, 1), qd1);
  StorePair(dx.data() + IdxQd(0, 0), (m11 * tau[0] - m01 * tau[1]) * inverse_det);
  StorePair(dx.data() + IdxQd(0, 1), (m00 * tau[1] - m01 * tau[0]) * inverse_det);
  if (truth != nullptr) {
    for (int r = 0; r < kNumRobots; ++r) {
      truth->q[r] = RobotQ(x, r);
      truth->qd[r] = RobotQd(x, r);
      truth->current[r] = Vector2(current[0][r], current[1][r]);
      truth->position[r] = Vector2(px[r], py[r]);
      truth->cuff_force[r] = Vector2(fx[r], fy[r]);
      truth->load_torque[r] = Vector2(load0[r], load1[r]);
    }
    truth->arm_q = x.segment<2>(kArmQ);
    truth->arm_qd = x.segment<2>(kArmQd);
    truth->arm_joint_torque = Vector2(joint_torque[0], joint_torque[1]);
  }
#else
  (void)x, (void)volts, (void)dx, (void)truth;
#endif
}

void RigPlant::Derivative(const StateVector& x, const RigCommand& volts,
                          StateVector& dx) const noexcept {
  Evaluate(x, volts, dx, nullptr);
}

RigPlant::Coefficients RigPlant::MakeCoefficients(double h) const noexcept {
  std::array<double, 4> rate{};
  for (int r = 0; r < kNumRobots; ++r) {
    for (int j = 0; j < 2; ++j) {
      const int s = IdxI(r, j) - IdxI(0, 0);
      const Drive& d = models_[r].drive[j];
      // An integrated current has the pole R/L; an algebraic (L = 0) or open-circuit one is
      // held at zero by its derivative and needs none.
      rate[s] = drives_enabled_ ? ElectricalPole(d.inductance, d.resistance) : 0.0;
    }
  }
  return Coefficients(h, rate);
}

void RigPlant::Substep(double h, const RigCommand& volts, bool first) noexcept {
  // The nominal substep (up to the rounding of the running time) uses the propagators made
  // once; a substep cut short by a load event computes its own.
  auto f = [&](const StateVector& x, StateVector& dx) { Derivative(x, volts, dx); };
  StateVector k1;
  if (first && rate_reusable_) {
    // UpdateTruth's evaluation at this very state (same load, same external torque) with the
    // forcing of the integrated currents, the only entries that depend on the volts, redone
    // for these volts by RobotStateDerivative's own expression.
    k1 = rate_;
    if (drives_enabled_) {
      for (int r = 0; r < kNumRobots; ++r) {
        for (int j = 0; j < 2; ++j) {
          const Drive& d = models_[r].drive[j];
          k1(IdxI(r, j)) = (volts[r](j) - BackEmf(d, x_(IdxQd(r, j)))) / d.inductance;
        }
      }
    }
  } else {
    f(x_, k1);
  }
  if (std::abs(h - substep_.h) <= 1e-9 * substep_.h) {
    EtdRk4StepFrom(f, substep_, h, k1, x_);
  } else {
    EtdRk4StepFrom(f, MakeCoefficients(h), h, k1, x_);
  }
}

void RigPlant::Step(const RigCommand& command) noexcept {
  LoadExternalTorque();
  for (int r = 0; r < kNumRobots; ++r) {
    for (int j = 0; j < 2; ++j) {
      motor_volts_[r](j) =
          drives_enabled_ ? AmplifierOutput(models_[r].drive[j], command[r](j)) : 0.0;
    }
  }
  const double start = time_;
  const double h = params_.control_period / params_.substeps;
  const auto& events = params_.load_events;
  bool first = true;  // the state UpdateTruth evaluated
  for (int k = 1; k <= params_.substeps; ++k) {
    const double end = start + k * h;
    // Split the substep at each event inside it so the load changes at exactly its time.
    while (next_event_ < events.size() && events[next_event_].time < end) {
      const double event_time = events[next_event_].time;
      if (event_time > time_) {
        Substep(event_time - time_, motor_volts_, first);
        time_ = event_time;
      }
      ApplyEventsUpTo(time_);
      first = false;  // the load changed
    }
    Substep(end - time_, motor_volts_, first);
    first = false;
    time_ = end;
  }
  ApplyEventsUpTo(time_);
  ++tick_;
  LoadExternalTorque();
  UpdateTruth();
}

void RigPlant::UpdateTruth() noexcept {
  Evaluate(x_, motor_volts_, rate_, &truth_);
  // Reusable as the next first stage unless an enabled drive's current is algebraic (L = 0:
  // then the volts enter the torques).
  rate_reusable_ = true;
  for (int r = 0; r < kNumRobots; ++r) {
    for (int j = 0; j < 2; ++j) {
      if (drives_enabled_ && !(models_[r].drive[j].inductance > 0.0)) rate_reusable_ = false;
    }
  }
  truth_.time = time_;
  truth_.motor_volts = motor_volts_;
  truth_.load = load_;
}

RigCounts RigPlant::ReadCounts() noexcept {
  RigCounts counts;
  for (int r = 0; r < kNumRobots; ++r) {
    for (int j = 0; j < 2; ++j) {
      const PotentiometerAdc& adc = params_.sensor[r][j];
      const double noise = adc.noise_counts > 0.0 ? adc.noise_counts * noise_.Next() : 0.0;
      counts[r][j] = AngleToCounts(adc, x_(IdxQ(r, j)), noise);
    }
  }
  return counts;
}

double RigPlant::Energy() const noexcept {
  double energy = 0.0;
  std::array<Vector2, kNumRobots> position;
  for (int r = 0; r < kNumRobots; ++r) {
    const Vector2 q = RobotQ(x_, r);
    energy += KineticEnergy(models_[r].inertia, q, RobotQd(x_, r));
    position[r] = ForwardKinematics(params_.robot[r].geometry, q);
    for (int j = 0; j < 2; ++j) {
      const double current = x_(IdxI(r, j));
      energy += 0.5 * models_[r].drive[j].inductance * current * current;
    }
  }
  if (params_.arm_attached) {
    const Vector2 theta = x_.segment<2>(kArmQ);
    energy += KineticEnergy(arm_inertia_, theta, Vector2(x_.segment<2>(kArmQd)));
    energy += ArmPotential(params_.arm, load_, theta, position[0], position[1]);
  }
  return energy;
}

}  // namespace fhc::model
