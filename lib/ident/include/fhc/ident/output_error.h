// Output-error fit of one robot by multiple shooting: the session is cut into
// short segments; each segment k has its own initial state x_k = (q, q̇) and is simulated
// with the logged commands on the model θ (simulate.h); the residuals are the differences
// between simulated and measured angles, in units of the sensor noise σ_q:
//   min_{θ, x_1..x_K}  Σ_k Σ_{i ∈ segment k} ρ(‖(q_sim,k(t_i; θ, x_k) − q_meas(t_i))/σ_q‖²)
// Short segments keep the problem well conditioned (a joint driven by its back-EMF is an
// integrator: over a long free run every small gain error turns into a drift) while each
// segment still spans several mechanical time constants (≈ 30 ms), so its initial state is
// forgotten and the dynamics decide the fit. The segments' end states are not tied to the
// next segments' starts: the data tie them already, to within the noise.
//
// Segments that carry no information about θ (the robot held still, or barely moved) cost
// as much as any other and, near zero speed where the Coulomb sign switches, slow the
// minimiser down. Before the fit each segment's Jacobian is evaluated once at the start
// (θ from equation error, x_k from the low-passed data) and reduced to its information
// about θ with its own start state eliminated (the Schur complement, in units of σ_q⁻²):
//   I_k = J_θᵀJ_θ − J_θᵀJ_x (J_xᵀJ_x)⁻¹ J_xᵀJ_θ,   I = Σ_k I_k,
//   share_k = tr(I⁻¹·I_k) / n_free                 (Σ_k share_k = 1, mean 1/K)
// share_k is the segment's fraction of the session's information averaged over the free
// parameters' directions, invariant to their units. Segments below min_information × the
// mean share are skipped; when more than max_segments remain, the rest are cut into
// max_segments consecutive groups and the most informative segment of each group is kept
// (even coverage of the session, the best of each stretch). SegmentUse says what was used
// and skipped; σ(θ) is that of the estimate from the segments used.
//
// Ceres: one AutoDiffCostFunction per segment (parameter blocks θ [kNumParams] and x_k [4]),
// Schur elimination of the x_k (DENSE_SCHUR: the reduced system is θ's, kNumParams²), bounds from
// ParamTable(), fixed parameters through a SubsetManifold, optional Huber loss, multi-threaded
// Jacobians, no projected line search (its Armijo test cost a Jacobian per step). σ(θ) is the
// inverse of the used segments' summed reduced information at the optimum (the θ block of (JᵀJ)⁻¹,
// as ceres::Covariance would give it without factorising the whole Jacobian; with a Huber loss
// ceres::Covariance itself), scaled by the residual variance s² = 2·cost/(m − n).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "fhc/ident/data.h"
#include "fhc/ident/equation_error.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/simulate.h"

namespace fhc::ident {

/// Residuals of one shooting segment: samples [begin, begin + length) of `data`.
struct SegmentError {
  SegmentError(const RobotSeries* data, std::size_t begin, std::size_t length,
               const RobotStructure* structure, int substeps, double noise_sigma)
      : data_(data),
        begin_(begin),
        length_(length),
        structure_(structure),
        integrator_(*structure, data->period, substeps),
        inv_sigma_(1.0 / noise_sigma) {}

  template <typename T>
  bool operator()(const T* theta, const T* x0, T* residuals) const {
    const model::RobotModelT<T> m = ToRobotModel(theta, *structure_);
    JointState<T> x;
    x.q = model::Vec2<T>(x0[0], x0[1]);
    x.qd = model::Vec2<T>(x0[2], x0[3]);
    const model::Vector2& held = data_->u[begin_ > 0 ? begin_ - 1 : begin_];
    x.current = HeldCurrent(m, model::Vec2<T>(T(held(0)), T(held(1))), x.qd);
    for (std::size_t i = 0; i < length_; ++i) {
      const model::Vector2& measured = data_->q[begin_ + i];
      residuals[2 * i] = (x.q(0) - T(measured(0))) * T(inv_sigma_);
      residuals[2 * i + 1] = (x.q(1) - T(measured(1))) * T(inv_sigma_);
      if (i + 1 < length_) {
        const model::Vector2& u = data_->u[begin_ + i];
        StepJoints(m, model::Vec2<T>(T(u(0)), T(u(1))), integrator_, x);
      }
    }
    return true;
  }

  static ceres::CostFunction* Create(const RobotSeries* data, std::size_t begin, std::size_t length,
                                     const RobotStructure* structure, int substeps,
                                     double noise_sigma) {
    return new ceres::AutoDiffCostFunction<SegmentError, ceres::DYNAMIC, kNumParams, 4>(
        new SegmentError(data, begin, length, structure, substeps, noise_sigma),
        static_cast<int>(2 * length));
  }

 private:
  const RobotSeries* data_;
  std::size_t begin_;
  std::size_t length_;
  const RobotStructure* structure_;
  JointIntegrator integrator_;
  double inv_sigma_;
};

/// SegmentError's residuals and Jacobians with derivatives carried only for the free
/// parameters (`fixed` false) and the start state: its Jets are n_free + 4 wide (padded to 15
/// or 18) instead of kNumParams + 4 = 18, so the default fit (k1, b1, b2 fixed: 11 free) does
/// 15/18 of the derivative arithmetic. Same parameter blocks (θ [kNumParams], x_k [4]) and
/// the same residuals and derivatives, bit for bit, as SegmentError::Create; the Jacobian
/// columns of the fixed parameters are zero (the fit holds them constant anyway).
ceres::CostFunction* CreateSegmentCost(const RobotSeries* data, std::size_t begin,
                                       std::size_t length, const RobotStructure* structure,
                                       int substeps, double noise_sigma, const ParamMask& fixed);

/// One Ceres iteration, for progress output.
struct IterationReport {
  int robot = 0;
  int iteration = 0;
  double cost = 0.0;
  double gradient_norm = 0.0;
};

struct OutputErrorOptions {
  double segment_seconds = 0.3;  ///< [s] shooting segment (≈ 10 mechanical time constants)
  /// ETDRK4 steps per control period: 4, as the simulated rig, resolves both the stiff
  /// Coulomb sign near zero speed and each command's current transient (L/R = 0.11 ms).
  int substeps = 4;
  int threads = 2;
  int max_iterations = 50;
  /// Huber loss scale in units of σ_q; 0 = plain least squares.
  double huber = 0.0;
  /// A segment whose information share is below this fraction of the mean share (1/K) is
  /// skipped as uninformative. 0.1: on the 20 s excitation only the fade-in and fade-out
  /// segments fall below it; a held-still segment's share is below 10⁻³ of the mean.
  double min_information = 0.1;
  /// At most this many segments enter the fit (0: no cap): 200 × 0.3 s = 60 s of
  /// informative data, 4× what the accuracy bars need (σ ∝ 1/√segments).
  std::size_t max_segments = 200;
  std::function<void(const IterationReport&)> progress;
};

/// Which shooting segments the fit used, and why the others were skipped.
struct SegmentUse {
  double segment_seconds = 0.0;   ///< [s] length of one segment (the last takes the rest)
  std::size_t total = 0;          ///< segments in the training data
  std::size_t used = 0;           ///< segments in the fit
  std::size_t uninformative = 0;  ///< skipped: share below min_information × the mean
  std::size_t capped = 0;         ///< informative, skipped by the max_segments cap
  double seconds_total = 0.0;     ///< [s] of data in each class
  double seconds_used = 0.0;
  double seconds_uninformative = 0.0;
  double seconds_capped = 0.0;
  double min_information = 0.0;  ///< the threshold, × the mean share
  std::size_t max_segments = 0;  ///< the cap (0: none)
  /// Share of the session's information (Σ share_k) in the segments used.
  double information_used = 1.0;
  /// false: the session's information matrix was singular (a free parameter not excited
  /// at all), so no segment could be ranked: every segment was used (the cap, if any,
  /// subsampled them evenly).
  bool measured = true;
};

struct OutputErrorResult {
  ParamVector theta{};
  ParamVector sigma{};  ///< 1σ; 0 for fixed parameters, NaN when the covariance failed
  Eigen::Matrix<double, kNumParams, kNumParams> correlation =
      Eigen::Matrix<double, kNumParams, kNumParams>::Zero();
  std::array<bool, kNumParams> at_bound{};
  double residual_rms = 0.0;       ///< [rad] RMS of q_sim − q_meas over all segments
  double residual_variance = 0.0;  ///< s² (dimensionless: residuals are in σ_q)
  int iterations = 0;
  bool converged = false;
  bool covariance_ok = false;
  std::string termination;    ///< Ceres' termination type (CONVERGENCE, NO_CONVERGENCE, ...)
  std::string solver_report;  ///< Ceres' one-line summary
  SegmentUse segments;
};

/// Information share of each segment (see the top of this file) for the segments
/// [k·seg, (k+1)·seg) of `data` (the last takes the remainder) with start states `states`
/// at parameters `theta`. Returns an empty vector when the session's information matrix
/// is singular (no ranking possible). Evaluates every segment's Jacobian once, on
/// `threads` threads.
std::vector<double> SegmentInformationShares(const RobotSeries& data,
                                             const RobotStructure& structure, std::size_t seg,
                                             const std::vector<std::array<double, 4>>& states,
                                             const ParamVector& theta, const ParamMask& fixed,
                                             double noise_sigma, int substeps, int threads);

/// The segments a fit uses given their shares (empty: unranked, all informative), the
/// threshold and the cap; fills `use` (counts; the caller adds seconds). Ascending indices.
std::vector<std::size_t> SelectSegments(const std::vector<double>& shares, std::size_t count,
                                        double min_information, std::size_t max_segments,
                                        SegmentUse* use);

/// Ceres' (glog's) own log: on stderr when `verbose`, silenced otherwise (fhc-fit -v).
void SetSolverLogging(bool verbose);

/// Fit θ starting from `initial` (the equation-error result), with the `fixed` parameters
/// held at their `initial` values. `noise_sigma` [rad] is σ_q of the angle sensors.
OutputErrorResult FitOutputError(const RobotSeries& data, const RobotStructure& structure,
                                 const ParamVector& initial, const ParamMask& fixed,
                                 double noise_sigma, const OutputErrorOptions& options = {});

}  // namespace fhc::ident
