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
                 s.step_is_successful});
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
  for (int k = 0; k < kNumShapeParams; ++k) {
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

TuneResult Tune(const std::vector<TuneCase>& cases, const coord::CoordinatorParams<double>& start,
                const FreeMask& free, const TuneSettings& settings,
                const std::function<void(const IterationReport&)>& progress) {
  if (cases.empty()) throw Error(ExitCode::kConfig, "tune: no exercise to tune on");
  ValidateBounds(settings.bounds, start, settings.solver.fd_step);
  const auto t0 = std::chrono::steady_clock::now();

  RolloutCostFunction cost(cases, start, free, settings);
  std::vector<double> x = cost.ScaledFree(start);
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  problem.AddResidualBlock(&cost, nullptr, x.data());
  for (std::size_t j = 0; j < x.size(); ++j) {
    const int k = cost.free_indices()[j];
    const int jj = static_cast<int>(j);
    problem.SetParameterLowerBound(x.data(), jj,
                                   settings.bounds.range[static_cast<std::size_t>(k)][0]);
    problem.SetParameterUpperBound(x.data(), jj,
                                   settings.bounds.range[static_cast<std::size_t>(k)][1]);
  }

  TuneResult result;
  result.initial = start;
  for (const TuneCase& c : cases) result.case_names.push_back(c.name());
  result.before = EvaluateParallel(cases, {start}, settings.solver.threads)[0];

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = settings.solver.max_iterations;
  options.function_tolerance = settings.solver.function_tolerance;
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
  ceres::Solve(options, &problem, &summary);

  result.tuned = cost.ParamsAt(x.data());
  result.after = EvaluateParallel(cases, {result.tuned}, settings.solver.threads)[0];
  result.cost_before = TotalCost(result.before, settings.weights);
  result.cost_after = TotalCost(result.after, settings.weights);
  // Ceres returns the best iterate it accepted, never one worse than the start; should
  // rounding say otherwise, the default stays.
  if (result.cost_after > result.cost_before) {
    result.tuned = start;
    result.after = result.before;
    result.cost_after = result.cost_before;
  }
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.rollouts = cost.rollouts() + 2 * static_cast<long>(cases.size());
  result.solver_report = summary.BriefReport();
  result.termination = ceres::TerminationTypeToString(summary.termination_type);
  const std::vector<double> tuned_x = cost.ScaledFree(result.tuned);
  for (std::size_t j = 0; j < tuned_x.size(); ++j) {
    const auto k = static_cast<std::size_t>(cost.free_indices()[j]);
    const auto& range = settings.bounds.range[k];
    const double tol = 1e-6 * (range[1] - range[0]);
    if (tuned_x[j] - range[0] <= tol || range[1] - tuned_x[j] <= tol) {
      result.at_bound.emplace_back(kShapeParamNames[k]);
    }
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
  os << "## Shape parameters (ε = " << Mm(r.initial.epsilon) << " mm, fixed)\n\n";
  os << "| parameter | default | tuned | bounds |\n|---|---|---|---|\n";
  for (int k = 0; k < kNumShapeParams; ++k) {
    const bool ratio = IsRatio(k);
    const double s = ratio ? 1.0 : 1e3;
    os << "| " << kShapeParamNames[static_cast<std::size_t>(k)] << (ratio ? "" : " [mm]") << " | "
       << Fixed(GetShape(r.initial, k) * s, 4) << " | " << Fixed(GetShape(r.tuned, k) * s, 4)
       << " | [" << Fixed(LowerBound(settings.bounds, k, r.initial.epsilon) * s, 3) << ", "
       << Fixed(UpperBound(settings.bounds, k, r.initial.epsilon) * s, 3) << "] |\n";
  }
  os << "\n## Tuning " << kind << "s\n\n";
  os << "| " << kind
     << " | J | outside | tracking | effort | max abs e_A |\n|---|---|---|---|---|---|\n";
  for (std::size_t c = 0; c < r.case_names.size(); ++c) {
    TermsRow(os, r.case_names[c], r.before[c], r.after[c], w);
  }
  os << "\nTotal J " << Mm2s(r.cost_before) << " → " << Mm2s(r.cost_after) << " mm²·s; "
     << r.iterations << " iterations, " << r.rollouts << " rollouts, " << Fixed(r.wall_seconds, 1)
     << " s wall.\n";
  if (v != nullptr) {
    const bool several = v->case_names.size() > 1;
    os << "\n## Held-out " << kind << (several ? "s" : "") << "\n\n";
    os << "| " << kind
       << " | J | outside | tracking | effort | max abs e_A "
          "|\n|---|---|---|---|---|---|\n";
    for (std::size_t c = 0; c < v->case_names.size(); ++c) {
      TermsRow(os, v->case_names[c], v->case_before[c], v->case_after[c], w);
    }
    if (several) TermsRow(os, "all held out", v->before, v->after, w);
    os << "\n## ε sweep on the held-out " << kind << (several ? "s (totals)" : "") << "\n\n";
    os << "| ε [mm] | J | outside | tracking | effort | max abs e_A |\n|---|---|---|---|---|---|\n";
    for (const ValidationRow& row : v->sweep)
      TermsRow(os, Mm(row.epsilon), row.before, row.after, w);
  }
  os << "\n## Convergence\n\n";
  os << "Ceres termination: " << r.termination << " after " << r.iterations << " iterations"
     << (r.termination == "CONVERGENCE" ? "" : " (the optimum was not reached)") << ".\n";
  std::string bound;
  for (const std::string& b : r.at_bound) bound += (bound.empty() ? "" : ", ") + b;
  os << "Parameters on their bounds: " << (bound.empty() ? "none" : bound) << ".\n";
  if (v != nullptr) {
    os << "Held-out objective: " << (HeldOutImproved(*v, w) ? "improved" : "NOT improved") << " (J "
       << Mm2s(WeightedCost(v->before, w)) << " → " << Mm2s(WeightedCost(v->after, w))
       << " mm²·s).\n";
  } else {
    os << "Held-out objective: not evaluated (no held-out " << kind << ").\n";
  }
  os << "\nSolver: " << r.solver_report << "\n";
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
                            const std::vector<std::string>& provenance) {
  CoordinatorFile file{coord::CoordinatorType::kFuzzy, params};
  std::string header =
      "# Written by fhc-tune: use as fhc-capture --control FILE or merge into a control "
      "file.\n";
  for (const std::string& line : provenance) header += "# " + line + "\n";
  return header + config::WriteAnnotatedYaml(file);
}

}  // namespace fhc::tune
