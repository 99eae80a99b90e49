#include "fhc/ident/arm_fit.h"

#include <ceres/ceres.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "estimate_yaml.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/number_format.h"
#include "fhc/core/status.h"
#include "fhc/experiment/session_config.h"
#include "fhc/ident/data.h"
#include "fhc/ident/filter.h"
#include "fhc/ident/plant_file.h"
#include "fhc/model/scara.h"
#include "fhc/session/session.h"

namespace fhc::ident {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

const std::array<ArmParamInfo, kNumArmParams>& ArmParamTable() {
  // Bounds: physical (non-negative) and wide of any adult arm (a 100 kg adult's p1 is ~0.2).
  static const std::array<ArmParamInfo, kNumArmParams> table = {{
      {"p1", "kg*m^2", "arm base inertia p1 = m_u*lc_u^2 + I_u + m_f*l_u^2", 1e-5, 2.0},
      {"p2", "kg*m^2", "arm base inertia p2 = m_f*lc_f^2 + I_f", 1e-5, 2.0},
      {"p3", "kg*m^2", "arm base inertia p3 = m_f*l_u*lc_f", 1e-5, 2.0},
      {"kappa_s", "N*m/rad", "shoulder torsion stiffness", 0.0, 100.0},
      {"kappa_e", "N*m/rad", "elbow torsion stiffness", 0.0, 100.0},
      {"rest_s", "rad", "shoulder rest angle (spring relaxed)", -kPi, kPi},
      {"rest_e", "rad", "elbow rest angle (spring relaxed)", -kPi, kPi},
      {"beta_s", "N*m*s/rad", "shoulder joint damping", 0.0, 20.0},
      {"beta_e", "N*m*s/rad", "elbow joint damping", 0.0, 20.0},
      {"k1", "N/m", "forearm cuff (robot 1) tissue stiffness", 10.0, 1e6},
      {"k2", "N/m", "upper-arm cuff (robot 2) tissue stiffness", 10.0, 1e6},
      {"d1", "N*s/m", "forearm cuff tissue damping", 0.0, 1e4},
      {"d2", "N*s/m", "upper-arm cuff tissue damping", 0.0, 1e4},
  }};
  return table;
}

ArmVector ArmVectorOf(const model::ArmParams& arm) {
  const model::ScaraInertia in = model::ArmInertia(arm);
  ArmVector p{};
  p[kArmP1] = in.p1;
  p[kArmP2] = in.p2;
  p[kArmP3] = in.p3;
  p[kArmKappaS] = arm.joint_stiffness(0);
  p[kArmKappaE] = arm.joint_stiffness(1);
  p[kArmRestS] = arm.joint_rest(0);
  p[kArmRestE] = arm.joint_rest(1);
  p[kArmBetaS] = arm.joint_damping(0);
  p[kArmBetaE] = arm.joint_damping(1);
  p[kArmK1] = arm.tissue_stiffness[model::kForearmCuff];
  p[kArmK2] = arm.tissue_stiffness[model::kUpperArmCuff];
  p[kArmD1] = arm.tissue_damping[model::kForearmCuff];
  p[kArmD2] = arm.tissue_damping[model::kUpperArmCuff];
  return p;
}

const std::array<ArmCoordinateInfo, 3>& ArmInertiaCoordinateTable() {
  // ρ < 1 strictly: at ρ = 1 the mass matrix is singular with the elbow straight; an adult's
  // arm has ρ ≈ 0.8 (rig_defaults.cpp: 0.77), p1/p2 ≈ 2–5.
  static const std::array<ArmCoordinateInfo, 3> table = {{
      {"p1/p2", "1", 0.05, 50.0},
      {"p2", "kg*m^2", 1e-5, 2.0},
      {"rho", "1", 1e-3, 0.995},
  }};
  return table;
}

ArmVector ArmFitCoordinates(const ArmVector& physical) {
  ArmVector u = physical;
  u[kArmP1] = physical[kArmP1] / physical[kArmP2];
  u[kArmP2] = physical[kArmP2];
  u[kArmP3] = physical[kArmP3] / std::sqrt(physical[kArmP1] * physical[kArmP2]);
  return u;
}

ArmSeries MakeArmSeries(std::span<const session::TickRecord> records, const model::RigParams& rig,
                        const std::array<model::RobotModel, 2>& models, bool with_truth,
                        const LoadTorqueOptions& options) {
  ArmSeries out;
  for (int r = 0; r < 2; ++r) {
    const RobotSeries series = ToDaqVolts(ExtractRobotSeries(records, r, false), rig.robot[r]);
    const std::vector<model::Vector2> tau = EstimateLoadTorque(series, models[r], options);
    const std::size_t n = series.size();
    const double h = series.period;
    out.period = h;
    out.t0 = series.t0;
    // The kinematics of EstimateLoadTorque's midpoints: the same filter, the same differences.
    std::array<std::vector<double>, 2> f;
    for (int j = 0; j < 2; ++j) {
      std::vector<double> q(n);
      for (std::size_t k = 0; k < n; ++k) q[k] = series.q[k](j);
      f[j] = ZeroPhaseLowPass(q, options.cutoff, 1.0 / h);
    }
    const model::ScaraGeometry& g = rig.robot[r].geometry;
    out.x[r].resize(n);
    out.v[r].resize(n);
    out.force[r].resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t a = std::min(std::max<std::size_t>(k, 1), n - 3);
      const model::Vector2 q(0.5 * (f[0][a] + f[0][a + 1]), 0.5 * (f[1][a] + f[1][a + 1]));
      const model::Vector2 qd((f[0][a + 1] - f[0][a]) / h, (f[1][a + 1] - f[1][a]) / h);
      const model::Matrix2 jac = model::Jacobian(g, q);
      const double det = jac.determinant();
      if (!(std::abs(det) > 1e-6)) {
        throw Error(ExitCode::kDataError,
                    "robot " + std::to_string(r + 1) + " at its singularity at t = " +
                        FormatShortest(series.t0 + h * static_cast<double>(k)) +
                        " s: the cuff force cannot be estimated from its joint torques");
      }
      out.x[r][k] = model::ForwardKinematics(g, q);
      out.v[r][k] = jac * qd;
      // τ_load = Jᵀ·F  →  F = J^{-T}·τ_load.
      out.force[r][k] = jac.transpose().partialPivLu().solve(tau[k]);
    }
  }
  if (with_truth) {
    out.arm_q_true.resize(records.size());
    for (std::size_t k = 0; k < records.size(); ++k) {
      out.arm_q_true[k] = model::Vector2(records[k].truth.arm_q[0], records[k].truth.arm_q[1]);
    }
  }
  return out;
}

namespace {

// The arm's dynamics from the fit's coordinates (ArmFitCoordinates).
template <typename T>
ArmDynamicsT<T> UnpackFit(const T* u) {
  const std::array<T, kNumArmParams> p = ArmPhysicalFromCoordinates(u);
  return UnpackArm(p.data());
}

// The arm posture whose cuffs are c1 (forearm) and c2 (upper arm): θs from the upper-arm cuff's
// direction from the shoulder, θe from the forearm cuff's direction from the elbow.
model::Vector2 AnglesFromCuffs(const model::ArmParams& g, const model::Vector2& c1,
                               const model::Vector2& c2) {
  const model::Vector2 d2 = c2 - g.shoulder;
  const double ts = std::atan2(d2.y(), d2.x());
  const model::Vector2 elbow =
      g.shoulder + g.upper_arm_length * model::Vector2(std::cos(ts), std::sin(ts));
  const model::Vector2 d1 = c1 - elbow;
  double te = std::atan2(d1.y(), d1.x()) - ts;
  te = std::remainder(te, 2.0 * kPi);
  return {ts, te};
}

// θ at sample k with the tissue stiffness k: c_i = x_i + F_i/k_i (F_i = −k_i·(x_i − c_i) at
// rest of the tissue damper).
model::Vector2 AnglesAt(const ArmSeries& d, const model::ArmParams& g, std::size_t k,
                        const ArmVector& p) {
  const model::Vector2 c1 = d.x[0][k] + d.force[0][k] / p[kArmK1];
  const model::Vector2 c2 = d.x[1][k] + d.force[1][k] / p[kArmK2];
  return AnglesFromCuffs(g, c1, c2);
}

Eigen::Vector4d StateAt(const ArmSeries& d, const model::ArmParams& g, std::size_t k,
                        const ArmVector& p) {
  const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(d.size() - 1, k + 1);
  const model::Vector2 th = AnglesAt(d, g, k, p);
  const model::Vector2 rate =
      (AnglesAt(d, g, b, p) - AnglesAt(d, g, a, p)) / (d.period * static_cast<double>(b - a));
  Eigen::Vector4d s;
  s << th, rate;
  return s;
}

// The joint loading at time t: κ and τ_add of the parameters, with every event up to t
// applied with its value (ev[e]).
template <typename T>
void LoadingAt(const std::vector<model::LoadEvent>& events, const ArmDynamicsT<T>& a,
               const T* const* ev, double t, model::Vec2<T>& kappa, model::Vec2<T>& tau) {
  kappa = a.kappa;
  tau = model::Vec2<T>(T(0), T(0));
  for (std::size_t e = 0; e < events.size(); ++e) {
    if (events[e].time > t) break;
    const int j = static_cast<int>(events[e].joint);
    if (events[e].kind == model::LoadEventKind::kStiffness) {
      kappa(j) = ev[e][0];
    } else {
      tau(j) = ev[e][0];
    }
  }
}

// RK4 over the data from sample `k` (state s) for one step of `step` samples.
template <typename T>
Eigen::Matrix<T, 4, 1> Rk4Step(const ArmSeries& d, const model::ArmParams& g,
                               const std::vector<model::LoadEvent>& events,
                               const ArmDynamicsT<T>& a, const T* const* ev, std::size_t k,
                               int step, const Eigen::Matrix<T, 4, 1>& s) {
  const double h = d.period * step;
  auto rate = [&](std::size_t i, const Eigen::Matrix<T, 4, 1>& x) {
    model::Vec2<T> kappa, tau;
    LoadingAt(events, a, ev, d.TimeOf(i), kappa, tau);
    return ArmStateRate(g, a, kappa, tau, x, {d.x[0][i], d.x[1][i]}, {d.v[0][i], d.v[1][i]});
  };
  const std::size_t mid = k + static_cast<std::size_t>(step / 2), end = k + step;
  const Eigen::Matrix<T, 4, 1> k1 = rate(k, s);
  const Eigen::Matrix<T, 4, 1> k2 = rate(mid, Eigen::Matrix<T, 4, 1>(s + T(0.5 * h) * k1));
  const Eigen::Matrix<T, 4, 1> k3 = rate(mid, Eigen::Matrix<T, 4, 1>(s + T(0.5 * h) * k2));
  const Eigen::Matrix<T, 4, 1> k4 = rate(end, Eigen::Matrix<T, 4, 1>(s + T(h) * k3));
  return s + T(h / 6.0) * (k1 + T(2) * k2 + T(2) * k3 + k4);
}

// One shooting segment: from its own initial state (the last parameter block) the arm is
// integrated over `steps` RK4 steps; residual = predicted − estimated cuff forces [N] at the
// steps listed. Blocks: the arm parameters (kNumArmParams), one block of 1 per load event,
// the state (4).
struct ArmSegmentError {
  const ArmSeries* data;
  const model::ArmParams* geometry;
  const std::vector<model::LoadEvent>* events;
  std::size_t begin;
  int steps;
  int step_ticks;
  std::vector<int> residual_steps;

  template <typename T>
  bool operator()(T const* const* blocks, T* residuals) const {
    const ArmDynamicsT<T> a = UnpackFit(blocks[0]);
    const T* const* ev = blocks + 1;
    const T* st = blocks[1 + events->size()];
    Eigen::Matrix<T, 4, 1> s(st[0], st[1], st[2], st[3]);
    std::size_t next = 0;
    for (int n = 0;; ++n) {
      const std::size_t k = begin + static_cast<std::size_t>(n * step_ticks);
      if (next < residual_steps.size() && residual_steps[next] == n) {
        const model::ArmTrig<T> trig = model::ComputeArmTrig(model::Vec2<T>(s(0), s(1)));
        const auto f =
            ArmCuffForces(*geometry, a, trig, model::Vec2<T>(s(2), s(3)),
                          {data->x[0][k], data->x[1][k]}, {data->v[0][k], data->v[1][k]});
        T* r = residuals + 4 * next;
        for (int i = 0; i < 2; ++i) {
          r[2 * i] = f[i](0) - T(data->force[i][k](0));
          r[2 * i + 1] = f[i](1) - T(data->force[i][k](1));
        }
        ++next;
      }
      if (n == steps) break;
      s = Rk4Step(*data, *geometry, *events, a, ev, k, step_ticks, s);
    }
    return true;
  }
};

// A residual at sample k is kept unless within `guard` of a load event.
bool NearEvent(const ArmSeries& d, std::size_t k, const std::vector<model::LoadEvent>& events,
               double guard) {
  const double t = d.TimeOf(k);
  return std::any_of(events.begin(), events.end(),
                     [&](const model::LoadEvent& e) { return std::abs(t - e.time) < guard; });
}

struct Segment {
  std::size_t begin;
  int steps;
  std::vector<int> residual_steps;
  Eigen::Vector4d state;
};

struct Solved {
  double cost = 0.0;
  int residuals = 0;
  int iterations = 0;
  bool converged = false;
  bool covariance_ok = false;
  ArmVector sigma{};
  std::vector<double> event_sigma;
  Eigen::MatrixXd correlation;  // over the free parameters, in `free_index` order
  Eigen::MatrixXd covariance;   // the same order
  std::vector<int> free_index;  // 0..12 arm parameters, 13+e events
};

// σ and correlations of the free parameters after a solve: the inverse of the information
// of the whole Jacobian (segment states included, so their elimination is accounted for),
// column-scaled, a direction below 1e-13 of the largest eigenvalue left undetermined (σ = ∞),
// scaled by the residual variance. Leaves σ at ∞ and covariance_ok false when the solver
// failed or the Jacobian cannot be evaluated.
void EstimateCovariance(ceres::Problem& problem, const ArmFitOptions& o, bool solver_failed,
                        bool all_fixed, const std::vector<char>& event_free, ArmVector& theta,
                        std::vector<double>& ev, std::vector<Segment>& segments, Solved& out) {
  const std::size_t ne = ev.size();
  // Information: J of every block (tangent columns: the free parameters, then the states).
  ceres::Problem::EvaluateOptions eo;
  // Only the blocks that vary: Evaluate holds the others constant, without columns.
  if (!all_fixed) eo.parameter_blocks.push_back(theta.data());
  for (std::size_t e = 0; e < ne; ++e) {
    if (event_free[e]) eo.parameter_blocks.push_back(&ev[e]);
  }
  for (Segment& s : segments) eo.parameter_blocks.push_back(s.state.data());
  eo.num_threads = o.threads;
  ceres::CRSMatrix crs;
  double cost = 0.0;
  out.sigma.fill(kInf);
  out.event_sigma.assign(ne, kInf);
  if (solver_failed || !problem.Evaluate(eo, &cost, nullptr, nullptr, &crs)) {
    return;
  }
  const int m = crs.num_rows, n = crs.num_cols;
  const int nf = static_cast<int>(out.free_index.size());
  if (n != nf + 4 * static_cast<int>(segments.size()) || m <= n) return;
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(m, n);
  for (int r = 0; r < m; ++r) {
    for (int i = crs.rows[r]; i < crs.rows[r + 1]; ++i) jac(r, crs.cols[i]) = crs.values[i];
  }
  // Column scaling keeps the information's eigenvalues comparable (k ~ 1e3, p ~ 1e-2).
  Eigen::VectorXd scale = jac.colwise().norm().transpose();
  for (int c = 0; c < n; ++c) scale(c) = scale(c) > 0.0 ? scale(c) : 1.0;
  const Eigen::MatrixXd js = jac * scale.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd info = js.transpose() * js;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(info);
  if (eig.info() != Eigen::Success) return;
  const double lmax = eig.eigenvalues().maxCoeff();
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(n);
  std::vector<char> undetermined(n, 0);
  for (int i = 0; i < n; ++i) {
    const double l = eig.eigenvalues()(i);
    if (l > 1e-13 * lmax) {
      inv(i) = 1.0 / l;
    } else {
      for (int c = 0; c < n; ++c) {
        if (std::abs(eig.eigenvectors()(c, i)) > 0.1) undetermined[c] = 1;
      }
    }
  }
  const Eigen::MatrixXd cov_scaled =
      eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  const double s2 = 2.0 * cost / static_cast<double>(m - n);  // cost = ½·Σr²
  Eigen::MatrixXd cov =
      scale.cwiseInverse().asDiagonal() * cov_scaled * scale.cwiseInverse().asDiagonal() * s2;
  out.correlation = Eigen::MatrixXd::Identity(nf, nf);
  out.covariance = cov.topLeftCorner(nf, nf);
  for (int a = 0; a < nf; ++a) {
    const double sa = undetermined[a] ? kInf : std::sqrt(std::max(0.0, cov(a, a)));
    const int p = out.free_index[a];
    if (p < kNumArmParams) {
      out.sigma[p] = sa;
    } else {
      out.event_sigma[p - kNumArmParams] = sa;
    }
    for (int b = 0; b < nf; ++b) {
      if (a != b && cov(a, a) > 0 && cov(b, b) > 0)
        out.correlation(a, b) = cov(a, b) / std::sqrt(cov(a, a) * cov(b, b));
    }
  }
  out.covariance_ok = true;
}

// One output-error solve of the free parameters from `theta`, `ev`, the segments' states;
// then σ from the Schur-reduced information (the full inverse's parameter block).
Solved Solve(const ArmSeries& d, const model::ArmParams& g,
             const std::vector<model::LoadEvent>& events, const ArmFitOptions& o,
             const std::array<bool, kNumArmParams>& free, const std::vector<char>& event_free,
             ArmVector& theta, std::vector<double>& ev, std::vector<Segment>& segments) {
  ceres::Problem::Options po;
  ceres::Problem problem(po);
  const std::size_t ne = events.size();
  std::vector<double*> order;
  order.push_back(theta.data());
  for (std::size_t e = 0; e < ne; ++e) order.push_back(&ev[e]);
  Solved out;
  for (Segment& s : segments) {
    auto* functor =
        new ArmSegmentError{&d, &g, &events, s.begin, s.steps, o.step_ticks, s.residual_steps};
    auto* cost = new ceres::DynamicAutoDiffCostFunction<ArmSegmentError, 8>(functor);
    cost->AddParameterBlock(kNumArmParams);
    for (std::size_t e = 0; e < ne; ++e) cost->AddParameterBlock(1);
    cost->AddParameterBlock(4);
    cost->SetNumResiduals(static_cast<int>(4 * s.residual_steps.size()));
    out.residuals += static_cast<int>(4 * s.residual_steps.size());
    std::vector<double*> blocks = order;
    blocks.push_back(s.state.data());
    problem.AddResidualBlock(cost, nullptr, blocks);
  }
  std::vector<int> fixed;
  for (int p = 0; p < kNumArmParams; ++p) {
    if (!free[p]) {
      fixed.push_back(p);
      continue;
    }
    // theta holds the fit's coordinates: the inertia's are bounded to physical arms.
    const bool inertia = p <= kArmP3;
    problem.SetParameterLowerBound(
        theta.data(), p, inertia ? ArmInertiaCoordinateTable()[p].lower : ArmParamTable()[p].lower);
    problem.SetParameterUpperBound(
        theta.data(), p, inertia ? ArmInertiaCoordinateTable()[p].upper : ArmParamTable()[p].upper);
    out.free_index.push_back(p);
  }
  if (static_cast<int>(fixed.size()) == kNumArmParams) {
    problem.SetParameterBlockConstant(theta.data());
  } else if (!fixed.empty()) {
    problem.SetManifold(theta.data(), new ceres::SubsetManifold(kNumArmParams, fixed));
  }
  for (std::size_t e = 0; e < ne; ++e) {
    if (!event_free[e]) {
      problem.SetParameterBlockConstant(&ev[e]);
    } else {
      out.free_index.push_back(kNumArmParams + static_cast<int>(e));
    }
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = o.threads;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-10;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.max_num_line_search_step_size_iterations = 0;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;

  EstimateCovariance(problem, o, summary.termination_type == ceres::FAILURE,
                     static_cast<int>(fixed.size()) == kNumArmParams, event_free, theta, ev,
                     segments, out);
  return out;
}

// Free run over the whole session from the posture the cuffs give at its start: the
// predicted forces and angles every `stride` samples from the first settled one.
std::vector<ArmFitResult::Trace> FreeRun(const ArmSeries& d, const model::ArmParams& g,
                                         const std::vector<model::LoadEvent>& events,
                                         const ArmVector& theta, const std::vector<double>& ev,
                                         const ArmFitOptions& o) {
  const ArmDynamicsT<double> a = UnpackFit(theta.data());
  std::vector<const double*> evp;
  for (const double& v : ev) evp.push_back(&v);
  Eigen::Vector4d s = StateAt(d, g, 0, theta);
  std::vector<ArmFitResult::Trace> out;
  const auto step = static_cast<std::size_t>(o.step_ticks);
  const auto stride = static_cast<std::size_t>(o.residual_ticks);
  for (std::size_t k = 0; k + step < d.size(); k += step) {
    // A diverged free run (an arm far from the forces: wrong plant) ends the trace there;
    // the held-out comparison then has no samples and the gate says the fit failed.
    if (!s.allFinite()) break;
    if (k % stride == 0) {
      const model::ArmTrig<double> trig = model::ComputeArmTrig(model::Vector2(s(0), s(1)));
      const auto f = ArmCuffForces(g, a, trig, model::Vector2(s(2), s(3)), {d.x[0][k], d.x[1][k]},
                                   {d.v[0][k], d.v[1][k]});
      ArmFitResult::Trace tr;
      tr.t = d.TimeOf(k);
      tr.measured = {d.force[0][k](0), d.force[0][k](1), d.force[1][k](0), d.force[1][k](1)};
      tr.predicted = {f[0](0), f[0](1), f[1](0), f[1](1)};
      tr.theta = {s(0), s(1)};
      const double nan = std::numeric_limits<double>::quiet_NaN();
      tr.theta_true = d.arm_q_true.empty()
                          ? std::array<double, 2>{nan, nan}
                          : std::array<double, 2>{d.arm_q_true[k](0), d.arm_q_true[k](1)};
      out.push_back(tr);
    }
    s = Rk4Step(d, g, events, a, evp.data(), k, o.step_ticks, s);
  }
  return out;
}

}  // namespace

namespace {

// How FitArm cuts the session: shooting segments of `segment_ticks` over [0, train_end), the
// rest held out.
struct ArmFitSpan {
  std::size_t segment_ticks = 0;
  std::size_t train_end = 0;
};

// Throws kSoftware on options the integrator cannot use, kDataError on a session too short
// for two segments and a held-out part.
ArmFitSpan SplitSession(const ArmSeries& d, const ArmFitOptions& o) {
  if (o.step_ticks < 2 || o.step_ticks % 2 != 0 || o.residual_ticks % o.step_ticks != 0) {
    throw Error(ExitCode::kSoftware, "arm fit: step_ticks must be even and divide residual_ticks");
  }
  const std::size_t n = d.size();
  ArmFitSpan span;
  span.segment_ticks =
      static_cast<std::size_t>(std::round(o.segment_seconds / d.period / o.step_ticks)) *
      o.step_ticks;
  span.train_end = static_cast<std::size_t>(static_cast<double>(n) * (1.0 - o.validation_fraction));
  if (span.segment_ticks == 0 || span.train_end < 2 * span.segment_ticks ||
      n - span.train_end < span.segment_ticks) {
    throw Error(ExitCode::kDataError,
                "arm fit: the session (" + FormatShortest(d.period * static_cast<double>(n)) +
                    " s) is too short for two " + FormatShortest(o.segment_seconds) +
                    " s segments and a held-out part");
  }
  return span;
}

// The start, independent of the prior's values: a generic soft arm (the prior's inertia,
// which the fit frees like the rest), resting at the mean posture of the training part.
ArmVector GenericStart(const ArmSeries& d, const model::ArmParams& geometry, const ArmVector& prior,
                       std::size_t train_end) {
  ArmVector theta = prior;
  theta[kArmKappaS] = theta[kArmKappaE] = 1.0;
  theta[kArmBetaS] = theta[kArmBetaE] = 0.1;
  theta[kArmK1] = theta[kArmK2] = 1000.0;
  theta[kArmD1] = theta[kArmD2] = 10.0;
  model::Vector2 mean = model::Vector2::Zero();
  for (std::size_t k = 0; k < train_end; ++k) mean += AnglesAt(d, geometry, k, theta);
  mean /= static_cast<double>(train_end);
  theta[kArmRestS] = mean(0);
  theta[kArmRestE] = mean(1);
  return theta;
}

// Every load event starts as "no change": stiffness 1 N·m/rad, added torque 0.
std::vector<double> GenericEventStart(const std::vector<model::LoadEvent>& events) {
  std::vector<double> ev(events.size(), 0.0);
  for (std::size_t e = 0; e < events.size(); ++e) {
    ev[e] = events[e].kind == model::LoadEventKind::kStiffness ? 1.0 : 0.0;
  }
  return ev;
}

// The shooting segments over the training part, each with its residual steps (every
// residual_ticks, none near a load event) and its start state from the cuffs under `theta`;
// a segment with fewer than 3 residual steps is left out.
std::vector<Segment> MakeSegments(const ArmSeries& d, const model::ArmParams& geometry,
                                  const std::vector<model::LoadEvent>& events,
                                  const ArmFitOptions& o, const ArmFitSpan& span,
                                  const ArmVector& theta) {
  std::vector<Segment> segments;
  const std::size_t stride = static_cast<std::size_t>(o.residual_ticks);
  for (std::size_t b = 0; b + span.segment_ticks <= span.train_end; b += span.segment_ticks) {
    Segment s;
    s.begin = b;
    s.steps = static_cast<int>(span.segment_ticks / o.step_ticks);
    for (int i = 0; i <= s.steps; ++i) {
      const std::size_t k = b + static_cast<std::size_t>(i * o.step_ticks);
      if (k % stride == 0 && !NearEvent(d, k, events, o.event_guard)) s.residual_steps.push_back(i);
    }
    s.state = StateAt(d, geometry, b, theta);
    if (s.residual_steps.size() >= 3) segments.push_back(std::move(s));
  }
  return segments;
}

// The last solve of FitUntilDetermined and what was free in it.
struct DeterminedFit {
  Solved solved;
  std::array<bool, kNumArmParams> free{};
  std::vector<char> event_free;
};

// Of the solve's free parameters (indices as Solved::free_index), those the data do not
// determine (σ above max_relative_sigma of the value): all beyond 100 % at once, otherwise
// the worst one; none when every free parameter is determined.
std::vector<int> UndeterminedToFix(const Solved& solved, const ArmVector& theta,
                                   const std::vector<double>& ev, const ArmFitOptions& o) {
  double worst = 0.0;
  int worst_index = -1;
  std::vector<int> hopeless;
  for (int idx : solved.free_index) {
    const bool is_event = idx >= kNumArmParams;
    const double value = is_event ? ev[idx - kNumArmParams] : theta[idx];
    const double sigma = is_event ? solved.event_sigma[idx - kNumArmParams] : solved.sigma[idx];
    const double rel = std::abs(value) > 0.0 ? sigma / std::abs(value) : kInf;
    if (rel > o.max_relative_sigma) {
      if (rel > 1.0) hopeless.push_back(idx);
      if (rel > worst) {
        worst = rel;
        worst_index = idx;
      }
    }
  }
  if (worst_index < 0) return {};
  if (hopeless.empty()) hopeless.push_back(worst_index);
  return hopeless;
}

// Fit everything free, then fix at the prior what the data do not determine
// (UndeterminedToFix) and fit again, until every free parameter is determined (or the
// covariance fails). theta, ev and the segments' states end at the last solve's values.
DeterminedFit FitUntilDetermined(const ArmSeries& d, const model::ArmParams& geometry,
                                 const std::vector<model::LoadEvent>& events,
                                 const ArmFitOptions& o, const ArmVector& prior, ArmVector& theta,
                                 std::vector<double>& ev, std::vector<Segment>& segments) {
  DeterminedFit fit;
  fit.free.fill(true);
  fit.event_free.assign(events.size(), 1);
  for (int round = 0; round <= kNumArmParams + static_cast<int>(events.size()); ++round) {
    fit.solved = Solve(d, geometry, events, o, fit.free, fit.event_free, theta, ev, segments);
    if (!fit.solved.covariance_ok) break;
    const std::vector<int> fix = UndeterminedToFix(fit.solved, theta, ev, o);
    if (fix.empty()) break;
    // (The inertia's coordinates keep every combination physical: fixing one at its
    // prior leaves the others where they are.)
    for (int idx : fix) {
      if (idx >= kNumArmParams) {
        fit.event_free[idx - kNumArmParams] = 0;
        ev[idx - kNumArmParams] = events[idx - kNumArmParams].value;
      } else {
        fit.free[idx] = false;
        theta[idx] = prior[idx];
      }
    }
  }
  return fit;
}

// Each arm parameter (or inertia coordinate) the final fit holds at its prior, released alone
// beside the final fit's free ones and refitted from the final values: its estimate and σ
// there. (The rounds' own estimates are no measure: with everything free, the weakly
// determined parameters wander to their bounds.)
std::vector<ArmFitResult::FixedCheck> ReleaseEachFixed(
    const ArmSeries& d, const model::ArmParams& geometry,
    const std::vector<model::LoadEvent>& events, const ArmFitOptions& o, const ArmVector& prior,
    const DeterminedFit& fit, const ArmVector& theta, const std::vector<double>& ev,
    const std::vector<Segment>& segments) {
  std::vector<ArmFitResult::FixedCheck> out;
  if (!fit.solved.covariance_ok) return out;
  for (int p = 0; p < kNumArmParams; ++p) {
    if (fit.free[p]) continue;
    std::array<bool, kNumArmParams> free = fit.free;
    free[p] = true;
    ArmVector th = theta;
    std::vector<double> e = ev;
    std::vector<Segment> seg = segments;
    ArmFitOptions oo = o;
    oo.max_iterations = std::min(o.max_iterations, 30);
    const Solved solved = Solve(d, geometry, events, oo, free, fit.event_free, th, e, seg);
    const double lower =
        p <= kArmP3 ? ArmInertiaCoordinateTable()[p].lower : ArmParamTable()[p].lower;
    const double upper =
        p <= kArmP3 ? ArmInertiaCoordinateTable()[p].upper : ArmParamTable()[p].upper;
    const double tol = 1e-6 * std::max(1.0, std::abs(upper - lower));
    ArmFitResult::FixedCheck c;
    c.name = p <= kArmP3 ? ArmInertiaCoordinateTable()[p].name : ArmParamTable()[p].name;
    c.free_estimate = th[p];
    c.free_sigma = solved.covariance_ok ? solved.sigma[p] : kInf;
    c.prior = prior[p];
    c.at_bound = th[p] - lower < tol || upper - th[p] < tol;
    for (int q = 0; q < kNumArmParams; ++q) {
      if (!fit.free[q] || !(fit.solved.sigma[q] > 0.0)) continue;
      const double shift = std::abs(th[q] - theta[q]) / fit.solved.sigma[q];
      if (!(shift <= c.identified_shift_sigma)) {  // NaN counts as the largest
        c.identified_shift_sigma = std::isfinite(shift) ? shift : kInf;
        c.shifted = q <= kArmP3 ? ArmInertiaCoordinateTable()[q].name : ArmParamTable()[q].name;
      }
    }
    out.push_back(c);
  }
  return out;
}

// r's estimates (physical; theta holds the fit's coordinates), σ (0 where fixed; p1..p3 by
// the delta method from the coordinates' covariance), bound flags, load events and solver
// figures from the final fit.
void StoreEstimates(const DeterminedFit& fit, const ArmVector& theta, const std::vector<double>& ev,
                    const std::vector<model::LoadEvent>& events, ArmFitResult& r) {
  const Solved& solved = fit.solved;
  r.estimate = ArmPhysical(theta);
  r.identified = fit.free;
  r.sigma = solved.sigma;
  r.iterations = solved.iterations;
  r.converged = solved.converged;
  r.covariance_ok = solved.covariance_ok;
  r.residuals = solved.residuals;
  r.residual_rms = std::sqrt(2.0 * solved.cost / std::max(1, solved.residuals));
  for (int p = kArmKappaS; p < kNumArmParams; ++p) {
    if (!fit.free[p]) r.sigma[p] = 0.0;
    const ArmParamInfo& info = ArmParamTable()[p];
    const double tol = 1e-6 * std::max(1.0, std::abs(info.upper - info.lower));
    r.at_bound[p] = fit.free[p] && (theta[p] - info.lower < tol || info.upper - theta[p] < tol);
  }
  // The inertia: its coordinates u (covariance over the free ones), then p = P(u) with
  // Σ_p = J·Σ_u·Jᵀ, J = ∂p/∂u at the estimate.
  Eigen::Matrix3d cov_u = Eigen::Matrix3d::Zero();
  const int nf = static_cast<int>(solved.free_index.size());
  const bool have_cov = solved.covariance.rows() == nf && nf > 0;
  for (int a = 0; a < nf && have_cov; ++a) {
    for (int b = 0; b < nf; ++b) {
      const int pa = solved.free_index[a], pb = solved.free_index[b];
      if (pa <= kArmP3 && pb <= kArmP3) cov_u(pa, pb) = solved.covariance(a, b);
    }
  }
  const double u1 = theta[kArmP1], u2 = theta[kArmP2], u3 = theta[kArmP3];
  Eigen::Matrix3d jac;
  jac << u2, u1, 0.0,  //
      0.0, 1.0, 0.0,   //
      0.5 * u3 * u2 / std::sqrt(u1), u3 * std::sqrt(u1), u2 * std::sqrt(u1);
  const Eigen::Matrix3d cov_p = jac * cov_u * jac.transpose();
  // Which coordinates each of p1, p2, p3 depends on.
  const std::array<std::array<bool, 3>, 3> depends = {
      {{true, true, false}, {false, true, false}, {true, true, true}}};
  for (int i = 0; i < 3; ++i) {
    const ArmCoordinateInfo& info = ArmInertiaCoordinateTable()[i];
    r.coordinates[i] = theta[i];
    r.coordinates_free[i] = fit.free[i];
    r.coordinates_sigma[i] = fit.free[i] ? solved.sigma[i] : 0.0;
    const double tol = 1e-6 * std::max(1.0, std::abs(info.upper - info.lower));
    r.coordinates_at_bound[i] =
        fit.free[i] && (theta[i] - info.lower < tol || info.upper - theta[i] < tol);
    bool all = true, any = false;
    for (int c = 0; c < 3; ++c) {
      if (!depends[i][c]) continue;
      all = all && fit.free[c];
      any = any || fit.free[c];
    }
    r.identified[i] = all;
    r.inertia_scaled[i] = any && !all;
    r.at_bound[i] = false;
    const bool undetermined = have_cov ? false : any;
    r.sigma[i] = undetermined ? kInf : std::sqrt(std::max(0.0, cov_p(i, i)));
    // A free coordinate the covariance left undetermined (σ = ∞) stays so.
    for (int c = 0; c < 3; ++c) {
      if (depends[i][c] && fit.free[c] && !std::isfinite(solved.sigma[c])) r.sigma[i] = kInf;
    }
  }
  r.coordinates_covariance = cov_u;
  for (std::size_t e = 0; e < events.size(); ++e) {
    ArmEventFit f;
    f.event = events[e];
    f.estimate = ev[e];
    f.identified = fit.event_free[e] != 0;
    f.sigma = f.identified ? solved.event_sigma[e] : 0.0;
    r.events.push_back(f);
  }
}

// r.max_abs_correlation over the free parameters, and r.correlations: the pairs beyond 0.9.
void StoreCorrelations(const Solved& solved, ArmFitResult& r) {
  const int nf = static_cast<int>(solved.free_index.size());
  if (solved.correlation.rows() != nf) return;
  auto name_of = [&](int idx) {
    if (idx <= kArmP3) return std::string(ArmInertiaCoordinateTable()[idx].name);
    return idx < kNumArmParams ? std::string(ArmParamTable()[idx].name)
                               : "event" + std::to_string(idx - kNumArmParams + 1);
  };
  for (int a = 0; a < nf; ++a) {
    for (int b = a + 1; b < nf; ++b) {
      const double c = solved.correlation(a, b);
      r.max_abs_correlation = std::max(r.max_abs_correlation, std::abs(c));
      if (std::abs(c) > 0.9) {
        char line[96];
        std::snprintf(line, sizeof line, "%s/%s r = %.3f", name_of(solved.free_index[a]).c_str(),
                      name_of(solved.free_index[b]).c_str(), c);
        r.correlations.push_back(line);
      }
    }
  }
}

// Held-out validation: r.trace, the free run of the fitted arm over the whole session, and
// its RMS against the estimated forces on the last part (never fitted), away from load
// events; needs r's spans and residual RMS.
void ValidateHeldOut(const ArmSeries& d, const model::ArmParams& geometry,
                     const std::vector<model::LoadEvent>& events, const ArmVector& theta,
                     const std::vector<double>& ev, const ArmFitOptions& o, ArmFitResult& r) {
  r.trace = FreeRun(d, geometry, events, theta, ev, o);
  double sum = 0.0, sum_f = 0.0, sum_train = 0.0;
  int count = 0, count_train = 0;
  for (const ArmFitResult::Trace& tr : r.trace) {
    bool near = std::any_of(events.begin(), events.end(), [&](const model::LoadEvent& e) {
      return std::abs(tr.t - e.time) < o.event_guard;
    });
    // The load estimate's last samples repeat their neighbours' differences and the
    // zero-phase filter's padding shows there: the last event_guard of the session is not
    // compared.
    if (near || tr.t > r.held_to - o.event_guard) continue;
    for (int c = 0; c < 4; ++c) {
      if (tr.t >= r.held_from + o.validation_settle) {
        sum += (tr.predicted[c] - tr.measured[c]) * (tr.predicted[c] - tr.measured[c]);
        sum_f += tr.measured[c] * tr.measured[c];
      } else if (tr.t < r.train_to) {
        sum_train += tr.measured[c] * tr.measured[c];
        ++count_train;
      }
    }
    if (tr.t >= r.held_from + o.validation_settle) count += 4;
  }
  r.free_run_rms = count > 0 ? std::sqrt(sum / count) : kInf;
  r.force_rms = count_train > 0 ? std::sqrt(sum_train / count_train) : 0.0;
  r.validation_ratio = r.residual_rms > 0.0 ? r.free_run_rms / r.residual_rms : kInf;
  r.nrmse_percent = sum_f > 0.0 ? 100.0 * std::sqrt(sum / sum_f) : kInf;
}

// The gate (as the robot fit's, gate.h): the reasons the fit r is rejected, none when it is
// accepted. `cost` is the final solve's.
std::vector<std::string> GateProblems(const ArmFitResult& r, double cost, const ArmFitOptions& o) {
  auto fmt = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  std::vector<std::string> problems;
  if (!r.covariance_ok) problems.push_back("the covariance could not be computed");
  if (!r.converged) problems.push_back("the solver did not converge");
  for (int p = 0; p < kNumArmParams; ++p) {
    if (r.at_bound[p]) problems.push_back(std::string(ArmParamTable()[p].name) + " on its bound");
  }
  for (int i = 0; i < 3; ++i) {
    if (r.coordinates_at_bound[i]) {
      problems.push_back(std::string("the inertia coordinate ") +
                         ArmInertiaCoordinateTable()[i].name +
                         " on its bound (rho = p3/sqrt(p1*p2) near 1 is an arm at the edge of "
                         "physical: its mass matrix nearly singular)");
    }
  }
  if (!std::isfinite(cost) || !std::isfinite(r.free_run_rms)) {
    problems.push_back(
        "the fit failed: the arm model's forces are not finite (the estimated "
        "forces are far from any arm: wrong plant?)");
  } else if (!(r.validation_ratio <= o.max_validation_ratio)) {
    problems.push_back("held-out free run " + fmt(r.free_run_rms) + " N RMS is " +
                       fmt(r.validation_ratio) + "x the fit's residual " + fmt(r.residual_rms) +
                       " N (limit " + fmt(o.max_validation_ratio) +
                       "x): the arm model does not predict what it was not fitted to");
  }
  if (std::isfinite(r.free_run_rms) && !(r.nrmse_percent <= o.max_validation_nrmse)) {
    problems.push_back("held-out free run " + fmt(r.free_run_rms) + " N RMS is " +
                       fmt(r.nrmse_percent) + " % of the held-out forces (limit " +
                       fmt(o.max_validation_nrmse) +
                       " %): the arm model does not explain the estimated forces (wrong plant, "
                       "or a load the model lacks)");
  }
  if (r.max_abs_correlation > o.max_correlation) {
    problems.push_back("two parameters correlated beyond |r| = " + fmt(o.max_correlation) + " (" +
                       fmt(r.max_abs_correlation) + ")");
  }
  // M(θ) positive definite at every elbow angle: p1·p2 > p3² (det M = p1·p2 − p3²·cos²θe).
  const ArmVector& theta = r.estimate;
  if (!(theta[kArmP1] * theta[kArmP2] > theta[kArmP3] * theta[kArmP3])) {
    problems.push_back(
        "the inertia is not physical: p1*p2 <= p3^2 (the mass matrix is not "
        "positive definite at every elbow angle)");
  }
  // A parameter fixed at its prior because its σ exceeds the 2 % rule is still measured
  // roughly: when that measurement is far from the prior, the prior does not fit this arm,
  // and everything fitted with it held there absorbs the difference.
  for (const ArmFitResult::FixedCheck& c : r.fixed_checks) {
    // A released estimate on its bound has no Gaussian σ; one the session barely sees
    // (σ above max_prior_check_sigma of its value) says nothing either way.
    if (c.at_bound || !(std::isfinite(c.free_sigma) && c.free_sigma > 0.0) ||
        c.free_sigma > o.max_prior_check_sigma * std::abs(c.free_estimate)) {
      continue;
    }
    const double z = std::abs(c.free_estimate - c.prior) / c.free_sigma;
    if (z > o.max_prior_conflict_sigma && !(c.identified_shift_sigma <= o.max_prior_shift_sigma)) {
      problems.push_back(
          "the prior does not fit this arm: " + c.name + " is not determined to " +
          fmt(100.0 * o.max_relative_sigma) + " % by this session, so it was fixed at its prior " +
          fmt(c.prior) + ", but the data put it at " + fmt(c.free_estimate) + " +- " +
          fmt(c.free_sigma) + " (" + fmt(z) + " sigma from the prior; limit " +
          fmt(o.max_prior_conflict_sigma) + "), and released it moves " + c.shifted + " by " +
          fmt(c.identified_shift_sigma) + " sigma (limit " + fmt(o.max_prior_shift_sigma) +
          "): the parameters fitted with it held there cannot be trusted. Correct the prior "
          "(the config's sim.rig.arm) or record an exercise that moves that joint");
    }
  }
  if (std::none_of(r.identified.begin(), r.identified.end(), [](bool b) { return b; })) {
    problems.push_back("no parameter is identifiable from this session");
  }
  return problems;
}

}  // namespace

namespace {

// The profile of the shooting cost over candidate times of load event `e`, the arm held at
// its fit (`theta`, fit coordinates; the other events' values `ev`): the training part
// within the window ±(load_time_window + one segment) of the event's time is cut into
// segments of their own (initial states free), the event's value free, and a residual every
// residual_ticks with none left out (the same residuals for every candidate, so the costs
// compare). The time enters the model only through the RK4 grid (a step function of time,
// not differentiable), so it is searched: a grid of load_time_step over the window, then the
// RK4 step (step_ticks periods) within one coarse step of the best.
struct ProfilePoint {
  double time, cost;
  int residuals, unknowns;
};

double ProfileCost(const ArmSeries& d, const model::ArmParams& g,
                   std::vector<model::LoadEvent> events, std::size_t e, double time,
                   bool with_event, const ArmFitOptions& o, const ArmVector& theta,
                   std::vector<double> ev, std::size_t from, std::size_t to, int& residuals,
                   int& unknowns) {
  if (with_event) {
    events[e].time = time;
  } else {
    events.erase(events.begin() + static_cast<std::ptrdiff_t>(e));
    ev.erase(ev.begin() + static_cast<std::ptrdiff_t>(e));
  }
  ArmFitOptions oo = o;
  oo.max_iterations = std::min(o.max_iterations, 30);
  const std::size_t seg_ticks =
      static_cast<std::size_t>(std::round(o.segment_seconds / d.period / o.step_ticks)) *
      static_cast<std::size_t>(o.step_ticks);
  std::vector<Segment> segments;
  for (std::size_t b = from; b + seg_ticks <= to; b += seg_ticks) {
    Segment s;
    s.begin = b;
    s.steps = static_cast<int>(seg_ticks / o.step_ticks);
    for (int i = 0; i <= s.steps; ++i) {
      const std::size_t k = b + static_cast<std::size_t>(i * o.step_ticks);
      if (k % static_cast<std::size_t>(o.residual_ticks) == 0) s.residual_steps.push_back(i);
    }
    s.state = StateAt(d, g, b, theta);
    segments.push_back(std::move(s));
  }
  std::array<bool, kNumArmParams> free{};
  std::vector<char> event_free(events.size(), 0);
  if (with_event) event_free[e] = 1;
  ArmVector th = theta;
  const Solved solved = Solve(d, g, events, oo, free, event_free, th, ev, segments);
  residuals = solved.residuals;
  unknowns = 4 * static_cast<int>(segments.size()) + (with_event ? 1 : 0);
  return solved.cost;
}

ArmEventTime EstimateEventTime(const ArmSeries& d, const model::ArmParams& g,
                               const std::vector<model::LoadEvent>& events, std::size_t e,
                               const ArmFitOptions& o, const ArmVector& theta,
                               const std::vector<double>& ev, std::size_t train_end) {
  ArmEventTime out;
  out.estimated = true;
  out.configured = events[e].time;
  out.window = o.load_time_window;
  const double fine = d.period * o.step_ticks;
  // The estimated forces are low-passed at 20 Hz (zero phase): a load step shows from
  // ~50 ms before it, the model's response only after it, so the profile's minimum sits
  // early, by up to the event guard (measured −60…−8 ms on the shipped exercises).
  out.resolution = std::max(fine, o.event_guard);
  out.step = fine;
  // The samples the profile sees: whole segments aligned to residual_ticks.
  const double lo_t = events[e].time - o.load_time_window - o.segment_seconds;
  const double hi_t = events[e].time + o.load_time_window + o.segment_seconds;
  const auto align = static_cast<std::size_t>(o.residual_ticks);
  auto index_of = [&](double t) {
    const double k = std::max(0.0, (t - d.t0) / d.period);
    return std::min(train_end, static_cast<std::size_t>(k) / align * align);
  };
  const std::size_t from = index_of(lo_t), to = index_of(hi_t);
  int m = 0, n = 0;
  auto cost_at = [&](double t) {
    return ProfileCost(d, g, events, e, t, true, o, theta, ev, from, to, m, n);
  };
  std::vector<ProfilePoint> points;
  const double t_lo = std::max(d.TimeOf(from) + 0.1, events[e].time - o.load_time_window);
  const double t_hi = std::min(d.TimeOf(to) - 0.1, events[e].time + o.load_time_window);
  if (!(t_hi > t_lo)) {
    out.note = "the search window lies outside the training part";
    return out;
  }
  for (double t = t_lo; t <= t_hi + 1e-9; t += o.load_time_step) {
    points.push_back({t, cost_at(t), m, n});
  }
  auto best = std::min_element(
      points.begin(), points.end(),
      [](const ProfilePoint& a, const ProfilePoint& b) { return a.cost < b.cost; });
  const double coarse_best = best->time;
  for (double t = coarse_best - o.load_time_step + fine; t < coarse_best + o.load_time_step - 1e-9;
       t += fine) {
    if (std::abs(t - coarse_best) < 1e-12 || t < t_lo || t > t_hi) continue;
    points.push_back({t, cost_at(t), m, n});
  }
  std::sort(points.begin(), points.end(),
            [](const ProfilePoint& a, const ProfilePoint& b) { return a.time < b.time; });
  best = std::min_element(
      points.begin(), points.end(),
      [](const ProfilePoint& a, const ProfilePoint& b) { return a.cost < b.cost; });
  out.candidates = static_cast<int>(points.size());
  const double s2 = 2.0 * best->cost / std::max(1, best->residuals - best->unknowns);
  // The 1σ interval of the profile: where the sum of squares rises by at most s² (χ²₁ = 1).
  double lo = best->time, hi = best->time;
  for (const ProfilePoint& p : points) {
    if (2.0 * (p.cost - best->cost) <= s2) {
      lo = std::min(lo, p.time);
      hi = std::max(hi, p.time);
    }
  }
  out.time = best->time;
  out.sigma = std::max(0.5 * (hi - lo), 0.5 * fine);
  int mn = 0, nn = 0;
  const double none = ProfileCost(d, g, events, e, 0.0, false, o, theta, ev, from, to, mn, nn);
  out.detection_sigma = s2 > 0.0 ? std::sqrt(std::max(0.0, 2.0 * (none - best->cost) / s2)) : 0.0;
  out.detected = out.detection_sigma > o.load_time_detect_sigma;
  out.at_edge =
      best->time - t_lo < 0.5 * o.load_time_step || t_hi - best->time < 0.5 * o.load_time_step;
  return out;
}

ArmFitResult FitArmAt(const ArmSeries& d, const model::ArmParams& prior,
                      const std::vector<model::LoadEvent>& events, const ArmFitOptions& o) {
  const ArmFitSpan span = SplitSession(d, o);
  ArmFitResult r;
  r.prior = ArmVectorOf(prior);
  r.train_from = d.t0;
  r.train_to = d.TimeOf(span.train_end);
  r.held_from = r.train_to;
  r.held_to = d.TimeOf(d.size() - 1);

  // The solver works in the inertia's coordinates (ArmFitCoordinates): every value it can
  // reach is a physical arm, and a prior whose overall mass is off keeps its ratios right.
  const ArmVector prior_u = ArmFitCoordinates(r.prior);
  ArmVector theta = GenericStart(d, prior, prior_u, span.train_end);
  std::vector<double> ev = GenericEventStart(events);
  std::vector<Segment> segments = MakeSegments(d, prior, events, o, span, theta);
  r.segments = static_cast<int>(segments.size());

  const DeterminedFit fit = FitUntilDetermined(d, prior, events, o, prior_u, theta, ev, segments);
  StoreEstimates(fit, theta, ev, events, r);
  StoreCorrelations(fit.solved, r);
  r.fixed_checks = ReleaseEachFixed(d, prior, events, o, prior_u, fit, theta, ev, segments);
  ValidateHeldOut(d, prior, events, theta, ev, o, r);
  r.problems = GateProblems(r, fit.solved.cost, o);
  return r;
}

}  // namespace

ArmFitResult FitArm(const ArmSeries& d, const model::ArmParams& prior,
                    const std::vector<model::LoadEvent>& events, const ArmFitOptions& o) {
  ArmFitResult first = FitArmAt(d, prior, events, o);
  if (!o.estimate_load_time || events.empty()) return first;
  // Each event's time by its profile around the configured one, the arm held at the first
  // fit; then the whole fit again at the estimated times (its guard, its segments).
  const ArmFitSpan span = SplitSession(d, o);
  ArmVector theta = ArmFitCoordinates(first.estimate);
  std::vector<double> ev;
  for (const ArmEventFit& f : first.events) ev.push_back(f.estimate);
  std::vector<model::LoadEvent> moved = events;
  std::vector<ArmEventTime> times;
  for (std::size_t e = 0; e < events.size(); ++e) {
    times.push_back(EstimateEventTime(d, prior, events, e, o, theta, ev, span.train_end));
    if (times.back().detected && !times.back().at_edge) moved[e].time = times.back().time;
  }
  // Events stay in the config's order (LoadAt needs them sorted): an estimate that would
  // pass a neighbour is not applied.
  for (std::size_t e = 0; e < moved.size(); ++e) {
    const bool after_prev = e == 0 || moved[e].time >= moved[e - 1].time;
    const bool before_next = e + 1 == moved.size() || moved[e].time <= events[e + 1].time;
    if (!after_prev || !before_next) {
      moved[e].time = events[e].time;
      times[e].detected = false;
      times[e].note = "the estimate would pass a neighbouring event";
    }
  }
  ArmFitResult r = FitArmAt(d, prior, moved, o);
  for (std::size_t e = 0; e < r.events.size(); ++e) r.events[e].time = times[e];
  for (std::size_t e = 0; e < r.events.size(); ++e) {
    const ArmEventTime& t = r.events[e].time;
    auto fmt = [](double v) {
      char b[32];
      std::snprintf(b, sizeof b, "%.3f", v);
      return std::string(b);
    };
    if (!t.estimated) continue;
    if (!t.detected) {
      r.problems.push_back("load event " + std::to_string(e + 1) +
                           ": no change of the arm's load is "
                           "detectable within +-" +
                           fmt(t.window) + " s of the configured t = " + fmt(t.configured) +
                           " s (the best candidate explains the forces only " +
                           fmt(t.detection_sigma) +
                           " sigma better than no event): its time cannot be "
                           "estimated from this session, and the configured time is not confirmed");
    } else if (t.at_edge) {
      r.problems.push_back("load event " + std::to_string(e + 1) + ": the best time " +
                           fmt(t.time) + " s is at the edge of the +-" + fmt(t.window) +
                           " s search around t = " + fmt(t.configured) +
                           " s: widen --load-time-window");
    }
  }
  return r;
}

// ---------------------------------------------------------------------------------------
// The session → arm.yaml, arm_report.md, arm_fit.csv.

namespace {

std::string Num(double v) { return FormatShortest(v); }

// A session time as a reader wants it: milliseconds (the control period's midpoints make
// the exact values 15.000499999998349).
std::string Ms(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", t);
  return b;
}

std::string Percent(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string Sig(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.5g", v);
  return b;
}

}  // namespace

std::string EventTimeText(const ArmEventFit& ev) {
  char b[160];
  if (!ev.time.estimated) {
    std::snprintf(b, sizeof b, "%.3f s, configured", ev.event.time);
  } else if (ev.time.detected && !ev.time.at_edge) {
    std::snprintf(b, sizeof b,
                  "%.3f s estimated (± %.0f ms: the force estimate's low-pass), "
                  "configured %.3f s",
                  ev.event.time, 1000.0 * ev.time.resolution, ev.time.configured);
  } else {
    std::snprintf(b, sizeof b, "%.3f s configured, NOT ESTIMATED: %s", ev.event.time,
                  ev.time.detected ? "best at the search's edge" : "no change detected");
  }
  return b;
}

namespace {

// The table's rows for the arm's parameters (with the therapist's words for each).
void ArmParamRows(const ArmFitResult& fit, std::ostringstream& s) {
  // What each row is, in a therapist's words (ArmParamTable's meanings carry formulas).
  static const char* const kWhat[kNumArmParams] = {"inertia seen at the shoulder (both segments)",
                                                   "forearm + hand inertia about the elbow",
                                                   "coupling inertia of the two segments",
                                                   "shoulder stiffness",
                                                   "elbow stiffness",
                                                   "shoulder relaxed angle",
                                                   "elbow relaxed angle",
                                                   "shoulder damping",
                                                   "elbow damping",
                                                   "forearm cuff: tissue stiffness",
                                                   "upper-arm cuff: tissue stiffness",
                                                   "forearm cuff: tissue damping",
                                                   "upper-arm cuff: tissue damping"};
  s << "| parameter | what | unit | value | σ | σ % | prior | truth | error % | status |\n"
    << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (int p = 0; p < kNumArmParams; ++p) {
    const ArmParamInfo& info = ArmParamTable()[p];
    const double v = fit.estimate[p];
    const bool scaled = p <= kArmP3 && fit.inertia_scaled[p];
    s << "| " << info.name << " | " << kWhat[p] << " | " << info.unit << " | " << Sig(v) << " | ";
    if (fit.identified[p] || scaled) {
      s << Sig(fit.sigma[p]) << " | " << Percent(100.0 * fit.sigma[p] / std::abs(v)) << " | ";
    } else {
      s << "— | — | ";
    }
    s << Sig(fit.prior[p]) << " | ";
    if (fit.truth) {
      const double t = (*fit.truth)[p];
      s << Sig(t) << " | "
        << (fit.identified[p] || scaled ? Percent(100.0 * (v - t) / std::abs(t)) : "—");
    } else {
      s << "— | —";
    }
    s << " | "
      << (fit.identified[p] ? (fit.at_bound[p] ? "identified, AT BOUND" : "identified")
          : scaled          ? "not identified: the identified coordinate(s) times the prior's ratio"
                            : "fixed at prior (not identifiable from this session)")
      << " |\n";
  }
}

// The rows of the fit's own inertia coordinates (what the 2 % rule fixes or frees).
void ArmCoordinateRows(const ArmFitResult& fit, std::ostringstream& s) {
  const ArmVector prior_u = ArmFitCoordinates(fit.prior);
  const std::optional<ArmVector> truth_u =
      fit.truth ? std::optional<ArmVector>(ArmFitCoordinates(*fit.truth)) : std::nullopt;
  for (int i = 0; i < 3; ++i) {
    if (i == kArmP2) continue;  // p2 is its own coordinate, above
    const ArmCoordinateInfo& info = ArmInertiaCoordinateTable()[i];
    const double v = fit.coordinates[i];
    s << "| " << info.name << (i == kArmP3 ? " = p3/sqrt(p1*p2)" : "") << " | "
      << (i == kArmP3 ? "fit coordinate: how the coupling compares (< 1: physical)"
                      : "fit coordinate: how the mass is spread along the arm")
      << " | " << info.unit << " | " << Sig(v) << " | ";
    if (fit.coordinates_free[i]) {
      s << Sig(fit.coordinates_sigma[i]) << " | "
        << Percent(100.0 * fit.coordinates_sigma[i] / std::abs(v)) << " | ";
    } else {
      s << "— | — | ";
    }
    s << Sig(prior_u[i]) << " | ";
    if (truth_u) {
      const double t = (*truth_u)[i];
      s << Sig(t) << " | "
        << (fit.coordinates_free[i] ? Percent(100.0 * (v - t) / std::abs(t)) : "—");
    } else {
      s << "— | —";
    }
    s << " | "
      << (fit.coordinates_free[i]
              ? (fit.coordinates_at_bound[i] ? "fit coordinate, AT BOUND" : "fit coordinate, free")
              : "fit coordinate, fixed at prior (not identifiable from this session)")
      << " |\n";
  }
}

// One row per load event: its time (configured or estimated), value and σ.
void ArmEventRows(const ArmFitResult& fit, std::ostringstream& s) {
  for (std::size_t e = 0; e < fit.events.size(); ++e) {
    const ArmEventFit& ev = fit.events[e];
    const bool torque = ev.event.kind == model::LoadEventKind::kTorque;
    s << "| event " << e + 1 << " | load change at t = " << EventTimeText(ev) << ": "
      << (ev.event.joint == model::ArmJoint::kElbow ? "elbow" : "shoulder") << " "
      << (torque ? "added torque" : "stiffness") << " | " << (torque ? "N*m" : "N*m/rad") << " | "
      << Sig(ev.estimate) << " | ";
    if (ev.identified) {
      s << Sig(ev.sigma) << " | " << Percent(100.0 * ev.sigma / std::abs(ev.estimate)) << " | ";
    } else {
      s << "— | — | ";
    }
    s << Sig(ev.event.value) << " | ";
    if (fit.truth) {
      s << Sig(ev.event.value) << " | "
        << (ev.identified
                ? Percent(100.0 * (ev.estimate - ev.event.value) / std::abs(ev.event.value))
                : "—");
    } else {
      s << "— | —";
    }
    s << " | " << (ev.identified ? "identified" : "fixed at prior (not identifiable)") << " |\n";
  }
}

}  // namespace

std::string FormatArmTable(const ArmFitResult& fit) {
  std::ostringstream s;
  ArmParamRows(fit, s);
  ArmCoordinateRows(fit, s);
  ArmEventRows(fit, s);
  return s.str();
}

namespace {

namespace fs = std::filesystem;

YAML::Node ParamNode(double value, double sigma, const char* unit, bool identified, bool at_bound,
                     double prior, std::optional<double> truth) {
  YAML::Node n = detail::EstimateNode(
      value, identified ? std::optional<double>(sigma) : std::nullopt, "fixed at prior", unit);
  n["identified"] = identified;
  n["at_bound"] = at_bound;
  n["prior"] = prior;
  if (truth) n["truth"] = *truth;
  return n;
}

// provenance: the session, exercise, plant, config, method and spans.
YAML::Node ArmProvenanceNode(const ArmFitResult& f, const ArmFitOutcome& o,
                             const ArmFitRequest& req, const std::string& config) {
  YAML::Node prov;
  prov["session"] = req.session.string();
  prov["exercise"] = o.exercise;
  prov["plant"] = o.plant;
  prov["config"] = config;
  prov["method"] = "output error, multiple shooting (" + Num(req.options.segment_seconds) +
                   " s segments, RK4 " + std::to_string(req.options.step_ticks) +
                   " ticks, a residual every " + std::to_string(req.options.residual_ticks) +
                   " ticks) on the cuff forces J^-T tau_load estimated from the robots' plant";
  prov["training"] = "t = " + Ms(f.train_from) + " to " + Ms(f.train_to) + " s";
  prov["validation"] = "t = " + Ms(f.held_from) + " to " + Ms(f.held_to) + " s (held out)";
  // The exact spans, as data.
  prov["training_from_s"] = f.train_from;
  prov["training_to_s"] = f.train_to;
  prov["validation_to_s"] = f.held_to;
  return prov;
}

YAML::Node ArmParametersNode(const ArmFitResult& f) {
  YAML::Node params;
  for (int p = 0; p < kNumArmParams; ++p) {
    const ArmParamInfo& info = ArmParamTable()[p];
    const bool scaled = p <= kArmP3 && f.inertia_scaled[p];
    YAML::Node n =
        ParamNode(f.estimate[p], f.sigma[p], info.unit, f.identified[p], f.at_bound[p], f.prior[p],
                  f.truth ? std::optional<double>((*f.truth)[p]) : std::nullopt);
    if (scaled) {
      // Not identified, but not the prior's value: an identified coordinate times a ratio
      // fixed at the prior's; σ is the identified part's.
      n["sigma"] = f.sigma[p];
      n["scaled_by_prior_ratio"] = true;
    }
    params[info.name] = n;
  }
  return params;
}

YAML::Node ArmCoordinatesNode(const ArmFitResult& f) {
  // The fit's inertia coordinates (every value in their bounds a physical arm): what the
  // 2 % rule frees or fixes; p1..p3 above follow from them (σ by the delta method).
  YAML::Node coords;
  const ArmVector prior_u = ArmFitCoordinates(f.prior);
  for (int i = 0; i < 3; ++i) {
    const ArmCoordinateInfo& info = ArmInertiaCoordinateTable()[i];
    coords[info.name] =
        ParamNode(f.coordinates[i], f.coordinates_sigma[i], info.unit, f.coordinates_free[i],
                  f.coordinates_at_bound[i], prior_u[i],
                  f.truth ? std::optional<double>(ArmFitCoordinates(*f.truth)[i]) : std::nullopt);
  }
  return coords;
}

// How a load event's time was estimated (--estimate-load-time).
YAML::Node TimeEstimateNode(const ArmEventTime& et) {
  YAML::Node t;
  t["configured"] = et.configured;
  t["detected"] = et.detected;
  t["at_window_edge"] = et.at_edge;
  if (et.detected && !et.at_edge) {
    t["estimate"] = et.time;
    t["sigma_statistical"] = et.sigma;
  } else {
    t["estimate"] = "not estimated";
  }
  t["resolution"] = et.resolution;
  t["grid_step"] = et.step;
  t["window"] = et.window;
  t["candidates"] = et.candidates;
  t["detection_sigma"] = et.detection_sigma;
  t["method"] =
      "profile of the shooting cost over candidate times (arm held at its first fit), "
      "grid then RK4 step; sigma_statistical where the sum of squares rises by the residual "
      "variance; resolution: the force estimate's low-pass, which biases the minimum early "
      "by up to it";
  return t;
}

YAML::Node ArmEventsNode(const ArmFitResult& f) {
  YAML::Node events(YAML::NodeType::Sequence);
  for (const ArmEventFit& e : f.events) {
    const bool torque = e.event.kind == model::LoadEventKind::kTorque;
    YAML::Node n =
        ParamNode(e.estimate, e.sigma, torque ? "N*m" : "N*m/rad", e.identified, false,
                  e.event.value, f.truth ? std::optional<double>(e.event.value) : std::nullopt);
    n["time"] = e.event.time;
    if (e.time.estimated) n["time_estimate"] = TimeEstimateNode(e.time);
    n["joint"] = e.event.joint == model::ArmJoint::kElbow ? "elbow" : "shoulder";
    n["kind"] = torque ? "torque" : "stiffness";
    events.push_back(n);
  }
  return events;
}

YAML::Node ArmFitNode(const ArmFitResult& f) {
  YAML::Node fit;
  fit["segments"] = f.segments;
  fit["residuals"] = f.residuals;
  fit["iterations"] = f.iterations;
  fit["converged"] = f.converged;
  fit["residual_rms_N"] = f.residual_rms;
  fit["force_rms_N"] = f.force_rms;
  fit["free_run_rms_N"] = f.free_run_rms;
  fit["validation_ratio"] = f.validation_ratio;
  fit["nrmse_percent"] = f.nrmse_percent;
  fit["max_abs_correlation"] = f.max_abs_correlation;
  YAML::Node corr(YAML::NodeType::Sequence);
  for (const std::string& c : f.correlations) corr.push_back(c);
  fit["correlations"] = corr;
  return fit;
}

std::string ArmYaml(const ArmFitOutcome& o, const ArmFitRequest& req, const std::string& config) {
  const ArmFitResult& f = o.fit;
  YAML::Node root;
  root["fhc_arm"] = 1;
  root["verdict"] = o.accepted ? "accepted" : "rejected";
  YAML::Node reasons(YAML::NodeType::Sequence);
  for (const std::string& p : f.problems) reasons.push_back(p);
  root["reasons"] = reasons;
  root["provenance"] = ArmProvenanceNode(f, o, req, config);
  root["parameters"] = ArmParametersNode(f);
  root["inertia_coordinates"] = ArmCoordinatesNode(f);
  root["load_events"] = ArmEventsNode(f);
  root["fit"] = ArmFitNode(f);
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << root;
  return std::string("# fhc-fit arm: the patient's arm model identified from one session\n") +
         e.c_str() + "\n";
}

std::string ArmReport(const ArmFitOutcome& o, const ArmFitRequest& req, const std::string& config) {
  const ArmFitResult& f = o.fit;
  std::ostringstream s;
  s << "# The patient's arm: " << o.exercise << "\n\n"
    << "- **verdict: " << (o.accepted ? "accepted" : "REJECTED") << "**\n";
  for (const std::string& p : f.problems) s << "  - reason: " << p << "\n";
  s << "- session: `" << req.session.string() << "` (exercise " << o.exercise << ")\n"
    << "- plant (robots' dynamics): " << o.plant << "\n"
    << "- config: " << config << "\n"
    << "- training t = " << Ms(f.train_from) << "–" << Ms(f.train_to)
    << " s, held out t = " << Ms(f.held_from) << "–" << Ms(f.held_to) << " s\n\n"
    << FormatArmTable(f) << "\n"
    << "σ: from the Schur-reduced information of the shooting fit scaled by its residual "
       "variance. A parameter whose σ would exceed "
    << Num(100.0 * req.options.max_relative_sigma)
    << " % of its value is not identifiable from this session and is fixed at the prior (the "
       "session config's arm); compare sessions on the identified rows only.\n\n"
    << "| fit | value |\n|---|---|\n"
    << "| segments, residuals | " << f.segments << ", " << f.residuals << " |\n"
    << "| residual RMS (training) | " << Sig(f.residual_rms) << " N |\n"
    << "| estimated force RMS (training) | " << Sig(f.force_rms) << " N |\n"
    << "| held-out free-run RMS | " << Sig(f.free_run_rms) << " N (" << Sig(f.validation_ratio)
    << "× the residual, limit " << Num(req.options.max_validation_ratio) << "×; NRMSE "
    << Percent(f.nrmse_percent) << " %, limit " << Num(req.options.max_validation_nrmse)
    << " %) |\n"
    << "| largest correlation | " << Sig(f.max_abs_correlation) << " |\n";
  for (const std::string& c : f.correlations) s << "| correlation | " << c << " |\n";
  s << "\n![the identified arm's free run against the estimated cuff forces](arm_fit.png)\n\n"
       "The free run of the identified arm against the estimated cuff forces, and the arm "
       "angles, are in `arm_fit.csv`; `fhc-plot arm DIR --out DIR` draws them as `arm_fit.png` "
       "(and .svg) beside this report.\n";
  return s.str();
}

// The "#" lines say what produced the traces (fhc-plot arm draws them into its title).
std::string ArmCsv(const ArmFitOutcome& o) {
  const ArmFitResult& f = o.fit;
  std::ostringstream s;
  s << "# verdict: " << (o.accepted ? "accepted" : "rejected") << "\n"
    << "# exercise: " << o.exercise << "\n"
    << "# plant: " << o.plant << "\n"
    << "# held_out_from: " << Num(f.held_from) << "\n"
    << "# nrmse_percent: " << Percent(f.nrmse_percent) << "\n";
  for (const ArmEventFit& e : f.events) s << "# load_event: " << Num(e.event.time) << "\n";
  // FreeRun ends the trace where the free run diverged.
  if (!f.trace.empty() && f.trace.back().t + 0.1 < f.held_to) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", f.trace.back().t);
    s << "# free_run_diverged_at: " << b << "\n";
  }
  s << "t,F1x_est,F1y_est,F2x_est,F2y_est,F1x_pred,F1y_pred,F2x_pred,F2y_pred,theta_s,theta_e,"
       "theta_s_true,theta_e_true,held_out\n";
  for (const ArmFitResult::Trace& t : f.trace) {
    s << Num(t.t);
    for (double v : t.measured) s << ',' << Num(v);
    for (double v : t.predicted) s << ',' << Num(v);
    for (double v : t.theta) s << ',' << Num(v);
    for (double v : t.theta_true) s << ',' << (std::isnan(v) ? std::string("nan") : Num(v));
    s << ',' << (t.t >= f.held_from ? 1 : 0) << '\n';
  }
  return s.str();
}

}  // namespace

ArmFitOutcome FitArmSession(const ArmFitRequest& req) {
  const fs::path yaml_path = req.out / "arm.yaml";
  if (fs::exists(yaml_path) && !req.force) {
    throw Error(ExitCode::kCantCreate,
                yaml_path.string() + " exists (use --force to overwrite it)");
  }
  const session::Session s = session::ReadSession(req.session);
  experiment::SessionConfig setup;
  try {
    setup = experiment::ReadSessionConfig(s);
  } catch (const Error& e) {
    throw Error(ExitCode::kDataError, e.what());
  }
  if (!setup.has_config) {
    throw Error(ExitCode::kDataError,
                req.session.string() +
                    " has no resolved config: the arm's geometry (shoulder, segment lengths, "
                    "cuff positions) must come from the session's rig config");
  }
  const model::RigParams rig = experiment::SimRigFor(setup.config);
  const bool simulated = setup.config.backend == "sim";
  ArmFitOutcome out;
  out.exercise =
      setup.config.exercise.name.empty() ? "(unnamed exercise)" : setup.config.exercise.name;
  if (!rig.arm_attached) {
    throw Error(ExitCode::kDataError,
                req.session.string() + " was recorded with the arm detached (exercise " +
                    out.exercise +
                    "): there is no arm to identify. Record an arm-attached exercise "
                    "(fhc-capture --exercise elbow_flexion, shoulder_sweep or combined_reach)");
  }
  std::array<model::RobotModel, 2> models;
  if (req.plant) {
    RequireAcceptedPlant(ReadPlantFile(*req.plant), *req.plant, false, "(none: refit the robots)");
    models = LoadPlantModels(*req.plant, rig);
    out.plant = req.plant->string();
  } else {
    if (!simulated) {
      throw Error(ExitCode::kUsage, req.session.string() + " has no simulated truth (backend " +
                                        setup.config.backend +
                                        "): give the robots' fitted plant with --plant plant.yaml");
    }
    for (int r = 0; r < 2; ++r) models[r] = model::MakeRobotModel(rig.robot[r]);
    out.plant = "the session's sim truth (robots as simulated; --sim-truth)";
  }
  std::vector<model::LoadEvent> events;
  const double last_t = s.records.empty() ? 0.0 : s.records.back().t;
  for (const model::LoadEvent& e : rig.load_events) {
    if (e.time <= last_t) events.push_back(e);
  }
  const ArmSeries data = MakeArmSeries(s.records, rig, models, simulated && s.metadata.sim_truth);
  out.fit = FitArm(data, rig.arm, events, req.options);
  if (simulated) out.fit.truth = ArmVectorOf(rig.arm);
  out.accepted = out.fit.problems.empty();
  const std::string config = "the session's resolved config (backend " + setup.config.backend +
                             ", rig seed " + std::to_string(rig.seed) + ", " +
                             std::to_string(events.size()) + " load event(s))";
  std::error_code ec;
  fs::create_directories(req.out, ec);
  if (ec) {
    throw Error(ExitCode::kCantCreate, "cannot create " + req.out.string() + ": " + ec.message());
  }
  WriteFileAtomically(req.out / "arm_fit.csv", ArmCsv(out), ExitCode::kCantCreate);
  WriteFileAtomically(req.out / "arm_report.md", ArmReport(out, req, config),
                      ExitCode::kCantCreate);
  WriteFileAtomically(yaml_path, ArmYaml(out, req, config), ExitCode::kCantCreate);
  out.written = true;
  return out;
}

}  // namespace fhc::ident
