// Identification of the patient's arm (model/arm.h) from an arm-attached exercise session,
// with the robots' dynamics known (a fitted plant.yaml, or a sim session's truth):
//
//  1. Per robot, the load torque τ_load the arm applied at its joints (load_torque.h, the
//     robot's joint equation inverted on the 20 Hz zero-phase low-passed angles and the
//     logged commands), and from it the force of the arm on the end-effector,
//       F_i = J_i(q)^{-T}·τ_load,i      (RigTruth::load_torque = J_iᵀ·F_i)
//     with the cuff position x_i = FK(q) and velocity ẋ_i = J_i(q)·q̇ of the same low-passed
//     angles, at the middle of each control period (as τ_load is formed).
//  2. The arm is then a 2-DOF system driven by known cuff motions x_i(t), ẋ_i(t):
//       M(θ)·θ̈ + c(θ, θ̇) = −Σ J_ci(θ)ᵀ·F_i − κ∘(θ − θ_rest) + τ_add(t) − β∘θ̇
//       F_i = −k_i·(x_i − c_i(θ)) − d_i·(ẋ_i − J_ci(θ)·θ̇)
//     (M, c: the SCARA form with Jr = 0 in the arm's base parameters p1, p2, p3). Its
//     parameters are fitted by output error with multiple shooting: the session is cut into
//     segments, each with its own initial arm state (θ, θ̇); RK4 integrates each segment, and
//     the residuals are the predicted minus the estimated cuff forces [N] every
//     `residual_ticks` (the estimate is low-passed at 20 Hz: samples closer than ~25 ms are
//     not independent). Ceres autodiff, bounds.
//  3. σ from the inverse of the Schur-reduced information about the parameters (the
//     segment states eliminated), scaled by the residual variance. A parameter whose σ is
//     above `max_relative_sigma` of its value is not identifiable from this session (e.g. the
//     inertia of slow motion, the shoulder's stiffness when the shoulder is held still): it is
//     fixed at its prior (the session config's arm, which a clinic fills from the patient's
//     anthropometry) and the fit repeated, and the result says so — never a value the data
//     do not support.
//  4. The quality gate (as the robot fit's, gate.h): the free run of the identified arm on
//     the held-out last part of the session against its estimated forces, correlations, bounds.
//
// The geometry (shoulder position, segment lengths, cuff positions) is what a therapist
// measures: an input, from the session's rig config.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fhc/ident/load_torque.h"
#include "fhc/model/arm.h"
#include "fhc/model/rig.h"
#include "fhc/model/scara_dynamics.h"
#include "fhc/session/record.h"

namespace fhc::ident {

/// The arm's fitted parameters, in this order.
enum ArmParam : int {
  kArmP1,      ///< arm base inertia p1 [kg·m²]
  kArmP2,      ///< p2 [kg·m²]
  kArmP3,      ///< p3 [kg·m²]
  kArmKappaS,  ///< shoulder torsion stiffness κs [N·m/rad]
  kArmKappaE,  ///< elbow torsion stiffness κe [N·m/rad]
  kArmRestS,   ///< shoulder rest angle [rad]
  kArmRestE,   ///< elbow rest angle [rad]
  kArmBetaS,   ///< shoulder damping βs [N·m·s/rad]
  kArmBetaE,   ///< elbow damping βe [N·m·s/rad]
  kArmK1,      ///< forearm cuff (robot 1) tissue stiffness [N/m]
  kArmK2,      ///< upper-arm cuff (robot 2) tissue stiffness [N/m]
  kArmD1,      ///< forearm cuff tissue damping [N·s/m]
  kArmD2,      ///< upper-arm cuff tissue damping [N·s/m]
  kNumArmParams
};

struct ArmParamInfo {
  const char* name;  ///< key in arm.yaml
  const char* unit;
  const char* meaning;
  double lower, upper;  ///< bounds of the fit
};
const std::array<ArmParamInfo, kNumArmParams>& ArmParamTable();

using ArmVector = std::array<double, kNumArmParams>;

/// The parameters of `arm` (ArmInertia for p1..p3: the segment masses, centres of mass and
/// inertias are not separable from the three base parameters).
ArmVector ArmVectorOf(const model::ArmParams& arm);

/// The fit's own coordinates of the inertia, in slots kArmP1..kArmP3 of an ArmVector (the
/// other slots are the parameters themselves):
///   u1 = p1/p2 (the shape of the arm's mass distribution),  u2 = p2 [kg·m²] (its scale),
///   u3 = ρ = p3/√(p1·p2) ∈ (0, 1)
/// so p2 = u2, p1 = u1·u2, p3 = u3·u2·√u1. Every value inside the bounds (ρ < 1, u1, u2 > 0)
/// is a physically consistent 2R arm (p1·p2 − p3² = (1 − ρ²)·p1·p2 > 0, and p1·p2 > p3² with
/// p3 > 0 is exactly the set two segments with non-negative masses and inertias produce), so
/// the solver cannot reach a mass matrix that is not positive definite. The ratios u1, ρ do
/// not depend on the arm's overall mass: a prior whose body mass is off (every segment mass
/// and inertia by the same factor) has the right u1 and ρ.
struct ArmCoordinateInfo {
  const char* name;
  const char* unit;
  double lower, upper;
};
/// Names, units and bounds of u1, u2, u3 (index 0..2).
const std::array<ArmCoordinateInfo, 3>& ArmInertiaCoordinateTable();

/// p (physical) → the fit's coordinates (inertia slots replaced by u1, u2, u3).
ArmVector ArmFitCoordinates(const ArmVector& physical);

/// The fit's coordinates → the physical parameters (inertia slots p1, p2, p3).
template <typename T>
std::array<T, kNumArmParams> ArmPhysicalFromCoordinates(const T* u) {
  using std::sqrt;
  std::array<T, kNumArmParams> p;
  for (int i = 0; i < kNumArmParams; ++i) p[i] = u[i];
  p[kArmP1] = u[kArmP1] * u[kArmP2];
  p[kArmP2] = u[kArmP2];
  p[kArmP3] = u[kArmP3] * u[kArmP2] * sqrt(u[kArmP1]);
  return p;
}
inline ArmVector ArmPhysical(const ArmVector& u) { return ArmPhysicalFromCoordinates(u.data()); }

/// The arm parameters in templated form for the shooting residuals.
template <typename T>
struct ArmDynamicsT {
  model::ScaraInertiaT<T> inertia;
  model::Vec2<T> kappa, rest, beta;
  std::array<T, 2> k, d;  ///< by cuff (model::kForearmCuff, kUpperArmCuff)
};

template <typename T>
ArmDynamicsT<T> UnpackArm(const T* p) {
  ArmDynamicsT<T> a;
  a.inertia.p1 = p[kArmP1];
  a.inertia.p2 = p[kArmP2];
  a.inertia.p3 = p[kArmP3];
  a.kappa = model::Vec2<T>(p[kArmKappaS], p[kArmKappaE]);
  a.rest = model::Vec2<T>(p[kArmRestS], p[kArmRestE]);
  a.beta = model::Vec2<T>(p[kArmBetaS], p[kArmBetaE]);
  a.k = {p[kArmK1], p[kArmK2]};
  a.d = {p[kArmD1], p[kArmD2]};
  return a;
}

/// Cuff forces F_i [N] (by robot) for arm state (θ, θ̇) and robot cuffs x, v (arm.h).
template <typename T>
std::array<model::Vec2<T>, 2> ArmCuffForces(const model::ArmParams& geometry,
                                            const ArmDynamicsT<T>& a, const model::ArmTrig<T>& trig,
                                            const model::Vec2<T>& theta_dot,
                                            const std::array<model::Vector2, 2>& x,
                                            const std::array<model::Vector2, 2>& v) {
  const auto c = model::CuffPositions(geometry, trig);
  const auto jc = model::CuffJacobians(geometry, trig);
  std::array<model::Vec2<T>, 2> f;
  for (int i = 0; i < 2; ++i) {
    const model::Vec2<T> cd = jc[i] * theta_dot;
    f[i] = -a.k[i] * (x[i].cast<T>() - c[i]) - a.d[i] * (v[i].cast<T>() - cd);
  }
  return f;
}

/// d/dt (θ, θ̇) of the header's equation, with the joint loading (κ, τ_add) in force.
template <typename T>
Eigen::Matrix<T, 4, 1> ArmStateRate(const model::ArmParams& geometry, const ArmDynamicsT<T>& a,
                                    const model::Vec2<T>& kappa, const model::Vec2<T>& tau_add,
                                    const Eigen::Matrix<T, 4, 1>& s,
                                    const std::array<model::Vector2, 2>& x,
                                    const std::array<model::Vector2, 2>& v) {
  const model::Vec2<T> theta(s(0), s(1)), theta_dot(s(2), s(3));
  const model::ArmTrig<T> trig = model::ComputeArmTrig(theta);
  const auto jc = model::CuffJacobians(geometry, trig);
  const auto f = ArmCuffForces(geometry, a, trig, theta_dot, x, v);
  // The cuffs push the arm with −F_i at c_i.
  model::Vec2<T> q = -(jc[0].transpose() * f[0]) - jc[1].transpose() * f[1];
  for (int j = 0; j < 2; ++j) {
    q(j) += -kappa(j) * (theta(j) - a.rest(j)) + tau_add(j) - a.beta(j) * theta_dot(j);
  }
  const model::Mat2<T> m = model::MassMatrix(a.inertia, trig.ce);
  const model::Vec2<T> acc =
      model::SolveMass(m, model::Vec2<T>(q - model::CoriolisTorque(a.inertia, trig.se, theta_dot)));
  Eigen::Matrix<T, 4, 1> out;
  out << theta_dot(0), theta_dot(1), acc(0), acc(1);
  return out;
}

/// What the arm fit reads, on the session's control-period grid (sample k at the middle of
/// period k: t0 + (k + ½)·period), indexed by robot (0 = robot 1 on the forearm cuff).
struct ArmSeries {
  double period = 0.0;
  double t0 = 0.0;  ///< [s] session time of period 0's start
  std::array<std::vector<model::Vector2>, 2> x, v, force;
  std::vector<model::Vector2> arm_q_true;  ///< the sim's true θ (empty without truth)
  std::size_t size() const { return x[0].size(); }
  double TimeOf(std::size_t k) const { return t0 + (static_cast<double>(k) + 0.5) * period; }
};

/// From a session's records, the rig's geometry and the robots' dynamic models (fitted or
/// true). Throws as ExtractRobotSeries and EstimateLoadTorque; kDataError where a robot is
/// at its singularity (J not invertible).
ArmSeries MakeArmSeries(std::span<const session::TickRecord> records, const model::RigParams& rig,
                        const std::array<model::RobotModel, 2>& models, bool with_truth,
                        const LoadTorqueOptions& options = {});

struct ArmFitOptions {
  double segment_seconds = 1.0;  ///< shooting segment length [s]
  int step_ticks = 4;            ///< RK4 step in control periods (even: the midpoint is a sample)
  int residual_ticks = 20;       ///< a residual every this many periods (multiple of step_ticks)
  /// [s] residuals this close to a load event are left out: the estimate's 20 Hz low-pass
  /// spreads the step over ±50 ms, the model's force steps at once.
  double event_guard = 0.1;
  double validation_fraction = 0.25;  ///< held out: the last part of the session
  /// [s] of the held-out free run skipped before comparing (the arm's fast tissue mode,
  /// ~12 Hz, ζ ≈ 0.3 on the test arm, forgets the guessed start state in ~0.1 s).
  double validation_settle = 0.3;
  /// A free parameter with σ above this share of its value is fixed at its prior.
  double max_relative_sigma = 0.02;
  /// [%] held-out free-run RMS over the RMS of the held-out estimated forces beyond which the
  /// arm model does not explain them. Measured on the shipped exercises with the robots' true
  /// dynamics: 2.8–3.3 %; with a plant whose drive gain k2 is 20 % low 14.7 %, with every
  /// inertia doubled 7.7 % (README).
  double max_validation_nrmse = 5.0;
  /// Held-out free-run RMS over the shooting fit's residual RMS (the robot fit's k = 3;
  /// measured 1.24–1.26 on the shipped exercises).
  double max_validation_ratio = 3.0;
  double max_correlation = 0.995;
  /// A parameter fixed at its prior (σ above max_relative_sigma) whose estimate when it was
  /// last free lies more than this many of its σ from the prior rejects the fit: the prior
  /// contradicts the data.
  double max_prior_conflict_sigma = 5.0;
  /// ... and only when releasing it moves an identified parameter by more than this many of
  /// its σ: a contradicted prior that no identified parameter depends on biases nothing.
  double max_prior_shift_sigma = 1.0;
  /// ... among those whose σ released is at most this share of the released value.
  double max_prior_check_sigma = 0.25;
  /// Estimate each load event's time (a profile over candidate times within ±window of the
  /// configured time) and fit at the estimated times.
  bool estimate_load_time = false;
  double load_time_window = 0.5;  ///< [s]
  double load_time_step = 0.02;   ///< [s] the coarse grid; then the RK4 step around its best
  /// The best candidate must explain the forces this many σ better than no event (√ΔSSR/s),
  /// else the event is "not detected".
  double load_time_detect_sigma = 5.0;
  int max_iterations = 100;
  int threads = 2;
};

/// A load event's time estimated (ArmFitOptions::estimate_load_time).
struct ArmEventTime {
  bool estimated = false;   ///< false: the configured time, not searched
  double configured = 0.0;  ///< [s] the config's time (the centre of the search)
  double time = 0.0;        ///< [s] the profile's best (valid when detected and not at_edge)
  /// [s] statistical: half the 1σ interval of the profile (at least step/2); the bias of
  /// `resolution` comes on top.
  double sigma = 0.0;
  /// [s] what the time is good to: the force estimate's low-pass (the event guard, 0.1 s),
  /// which shifts the minimum early by up to this; at least `step`.
  double resolution = 0.0;
  double step = 0.0;    ///< [s] the finest grid step (the RK4 step)
  double window = 0.0;  ///< [s] searched ±window around `configured`
  int candidates = 0;
  /// √(ΔSSR/s²) of the best candidate against no event at all: how clearly the data show a
  /// change of load in the window.
  double detection_sigma = 0.0;
  bool detected = false;
  bool at_edge = false;  ///< the best candidate on the window's edge: not bracketed
  std::string note;
};

/// One load event of the session with its fitted value.
struct ArmEventFit {
  model::LoadEvent event;  ///< time (estimated if time.estimated), joint, kind; value = the prior
  double estimate = 0.0, sigma = 0.0;
  bool identified = false;
  ArmEventTime time;
};

struct ArmFitResult {
  /// Physical parameters (p1, p2, p3 in kg·m²) with σ; the inertia's σ by the delta method
  /// from `coordinates_covariance`.
  ArmVector estimate{}, sigma{}, prior{};
  /// The fit's inertia coordinates u1 = p1/p2, u2 = p2, u3 = ρ (ArmFitCoordinates), their σ
  /// (0 where fixed at the prior's), which were free, and their covariance (zero rows and
  /// columns where fixed).
  std::array<double, 3> coordinates{}, coordinates_sigma{};
  std::array<bool, 3> coordinates_free{};
  std::array<bool, 3> coordinates_at_bound{};
  Eigen::Matrix3d coordinates_covariance = Eigen::Matrix3d::Zero();
  /// p1..p3 (index 0..2) whose value follows an identified coordinate through a ratio fixed
  /// at the prior's (e.g. p1 = prior's p1/p2 × identified p2): not identified, but not the
  /// prior's value either. σ is then the identified part's only.
  std::array<bool, 3> inertia_scaled{};
  /// Each parameter (or inertia coordinate) the 2 % rule fixed at its prior, released alone
  /// beside the final fit's free ones and refitted: its estimate and σ there. The gate
  /// rejects the fit when one is more than max_prior_conflict_sigma from its prior.
  struct FixedCheck {
    std::string name;
    double free_estimate = 0.0, free_sigma = 0.0, prior = 0.0;
    bool at_bound = false;
    /// How far releasing it moves the identified parameters: the largest |change| of any of
    /// them in units of its σ in the fit (0 when none is identified).
    double identified_shift_sigma = 0.0;
    std::string shifted;  ///< the identified parameter that moves most
  };
  std::vector<FixedCheck> fixed_checks;
  std::optional<ArmVector> truth;                ///< sim sessions: the config's arm
  std::array<bool, kNumArmParams> identified{};  ///< free in the final fit
  std::array<bool, kNumArmParams> at_bound{};
  std::vector<ArmEventFit> events;
  std::vector<std::string> correlations;  ///< "a/b r = 0.93" for |r| > 0.9 (identified only)
  double max_abs_correlation = 0.0;
  int segments = 0;
  int residuals = 0;
  int iterations = 0;
  bool converged = false;
  bool covariance_ok = false;
  double residual_rms = 0.0;      ///< [N] of the shooting fit
  double force_rms = 0.0;         ///< [N] RMS of the estimated forces (training part)
  double free_run_rms = 0.0;      ///< [N] held-out free run against the estimated forces
  double validation_ratio = 0.0;  ///< free_run_rms / residual_rms
  double nrmse_percent = 0.0;     ///< free_run_rms / RMS of the held-out forces
  double train_from = 0.0, train_to = 0.0, held_from = 0.0, held_to = 0.0;  ///< [s]
  std::vector<std::string> problems;  ///< the gate's reasons (empty: accepted)
  /// The held-out traces for the figure: time [s], estimated and predicted F (robot 1 x, y,
  /// robot 2 x, y) [N], θ predicted [rad], θ true (NaN without truth).
  struct Trace {
    double t;
    std::array<double, 4> measured, predicted;
    std::array<double, 2> theta, theta_true;
  };
  std::vector<Trace> trace;
};

/// Fits `data` (geometry of `prior`, priors and fixed values from `prior`, load events
/// `events` with their times and kinds: values fitted). Throws fhc::Error(kDataError) for a
/// session too short to cut into two segments and a held-out part.
ArmFitResult FitArm(const ArmSeries& data, const model::ArmParams& prior,
                    const std::vector<model::LoadEvent>& events, const ArmFitOptions& options = {});

/// `fhc-fit arm SESSION (--plant plant.yaml | --sim-truth) --out DIR`.
struct ArmFitRequest {
  std::filesystem::path session;
  std::optional<std::filesystem::path> plant;  ///< nullopt: the sim session's own robots
  std::filesystem::path out;                   ///< directory: arm.yaml, arm_report.md, arm_fit.csv
  bool force = false;  ///< write into an existing DIR; write a rejected fit (marked)
  ArmFitOptions options;
};
struct ArmFitOutcome {
  ArmFitResult fit;
  bool accepted = false;
  bool written = false;
  std::string exercise, plant;  ///< provenance as written
};
/// Refuses before the fit (kDataError): a session with the arm detached, a session with no
/// sim truth and no plant, a plant marked rejected or of another rig. Writes arm.yaml
/// (atomically; verdict, reasons, each parameter's value, σ, unit, identified, at_bound,
/// prior, truth on the sim; provenance), arm_report.md and arm_fit.csv (the held-out traces)
/// when accepted, or with `force` marked rejected. kCantCreate when DIR exists with an
/// arm.yaml and no `force`.
ArmFitOutcome FitArmSession(const ArmFitRequest& request);

/// The table of the result (parameter, value, σ, σ %, prior, truth, error %, status) as
/// Markdown: arm_report.md's and the test's.
std::string FormatArmTable(const ArmFitResult& fit);

}  // namespace fhc::ident
