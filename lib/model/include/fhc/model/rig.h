// The simulated test bench (paper §5, DESIGN §4): two SCARA robots with geared DC drives
// and potentiometers, coupled only through the human-arm model they hold.
//
// One Step advances everything by one control period with fixed-step RK4 substeps (ETDRK4,
// etdrk4.h: RK4 with the drives' electrical poles R/L propagated exactly) and a zero-order
// hold on both robots' voltage pairs. Load events fall exactly at their time:
// a substep containing an event is split there. The state vector (16 entries) holds the two
// robots' like quantities side by side, so each pair is one 16-byte lane of EvaluateLanes:
//   [q1, q2, q̇1, q̇2, i1, i2] with (robot 1, robot 2) in each, then [θ, θ̇] of the arm
// (q1 = (q1 of robot 1, q1 of robot 2), …; see rig.cpp's index functions).
// Step, ReadCounts and the accessors are real-time safe (noexcept, no allocation); the
// constructor and Reset validate and may throw fhc::Error(kConfig).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "fhc/model/arm.h"
#include "fhc/model/etdrk4.h"
#include "fhc/model/rng.h"
#include "fhc/model/robot.h"
#include "fhc/model/sensor.h"

namespace fhc::model {

inline constexpr int kNumRobots = 2;

struct RigParams {
  std::array<RobotParams, kNumRobots> robot;  ///< [0] = robot 1 (forearm), [1] = robot 2
  ArmParams arm;
  /// Potentiometer + ADC per robot and joint: sensor[robot][joint].
  std::array<std::array<PotentiometerAdc, 2>, kNumRobots> sensor;
  double control_period = 1e-3;        ///< [s] zero-order-hold period (1 kHz loop)
  int substeps = 4;                    ///< ETDRK4 substeps per control period
  std::uint64_t seed = 1;              ///< sensor noise seed
  bool arm_attached = true;            ///< false: robots move free (identification runs)
  std::vector<LoadEvent> load_events;  ///< sorted by time
  /// Optional stand-in for MakeRobotModel(robot[r]): RigPlant then simulates robot r on this
  /// dynamic model (an identified plant, fhc-fit's plant.yaml), while robot[r] still gives the
  /// geometry, elbow branch and sensors. Not part of any config file.
  std::array<std::optional<RobotModel>, kNumRobots> model_override;
  /// Optional external joint torque [N·m] on robot r during control period k (zero-order
  /// hold; past the end of the list the last entry holds): an exogenous load, such as the
  /// one fhc-replay estimates from a hardware session for its fitted plant (the arm is then
  /// detached). Added to the arm's J_iᵀ·F_i, part of the truth's load_torque. Not part of
  /// any config file.
  std::array<std::vector<Vector2>, kNumRobots> joint_torque_profile;
};

/// The default lab rig (see rig_defaults.cpp for the source of every number).
RigParams DefaultRigParams();

/// Throws fhc::Error(kConfig) naming the parameter and value at fault. Any inductance ≥ 0
/// is fine: the integrator is exact on the electrical pole R/L whatever the substep (a
/// stiff L only makes the current settle within the substep). A model_override is checked too:
/// finite, a mass matrix positive definite at every elbow angle (cos q2 = ±1 bound it, M is
/// affine in cos q2), and its drives and friction within the same ranges.
void ValidateRig(const RigParams& params);

/// Full simulated state.
struct RigState {
  double time = 0.0;  ///< [s]
  std::array<RobotState, kNumRobots> robot;
  Vector2 arm_q = Vector2::Zero();   ///< θ [rad]
  Vector2 arm_qd = Vector2::Zero();  ///< θ̇ [rad/s]
};

/// Simulation truth after the latest Step/Reset, for validation and the sessions' true_
/// columns. All per-robot arrays are indexed by robot.
struct RigTruth {
  double time = 0.0;                              ///< [s]
  std::array<Vector2, kNumRobots> q{};            ///< true joint angles [rad]
  std::array<Vector2, kNumRobots> qd{};           ///< true joint speeds [rad/s]
  std::array<Vector2, kNumRobots> current{};      ///< motor currents [A]
  std::array<Vector2, kNumRobots> motor_volts{};  ///< amplifier outputs held this period [V]
  std::array<Vector2, kNumRobots> position{};     ///< end-effector x_i (table frame) [m]
  std::array<Vector2, kNumRobots> cuff_force{};   ///< F_i, force of the arm on robot i [N]
  std::array<Vector2, kNumRobots> load_torque{};  ///< J_iᵀ·F_i at robot i's joints [N·m]
  Vector2 arm_q = Vector2::Zero();                ///< θ [rad]
  Vector2 arm_qd = Vector2::Zero();               ///< θ̇ [rad/s]
  Vector2 arm_joint_torque = Vector2::Zero();     ///< Q on the arm joints [N·m]
  ArmLoad load;                                   ///< joint loading in force
};

using RigCommand = std::array<Vector2, kNumRobots>;  ///< DAQ output volts [robot](joint)
using RigCounts = std::array<std::array<std::int32_t, 2>, kNumRobots>;

class RigPlant {
 public:
  using StateVector = Eigen::Matrix<double, 16, 1>;

  /// Validates (throws fhc::Error(kConfig)) and resets to the rest posture.
  explicit RigPlant(RigParams params);

  /// Arm at its rest posture (joint_rest), robots at the rest cuff positions in their
  /// elbow configuration, everything at rest, currents zero, time 0, load events rewound,
  /// noise generator reseeded, drives enabled.
  void Reset();
  /// The same with the arm at `arm_angles` [rad]; robots still placed exactly on their
  /// cuffs, so the tissue springs start relaxed. Throws fhc::Error(kConfig) when a robot
  /// cannot reach its cuff.
  void Reset(const Vector2& arm_angles);

  /// Overwrite the state (tests, replays). Load events before state.time are applied;
  /// currents are zeroed for drives with L = 0.
  void SetState(const RigState& state) noexcept;
  RigState State() const noexcept;

  /// Open (false) or close the amplifiers' outputs; opening also zeroes the currents.
  void SetDrivesEnabled(bool enabled) noexcept;
  bool drives_enabled() const noexcept { return drives_enabled_; }

  /// Advance one control period holding DAQ outputs `command` [V] (amplified, saturated).
  void Step(const RigCommand& command) noexcept;

  /// Sample both robots' potentiometers now (draws noise from the seeded generator).
  RigCounts ReadCounts() noexcept;

  const RigTruth& truth() const noexcept { return truth_; }
  const RigParams& params() const noexcept { return params_; }
  const RobotModel& model(int robot) const noexcept { return models_[robot]; }
  double time() const noexcept { return time_; }
  std::int64_t tick() const noexcept { return tick_; }

  /// Stored energy [J]: kinetic energy of robots (rotors included) and arm, arm potential
  /// V (tissue and torsion springs, added torques), magnetic energy ½·L·i² of the drives.
  double Energy() const noexcept;

 private:
  // One evaluation of the state equation; fills `truth` (if given) with the same quantities.
  void Evaluate(const StateVector& x, const RigCommand& volts, StateVector& dx,
                RigTruth* truth) const noexcept;
  // The same evaluation with the two robots in the two lanes of SSE2 operations (the same
  // IEEE operations in the same order per robot: bit-identical); only where lanes_ok_ and the
  // drives are enabled.
  void EvaluateLanes(const StateVector& x, const RigCommand& volts, StateVector& dx,
                     RigTruth* truth) const noexcept;
  void MakeLanes();
  // dx of the currents leaves out −(R/L)·i (model::CurrentRate::kForcing): see Substep.
  void Derivative(const StateVector& x, const RigCommand& volts, StateVector& dx) const noexcept;
  using Coefficients = EtdRk4Coefficients<16, 8, 9, 10, 11>;  // the four motor currents
  Coefficients MakeCoefficients(double h) const noexcept;
  // `first`: the substep starts at the state UpdateTruth last evaluated (see rate_).
  void Substep(double h, const RigCommand& volts, bool first) noexcept;
  void ApplyEventsUpTo(double t) noexcept;
  void UpdateTruth() noexcept;
  void LoadExternalTorque() noexcept;

  RigParams params_;
  std::array<RobotModel, kNumRobots> models_;
  ScaraInertia arm_inertia_;
  StateVector x_ = StateVector::Zero();
  double time_ = 0.0;
  std::int64_t tick_ = 0;
  std::size_t next_event_ = 0;
  ArmLoad load_;
  bool drives_enabled_ = true;
  Coefficients substep_;  // propagators of the nominal substep for the drives' state
  RigCommand motor_volts_{};
  std::array<Vector2, kNumRobots> external_torque_{};  // this period's joint_torque_profile
  NormalSampler noise_;
  RigTruth truth_;
  // N(x_) as UpdateTruth evaluated it (with the volts then held). Everything but the
  // integrated currents' entries is independent of the volts when every enabled drive has
  // L > 0 (rate_reusable_), so the next period's first ETDRK4 stage takes it with those four
  // entries recomputed for the new volts: one evaluation of 17 per period saved, same bits.
  StateVector rate_ = StateVector::Zero();
  bool rate_reusable_ = false;
  // EvaluateLanes' constants, lane_[c] = {robot 1's, robot 2's} (the arm's: per cuff or per
  // arm joint); lanes_ok_ when both robots' drives have L > 0 and no joint has a Stribeck
  // term (what EvaluateLanes implements).
  static constexpr int kLaneConstants = 48;
  alignas(16) std::array<std::array<double, 2>, kLaneConstants> lane_{};
  bool lanes_ok_ = false;
};

}  // namespace fhc::model
