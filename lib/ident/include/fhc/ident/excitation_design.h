// Designed excitation (`fhc-fit excitation --design optimal`): the relative weight of every
// harmonic of the multi-sine (excitation.h) chosen to maximise a criterion of the Fisher
// information of the robot's free parameters, computed from a PRIOR plant.
//
// The information is the output-error fit's own (output_error.h): the closed loop the
// identification runs (the joint PD of sim_excitation.h, u = ê·q̇_ref + kp·(q_ref − q) +
// kd·(q̇_ref − q̇_est)) is simulated noise-free on the prior model; the simulated angles and
// commands are cut into the fit's 0.3 s shooting segments, and each segment's SegmentError
// Jacobian (θ and the segment's initial state, ceres autodiff, residuals in units of σ_q) is
// accumulated into the Schur complement
//   F = Σ_k  Jθᵀ·Jθ − Jθᵀ·Jx·(Jxᵀ·Jx)⁻¹·Jxᵀ·Jθ
// (the segment states are nuisance parameters, eliminated as the fit's covariance does), so
// F⁻¹ is the covariance the fit will report on data from the prior, before the residual
// variance (≈ 1) scales it. The criterion is taken on the relative information
// F_rel = diag(θ)·F·diag(θ) (σ in % of each parameter). Default: minimax σ, the largest
// predicted relative σ_p = √(F_rel⁻¹)_pp of any free parameter (what "every parameter within
// 1 %" asks; on the shipped rig D-optimal raised log det but made robot 2's worst σ, τc1,
// 0.61 → 0.97 %); also D-optimal log det F_rel and E-optimal log λ_min(F_rel). The output-error
// sensitivities rather than the equation-error regressor, because the regressor's information
// describes the filtered least squares, not the fit whose σ the gate and the 4σ bar use, and
// because it cannot see the segment-state elimination that makes a slow harmonic cheap to fit.
//
// Search: the criterion is evaluated by simulation and is not smooth in the weights (each
// candidate is rescaled to the tighter of its range and speed limits, a max over the run),
// so a deterministic derivative-free compass search over the log-weights (step e^±1 halved
// when a sweep brings no gain, weights in [1/20, 20]) starts at the hand design; candidates
// whose simulated loop commands more than the voltage limit are infeasible. During the search
// the information is computed with 1 ETDRK4 substep and every fourth segment (×4), a proxy
// ~15× cheaper; the reported figures use the fit's 4 substeps and every
// segment. The search is bounded by an evaluation count (deterministic) and a wall-time budget
// (the result says whether the budget stopped it).
#pragma once

#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "fhc/control/trajectory.h"
#include "fhc/ident/equation_error.h"
#include "fhc/ident/excitation.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/model/rig.h"

namespace fhc::ident {

enum class DesignCriterion { kMinimaxSigma, kDOptimal, kEOptimal };
/// "minimax sigma (-log max_p sigma_p/|theta_p|)", "d-optimal (log det F_rel)",
/// "e-optimal (log lambda_min F_rel)".
const char* CriterionName(DesignCriterion c);

/// What the designed excitation must stay inside.
struct ExcitationLimits {
  std::array<double, 2> max_speed{1.2, 2.4};  ///< [rad/s] |q̇_ref| per joint
  double limit_margin = 0.2;                  ///< [rad] kept clear of the joint stops
  /// [V] motor volts the identification loop may command, [robot][joint].
  std::array<std::array<double, 2>, 2> max_volts{{{12.0, 12.0}, {12.0, 12.0}}};
};

/// The limits from a rig config: reference speeds 0.4 / 0.8 × the safety supervisor's
/// max_joint_speed (room for tracking overshoot; 1.2 / 2.4 rad/s on the shipped 3 rad/s), twice
/// its joint_margin to the stops, and `voltage_fraction` × the smallest of the drive's
/// voltage_limit, the supervisor's max_motor_volts and the DAQ range (10 V × amplifier gain).
ExcitationLimits LimitsFromConfig(const model::RigParams& rig, double max_joint_speed,
                                  double joint_margin, double max_motor_volts,
                                  double voltage_fraction = 0.5);

/// Progress of the search, one report per improvement and per halved step.
struct DesignProgress {
  int robot = 0;
  int evaluation = 0;
  double criterion = 0.0;
  double worst_sigma_percent = 0.0;  ///< proxy's worst predicted σ_p/|θ_p| [%]
  double step = 0.0;
};

struct DesignOptions {
  /// Duration, harmonics and fades; max_speed and limit_margin are taken from `limits`.
  ExcitationOptions excitation = CaptureExcitationOptions();
  ExcitationLimits limits;
  SimExcitationOptions loop;  ///< PD gains and DAQ range of the identification loop
  DesignCriterion criterion = DesignCriterion::kMinimaxSigma;
  int max_evaluations = 200;   ///< per robot
  double time_budget = 300.0;  ///< [s] wall time for both robots
  std::function<void(const DesignProgress&)> progress;
};

/// The information one robot's excitation carries on the prior plant.
struct ExcitationInformation {
  bool feasible = false;
  std::string infeasible;        ///< why not (the limit the loop broke), when !feasible
  double log_det = 0.0;          ///< log det F_rel over the free parameters
  double log_min_eigen = 0.0;    ///< log λ_min(F_rel)
  ParamVector relative_sigma{};  ///< predicted σ_p / |θ_p| (0 for fixed parameters)
  ParamMask fixed{};
  std::array<double, 2> peak_volts{};  ///< largest |motor volts| the loop commanded
  double Criterion(DesignCriterion c) const {
    if (c == DesignCriterion::kDOptimal) return log_det;
    if (c == DesignCriterion::kEOptimal) return log_min_eigen;
    return -std::log(WorstSigma());
  }
  double WorstSigma() const;  ///< max relative σ over the free parameters
  int WorstParam() const;
};

/// Information of robot `robot`'s excitation under `excitation` (its harmonic weights)
/// about prior θ, on the closed loop of `design.loop` within `design.limits`.
/// `substeps` ETDRK4 steps per period, every `stride`-th segment (scaled by the stride).
ExcitationInformation EvaluateExcitation(const model::RigParams& rig, const ParamVector& prior,
                                         int robot, const ExcitationOptions& excitation,
                                         const DesignOptions& design, int substeps = 4,
                                         int stride = 1);

struct RobotExcitationDesign {
  std::array<std::vector<double>, 2> weight;  ///< per joint, in harmonic order
  ExcitationInformation hand, designed;       ///< full accuracy (4 substeps, every segment)
  int evaluations = 0;
  bool budget_exhausted = false;  ///< the wall-time budget stopped the search
};

struct ExcitationDesign {
  ExcitationOptions options;  ///< with harmonic_weight set for both robots
  DesignCriterion criterion = DesignCriterion::kMinimaxSigma;
  std::array<RobotExcitationDesign, 2> robots;
  double seconds = 0.0;  ///< wall time of the design
};

/// Design both robots' excitations for the priors θ (rig-model parameter vectors, one per
/// robot). Throws fhc::Error(kConfig) when even the hand design breaks the limits.
ExcitationDesign DesignOptimalExcitation(const model::RigParams& rig,
                                         const std::array<ParamVector, 2>& prior,
                                         const DesignOptions& options);

/// The "# key: value" header of the excitation CSV: design, criterion and its value per
/// robot (and the hand design's), the predicted worst σ, the prior, the limits, the duration,
/// the search's effort (and whether the time budget stopped it) and the harmonic weights.
control::CuffCsvAttributes ExcitationHeader(const ExcitationDesign& design, bool optimal,
                                            const std::string& prior,
                                            const ExcitationLimits& limits);

}  // namespace fhc::ident
