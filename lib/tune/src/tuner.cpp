#include "fhc/tune/tuner.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "fhc/config/binder.h"
#include "fhc/core/status.h"
#include "fhc/experiment/capture_config.h"
#include "fhc/fuzzy/export.h"
#include "fhc/fuzzy/spec.h"

namespace fhc::tune {

namespace {

// Residuals in mm·√s: terms are O(1e-6…1e-4) m²·s, so r = O(0.1…10) and Ceres' absolute
// tolerances act on numbers of order one.
constexpr double kResidualScale = 1e3;
constexpr int kTermsPerCase = 3;

double TotalCost(const std::vector<ObjectiveTerms>& terms, const TuneWeights& w) {
  double j = 0;
  for (const ObjectiveTerms& t : terms) j += WeightedCost(t, w);
  return j;
}

class ProgressCallback final : public ceres::IterationCallback {
 public:
  explicit ProgressCallback(const std::function<void(const IterationReport&)>& progress)
      : progress_(progress) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (progress_) {
      // Ceres' cost is ½Σr² with r = 10³·sqrt(weight·term): J = 2·cost·10⁻⁶.
      progress_({s.iteration, 2.0 * s.cost / (kResidualScale * kResidualScale), s.gradient_max_norm,
                 s.step_is_successful, "lm", s.step_norm});
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const std::function<void(const IterationReport&)>& progress_;
};

}  // namespace

RolloutCostFunction::RolloutCostFunction(const std::vector<TuneCase>& cases,
                                         coord::CoordinatorParams<double> start, FreeMask free,
                                         TuneSettings settings)
    : cases_(cases), start_(start), settings_(std::move(settings)) {
  for (int k = 0; k < kNumTunableParams; ++k) {
    if (free[static_cast<std::size_t>(k)]) free_indices_.push_back(k);
  }
  set_num_residuals(static_cast<int>(cases.size()) * kTermsPerCase);
  mutable_parameter_block_sizes()->push_back(static_cast<int>(free_indices_.size()));
}

coord::CoordinatorParams<double> RolloutCostFunction::ParamsAt(const double* x) const {
  coord::CoordinatorParams<double> p = start_;
  for (std::size_t j = 0; j < free_indices_.size(); ++j) {
    const int k = free_indices_[j];
    SetShape(p, k, x[j] * Scale(k, start_.epsilon));
  }
  return p;
}

std::vector<double> RolloutCostFunction::ScaledFree(
    const coord::CoordinatorParams<double>& p) const {
  std::vector<double> x;
  for (int k : free_indices_) x.push_back(GetShape(p, k) / Scale(k, start_.epsilon));
  return x;
}

std::vector<double> RolloutCostFunction::CostsAt(const std::vector<std::vector<double>>& xs) const {
  std::vector<coord::CoordinatorParams<double>> points;
  for (const std::vector<double>& x : xs) points.push_back(ParamsAt(x.data()));
  const auto terms = EvaluateParallel(cases_, points, settings_.solver.threads);
  rollouts_ += static_cast<long>(points.size() * cases_.size());
  std::vector<double> costs;
  for (const auto& t : terms) costs.push_back(TotalCost(t, settings_.weights));
  return costs;
}

void RolloutCostFunction::Residuals(const std::vector<ObjectiveTerms>& terms, double* out) const {
  const TuneWeights& w = settings_.weights;
  for (std::size_t c = 0; c < terms.size(); ++c) {
    out[kTermsPerCase * c + 0] = kResidualScale * std::sqrt(w.outside * terms[c].outside);
    out[kTermsPerCase * c + 1] = kResidualScale * std::sqrt(w.tracking * terms[c].tracking);
    out[kTermsPerCase * c + 2] = kResidualScale * std::sqrt(w.effort * terms[c].effort);
  }
}

bool RolloutCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  const double* x = parameters[0];
  const std::size_t n = free_indices_.size();
  const double h = settings_.solver.fd_step;
  // Stencil: x, then x + h·e_j and x − h·e_j for every free j (central differences; the
  // box bounds leave room for ±h, see ValidateBounds).
  std::vector<coord::CoordinatorParams<double>> points{ParamsAt(x)};
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    std::vector<double> xs(x, x + n);
    for (std::size_t j = 0; j < n; ++j) {
      for (double sign : {1.0, -1.0}) {
        xs[j] = x[j] + sign * h;
        points.push_back(ParamsAt(xs.data()));
      }
      xs[j] = x[j];
    }
  }
  const std::vector<std::vector<ObjectiveTerms>> terms =
      EvaluateParallel(cases_, points, settings_.solver.threads);
  rollouts_ += static_cast<long>(points.size() * cases_.size());
  Residuals(terms[0], residuals);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    const std::size_t m = static_cast<std::size_t>(num_residuals());
    std::vector<double> plus(m), minus(m);
    for (std::size_t j = 0; j < n; ++j) {
      Residuals(terms[1 + 2 * j], plus.data());
      Residuals(terms[2 + 2 * j], minus.data());
      for (std::size_t i = 0; i < m; ++i) {
        jacobians[0][i * n + j] = (plus[i] - minus[i]) / (2.0 * h);
      }
    }
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(num_residuals()); ++i) {
    if (!std::isfinite(residuals[i])) return false;
  }
  return true;
}

namespace {

using Box = std::vector<std::array<double, 2>>;  // scaled [lower, upper] per free parameter

// Compass (pattern) search: poll x ± step·e_j for every free j (clamped into the box), move
// to the lowest if it lowers J by more than `tolerance`·J, else halve the step (never below
// fd_step). It ends, converged, after a poll at fd_step that found nothing lower — a discrete
// KKT point: no coordinate direction into the box lowers J at the resolution the central
// differences have — or, not converged, after max_polls polls.
struct CompassOutcome {
  std::vector<double> x;
  double cost = 0;
  int polls = 0;
  int moves = 0;
  bool converged = false;
};
CompassOutcome CompassSearch(const RolloutCostFunction& cost, std::vector<double> x, double j,
                             double step, const Box& box, const SolverSettings& solver,
                             const char* stage,
                             const std::function<void(const IterationReport&)>& progress) {
  CompassOutcome out;
  const double h = solver.fd_step;
  step = std::max(step, h);
  while (true) {
    if (out.polls >= solver.max_polls) break;
    std::vector<std::vector<double>> trials;
    for (std::size_t i = 0; i < x.size(); ++i) {
      for (double sign : {-1.0, 1.0}) {
        std::vector<double> y = x;
        y[i] = std::clamp(x[i] + sign * step, box[i][0], box[i][1]);
        if (y[i] != x[i]) trials.push_back(std::move(y));
      }
    }
    const std::vector<double> costs = cost.CostsAt(trials);
    ++out.polls;
    const auto best = std::min_element(costs.begin(), costs.end());
    const bool lower = best != costs.end() && *best < j * (1.0 - solver.function_tolerance);
    if (lower) {
      x = trials[static_cast<std::size_t>(best - costs.begin())];
      j = *best;
      ++out.moves;
    }
    if (progress) progress({out.polls, j, 0.0, lower, stage, step});
    if (!lower) {
      if (step <= h * (1.0 + 1e-12)) {
        out.converged = true;
        break;
      }
      step = std::max(0.5 * step, h);
    }
  }
  out.x = std::move(x);
  out.cost = j;
  return out;
}

std::string Percent(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.2f %%", 100.0 * x);
  return buf;
}
std::string Number(double x) { return fuzzy::FormatNumber(x); }

// What a bound that binds is (ShapeLimitOf): the limit itself, or a chosen box short of one.
std::string WhyItBinds(int k, int side, double bound, double fd_step) {
  const ShapeLimit limit = ShapeLimitOf(k, side);
  const std::string name(IsPredictive(k) ? "predictive." + std::string(ParamName(k))
                                         : std::string(ParamName(k)));
  const std::string unit = IsPredictive(k) ? (IsPredictiveTime(k) ? " × 10 ms" : "")
                           : IsRatio(k)    ? ""
                                           : "ε";
  const std::string which = side < 0 ? "lower" : "upper";
  // The stencil needs fd_step between a bound and a definitional limit (ValidateBounds), so a
  // bound within fd_step (and a little) of its limit is at it.
  if (limit.exists && std::abs(bound - limit.value) <= fd_step + 0.025) {
    return "the bound " + Number(bound) + unit + " is the limit: " + std::string(limit.why) +
           (bound != limit.value ? " (less the finite-difference step)" : "");
  }
  if (limit.exists) {
    return "the " + which + " bound " + Number(bound) + unit +
           " is a chosen box short of the limit (" + std::string(limit.why) + "): widen bounds." +
           name + " to let the data decide";
  }
  return "the " + which + " bound " + Number(bound) + unit +
         " is a chosen box (no limit of definition or safety on this side): widen bounds." + name +
         " to let the data decide";
}

// One step h either side of every free parameter (into the box and, on a bound, past it).
ConvergenceDiagnosis Diagnose(const RolloutCostFunction& cost, const std::vector<double>& x,
                              double j, const Box& box, const SolverSettings& solver) {
  ConvergenceDiagnosis d;
  d.cost = j;
  d.step = solver.fd_step;
  d.tolerance = solver.function_tolerance;
  const double h = solver.fd_step;
  const long rollouts_before = cost.rollouts();
  std::vector<std::vector<double>> points;
  for (std::size_t i = 0; i < x.size(); ++i) {
    ParameterDiagnosis p;
    p.index = cost.free_indices()[i];
    p.value = x[i];
    const double tol = 1e-6 * (box[i][1] - box[i][0]);
    p.side = x[i] - box[i][0] <= tol ? -1 : box[i][1] - x[i] <= tol ? 1 : 0;
    if (p.side != 0) p.bound = p.side < 0 ? box[i][0] : box[i][1];
    std::vector<double> into = x, past = x;
    if (p.side == 0) {  // both neighbours inside the box (clamped)
      into[i] = std::max(x[i] - h, box[i][0]);
      past[i] = std::min(x[i] + h, box[i][1]);
    } else {
      into[i] = x[i] - p.side * h;
      past[i] = x[i] + p.side * h;
    }
    points.push_back(into);
    points.push_back(past);
    d.params.push_back(p);
  }
  const std::vector<double> costs = cost.CostsAt(points);
  const double lower_than = j * (1.0 - solver.function_tolerance);
  d.kkt = true;
  for (std::size_t i = 0; i < d.params.size(); ++i) {
    ParameterDiagnosis& p = d.params[i];
    p.cost_into = costs[2 * i];
    p.cost_past = costs[2 * i + 1];
    const double dx_into = std::abs(points[2 * i][i] - x[i]);
    const double dx_past = std::abs(points[2 * i + 1][i] - x[i]);
    p.slope_into = dx_into > 0 ? (p.cost_into - j) / dx_into : 0.0;
    p.slope_past = dx_past > 0 ? (p.cost_past - j) / dx_past : 0.0;
    const bool into_lower = dx_into > 0 && p.cost_into < lower_than;
    const bool past_lower = dx_past > 0 && p.cost_past < lower_than;
    const double band = j * solver.function_tolerance;
    const bool flat = std::abs(p.cost_into - j) <= band && std::abs(p.cost_past - j) <= band;
    if (flat) {
      p.status = "flat";  // J does not depend on it here (within the tolerance)
    } else if (p.side == 0) {
      p.status = into_lower || past_lower ? "falls" : "stationary";
      d.kkt = d.kkt && !into_lower && !past_lower;
    } else if (into_lower) {
      p.status = "falls into the box";
      d.kkt = false;
    } else if (past_lower) {
      p.status = "binds";
      p.why = WhyItBinds(p.index, p.side, p.bound, h);
    } else {
      p.status = "rests";
    }
  }
  d.rollouts = cost.rollouts() - rollouts_before;
  return d;
}

std::string Verdict(const ConvergenceDiagnosis& d, bool search_converged, const char* budget) {
  std::string binds, rests, flat, falls;
  for (const ParameterDiagnosis& p : d.params) {
    const std::string name(ParamName(p.index));
    std::string& list = p.status == "binds"        ? binds
                        : p.status == "rests"      ? rests
                        : p.status == "flat"       ? flat
                        : p.status == "stationary" ? rests
                                                   : falls;
    if (p.status == "stationary" || (p.status == "flat" && p.side == 0)) continue;
    list += (list.empty() ? "" : ", ") + name;
  }
  if (!d.kkt) {
    return "NOT converged: J still falls along " + falls + " one step (" + Number(d.step) +
           ") inside the box" + (search_converged ? "" : std::string(" (") + budget + ")");
  }
  if (!search_converged) {
    return std::string("NOT converged: ") + budget +
           " (the last shape is a KKT point of its fd-step stencil, the search had not ended)";
  }
  if (binds.empty() && rests.empty() && flat.empty()) return "converged inside the bounds";
  std::string v = "converged at the bounds (KKT)";
  std::string sep = ": ";
  for (const auto& [what, list] : {std::pair{"binds ", &binds}, std::pair{"rests ", &rests},
                                   std::pair{"flat (J does not depend on it) ", &flat}}) {
    if (list->empty()) continue;
    v += sep + what + *list;
    sep = "; ";
  }
  return v;
}

}  // namespace

std::string MethodName(TuneMethod method) {
  return method == TuneMethod::kCompass ? "compass" : "lm";
}

TuneResult Tune(const std::vector<TuneCase>& cases, const coord::CoordinatorParams<double>& start,
                const FreeMask& free, const TuneSettings& settings,
                const std::function<void(const IterationReport&)>& progress) {
  if (cases.empty()) throw Error(ExitCode::kConfig, "tune: no exercise to tune on");
  const TunedCoordinator which = CoordinatorOf(free);
  for (const TuneCase& c : cases) {
    if (c.coordinator() != which) {
      throw Error(ExitCode::kConfig,
                  "tune: " + c.name() + " runs the " +
                      (c.coordinator() == TunedCoordinator::kPredictive ? "predictive" : "fuzzy") +
                      " coordinator but the free parameters are the " +
                      (which == TunedCoordinator::kPredictive ? "predictive" : "fuzzy") +
                      " coordinator's");
    }
  }
  if (which == TunedCoordinator::kPredictive) {
    ValidatePredictiveBounds(settings.bounds, start, settings.solver.fd_step, cases[0].period());
  } else {
    ValidateBounds(settings.bounds, start, settings.solver.fd_step);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const SolverSettings& solver = settings.solver;

  RolloutCostFunction cost(cases, start, free, settings);
  std::vector<double> x = cost.ScaledFree(start);
  Box box;
  for (int k : cost.free_indices()) box.push_back(BoxOf(settings.bounds, k));

  TuneResult result;
  result.method = solver.method;
  result.coordinator = which;
  result.initial = start;
  for (const TuneCase& c : cases) result.case_names.push_back(c.name());
  result.before = EvaluateParallel(cases, {start}, solver.threads)[0];
  result.cost_before = TotalCost(result.before, settings.weights);

  bool search_converged = false;
  const char* budget = "";
  if (solver.method == TuneMethod::kLm) {
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    problem.AddResidualBlock(&cost, nullptr, x.data());
    for (std::size_t j = 0; j < x.size(); ++j) {
      problem.SetParameterLowerBound(x.data(), static_cast<int>(j), box[j][0]);
      problem.SetParameterUpperBound(x.data(), static_cast<int>(j), box[j][1]);
    }
    ceres::Solver::Options options;
    options.minimizer_type = ceres::TRUST_REGION;
    options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = solver.max_iterations;
    options.function_tolerance = solver.function_tolerance;
    // A step below a tenth of the central-difference step is below what the stencil
    // resolves (J is rough at the percent level on finer scales): Ceres' CONVERGENCE by
    // parameter tolerance then means the trust region shrank to the objective's resolution.
    options.parameter_tolerance = 0.1 * solver.fd_step;
    options.num_threads = 1;  // the parallelism is in the rollouts
    // With bounds, Ceres by default line-searches along the projected step using gradients,
    // i.e. a full finite-difference stencil per trial point; the plain trust-region step
    // (candidate projected into the box, accepted or rejected on its cost) needs one rollout
    // set per trial.
    options.max_num_line_search_step_size_iterations = 0;
    options.logging_type = ceres::SILENT;
    ProgressCallback callback(progress);
    options.callbacks.push_back(&callback);
    ceres::Solver::Summary summary;
    if (solver.max_iterations > 0) ceres::Solve(options, &problem, &summary);
    result.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
    result.solver_report = solver.max_iterations > 0 ? summary.BriefReport() : "no search";
    result.termination = solver.max_iterations > 0
                             ? ceres::TerminationTypeToString(summary.termination_type)
                             : "NO_SEARCH";
    // Ceres returns the best iterate it accepted, never one worse than the start; should
    // rounding say otherwise, the start stays.
    double j = TotalCost(EvaluateParallel(cases, {cost.ParamsAt(x.data())}, solver.threads)[0],
                         settings.weights);
    result.rollouts += static_cast<long>(cases.size());
    if (j > result.cost_before) {
      x = cost.ScaledFree(start);
      j = result.cost_before;
    }
    if (solver.max_iterations > 0) {
      // Polish: LM on a piecewise-smooth J often stops where its quadratic model fails
      // (every step rejected, NO_CONVERGENCE); a compass search at the stencil's own step
      // takes it to a point no coordinate step into the box improves.
      CompassOutcome polish =
          CompassSearch(cost, x, j, solver.fd_step, box, solver, "polish", progress);
      x = polish.x;
      result.polls = polish.polls;
      result.moves = polish.moves;
      search_converged = polish.converged;
      budget = "the polish used its max_polls";
    } else {
      search_converged = true;  // nothing was searched: the diagnosis says what the start is
    }
  } else {
    CompassOutcome search = CompassSearch(cost, x, result.cost_before, solver.compass_step, box,
                                          solver, "compass", progress);
    x = search.x;
    result.polls = search.polls;
    result.moves = search.moves;
    result.termination = "COMPASS";
    search_converged = search.converged;
    budget = "the compass search used its max_polls";
  }

  result.tuned = cost.ParamsAt(x.data());
  result.after = EvaluateParallel(cases, {result.tuned}, solver.threads)[0];
  result.cost_after = TotalCost(result.after, settings.weights);
  result.diagnosis = Diagnose(cost, x, result.cost_after, box, solver);
  result.converged = result.diagnosis.kkt && search_converged;
  result.verdict = Verdict(result.diagnosis, search_converged, budget);
  result.rollouts += cost.rollouts() + 2 * static_cast<long>(cases.size());
  for (const ParameterDiagnosis& p : result.diagnosis.params) {
    if (p.side != 0) result.at_bound.emplace_back(ParamName(p.index));
  }
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

namespace {

// Terms of several cases as one: integrals add, the largest |e_A| is the largest.
void Accumulate(ObjectiveTerms& total, const ObjectiveTerms& t) {
  total.outside += t.outside;
  total.tracking += t.tracking;
  total.effort += t.effort;
  total.max_e_a = std::max(total.max_e_a, t.max_e_a);
}

}  // namespace

ValidationResult Validate(std::span<const TuneCase> held_out,
                          const coord::CoordinatorParams<double>& initial,
                          const coord::CoordinatorParams<double>& tuned,
                          const std::vector<double>& epsilon_factors,
                          const TuneSettings& settings) {
  std::vector<coord::CoordinatorParams<double>> points{initial, tuned};
  for (double f : epsilon_factors) {
    for (coord::CoordinatorParams<double> p : {initial, tuned}) {
      p.epsilon = f * initial.epsilon;
      points.push_back(p);
    }
  }
  const auto terms = EvaluateParallel(held_out, points, settings.solver.threads);
  ValidationResult v;
  for (std::size_t c = 0; c < held_out.size(); ++c) {
    v.case_names.push_back(held_out[c].name());
    v.case_before.push_back(terms[0][c]);
    v.case_after.push_back(terms[1][c]);
    Accumulate(v.before, terms[0][c]);
    Accumulate(v.after, terms[1][c]);
  }
  for (std::size_t i = 0; i < epsilon_factors.size(); ++i) {
    ValidationRow row{epsilon_factors[i] * initial.epsilon, {}, {}};
    for (std::size_t c = 0; c < held_out.size(); ++c) {
      Accumulate(row.before, terms[2 + 2 * i][c]);
      Accumulate(row.after, terms[3 + 2 * i][c]);
    }
    v.sweep.push_back(row);
  }
  return v;
}

bool HeldOutImproved(const ValidationResult& v, const TuneWeights& weights) {
  return WeightedCost(v.after, weights) < WeightedCost(v.before, weights);
}

namespace {

std::string Fixed(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}
// m²·s → mm²·s, the unit the report shows.
std::string Mm2s(double x) { return Fixed(x * 1e6, 4); }
std::string Mm(double x) { return Fixed(x * 1e3, 3); }

void TermsRow(std::ostringstream& os, const std::string& label, const ObjectiveTerms& b,
              const ObjectiveTerms& a, const TuneWeights& w) {
  os << "| " << label << " | " << Mm2s(WeightedCost(b, w)) << " → " << Mm2s(WeightedCost(a, w))
     << " | " << Mm2s(b.outside) << " → " << Mm2s(a.outside) << " | " << Mm2s(b.tracking) << " → "
     << Mm2s(a.tracking) << " | " << Mm2s(b.effort) << " → " << Mm2s(a.effort) << " | "
     << Mm(b.max_e_a) << " → " << Mm(a.max_e_a) << " |\n";
}

// report.md's parameter table: the predictive coordinator's five (and the values kept), or
// the fuzzy shape's six, each default, tuned and its box.
void ParametersSection(std::ostringstream& os, const TuneResult& r, const TuneSettings& settings) {
  const bool predictive = r.coordinator == TunedCoordinator::kPredictive;
  os << "## " << (predictive ? "Predictive" : "Shape")
     << " parameters (ε = " << Mm(r.initial.epsilon) << " mm, fixed)\n\n";
  os << "| parameter | default | tuned | bounds |\n|---|---|---|---|\n";
  auto row = [&](int k, const std::string& name, double s) {
    os << "| " << name << " | " << Fixed(GetShape(r.initial, k) * s, 4) << " | "
       << Fixed(GetShape(r.tuned, k) * s, 4) << " | ["
       << Fixed(LowerBound(settings.bounds, k, r.initial.epsilon) * s, 3) << ", "
       << Fixed(UpperBound(settings.bounds, k, r.initial.epsilon) * s, 3) << "] |\n";
  };
  if (!predictive) {
    for (int k = 0; k < kNumShapeParams; ++k) {
      const bool ratio = IsRatio(k);
      row(k, std::string(kShapeParamNames[static_cast<std::size_t>(k)]) + (ratio ? "" : " [mm]"),
          ratio ? 1.0 : 1e3);
    }
    return;
  }
  for (int k = kNumShapeParams; k < kNumTunableParams; ++k) {
    const bool time = IsPredictiveTime(k);
    row(k, std::string(ParamName(k)) + (time ? " [ms]" : ""), time ? 1e3 : 1.0);
  }
  const coord::PredictiveParams& p = r.tuned.predictive;
  os << "\nKept at the control config's values: rate_filter_tau " << Number(p.rate_filter_tau * 1e3)
     << " ms, dwell " << Number(p.dwell * 1e3) << " ms, lead " << Number(p.lead) << ", fade "
     << Number(p.fade * 1e3) << " ms, r_limit " << Number(p.r_limit * 1e3) << " mm, share_floor "
     << Number(p.share_floor * 1e3) << " mm; zero_band δ " << Number(r.tuned.zero_band * 1e3)
     << " mm"
     << ". A parameter not freed (--free/--fix) shows default = tuned.\n";
}

constexpr const char* kTermsHeader =
    " | J | outside | tracking | effort | max abs e_A |\n|---|---|---|---|---|---|\n";

// The tuning cases' terms before → after, and the totals.
void TuningSection(std::ostringstream& os, const TuneResult& r, const TuneWeights& w,
                   const char* kind) {
  os << "\n## Tuning " << kind << "s\n\n";
  os << "| " << kind << kTermsHeader;
  for (std::size_t c = 0; c < r.case_names.size(); ++c) {
    TermsRow(os, r.case_names[c], r.before[c], r.after[c], w);
  }
  os << "\nTotal J " << Mm2s(r.cost_before) << " → " << Mm2s(r.cost_after) << " mm²·s; "
     << r.iterations << " iterations, " << r.rollouts << " rollouts, " << Fixed(r.wall_seconds, 1)
     << " s wall.\n";
}

// The held-out cases (and their total when several), then the ε sweep on them.
void HeldOutSection(std::ostringstream& os, const ValidationResult& v, const TuneWeights& w,
                    const char* kind) {
  const bool several = v.case_names.size() > 1;
  os << "\n## Held-out " << kind << (several ? "s" : "") << "\n\n";
  os << "| " << kind << kTermsHeader;
  for (std::size_t c = 0; c < v.case_names.size(); ++c) {
    TermsRow(os, v.case_names[c], v.case_before[c], v.case_after[c], w);
  }
  if (several) TermsRow(os, "all held out", v.before, v.after, w);
  os << "\n## ε sweep on the held-out " << kind << (several ? "s (totals)" : "") << "\n\n";
  os << "| ε [mm]" << kTermsHeader;
  for (const ValidationRow& row : v.sweep) TermsRow(os, Mm(row.epsilon), row.before, row.after, w);
}

// The search that ran, the verdict, and J one step either side of every free parameter.
void ConvergenceSection(std::ostringstream& os, const TuneResult& r, const TuneSettings& settings) {
  os << "\n## Convergence\n\n";
  const ConvergenceDiagnosis& d = r.diagnosis;
  os << "Method: " << MethodName(r.method);
  if (r.method == TuneMethod::kLm) {
    os << " (Ceres Levenberg–Marquardt: " << r.termination << " after " << r.iterations
       << " iterations; compass polish at the fd step: " << r.polls << " polls, " << r.moves
       << " moves)";
  } else {
    os << " (derivative-free compass search: " << r.polls << " polls, " << r.moves
       << " moves, first step " << Fixed(settings.solver.compass_step, 3) << ")";
  }
  os << "; " << r.rollouts << " rollouts, " << Fixed(r.wall_seconds, 1) << " s wall.\n\n";
  os << "**Verdict: " << r.verdict << ".**\n\n";
  os << "Each free parameter one step h = " << Fixed(d.step, 3)
     << (r.coordinator == TunedCoordinator::kPredictive
             ? " (scaled: ratios and K absolute, times × 10 ms)"
             : " (scaled: h absolute, lengths × ε)")
     << " either side of the tuned shape: J there, and the "
        "one-sided slope dJ/dx in mm²·s per scaled unit. Past a bound the shape leaves the box "
        "but is still a valid coordinator; a neighbour counts as lower below J·(1 − "
     << Number(d.tolerance) << ").\n\n";
  os << "| parameter | where | J into the box (inside: −h) | J past the bound (inside: +h) | "
        "slope into | slope past | status |\n|---|---|---|---|---|---|---|\n";
  for (const ParameterDiagnosis& p : d.params) {
    const std::string where =
        p.side == 0 ? "inside" : (p.side < 0 ? "lower " : "upper ") + Fixed(p.bound, 3);
    os << "| " << ParamName(p.index) << " | " << where << " | " << Mm2s(p.cost_into) << " ("
       << Percent(p.cost_into / d.cost - 1.0) << ") | " << Mm2s(p.cost_past) << " ("
       << Percent(p.cost_past / d.cost - 1.0) << ") | " << Fixed(p.slope_into * 1e6, 3) << " | "
       << Fixed(p.slope_past * 1e6, 3) << " | " << p.status << " |\n";
  }
}

// Why each binding bound binds, which parameters rest on a bound, whether the held-out J
// fell, and Ceres' own summary.
void ConclusionLines(std::ostringstream& os, const TuneResult& r, const ValidationResult* v,
                     const TuneWeights& w, const char* kind) {
  const ConvergenceDiagnosis& d = r.diagnosis;
  bool any_why = false;
  for (const ParameterDiagnosis& p : d.params) {
    if (p.why.empty()) continue;
    if (!any_why) os << "\n";
    any_why = true;
    os << "- " << ParamName(p.index) << " binds: J is "
       << Fixed(100.0 * (1.0 - p.cost_past / d.cost), 2) << " % lower one step past it; " << p.why
       << ".\n";
  }
  std::string bound;
  for (const std::string& b : r.at_bound) bound += (bound.empty() ? "" : ", ") + b;
  os << "\nParameters on their bounds: " << (bound.empty() ? "none" : bound) << ".\n";
  if (v != nullptr) {
    os << "Held-out objective: " << (HeldOutImproved(*v, w) ? "improved" : "NOT improved") << " (J "
       << Mm2s(WeightedCost(v->before, w)) << " → " << Mm2s(WeightedCost(v->after, w))
       << " mm²·s).\n";
  } else {
    os << "Held-out objective: not evaluated (no held-out " << kind << ").\n";
  }
  if (!r.solver_report.empty()) os << "\nSolver: " << r.solver_report << "\n";
}

}  // namespace

std::string FormatReport(const TuneResult& r, const ValidationResult* v,
                         const TuneSettings& settings, const ReportProvenance& provenance) {
  const TuneWeights& w = settings.weights;
  const char* kind = provenance.sessions ? "session" : "exercise";
  std::ostringstream os;
  os << "# fhc-tune report\n\n";
  if (!provenance.markdown.empty()) os << provenance.markdown << "\n";
  os << "Weights: outside " << w.outside << ", tracking " << w.tracking << ", effort " << w.effort
     << ". Terms in mm²·s, |e_A| in mm; each cell is default → tuned.\n\n";
  ParametersSection(os, r, settings);
  TuningSection(os, r, w, kind);
  if (v != nullptr) HeldOutSection(os, *v, w, kind);
  ConvergenceSection(os, r, settings);
  ConclusionLines(os, r, v, w, kind);
  return os.str();
}

namespace {

// The control file's layout: the coordinator section at the top level.
struct CoordinatorFile {
  coord::CoordinatorType type = coord::CoordinatorType::kFuzzy;
  coord::CoordinatorParams<double> params;
};
template <class V>
void Visit(V& v, CoordinatorFile& f) {
  experiment::CoordinatorConfigView view{f.type, f.params};
  v.Section("coordinator", view, config::kOptional,
            "the coordinator (paper §3–4, params.h), shaped by fhc-tune");
}

}  // namespace

std::string CoordinatorYaml(const coord::CoordinatorParams<double>& params,
                            const std::vector<std::string>& provenance, TunedCoordinator type) {
  CoordinatorFile file{type == TunedCoordinator::kPredictive ? coord::CoordinatorType::kPredictive
                                                             : coord::CoordinatorType::kFuzzy,
                       params};
  std::string header =
      "# Written by fhc-tune: use as fhc-capture --control FILE or merge into a control "
      "file.\n";
  for (const std::string& line : provenance) header += "# " + line + "\n";
  return header + config::WriteAnnotatedYaml(file);
}

}  // namespace fhc::tune
