// Ceres tuning of the fuzzy coordinator's membership functions (DESIGN §9).
//
// Why finite differences and not Jets: the closed loop (plant, neuro-fuzzy controllers,
// hysteresis switch) is double-only, and the switch makes the rollout cost piecewise
// smooth in the shape parameters — a Jet through one rollout would give the derivative of
// one switching pattern, blind to the switching times moving. RolloutCostFunction is a
// ceres::CostFunction that estimates its Jacobian by central differences with a step far
// above the rollout's numerical noise (a few % of ε; see objective.h for how the cost is
// made smooth) and evaluates the 2n + 1 stencil rollouts in parallel — Ceres'
// NumericDiffCostFunction would run them one after the other. Levenberg–Marquardt with
// Ceres' box bounds (projected steps) then keeps every iterate inside the valid region.
// The part that is analytically differentiable — the coordinator's output as a function
// of its shape at fixed inputs — is Jet-capable in lib/coord and tested against central
// differences in tests/tune.
#pragma once

#include <ceres/cost_function.h>

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "fhc/coord/params.h"
#include "fhc/tune/objective.h"
#include "fhc/tune/shape.h"

namespace fhc::tune {

/// Residuals (3 per case): r = sqrt(weight·term) in mm·√s, so ½Σr² = ½·J·10⁶. Parameters:
/// one block holding the free shape parameters in scaled units (shape.h), in index order.
class RolloutCostFunction final : public ceres::CostFunction {
 public:
  RolloutCostFunction(const std::vector<TuneCase>& cases, coord::CoordinatorParams<double> start,
                      FreeMask free, TuneSettings settings);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  /// The full parameter set for scaled free values x.
  coord::CoordinatorParams<double> ParamsAt(const double* x) const;
  /// The scaled free values of `p`.
  std::vector<double> ScaledFree(const coord::CoordinatorParams<double>& p) const;
  const std::vector<int>& free_indices() const { return free_indices_; }
  /// Rollouts run so far (each case counts once).
  long rollouts() const { return rollouts_; }
  /// J (weighted sum over the cases, m²·s) at each scaled point, all rollouts in one
  /// parallel batch on the cost's cases (same seed, warm-up and window as Evaluate).
  std::vector<double> CostsAt(const std::vector<std::vector<double>>& xs) const;

 private:
  void Residuals(const std::vector<ObjectiveTerms>& terms, double* out) const;

  const std::vector<TuneCase>& cases_;
  coord::CoordinatorParams<double> start_;
  std::vector<int> free_indices_;
  TuneSettings settings_;
  mutable long rollouts_ = 0;
};

struct IterationReport {
  int iteration = 0;
  double cost = 0;           ///< J (weighted sum over cases)
  double gradient_norm = 0;  ///< lm: Ceres' projected-gradient max norm
  bool step_accepted = false;
  /// "lm" (a Ceres iteration), "polish" (lm's compass polish at fd_step) or "compass" (a poll
  /// of the compass search); polls report their step in `step` (scaled units).
  std::string stage = "lm";
  double step = 0;
};

/// What J does one finite-difference step h (solver.fd_step) either side of the final shape,
/// per free parameter: the discrete first-order (KKT) check of where the search stopped. Past
/// a bound the shape is outside the box but still a valid coordinator (ValidateBounds leaves
/// room for h), so the check can say whether J would go on falling there.
struct ParameterDiagnosis {
  int index = 0;         ///< shape parameter (shape.h)
  int side = 0;          ///< −1 on its lower bound, +1 on its upper, 0 inside the box
  double value = 0;      ///< scaled units
  double bound = 0;      ///< the bound it is on (scaled), if side != 0
  double cost_into = 0;  ///< J one step into the box (inside: the lower neighbour) [m²·s]
  double cost_past = 0;  ///< J one step past the bound (inside: the upper neighbour) [m²·s]
  /// One-sided derivatives dJ/dx [m²·s per scaled unit]: into the box and past the bound
  /// (inside: towards lower and towards upper).
  double slope_into = 0;
  double slope_past = 0;
  /// "binds" (J falls past the bound: the bound decides, not the data), "rests" (J rises on
  /// both sides: a minimum on the bound), "stationary" (inside, no neighbour lower), "flat"
  /// (both neighbours within the tolerance of J: J does not depend on it there),
  /// "falls into the box" / "falls" (a neighbour inside the box is lower: not converged).
  std::string status;
  /// For a bound that binds: what it is (a definition, the safety limit, or a chosen box
  /// the data would push past — then widen it) — one sentence.
  std::string why;
};
struct ConvergenceDiagnosis {
  double cost = 0;       ///< J at the final shape [m²·s]
  double step = 0;       ///< h [scaled units]
  double tolerance = 0;  ///< a neighbour counts as lower below cost·(1 − tolerance)
  std::vector<ParameterDiagnosis> params;
  /// No neighbour inside the box lower than tolerance allows: a discrete KKT point at h.
  bool kkt = false;
  long rollouts = 0;
};

struct TuneResult {
  coord::CoordinatorParams<double> initial;
  coord::CoordinatorParams<double> tuned;
  std::vector<std::string> case_names;
  std::vector<ObjectiveTerms> before;  ///< per tuning case, initial parameters
  std::vector<ObjectiveTerms> after;   ///< per tuning case, tuned parameters
  double cost_before = 0;
  double cost_after = 0;
  int iterations = 0;
  long rollouts = 0;
  double wall_seconds = 0;
  std::string solver_report;  ///< ceres::Solver::Summary::BriefReport() ("" for compass)
  /// Ceres' termination type (CONVERGENCE, NO_CONVERGENCE, ...); compass: "COMPASS".
  std::string termination;
  std::vector<std::string> at_bound;  ///< free shape parameters whose tuned value is on a bound
  TuneMethod method = TuneMethod::kLm;
  /// Whose parameters were tuned (the free set's: CoordinatorOf).
  TunedCoordinator coordinator = TunedCoordinator::kFuzzy;
  int polls = 0;  ///< compass polls (lm: of the polish)
  int moves = 0;  ///< polls that found a lower J
  ConvergenceDiagnosis diagnosis;
  /// The diagnosis is a KKT point and the search ended by its own criterion, not its budget.
  bool converged = false;
  /// One line: "converged inside the bounds", "converged at the bounds (KKT): r_max binds
  /// (…), …" or "NOT converged: …".
  std::string verdict;
};

/// "lm" or "compass".
std::string MethodName(TuneMethod method);

/// Tune the free shape parameters of `start` (ε kept) on `cases` by settings.solver.method,
/// then diagnose the result (ConvergenceDiagnosis). lm: Ceres Levenberg–Marquardt, then a
/// compass polish at fd_step until no in-box neighbour is lower (max_iterations = 0: no search
/// at all, the start shape is scored and diagnosed). compass: a derivative-free pattern search
/// from the start in the same box (compass_step halving to fd_step). Throws fhc::Error:
/// kConfig for infeasible bounds (ValidateBounds; ValidatePredictiveBounds when `free` holds
/// predictive parameters) or no cases, or cases that run another coordinator than `free`'s;
/// kUsage for a free set of both coordinators.
TuneResult Tune(const std::vector<TuneCase>& cases, const coord::CoordinatorParams<double>& start,
                const FreeMask& free, const TuneSettings& settings,
                const std::function<void(const IterationReport&)>& progress = {});

/// Held-out comparison of the default and tuned shapes on held-out cases (exercises or
/// recorded sessions), and the same at other tolerances ε (the sweep). With several cases
/// `before`/`after` and the sweep are totals: terms summed, max |e_A| the largest.
struct ValidationRow {
  double epsilon = 0;  ///< [m]
  ObjectiveTerms before;
  ObjectiveTerms after;
};
struct ValidationResult {
  std::vector<std::string> case_names;
  std::vector<ObjectiveTerms> case_before;  ///< per case, at the tuning ε
  std::vector<ObjectiveTerms> case_after;
  ObjectiveTerms before;  ///< all cases, at the tuning ε
  ObjectiveTerms after;
  std::vector<ValidationRow> sweep;
};
/// `epsilon_factors` multiply ε for the sweep (both shapes keep their other values).
ValidationResult Validate(std::span<const TuneCase> held_out,
                          const coord::CoordinatorParams<double>& initial,
                          const coord::CoordinatorParams<double>& tuned,
                          const std::vector<double>& epsilon_factors, const TuneSettings& settings);
inline ValidationResult Validate(const TuneCase& held_out,
                                 const coord::CoordinatorParams<double>& initial,
                                 const coord::CoordinatorParams<double>& tuned,
                                 const std::vector<double>& epsilon_factors,
                                 const TuneSettings& settings) {
  return Validate(std::span<const TuneCase>(&held_out, 1), initial, tuned, epsilon_factors,
                  settings);
}

/// Whether the tuned shapes lower the held-out objective J at the tuning ε (strictly).
bool HeldOutImproved(const ValidationResult& v, const TuneWeights& weights);

/// What the report says produced it: the data (exercises or recorded sessions), subject,
/// plant and coordinator, as Markdown lines; `sessions` words the tables for sessions.
struct ReportProvenance {
  bool sessions = false;
  std::string markdown;
};

/// The before/after table as Markdown (mm²·s and mm).
std::string FormatReport(const TuneResult& result, const ValidationResult* validation,
                         const TuneSettings& settings, const ReportProvenance& provenance = {});

/// The control file's coordinator section (`coordinator: {type: fuzzy, epsilon, …}`), as
/// fhc-capture --control and fhc-replay read it, with units and ranges as comments.
/// `provenance` (optional, one line each) goes into the file's header comment: what the
/// shape was tuned on.
/// `type` kPredictive writes `type: predictive` (the tuned predictive section is in the file
/// either way).
std::string CoordinatorYaml(const coord::CoordinatorParams<double>& params,
                            const std::vector<std::string>& provenance = {},
                            TunedCoordinator type = TunedCoordinator::kFuzzy);

}  // namespace fhc::tune
