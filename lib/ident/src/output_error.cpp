#include "fhc/ident/output_error.h"

#include <glog/logging.h>

#ifdef FHC_HAVE_SUITESPARSE_CONFIG
#include <SuiteSparse_config.h>

#include <cstdarg>
#include <cstdio>
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "fhc/core/status.h"
#include "fhc/ident/filter.h"

namespace fhc::ident {
namespace {

class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(int robot, const std::function<void(const IterationReport&)>& f)
      : robot_(robot), f_(f) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (f_) f_({robot_, s.iteration, s.cost, s.gradient_norm});
    return ceres::SOLVER_CONTINUE;
  }

 private:
  int robot_;
  const std::function<void(const IterationReport&)>& f_;
};

// Initial segment states: angles and speeds of the low-passed measurement (20 Hz: far
// above the excitation, far below the noise), central differences for the speed.
std::vector<std::array<double, 4>> InitialSegmentStates(const RobotSeries& data, std::size_t seg) {
  const double h = data.period;
  std::array<std::vector<double>, 2> qf;
  for (int j = 0; j < 2; ++j) {
    std::vector<double> x(data.size());
    for (std::size_t k = 0; k < data.size(); ++k) x[k] = data.q[k](j);
    qf[j] = ZeroPhaseLowPass(x, 20.0, 1.0 / h);
  }
  const std::size_t count = data.size() / seg;
  std::vector<std::array<double, 4>> states(count);
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t b = k * seg;
    for (int j = 0; j < 2; ++j) {
      states[k][j] = qf[j][b];
      const std::size_t lo = b == 0 ? 0 : b - 1;
      const std::size_t hi = std::min(data.size() - 1, b + 1);
      states[k][2 + j] = (qf[j][hi] - qf[j][lo]) / (h * static_cast<double>(hi - lo));
    }
  }
  return states;
}

// Free parameters start inside their bounds, which the solver enforces.
ParamVector ClampedStart(const ParamVector& initial, const ParamMask& fixed) {
  ParamVector theta = initial;
  for (int p = 0; p < kNumParams; ++p) {
    const ParamInfo& info = ParamTable()[p];
    if (!fixed[p]) theta[p] = std::clamp(theta[p], info.lower, info.upper);
  }
  return theta;
}

// Multiple shooting: one residual block per segment of `seg` samples (the last one takes the
// remainder), each with its own initial state; θ is shared. `theta` and `states` must
// outlive `problem`.
void AddSegments(const RobotSeries& data, const RobotStructure& structure, std::size_t seg,
                 double noise_sigma, const OutputErrorOptions& o, ParamVector* theta,
                 std::vector<std::array<double, 4>>* states, ceres::Problem* problem) {
  const std::size_t count = states->size();
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t b = k * seg;
    const std::size_t len = (k + 1 == count) ? data.size() - b : seg;
    ceres::LossFunction* loss = o.huber > 0.0 ? new ceres::HuberLoss(o.huber) : nullptr;
    problem->AddResidualBlock(
        SegmentError::Create(&data, b, len, &structure, o.substeps, noise_sigma), loss,
        theta->data(), (*states)[k].data());
  }
}

// Fixed parameters are held constant (all of θ, or a subset manifold); free ones are bounded
// by the parameter table.
void FixAndBound(const ParamMask& fixed, ParamVector* theta, ceres::Problem* problem) {
  std::vector<int> fixed_indices;
  for (int p = 0; p < kNumParams; ++p) {
    if (fixed[p]) fixed_indices.push_back(p);
  }
  if (static_cast<int>(fixed_indices.size()) == kNumParams) {
    problem->SetParameterBlockConstant(theta->data());
  } else if (!fixed_indices.empty()) {
    problem->SetManifold(theta->data(), new ceres::SubsetManifold(kNumParams, fixed_indices));
  }
  for (int p = 0; p < kNumParams; ++p) {
    if (fixed[p]) continue;
    problem->SetParameterLowerBound(theta->data(), p, ParamTable()[p].lower);
    problem->SetParameterUpperBound(theta->data(), p, ParamTable()[p].upper);
  }
}

ceres::Solver::Options SolverOptions(const OutputErrorOptions& o) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.num_threads = std::max(1, o.threads);
  so.max_num_iterations = o.max_iterations;
  // Stop when the cost changes by < 1e-6 of itself: with ~10⁴ residuals of unit variance that
  // is ≈ 0.01, far below the 0.5 by which one σ of any parameter changes the cost.
  so.function_tolerance = 1e-6;
  so.parameter_tolerance = 1e-10;
  so.gradient_tolerance = 1e-12;
  // Progress goes through the iteration callback (fhc-fit prints it); Ceres' own log only
  // through glog, which fhc-fit silences unless -v (SetSolverLogging).
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  return so;
}

// The fit's outcome without the covariance: residual variance per degree of freedom (the
// residuals are in units of σ), RMS in rad, and which free parameters ended at a bound.
OutputErrorResult Summarise(const ceres::Solver::Summary& summary, const ParamVector& theta,
                            const ParamMask& fixed, double noise_sigma) {
  OutputErrorResult r;
  r.theta = theta;
  r.iterations = static_cast<int>(summary.iterations.size()) - 1;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.termination = ceres::TerminationTypeToString(summary.termination_type);
  r.solver_report = summary.BriefReport();
  const double m = static_cast<double>(summary.num_residuals_reduced);
  const double n = static_cast<double>(summary.num_effective_parameters_reduced);
  r.residual_variance = 2.0 * summary.final_cost / std::max(1.0, m - n);
  r.residual_rms = std::sqrt(2.0 * summary.final_cost / std::max(1.0, m)) * noise_sigma;
  for (int p = 0; p < kNumParams; ++p) {
    if (fixed[p]) continue;
    const ParamInfo& info = ParamTable()[p];
    const double span = info.upper - info.lower;
    r.at_bound[p] = theta[p] - info.lower <= 1e-6 * span || info.upper - theta[p] <= 1e-6 * span;
  }
  return r;
}

// σ and correlations of θ from the covariance at the optimum, scaled by the residual
// variance; leaves covariance_ok false when Compute fails.
void EstimateCovariance(int num_threads, const ParamMask& fixed, ParamVector* theta,
                        ceres::Problem* problem, OutputErrorResult* r) {
  ceres::Covariance::Options co;
  co.num_threads = num_threads;
  // Sparse QR of the whole Jacobian (θ and every segment state): DENSE_SVD would be cubic
  // in the hundreds of segment-state columns. A rank-deficient Jacobian makes Compute fail,
  // reported as covariance_ok = false.
  co.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(co);
  const std::vector<std::pair<const double*, const double*>> blocks = {
      {theta->data(), theta->data()}};
  if (covariance.Compute(blocks, problem)) {
    Eigen::Matrix<double, kNumParams, kNumParams, Eigen::RowMajor> c;
    covariance.GetCovarianceBlock(theta->data(), theta->data(), c.data());
    c *= r->residual_variance;
    for (int p = 0; p < kNumParams; ++p)
      r->sigma[p] = fixed[p] ? 0.0 : std::sqrt(std::max(0.0, c(p, p)));
    for (int a = 0; a < kNumParams; ++a) {
      for (int b = 0; b < kNumParams; ++b) {
        const double d = r->sigma[a] * r->sigma[b];
        r->correlation(a, b) = d > 0.0 ? c(a, b) / d : (a == b ? 1.0 : 0.0);
      }
    }
    r->covariance_ok = true;
  } else {
    // No σ is known: NaN, so no reader can take it for a confident 0.
    for (int p = 0; p < kNumParams; ++p) {
      r->sigma[p] = fixed[p] ? 0.0 : std::numeric_limits<double>::quiet_NaN();
    }
  }
}

}  // namespace

#ifdef FHC_HAVE_SUITESPARSE_CONFIG
namespace {
// SuiteSparse's printf hook (CHOLMOD's error messages of a failed covariance), to stderr.
int PrintToStderr(const char* format, ...) {
  va_list args;
  va_start(args, format);
  const int n = std::vfprintf(stderr, format, args);
  va_end(args);
  return n;
}
}  // namespace
#endif

void SetSolverLogging(bool verbose) {
  // Without InitGoogleLogging glog writes every message at or above minloglevel to stderr:
  // the minimizer's warnings and Ceres' "SuiteSparseQR returned R = nullptr".
  FLAGS_minloglevel = verbose ? google::GLOG_INFO : google::GLOG_FATAL;
#ifdef FHC_HAVE_SUITESPARSE_CONFIG
  // CHOLMOD prints its own errors through SuiteSparse's printf hook, on stdout by default.
  SuiteSparse_config.printf_func = verbose ? &PrintToStderr : nullptr;
#endif
}

OutputErrorResult FitOutputError(const RobotSeries& data, const RobotStructure& structure,
                                 const ParamVector& initial, const ParamMask& fixed,
                                 double noise_sigma, const OutputErrorOptions& o) {
  const double h = data.period;
  const auto seg = static_cast<std::size_t>(std::max(2.0, std::round(o.segment_seconds / h)));
  if (data.size() < 2 * seg) {
    throw Error(ExitCode::kDataError,
                "output error: " + std::to_string(data.size()) + " samples make fewer than two " +
                    std::to_string(o.segment_seconds) + " s shooting segments");
  }
  if (!(noise_sigma > 0.0)) {
    throw Error(ExitCode::kConfig, "output error: sensor noise sigma must be > 0 rad, got " +
                                       std::to_string(noise_sigma));
  }
  std::vector<std::array<double, 4>> states = InitialSegmentStates(data, seg);
  ParamVector theta = ClampedStart(initial, fixed);

  ceres::Problem problem;
  AddSegments(data, structure, seg, noise_sigma, o, &theta, &states, &problem);
  FixAndBound(fixed, &theta, &problem);

  ceres::Solver::Options so = SolverOptions(o);
  ProgressCallback callback(data.robot, o.progress);
  so.callbacks.push_back(&callback);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  OutputErrorResult r = Summarise(summary, theta, fixed, noise_sigma);
  EstimateCovariance(so.num_threads, fixed, &theta, &problem, &r);
  return r;
}

}  // namespace fhc::ident
