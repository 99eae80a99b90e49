#include "fhc/ident/output_error.h"

#include <glog/logging.h>

#ifdef FHC_HAVE_SUITESPARSE_CONFIG
#include <SuiteSparse_config.h>

#include <cstdarg>
#include <cstdio>
#endif

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <thread>
#include <utility>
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

// Samples [begin, begin + length) of segment k of `count` (the last takes the remainder).
std::pair<std::size_t, std::size_t> SegmentSpan(std::size_t k, std::size_t count, std::size_t seg,
                                                std::size_t n) {
  const std::size_t b = k * seg;
  return {b, (k + 1 == count) ? n - b : seg};
}

// Multiple shooting: one residual block per segment used (`used`, indices into `states`),
// each with its own initial state; θ is shared. `theta` and `states` must outlive `problem`.
void AddSegments(const RobotSeries& data, const RobotStructure& structure, std::size_t seg,
                 double noise_sigma, const OutputErrorOptions& o, const ParamMask& fixed,
                 const std::vector<std::size_t>& used, ParamVector* theta,
                 std::vector<std::array<double, 4>>* states, ceres::Problem* problem) {
  const std::size_t count = states->size();
  for (const std::size_t k : used) {
    const auto [b, len] = SegmentSpan(k, count, seg, data.size());
    ceres::LossFunction* loss = o.huber > 0.0 ? new ceres::HuberLoss(o.huber) : nullptr;
    problem->AddResidualBlock(
        CreateSegmentCost(&data, b, len, &structure, o.substeps, noise_sigma, fixed), loss,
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
  // No projected line search along each step: with bounds Ceres runs one by default, and its
  // first trial evaluates the full Jacobian at the candidate (Armijo's gradient), so it took
  // 70 % of the solve's time (4.2 of 6.0 s on a 20 s excitation) while accepting the step as
  // it was every time. The step is still projected onto the bounds.
  so.max_num_line_search_step_size_iterations = 0;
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

// The free parameters' indices.
std::vector<int> FreeIndices(const ParamMask& fixed) {
  std::vector<int> free;
  for (int p = 0; p < kNumParams; ++p) {
    if (!fixed[p]) free.push_back(p);
  }
  return free;
}

// SegmentError evaluated with Jets of width W ≥ n_free + 4: derivative slot i < n_free is
// free parameter free[i], slot n_free + s the start state's entry s (see CreateSegmentCost).
template <int W>
class NarrowSegmentCost final : public ceres::CostFunction {
 public:
  NarrowSegmentCost(const SegmentError& functor, std::vector<int> free, int residuals)
      : functor_(functor), free_(std::move(free)) {
    set_num_residuals(residuals);
    mutable_parameter_block_sizes()->assign({kNumParams, 4});
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const bool theta_wanted = jacobians != nullptr && jacobians[0] != nullptr;
    const bool state_wanted = jacobians != nullptr && jacobians[1] != nullptr;
    if (!theta_wanted && !state_wanted) return functor_(parameters[0], parameters[1], residuals);
    using J = ceres::Jet<double, W>;
    const int n = static_cast<int>(free_.size());
    std::array<J, kNumParams> theta;
    for (int p = 0; p < kNumParams; ++p) theta[p] = J(parameters[0][p]);
    for (int i = 0; i < n; ++i) theta[free_[i]].v[i] = 1.0;
    std::array<J, 4> x0;
    for (int s = 0; s < 4; ++s) x0[s] = J(parameters[1][s], n + s);
    const int m = num_residuals();
    std::vector<J> out(static_cast<std::size_t>(m));
    if (!functor_(theta.data(), x0.data(), out.data())) return false;
    for (int r = 0; r < m; ++r) {
      const J& e = out[static_cast<std::size_t>(r)];
      residuals[r] = e.a;
      if (theta_wanted) {
        double* row = jacobians[0] + r * kNumParams;
        std::fill(row, row + kNumParams, 0.0);
        for (int i = 0; i < n; ++i) row[free_[i]] = e.v[i];
      }
      if (state_wanted) {
        for (int s = 0; s < 4; ++s) jacobians[1][r * 4 + s] = e.v[n + s];
      }
    }
    return true;
  }

 private:
  SegmentError functor_;
  std::vector<int> free_;
};

}  // namespace

ceres::CostFunction* CreateSegmentCost(const RobotSeries* data, std::size_t begin,
                                       std::size_t length, const RobotStructure* structure,
                                       int substeps, double noise_sigma, const ParamMask& fixed) {
  std::vector<int> free = FreeIndices(fixed);
  const SegmentError functor(data, begin, length, structure, substeps, noise_sigma);
  const int residuals = static_cast<int>(2 * length);
  if (free.size() + 4 <= 15) return new NarrowSegmentCost<15>(functor, std::move(free), residuals);
  return new NarrowSegmentCost<kNumParams + 4>(functor, std::move(free), residuals);
}

namespace {

// Schur-reduced information about the free parameters of the segments `which`, at θ and
// their start states: n × n each (column-major, back to back, in the order of `which`);
// ok[i] false where a Jacobian was not finite (that segment contributes nothing).
struct InformationMatrices {
  Eigen::Index n = 0;
  std::vector<double> info;
  std::vector<char> ok;
  Eigen::Map<const Eigen::MatrixXd> At(std::size_t i) const {
    return {info.data() + i * static_cast<std::size_t>(n * n), n, n};
  }
};

InformationMatrices Information(const RobotSeries& data, const RobotStructure& structure,
                                std::size_t seg, std::size_t count,
                                const std::vector<std::size_t>& which,
                                const std::vector<std::array<double, 4>>& states,
                                const ParamVector& theta, const ParamMask& fixed,
                                double noise_sigma, int substeps, int threads) {
  const std::vector<int> free = FreeIndices(fixed);
  InformationMatrices m;
  m.n = static_cast<Eigen::Index>(free.size());
  const Eigen::Index n = m.n;
  const auto nn = static_cast<std::size_t>(n * n);
  m.info.assign(which.size() * nn, 0.0);
  m.ok.assign(which.size(), 1);
  if (n == 0 || which.empty()) return m;
  auto work = [&](std::size_t first, std::size_t step) {
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    RowMajor j_theta, j_x;
    Eigen::VectorXd residuals;
    Eigen::MatrixXd j_free;
    for (std::size_t i = first; i < which.size(); i += step) {
      const std::size_t k = which[i];
      const auto [b, len] = SegmentSpan(k, count, seg, data.size());
      const auto rows = static_cast<Eigen::Index>(2 * len);
      const std::unique_ptr<ceres::CostFunction> cost(
          CreateSegmentCost(&data, b, len, &structure, substeps, noise_sigma, fixed));
      j_theta.resize(rows, kNumParams);
      j_x.resize(rows, 4);
      residuals.resize(rows);
      const double* parameters[] = {theta.data(), states[k].data()};
      double* jacobians[] = {j_theta.data(), j_x.data()};
      if (!cost->Evaluate(parameters, residuals.data(), jacobians) || !j_theta.allFinite() ||
          !j_x.allFinite()) {
        m.ok[i] = 0;
        continue;
      }
      j_free.resize(rows, n);
      for (Eigen::Index c = 0; c < n; ++c) j_free.col(c) = j_theta.col(free[c]);
      const Eigen::MatrixXd a = j_free.transpose() * j_free;
      const Eigen::MatrixXd bx = j_free.transpose() * j_x;
      const Eigen::Matrix4d c = j_x.transpose() * j_x;
      // The start state's own information eliminated (a state the data cannot fix, never
      // in practice since x_k moves the first samples directly, drops out of the
      // pseudo-inverse).
      const Eigen::MatrixXd reduced =
          a - bx * c.completeOrthogonalDecomposition().solve(bx.transpose());
      Eigen::Map<Eigen::MatrixXd>(m.info.data() + i * nn, n, n) =
          0.5 * (reduced + reduced.transpose());
    }
  };
  const std::size_t workers =
      std::clamp<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), 1, which.size());
  std::vector<std::jthread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w, workers);
  work(0, workers);
  return m;
}

// The inverse of a symmetric information matrix, or nothing when it is singular: scaled to
// unit diagonal first, so the test does not depend on the units; singular below a
// reciprocal condition number of `min_rcond` (DENSE_SVD covariance's default is 1e-14).
std::optional<Eigen::MatrixXd> InverseInformation(const Eigen::MatrixXd& total, double min_rcond) {
  const Eigen::VectorXd diag = total.diagonal();
  if (total.size() == 0 || !total.allFinite() || !(diag.minCoeff() > 0.0)) return std::nullopt;
  const Eigen::VectorXd d = diag.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = d.asDiagonal() * total * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  if (eig.info() != Eigen::Success ||
      !(eig.eigenvalues().minCoeff() > min_rcond * eig.eigenvalues().maxCoeff())) {
    return std::nullopt;
  }
  return Eigen::MatrixXd(d.asDiagonal() *
                         (eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                          eig.eigenvectors().transpose()) *
                         d.asDiagonal());
}

Eigen::MatrixXd Total(const InformationMatrices& m) {
  Eigen::MatrixXd total = Eigen::MatrixXd::Zero(m.n, m.n);
  for (std::size_t i = 0; i < m.ok.size(); ++i) {
    if (m.ok[i]) total += m.At(i);
  }
  return total;
}

}  // namespace

std::vector<double> SegmentInformationShares(const RobotSeries& data,
                                             const RobotStructure& structure, std::size_t seg,
                                             const std::vector<std::array<double, 4>>& states,
                                             const ParamVector& theta, const ParamMask& fixed,
                                             double noise_sigma, int substeps, int threads) {
  const std::size_t count = states.size();
  std::vector<std::size_t> all(count);
  for (std::size_t k = 0; k < count; ++k) all[k] = k;
  const InformationMatrices m = Information(data, structure, seg, count, all, states, theta, fixed,
                                            noise_sigma, substeps, threads);
  // A ranking needs the session's information to be invertible (10⁻¹²: far from what
  // any excitation gives, 10⁻³ and above, and far above a direction nothing excites).
  const std::optional<Eigen::MatrixXd> inverse = InverseInformation(Total(m), 1e-12);
  if (!inverse) return {};
  std::vector<double> shares(count, 0.0);
  for (std::size_t k = 0; k < count; ++k) {
    if (m.ok[k]) shares[k] = inverse->cwiseProduct(m.At(k)).sum() / static_cast<double>(m.n);
  }
  return shares;
}

std::vector<std::size_t> SelectSegments(const std::vector<double>& shares, std::size_t count,
                                        double min_information, std::size_t max_segments,
                                        SegmentUse* use) {
  use->total = count;
  use->min_information = min_information;
  use->max_segments = max_segments;
  use->measured = !shares.empty();
  std::vector<std::size_t> informative;
  const double threshold = min_information / static_cast<double>(std::max<std::size_t>(1, count));
  for (std::size_t k = 0; k < count; ++k) {
    if (shares.empty() || shares[k] >= threshold) informative.push_back(k);
  }
  // Never fewer than two segments (or all there are): the two most informative.
  if (informative.size() < std::min<std::size_t>(2, count)) {
    std::vector<std::size_t> order(count);
    for (std::size_t k = 0; k < count; ++k) order[k] = k;
    const std::size_t keep = std::min<std::size_t>(2, count);
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(keep), order.end(),
                      [&](std::size_t a, std::size_t b) { return shares[a] > shares[b]; });
    informative.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(keep));
    std::sort(informative.begin(), informative.end());
  }
  use->uninformative = count - informative.size();
  std::vector<std::size_t> used;
  if (max_segments > 0 && informative.size() > max_segments) {
    // max_segments consecutive groups of the informative segments; the best of each (the
    // middle one when unranked).
    const std::size_t m = informative.size();
    for (std::size_t g = 0; g < max_segments; ++g) {
      const std::size_t lo = g * m / max_segments, hi = (g + 1) * m / max_segments;
      std::size_t best = lo + (hi - lo) / 2;
      if (!shares.empty()) {
        for (std::size_t i = lo; i < hi; ++i) {
          if (shares[informative[i]] > shares[informative[best]]) best = i;
        }
      }
      used.push_back(informative[best]);
    }
  } else {
    used = std::move(informative);
  }
  use->used = used.size();
  use->capped = count - use->uninformative - use->used;
  use->information_used = 0.0;
  if (shares.empty()) {
    use->information_used = std::numeric_limits<double>::quiet_NaN();
  } else {
    for (const std::size_t k : used) use->information_used += shares[k];
  }
  return used;
}

namespace {

// σ and correlations of θ from the segments' reduced information at the optimum: the θ
// block of (JᵀJ)⁻¹ over θ and every start state is the inverse of Σ_k I_k (the Schur
// complement), scaled by the residual variance. The same as ceres::Covariance gives, without
// factorising the whole Jacobian. covariance_ok false (σ NaN) when it is singular.
void SchurCovariance(const InformationMatrices& m, const ParamMask& fixed, OutputErrorResult* r) {
  const std::vector<int> free = FreeIndices(fixed);
  const std::optional<Eigen::MatrixXd> inverse = InverseInformation(Total(m), 1e-14);
  if (!inverse) {
    for (int p = 0; p < kNumParams; ++p) {
      r->sigma[p] = fixed[p] ? 0.0 : std::numeric_limits<double>::quiet_NaN();
    }
    return;
  }
  Eigen::Matrix<double, kNumParams, kNumParams> c =
      Eigen::Matrix<double, kNumParams, kNumParams>::Zero();
  for (std::size_t a = 0; a < free.size(); ++a) {
    for (std::size_t b = 0; b < free.size(); ++b) {
      c(free[a], free[b]) = (*inverse)(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
    }
  }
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

  SegmentUse use;
  use.segment_seconds = h * static_cast<double>(seg);
  const std::vector<double> shares = SegmentInformationShares(
      data, structure, seg, states, theta, fixed, noise_sigma, o.substeps, o.threads);
  const std::vector<std::size_t> used =
      SelectSegments(shares, states.size(), o.min_information, o.max_segments, &use);
  {
    std::vector<char> in_fit(states.size(), 0);
    for (const std::size_t k : used) in_fit[k] = 1;
    const double threshold = o.min_information / static_cast<double>(states.size());
    for (std::size_t k = 0; k < states.size(); ++k) {
      const double seconds =
          h * static_cast<double>(SegmentSpan(k, states.size(), seg, data.size()).second);
      use.seconds_total += seconds;
      if (in_fit[k]) {
        use.seconds_used += seconds;
      } else if (shares.empty() || shares[k] >= threshold) {
        use.seconds_capped += seconds;
      } else {
        use.seconds_uninformative += seconds;
      }
    }
  }

  ceres::Problem problem;
  AddSegments(data, structure, seg, noise_sigma, o, fixed, used, &theta, &states, &problem);
  FixAndBound(fixed, &theta, &problem);

  ceres::Solver::Options so = SolverOptions(o);
  ProgressCallback callback(data.robot, o.progress);
  so.callbacks.push_back(&callback);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  OutputErrorResult r = Summarise(summary, theta, fixed, noise_sigma);
  r.segments = use;
  if (o.huber > 0.0) {
    // The loss reweights the residuals: Ceres' covariance applies its correction.
    EstimateCovariance(so.num_threads, fixed, &theta, &problem, &r);
  } else {
    SchurCovariance(Information(data, structure, seg, states.size(), used, states, theta, fixed,
                                noise_sigma, o.substeps, o.threads),
                    fixed, &r);
  }
  return r;
}

}  // namespace fhc::ident
