#include "fhc/ident/excitation_design.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>

#include "fhc/core/status.h"
#include "fhc/ident/data.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/output_error.h"
#include "fhc/ident/simulate.h"

namespace fhc::ident {
namespace {

using Matrix = Eigen::Matrix<double, kNumParams, kNumParams>;

// The fit's defaults: k1 (torque scale), b1 and b2 fixed (fit.h).
ParamMask DefaultFixed(const ParamVector& prior) {
  ParamVector values;
  return ResolveFixed(FitOptions{}, prior, values);
}

// The noise-free closed loop of RecordSimExcitation on the prior model of one robot: the
// logged angles and DAQ commands, and the state at the start of every sample.
struct LoopRun {
  RobotSeries series;
  std::vector<std::array<double, 4>> state;  // q1, q2, q̇1, q̇2 at each sample
  std::array<double, 2> peak_volts{};
};

LoopRun SimulateLoop(const model::RigParams& rig, const ParamVector& prior, int robot,
                     const Excitation& exc, const SimExcitationOptions& loop,
                     const RobotStructure& structure, int substeps) {
  const double h = rig.control_period;
  const model::RobotModel m = ToRobotModel(prior, structure);
  const JointIntegrator integrator(structure, h, substeps);
  const auto ticks = static_cast<std::size_t>(std::ceil(exc.duration() / h));
  LoopRun run;
  run.series.robot = robot;
  run.series.period = h;
  run.series.q.resize(ticks);
  run.series.u.resize(ticks);
  run.state.resize(ticks);
  JointState<double> x;
  x.q = model::Vector2(exc.centre(0), exc.centre(1));
  std::array<double, 2> prev_q{x.q(0), x.q(1)}, speed{};
  const double alpha = h / (h + 0.005);  // RecordSimExcitation's 5 ms speed filter
  for (std::size_t k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) * h;
    model::Vector2 u;
    for (int j = 0; j < 2; ++j) {
      const double q = x.q(j);
      speed[j] += alpha * ((q - prev_q[j]) / h - speed[j]);
      prev_q[j] = q;
      const JointReference ref = exc.Evaluate(j, t);
      const double v = prior[kBackEmf1 + j] * ref.qd + loop.kp[j] * (ref.q - q) +
                       loop.kd[j] * (ref.qd - speed[j]);
      u(j) = std::clamp(v, -loop.command_limit, loop.command_limit);
      run.peak_volts[j] =
          std::max(run.peak_volts[j], std::abs(rig.robot[robot].drive[j].amplifier_gain * v));
    }
    run.series.q[k] = x.q;
    run.series.u[k] = u;
    run.state[k] = {x.q(0), x.q(1), x.qd(0), x.qd(1)};
    StepJoints(m, u, integrator, x);
  }
  return run;
}

// Σ over the used segments of the Schur complement of one segment's Gauss-Newton matrix.
Matrix SegmentInformation(const LoopRun& run, const RobotStructure& structure,
                          const ParamVector& theta, double noise_sigma, int substeps,
                          const std::vector<std::size_t>& begins, std::size_t seg,
                          std::size_t first, std::size_t step) {
  Matrix f = Matrix::Zero();
  const std::size_t n = run.series.size();
  const std::size_t count = n / seg;
  std::vector<double> residuals, jt, jx;
  for (std::size_t i = first; i < begins.size(); i += step) {
    const std::size_t b = begins[i];
    const std::size_t len = (b / seg + 1 == count) ? n - b : seg;
    std::unique_ptr<ceres::CostFunction> cost(
        SegmentError::Create(&run.series, b, len, &structure, substeps, noise_sigma));
    const std::size_t rows = 2 * len;
    residuals.resize(rows);
    jt.resize(rows * kNumParams);
    jx.resize(rows * 4);
    const double* params[2] = {theta.data(), run.state[b].data()};
    double* jacobians[2] = {jt.data(), jx.data()};
    cost->Evaluate(params, residuals.data(), jacobians);
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const Eigen::Map<const RowMajor> a(jt.data(), static_cast<Eigen::Index>(rows), kNumParams);
    const Eigen::Map<const RowMajor> c(jx.data(), static_cast<Eigen::Index>(rows), 4);
    const Eigen::Matrix4d cc = c.transpose() * c;
    const Eigen::Matrix<double, kNumParams, 4> ac = a.transpose() * c;
    f += a.transpose() * a - ac * cc.ldlt().solve(ac.transpose());
  }
  return f;
}

/// `base` with robot r's harmonic weights exp(logw): joint 1's harmonics first, then joint 2's.
ExcitationOptions WithLogWeights(const ExcitationOptions& base, int r,
                                 const std::vector<double>& logw) {
  ExcitationOptions o = base;
  auto& w = o.harmonic_weight[static_cast<std::size_t>(r)];
  const auto joint1 = static_cast<std::size_t>(HarmonicCount(base, 0));
  w[0].clear();
  w[1].clear();
  for (std::size_t i = 0; i < logw.size(); ++i) w[i < joint1 ? 0 : 1].push_back(std::exp(logw[i]));
  return o;
}

double Log(double x) { return x > 0.0 ? std::log(x) : -std::numeric_limits<double>::infinity(); }

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

const char* CriterionName(DesignCriterion c) {
  switch (c) {
    case DesignCriterion::kDOptimal:
      return "d-optimal (log det F_rel)";
    case DesignCriterion::kEOptimal:
      return "e-optimal (log lambda_min F_rel)";
    case DesignCriterion::kMinimaxSigma:
      break;
  }
  return "minimax sigma (-log max_p sigma_p/|theta_p|)";
}

ExcitationLimits LimitsFromConfig(const model::RigParams& rig, double max_joint_speed,
                                  double joint_margin, double max_motor_volts,
                                  double voltage_fraction) {
  ExcitationLimits l;
  l.max_speed = {max_joint_speed * 2.0 / 5.0, max_joint_speed * 4.0 / 5.0};  // 1.2, 2.4 exactly
  l.limit_margin = 2.0 * joint_margin;
  const SimExcitationOptions loop;
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) {
      const model::Drive& d = rig.robot[r].drive[j];
      l.max_volts[r][j] = voltage_fraction * std::min({d.voltage_limit, max_motor_volts,
                                                       loop.command_limit * d.amplifier_gain});
    }
  }
  return l;
}

double ExcitationInformation::WorstSigma() const {
  const int p = WorstParam();
  return p < 0 ? std::numeric_limits<double>::infinity() : relative_sigma[p];
}

int ExcitationInformation::WorstParam() const {
  int worst = -1;
  for (int p = 0; p < kNumParams; ++p) {
    if (fixed[p]) continue;
    if (worst < 0 || !(relative_sigma[p] <= relative_sigma[worst])) worst = p;
  }
  return worst;
}

ExcitationInformation EvaluateExcitation(const model::RigParams& rig, const ParamVector& prior,
                                         int robot, const ExcitationOptions& options,
                                         const DesignOptions& design, int substeps, int stride) {
  model::RigParams detached = rig;
  detached.arm_attached = false;
  const model::RigPlant plant(detached);
  ExcitationOptions o = options;
  o.max_speed = design.limits.max_speed;
  o.limit_margin = design.limits.limit_margin;
  const Excitation exc =
      DesignExcitation(rig.robot[robot].geometry, plant.truth().q[robot], o, robot);
  const RobotStructure structure = StructureOf(rig.robot[robot]);
  const LoopRun run = SimulateLoop(rig, prior, robot, exc, design.loop, structure, substeps);

  ExcitationInformation info;
  info.fixed = DefaultFixed(prior);
  info.peak_volts = run.peak_volts;
  for (int j = 0; j < 2; ++j) {
    if (run.peak_volts[j] > design.limits.max_volts[robot][j]) {
      info.infeasible = "robot " + std::to_string(robot + 1) + " joint " + std::to_string(j + 1) +
                        " commands " + Fixed(run.peak_volts[j], 1) + " V (limit " +
                        Fixed(design.limits.max_volts[robot][j], 1) + " V)";
      return info;
    }
  }
  // The fit's segments (output_error.cpp): seg samples each, the last takes the remainder.
  const auto seg = static_cast<std::size_t>(
      std::max(2.0, std::round(OutputErrorOptions{}.segment_seconds / rig.control_period)));
  const std::size_t count = run.series.size() / seg;
  if (count < 2) throw Error(ExitCode::kConfig, "excitation: too short for two fit segments");
  std::vector<std::size_t> begins;
  for (std::size_t k = 0; k < count; k += static_cast<std::size_t>(std::max(1, stride)))
    begins.push_back(k * seg);
  const double noise = NoiseSigma(rig, robot);
  // Two threads, each over every other used segment.
  Matrix f0 = Matrix::Zero(), f1 = Matrix::Zero();
  std::thread second(
      [&] { f1 = SegmentInformation(run, structure, prior, noise, substeps, begins, seg, 1, 2); });
  f0 = SegmentInformation(run, structure, prior, noise, substeps, begins, seg, 0, 2);
  second.join();
  const Matrix f = (f0 + f1) * (static_cast<double>(count) / static_cast<double>(begins.size()));

  std::vector<int> free;
  for (int p = 0; p < kNumParams; ++p)
    if (!info.fixed[p]) free.push_back(p);
  const auto nf = static_cast<Eigen::Index>(free.size());
  Eigen::MatrixXd rel(nf, nf);
  for (Eigen::Index a = 0; a < nf; ++a) {
    for (Eigen::Index b = 0; b < nf; ++b) {
      rel(a, b) = f(free[a], free[b]) * prior[free[a]] * prior[free[b]];
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(rel);
  const Eigen::VectorXd lambda = eig.eigenvalues();
  info.log_min_eigen = Log(lambda(0));
  info.log_det = 0.0;
  for (Eigen::Index i = 0; i < nf; ++i) info.log_det += Log(lambda(i));
  if (!(lambda(0) > 0.0)) {
    info.infeasible = "the information matrix is singular (some parameter is not excited)";
    return info;
  }
  const Eigen::MatrixXd cov =
      eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  for (Eigen::Index a = 0; a < nf; ++a) info.relative_sigma[free[a]] = std::sqrt(cov(a, a));
  info.feasible = true;
  return info;
}

namespace {

/// Robot r's harmonic weights (w = exp(z), z within ±log 20) by a compass search on the
/// criterion, evaluated on the fast proxy (1 substep, every 4th sample); stops at the
/// evaluation cap, when `elapsed()` passes `budget` (d.budget_exhausted) or when the step falls
/// below 1/16. Returns the best z found.
std::vector<double> CompassSearch(const model::RigParams& rig, const ParamVector& prior, int r,
                                  const ExcitationOptions& base, const DesignOptions& options,
                                  double budget, const std::function<double()>& elapsed,
                                  RobotExcitationDesign& d) {
  constexpr int kSearchSubsteps = 1, kSearchStride = 4;
  const double lo = std::log(1.0 / 20.0), hi = std::log(20.0);
  std::vector<double> z(static_cast<std::size_t>(HarmonicCount(base, 0) + HarmonicCount(base, 1)),
                        0.0);
  auto evaluate = [&](const std::vector<double>& logw) {
    ++d.evaluations;
    return EvaluateExcitation(rig, prior, r, WithLogWeights(base, r, logw), options,
                              kSearchSubsteps, kSearchStride);
  };
  ExcitationInformation best = evaluate(z);
  if (!best.feasible) {
    throw Error(ExitCode::kConfig,
                "excitation: the hand design already breaks the limits: " + best.infeasible);
  }
  double best_value = best.Criterion(options.criterion);
  auto report = [&](double step) {
    if (options.progress)
      options.progress({r, d.evaluations, best_value, 100.0 * best.WorstSigma(), step});
  };
  report(1.0);
  for (double step = 1.0; step > 0.06;) {
    bool improved = false;
    for (std::size_t c = 0; c < z.size(); ++c) {
      for (const double sign : {1.0, -1.0}) {
        if (d.evaluations >= options.max_evaluations || elapsed() > budget) break;
        std::vector<double> trial = z;
        trial[c] = std::clamp(trial[c] + sign * step, lo, hi);
        if (trial[c] == z[c]) continue;
        const ExcitationInformation info = evaluate(trial);
        if (info.feasible && info.Criterion(options.criterion) > best_value) {
          z = trial;
          best = info;
          best_value = info.Criterion(options.criterion);
          improved = true;
          report(step);
          break;
        }
      }
    }
    if (d.evaluations >= options.max_evaluations) break;
    if (elapsed() > budget) {
      d.budget_exhausted = true;
      break;
    }
    if (!improved) {
      step *= 0.5;
      report(step);
    }
  }
  return z;
}

}  // namespace

ExcitationDesign DesignOptimalExcitation(const model::RigParams& rig,
                                         const std::array<ParamVector, 2>& prior,
                                         const DesignOptions& options) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const std::function<double()> elapsed = [start] {
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
  ExcitationDesign out;
  out.criterion = options.criterion;
  out.options = options.excitation;
  out.options.max_speed = options.limits.max_speed;
  out.options.limit_margin = options.limits.limit_margin;
  for (int r = 0; r < 2; ++r) {
    const auto ri = static_cast<std::size_t>(r);
    RobotExcitationDesign& d = out.robots[ri];
    const double budget = options.time_budget * (r == 0 ? 0.5 : 1.0);
    const std::vector<double> z =
        CompassSearch(rig, prior[ri], r, out.options, options, budget, elapsed, d);
    // The reported figures at the fit's accuracy; the proxy's pick is kept only if it is
    // better there too.
    const ExcitationOptions designed = WithLogWeights(out.options, r, z);
    d.hand = EvaluateExcitation(rig, prior[ri], r, out.options, options);
    d.designed = EvaluateExcitation(rig, prior[ri], r, designed, options);
    if (d.designed.feasible &&
        d.designed.Criterion(options.criterion) > d.hand.Criterion(options.criterion)) {
      out.options.harmonic_weight[ri] = designed.harmonic_weight[ri];
    } else {
      d.designed = d.hand;
    }
    d.weight = out.options.harmonic_weight[ri];
  }
  out.seconds = elapsed();
  return out;
}

}  // namespace fhc::ident

namespace fhc::ident {

control::CuffCsvAttributes ExcitationHeader(const ExcitationDesign& design, bool optimal,
                                            const std::string& prior,
                                            const ExcitationLimits& limits) {
  control::CuffCsvAttributes h;
  h.emplace_back("arm_attached", "false");
  h.emplace_back("design", optimal ? "optimal (harmonic weights maximise the criterion)"
                                   : "hand (every harmonic weight 1)");
  h.emplace_back("criterion", CriterionName(design.criterion));
  std::string value, sigma;
  for (int r = 0; r < 2; ++r) {
    const RobotExcitationDesign& d = design.robots[static_cast<std::size_t>(r)];
    const std::string robot = "robot" + std::to_string(r + 1);
    value += (r ? ", " : "") + robot + " " + Fixed(d.designed.Criterion(design.criterion), 3) +
             " (hand " + Fixed(d.hand.Criterion(design.criterion), 3) + ")";
    const int p = d.designed.WorstParam();
    sigma += (r ? ", " : "") + robot + " " + Fixed(100.0 * d.designed.WorstSigma(), 3) + " % (" +
             (p >= 0 ? std::string(ParamTable()[p].name) : std::string("-")) + "; hand " +
             Fixed(100.0 * d.hand.WorstSigma(), 3) + " %)";
  }
  h.emplace_back("criterion_value", value);
  h.emplace_back("predicted_worst_sigma", sigma + " on the prior, output error, whole run");
  h.emplace_back("prior", prior);
  h.emplace_back(
      "limits",
      "reference speed <= " + Fixed(limits.max_speed[0], 3) + " / " +
          Fixed(limits.max_speed[1], 3) + " rad/s, >= " + Fixed(limits.limit_margin, 3) +
          " rad from the stops, identification loop <= " + Fixed(limits.max_volts[0][0], 1) + " V");
  h.emplace_back("duration", Fixed(design.options.duration, 3) + " s");
  if (optimal) {
    std::string search;
    bool exhausted = false;
    for (int r = 0; r < 2; ++r) {
      search += (r ? ", " : "") + std::string("robot") + std::to_string(r + 1) + " " +
                std::to_string(design.robots[static_cast<std::size_t>(r)].evaluations) +
                " evaluations";
      exhausted = exhausted || design.robots[static_cast<std::size_t>(r)].budget_exhausted;
    }
    search += "; " + Fixed(design.seconds, 1) + " s" +
              (exhausted ? "; STOPPED BY THE TIME BUDGET (not converged)" : "");
    h.emplace_back("search", search);
    for (int r = 0; r < 2; ++r) {
      for (int j = 0; j < 2; ++j) {
        std::string w;
        for (double c : design.robots[static_cast<std::size_t>(r)].weight[j])
          w += (w.empty() ? "" : " ") + Fixed(c, 4);
        h.emplace_back("weights_robot" + std::to_string(r + 1) + "_joint" + std::to_string(j + 1),
                       w);
      }
    }
  }
  return h;
}

}  // namespace fhc::ident
