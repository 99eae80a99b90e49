#include "fhc/tune/oracle.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "fhc/core/status.h"
#include "fhc/experiment/capture_config.h"
#include "fhc/rig/control_loop.h"
#include "fhc/rig/sim_daq.h"
#include "fhc/rig/sim_run.h"

namespace fhc::tune {

struct LoopSnapshot {
  rig::ControlLoop loop;
  model::RigPlant plant;
};

namespace {

std::size_t U(long i) { return static_cast<std::size_t>(i); }

std::string Num(double v, const char* format = "%g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// A SimDaq ready for ticks (configured, active) on the rig's parameters.
std::unique_ptr<rig::SimDaq> ActiveDaq(const model::RigParams& params) {
  auto daq = std::make_unique<rig::SimDaq>(params);
  daq::DaqConfig config;
  config.channels = experiment::SimChannelMap(daq->plant().params());
  daq->Configure(config);
  daq->Activate();
  return daq;
}

// The per-tick scores of a window run: true e_A per axis at tick k − window_begin.
struct TickScores {
  std::vector<Eigen::Vector2d> true_ea;
};

// Accumulates WindowMetrics tick by tick (true e_A from the plant's cuff positions at the
// reading instant, measured from the record, as the claim table's Stats does).
struct MetricsAccumulator {
  double epsilon = 0, period = 0;
  WindowMetrics m;
  void Add(const Eigen::Vector2d& true_ea, const session::TickRecord& r) {
    m.max_abs_ea = std::max({m.max_abs_ea, std::abs(true_ea[0]), std::abs(true_ea[1])});
    if (std::abs(true_ea[0]) > epsilon || std::abs(true_ea[1]) > epsilon) m.time_outside += period;
    m.measured_max_abs_ea =
        std::max({m.measured_max_abs_ea, std::abs(r.coord.e_a[0]), std::abs(r.coord.e_a[1])});
    if (std::abs(r.coord.e_a[0]) > epsilon || std::abs(r.coord.e_a[1]) > epsilon)
      m.measured_time_outside += period;
    bool compensating = false;
    for (int a = 0; a < 2; ++a) compensating |= r.coord.r1[a] != 0.0 || r.coord.r2[a] != 0.0;
    if (compensating) m.compensated_time += period;
    for (int i = 0; i < 2; ++i) {
      for (int a = 0; a < 2; ++a) {
        m.peak_e[U(i)][U(a)] = std::max(m.peak_e[U(i)][U(a)],
                                        std::abs(r.robot[U(i)].x[U(a)] - r.robot[U(i)].xd[U(a)]));
      }
    }
  }
};

// One control tick on the sim as RunOnSim does it; returns the true e_A at the reading.
Eigen::Vector2d Tick(rig::SimDaq& daq, rig::ControlLoop& loop, long k,
                     session::TickRecord& record) {
  daq::DaqReading reading;
  daq.Read(reading);
  if (k == 0) loop.Reset(reading);
  const model::RigTruth& truth = daq.plant().truth();
  rig::TickStatus status;
  const daq::DaqCommand command = loop.Step(reading, record, status);
  const Eigen::Vector2d true_ea = (truth.position[0] - truth.position[1]) -
                                  (Eigen::Vector2d(record.robot[0].xd[0], record.robot[0].xd[1]) -
                                   Eigen::Vector2d(record.robot[1].xd[0], record.robot[1].xd[1]));
  daq.Write(command);
  return true_ea;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Scenarios

ClaimScenario ParseClaimScenario(const std::string& name) {
  ClaimScenario s;
  s.name = name;
  const std::size_t slash = name.find('/');
  s.exercise = name.substr(0, slash);
  if (slash == std::string::npos) return s;
  const std::string variant = name.substr(slash + 1);
  auto number = [&](std::size_t prefix) {
    const std::string text = variant.substr(prefix);
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size() || !std::isfinite(v)) {
      throw Error(ExitCode::kUsage, "scenario '" + name + "': '" + variant +
                                        "' is not epsN (ε N mm), loadX (X N·m) or seedN");
    }
    return v;
  };
  if (variant.rfind("eps", 0) == 0) {
    s.epsilon = number(3) * 1e-3;
  } else if (variant.rfind("load", 0) == 0) {
    s.load_torque = number(4);
  } else if (variant.rfind("seed", 0) == 0) {
    const double v = number(4);
    if (v < 0 || v != std::floor(v)) throw Error(ExitCode::kUsage, name + ": seed must be >= 0");
    s.seed = static_cast<std::uint64_t>(v);
  } else {
    throw Error(ExitCode::kUsage, "scenario '" + name + "': '" + variant +
                                      "' is not epsN (ε N mm), loadX (X N·m) or seedN");
  }
  return s;
}

ClaimRig::ClaimRig(const ClaimScenario& scenario) : scenario_(scenario) {
  coord::CheckEpsilon(scenario.epsilon, "scenario " + scenario.name, ExitCode::kConfig);
  exercise_ = experiment::BuiltinExercise(scenario.exercise);
  if (exercise_.load_events.empty()) {
    throw Error(ExitCode::kConfig,
                "exercise '" + scenario.exercise + "' has no load change to score the bound at");
  }
  for (model::LoadEvent& e : exercise_.load_events) {
    if (scenario.load_torque && e.kind == model::LoadEventKind::kTorque)
      e.value = *scenario.load_torque;
  }
  load_time_ = exercise_.load_events.front().time;
  load_torque_ = exercise_.load_events.front().value;
  rig_ = experiment::RigForExercise(model::DefaultRigParams(), exercise_);
  if (scenario.seed) rig_.seed = *scenario.seed;
  trajectory_ = experiment::MakeTrajectory(exercise_, rig_.arm, 1.0 / rig_.control_period);
  setup_ = experiment::DefaultControlSetup(rig_);
  setup_.coordinator_params.epsilon = scenario.epsilon;
  arm_start_ = experiment::StartArmAngles(exercise_, rig_.arm, trajectory_);
  const double ts = period();
  window_begin_ = std::lround((load_time_ - scenario.before) / ts);
  window_end_ = std::lround((load_time_ + scenario.after) / ts);
  onset_ = static_cast<long>(std::floor(load_time_ / ts + 1e-9)) + 1;
  const long duration = std::lround(experiment::ExerciseDuration(exercise_, trajectory_) / ts);
  if (!(window_begin_ >= 0 && window_begin_ < onset_ && onset_ < window_end_ &&
        window_end_ <= duration)) {
    throw Error(ExitCode::kConfig, "scenario " + scenario.name + ": the window [" +
                                       Num(load_time_ - scenario.before) + ", " +
                                       Num(load_time_ + scenario.after) +
                                       "] s does not fit the exercise around its load change");
  }
}

std::string DescribeScenario(const ClaimScenario& s) {
  std::string out = s.exercise + ", ε " + Num(s.epsilon * 1e3) + " mm";
  if (s.load_torque) out += ", load " + Num(*s.load_torque) + " N·m";
  if (s.seed) out += ", seed " + std::to_string(*s.seed);
  return out + ", sim truth (default rig and controllers)";
}

// ---------------------------------------------------------------------------------------
// Coordinator runs and replays

CoordinatorRun RunCoordinator(const ClaimRig& claim, coord::CoordinatorType type) {
  experiment::ControlSetup setup = claim.setup();
  setup.coordinator = type;
  rig::ControlLoop loop(setup, claim.trajectory());
  std::unique_ptr<rig::SimDaq> daq = ActiveDaq(claim.rig());
  daq->plant().Reset(claim.arm_start());
  CoordinatorRun run;
  run.name = std::string(coord::CoordinatorTypeName(type));
  MetricsAccumulator acc{claim.scenario().epsilon, claim.period(), {}};
  session::TickRecord record;
  for (long k = 0; k < claim.window_end(); ++k) {
    if (k == claim.window_begin()) {
      run.at_window_begin = std::make_shared<LoopSnapshot>(LoopSnapshot{loop, daq->plant()});
    }
    const Eigen::Vector2d ea = Tick(*daq, loop, k, record);
    if (k < claim.window_begin()) continue;
    acc.Add(ea, record);
    run.r.push_back({Eigen::Vector2d(record.coord.r1[0], record.coord.r1[1]),
                     Eigen::Vector2d(record.coord.r2[0], record.coord.r2[1])});
    run.measured_ea.emplace_back(record.coord.e_a[0], record.coord.e_a[1]);
  }
  run.metrics = acc.m;
  return run;
}

Detection DetectLoadChange(const ClaimRig& claim, const CoordinatorRun& run, double sigmas) {
  const long b = claim.window_begin(), onset = claim.onset();
  if (run.measured_ea.size() != U(claim.window_end() - b) || onset - b < 2) {
    throw Error(ExitCode::kSoftware, "DetectLoadChange: one measured e_A per window tick expected");
  }
  Detection d;
  d.sigmas = sigmas;
  const double n = static_cast<double>(onset - b);
  for (long k = b; k < onset; ++k) d.mean += run.measured_ea[U(k - b)];
  d.mean /= n;
  Eigen::Vector2d var = Eigen::Vector2d::Zero();
  for (long k = b; k < onset; ++k) {
    var += (run.measured_ea[U(k - b)] - d.mean).cwiseAbs2();
  }
  d.sigma = (var / (n - 1)).cwiseSqrt();
  d.tick = claim.window_end();
  for (long k = onset; k < claim.window_end(); ++k) {
    const Eigen::Vector2d dev = (run.measured_ea[U(k - b)] - d.mean).cwiseAbs();
    if (dev[0] > sigmas * d.sigma[0] || dev[1] > sigmas * d.sigma[1]) {
      d.tick = k;
      break;
    }
  }
  return d;
}

namespace {

// Simulates window ticks [from, window_end) from a snapshot taken at `from`, with the
// compensation `r` (per window tick) through the override; `on_tick(k, ea, record)`.
// `snapshots_at` (sorted ticks ≥ from) are copied into `snapshots` as they pass.
template <class OnTick>
void SimulateWindow(const ClaimRig& claim, rig::SimDaq& daq, rig::ControlLoop& loop,
                    const LoopSnapshot& from_state, long from, const std::vector<Compensation>& r,
                    OnTick&& on_tick, const std::vector<long>* snapshots_at = nullptr,
                    std::vector<std::shared_ptr<LoopSnapshot>>* snapshots = nullptr) {
  loop = from_state.loop;
  daq.plant() = from_state.plant;
  const rig::CompensationOverride override{claim.window_begin(), r};
  loop.SetCompensationOverride(&override);
  session::TickRecord record;
  std::size_t next_snapshot = 0;
  for (long k = from; k < claim.window_end(); ++k) {
    while (snapshots_at && next_snapshot < snapshots_at->size() &&
           (*snapshots_at)[next_snapshot] == k) {
      (*snapshots)[next_snapshot] = std::make_shared<LoopSnapshot>(LoopSnapshot{loop, daq.plant()});
      (*snapshots)[next_snapshot]->loop.SetCompensationOverride(nullptr);
      ++next_snapshot;
    }
    const Eigen::Vector2d ea = Tick(daq, loop, k, record);
    on_tick(k, ea, record);
  }
  loop.SetCompensationOverride(nullptr);
}

}  // namespace

WindowMetrics ReplayCompensation(const ClaimRig& claim, const CoordinatorRun& start,
                                 const std::vector<Compensation>& r) {
  if (r.size() != U(claim.window_end() - claim.window_begin())) {
    throw Error(ExitCode::kSoftware, "ReplayCompensation: one R per window tick expected");
  }
  std::unique_ptr<rig::SimDaq> daq = ActiveDaq(claim.rig());
  rig::ControlLoop loop = start.at_window_begin->loop;
  MetricsAccumulator acc{claim.scenario().epsilon, claim.period(), {}};
  SimulateWindow(
      claim, *daq, loop, *start.at_window_begin, claim.window_begin(), r,
      [&](long, const Eigen::Vector2d& ea, const session::TickRecord& rec) { acc.Add(ea, rec); });
  return acc.m;
}

// ---------------------------------------------------------------------------------------
// The oracle

namespace {

enum class Objective { kPNorm, kOutside };

// The shared state of one start's optimisation: the knots, the start's R, the workers.
class WindowProblem {
 public:
  // `robot_limit` (optional): per robot and axis, the own error above which the penalty
  // residuals weight·max(0, |e_i| − limit)/scale act.
  WindowProblem(const ClaimRig& claim, const CoordinatorRun& start, const std::vector<long>& knots,
                double r_limit, int threads,
                const std::optional<std::array<std::array<double, 2>, 2>>& robot_limit = {},
                double robot_weight = 0)
      : claim_(claim),
        start_(start),
        knots_(knots),
        r_limit_(r_limit),
        robot_limit_(robot_limit),
        robot_weight_(robot_weight) {
    for (int t = 0; t < std::max(1, threads); ++t) {
      workers_.push_back(std::make_unique<Worker>(claim, *start.at_window_begin));
    }
    n_ticks_ = claim.window_end() - claim.window_begin();
  }

  int parameters() const { return static_cast<int>(knots_.size()) * 4; }
  long residuals() const { return n_ticks_ * (robot_limit_ ? 6 : 2); }

  // R(k) = clamp(R_start(k) + Σ θ_j φ_j(k)) on every window tick.
  void Schedule(const double* theta, std::vector<Compensation>& r) const {
    r = start_.r;
    const long b = claim_.window_begin();
    for (std::size_t j = 0; j + 1 < knots_.size(); ++j) {
      const long k0 = knots_[j], k1 = knots_[j + 1];
      for (long k = k0; k < k1 + (j + 2 == knots_.size() ? 1 : 0) && k < claim_.window_end(); ++k) {
        const double s = static_cast<double>(k - k0) / static_cast<double>(k1 - k0);
        for (int c = 0; c < 4; ++c) {
          const double v = (1 - s) * theta[j * 4 + U(c)] + s * theta[(j + 1) * 4 + U(c)];
          r[U(k - b)][U(c / 2)][c % 2] += v;
        }
      }
    }
    for (Compensation& rr : r) {
      for (Eigen::Vector2d& v : rr) v = v.cwiseMax(-r_limit_).cwiseMin(r_limit_);
    }
  }

  // Residual of one tick and axis.
  static double Residual(Objective o, double p, double scale, double eps, double ea) {
    const double e = std::abs(ea);
    if (o == Objective::kPNorm) return std::pow(e / scale, 0.5 * p);
    return std::max(0.0, e - eps) / scale;
  }

  struct Evaluation {
    std::vector<Compensation> r;
    std::vector<Eigen::Vector2d> ea;  // per window tick
    std::vector<Compensation> e;      // each robot's own error x_i − x_i^d per window tick
    WindowMetrics metrics;
  };

  static Compensation OwnErrors(const session::TickRecord& rec) {
    Compensation e;
    for (std::size_t i = 0; i < 2; ++i) {
      e[i] = Eigen::Vector2d(rec.robot[i].x[0] - rec.robot[i].xd[0],
                             rec.robot[i].x[1] - rec.robot[i].xd[1]);
    }
    return e;
  }

  // All residuals of window tick i (2 of e_A, then 4 of the robots' own errors if limited).
  void TickResiduals(Objective o, double p, double scale, const Eigen::Vector2d& ea,
                     const Compensation& e, long i, double* out) const {
    const double eps = claim_.scenario().epsilon;
    for (int a = 0; a < 2; ++a) out[i * 2 + a] = Residual(o, p, scale, eps, ea[a]);
    if (!robot_limit_) return;
    double* r = out + n_ticks_ * 2 + i * 4;
    for (std::size_t robot = 0; robot < 2; ++robot) {
      for (std::size_t a = 0; a < 2; ++a) {
        r[robot * 2 + a] = robot_weight_ *
                           std::max(0.0, std::abs(e[robot][static_cast<Eigen::Index>(a)]) -
                                             (*robot_limit_)[robot][a]) /
                           scale;
      }
    }
  }

  // Full window at θ, keeping snapshots at the knots (for the Jacobian) when asked.
  void Evaluate(const double* theta, Evaluation& out, bool keep_snapshots) {
    Worker& w = *workers_[0];
    Schedule(theta, out.r);
    out.ea.assign(U(n_ticks_), Eigen::Vector2d::Zero());
    out.e.assign(U(n_ticks_), Compensation{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()});
    MetricsAccumulator acc{claim_.scenario().epsilon, claim_.period(), {}};
    snapshots_.assign(knots_.size(), nullptr);
    SimulateWindow(
        claim_, *w.daq, w.loop, *start_.at_window_begin, claim_.window_begin(), out.r,
        [&](long k, const Eigen::Vector2d& ea, const session::TickRecord& rec) {
          out.ea[U(k - claim_.window_begin())] = ea;
          out.e[U(k - claim_.window_begin())] = OwnErrors(rec);
          acc.Add(ea, rec);
        },
        keep_snapshots ? &knots_ : nullptr, keep_snapshots ? &snapshots_ : nullptr);
    out.metrics = acc.m;
    ++evaluations_;
  }

  // Forward-difference Jacobian (row-major, residuals × parameters) at θ after Evaluate(θ,
  // base, true): column (j, c) is simulated from the knot where φ_j starts.
  void Jacobian(const double* theta, const Evaluation& base, Objective o, double p, double scale,
                double h, double* jac) {
    const int n = parameters();
    const long m = residuals();
    std::fill(jac, jac + m * n, 0.0);
    std::vector<double> base_res(U(m), 0.0);
    for (long i = 0; i < n_ticks_; ++i) {
      TickResiduals(o, p, scale, base.ea[U(i)], base.e[U(i)], i, base_res.data());
    }
    std::atomic<int> next{0};
    auto work = [&](Worker& w) {
      std::vector<double> perturbed(theta, theta + n);
      std::vector<double> res(U(m), 0.0);
      std::vector<Compensation> r;
      for (int col = next++; col < n; col = next++) {
        const std::size_t j = U(col / 4);
        const std::size_t from_knot = j == 0 ? 0 : j - 1;
        const long from = knots_[from_knot];
        perturbed[U(col)] = theta[col] + h;
        Schedule(perturbed.data(), r);
        perturbed[U(col)] = theta[col];
        SimulateWindow(claim_, *w.daq, w.loop, *snapshots_[from_knot], from, r,
                       [&](long k, const Eigen::Vector2d& ea, const session::TickRecord& rec) {
                         const long i = k - claim_.window_begin();
                         TickResiduals(o, p, scale, ea, OwnErrors(rec), i, res.data());
                         for (int a = 0; a < 2; ++a) {
                           const long row = i * 2 + a;
                           jac[row * n + col] = (res[U(row)] - base_res[U(row)]) / h;
                         }
                         if (!robot_limit_) return;
                         for (long c = 0; c < 4; ++c) {
                           const long row = n_ticks_ * 2 + i * 4 + c;
                           jac[row * n + col] = (res[U(row)] - base_res[U(row)]) / h;
                         }
                       });
        ++evaluations_;
      }
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < workers_.size(); ++t)
      pool.emplace_back(work, std::ref(*workers_[t]));
    work(*workers_[0]);
    for (std::thread& t : pool) t.join();
  }

  long evaluations() const { return evaluations_; }

 private:
  struct Worker {
    Worker(const ClaimRig& claim, const LoopSnapshot& s)
        : daq(ActiveDaq(claim.rig())), loop(s.loop) {}
    std::unique_ptr<rig::SimDaq> daq;
    rig::ControlLoop loop;
  };
  const ClaimRig& claim_;
  const CoordinatorRun& start_;
  const std::vector<long>& knots_;
  double r_limit_;
  std::optional<std::array<std::array<double, 2>, 2>> robot_limit_;
  double robot_weight_ = 0;
  long n_ticks_ = 0;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<std::shared_ptr<LoopSnapshot>> snapshots_;
  std::atomic<long> evaluations_{0};
};

// The best true results seen, over every full evaluation.
// With a per-robot limit only R meeting it count.
struct BestTracker {
  OracleSolution by_max, by_time;
  bool any = false;
  std::optional<std::array<std::array<double, 2>, 2>> robot_limit;
  bool Feasible(const WindowMetrics& m) const { return WithinRobotPeakLimit(m, robot_limit); }
  void Offer(const std::string& label, const WindowMetrics& m, const std::vector<Compensation>& r) {
    if (!Feasible(m)) return;
    if (!any || m.max_abs_ea < by_max.metrics.max_abs_ea) by_max = {label, m, r};
    if (!any || m.time_outside < by_time.metrics.time_outside ||
        (m.time_outside == by_time.metrics.time_outside &&
         m.max_abs_ea < by_time.metrics.max_abs_ea)) {
      by_time = {label, m, r};
    }
    any = true;
  }
};

class WindowCost final : public ceres::CostFunction {
 public:
  WindowCost(WindowProblem& problem, Objective o, double p, double scale, double epsilon, double h,
             BestTracker& best, std::string label)
      : problem_(problem),
        o_(o),
        p_(p),
        scale_(scale),
        epsilon_(epsilon),
        h_(h),
        best_(best),
        label_(std::move(label)) {
    set_num_residuals(static_cast<int>(problem.residuals()));
    mutable_parameter_block_sizes()->push_back(problem.parameters());
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    WindowProblem::Evaluation base;
    problem_.Evaluate(parameters[0], base, jacobians != nullptr && jacobians[0] != nullptr);
    best_.Offer(label_, base.metrics, base.r);
    for (std::size_t i = 0; i < base.ea.size(); ++i) {
      problem_.TickResiduals(o_, p_, scale_, base.ea[i], base.e[i], static_cast<long>(i),
                             residuals);
    }
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      problem_.Jacobian(parameters[0], base, o_, p_, scale_, h_, jacobians[0]);
    }
    return true;
  }

 private:
  WindowProblem& problem_;
  Objective o_;
  double p_, scale_, epsilon_, h_;
  BestTracker& best_;
  std::string label_;
};

}  // namespace

std::vector<long> KnotTicks(const ClaimRig& claim, const OracleSettings& s) {
  return KnotTicks(claim, s, claim.onset());
}

std::vector<long> KnotTicks(const ClaimRig& claim, const OracleSettings& s, long first) {
  if (first < claim.onset()) {
    throw Error(ExitCode::kSoftware, "KnotTicks: R may not change before the onset");
  }
  const double ts = claim.period();
  const long fine = std::max(1L, std::lround(s.fine_step / ts));
  const long coarse = std::max(1L, std::lround(s.coarse_step / ts));
  const long fine_end = first + std::lround(s.fine_span / ts);
  std::vector<long> knots;
  for (long k = first; k < claim.window_end() - 1; k += (k < fine_end ? fine : coarse)) {
    knots.push_back(k);
  }
  knots.push_back(claim.window_end() - 1);
  return knots;
}

OracleSettings CoarseOracleSettings() {
  OracleSettings s;
  s.fine_step = 0.02;
  s.fine_span = 0.3;
  s.coarse_step = 0.1;
  s.p_schedule = {8, 32};
  s.iterations_per_stage = 4;
  s.starts_to_optimise = 1;
  return s;
}

OracleSettings FineOracleSettings() {
  OracleSettings s;
  s.coarse_first = true;
  return s;
}

std::vector<coord::CoordinatorType> ShippedCoordinators() {
  return {coord::CoordinatorType::kNone, coord::CoordinatorType::kCrisp,
          coord::CoordinatorType::kFuzzy, coord::CoordinatorType::kPredictive};
}

std::vector<CoordinatorRun> RunShippedCoordinators(const ClaimRig& claim) {
  std::vector<CoordinatorRun> runs;
  for (coord::CoordinatorType type : ShippedCoordinators()) {
    runs.push_back(RunCoordinator(claim, type));
  }
  return runs;
}

double ShippedRLimit(const coord::CoordinatorParams<double>& params) {
  return std::max(params.r_max + params.output_width, params.predictive.r_limit);
}

std::string ShippedRLimitSource(const coord::CoordinatorParams<double>& params) {
  return params.predictive.r_limit >= params.r_max + params.output_width
             ? "predictive.r_limit"
             : "crisp/fuzzy r_max + output_width";
}

bool WithinRobotPeakLimit(const WindowMetrics& m, const std::optional<RobotPeakLimits>& limit) {
  if (!limit) return true;
  for (std::size_t i = 0; i < 2; ++i) {
    for (std::size_t a = 0; a < 2; ++a) {
      if (m.peak_e[i][a] > (*limit)[i][a]) return false;
    }
  }
  return true;
}

void CheckBoundNotAboveStarts(const OracleResult& result,
                              const std::vector<CoordinatorRun>& starts) {
  for (const CoordinatorRun& r : starts) {
    // Outside the per-robot limit a start is not in the restricted set: no result to beat.
    if (!WithinRobotPeakLimit(r.metrics, result.robot_peak_limit)) continue;
    if (result.by_max.metrics.max_abs_ea > r.metrics.max_abs_ea) {
      throw Error(ExitCode::kSoftware,
                  "bound above the " + r.name + " coordinator's own result (max |e_A| " +
                      Num(result.by_max.metrics.max_abs_ea * 1e3, "%.4f") + " > " +
                      Num(r.metrics.max_abs_ea * 1e3, "%.4f") + " mm): the oracle is broken");
    }
    if (result.by_time.metrics.time_outside > r.metrics.time_outside) {
      throw Error(ExitCode::kSoftware,
                  "bound above the " + r.name + " coordinator's own result (time outside ε " +
                      Num(result.by_time.metrics.time_outside * 1e3, "%.0f") + " > " +
                      Num(r.metrics.time_outside * 1e3, "%.0f") + " ms): the oracle is broken");
    }
  }
}

std::vector<double> CarryCorrection(const std::vector<double>& theta, const std::vector<long>& from,
                                    const std::vector<long>& to) {
  if (from.empty() || theta.size() != from.size() * 4) {
    throw Error(ExitCode::kSoftware, "CarryCorrection: 4 values per knot expected");
  }
  std::vector<double> out(to.size() * 4, 0.0);
  for (std::size_t i = 0; i < to.size(); ++i) {
    const long k = to[i];
    if (k <= from.front() || k >= from.back()) {
      const std::size_t j = k <= from.front() ? 0 : from.size() - 1;
      for (std::size_t c = 0; c < 4; ++c) out[i * 4 + c] = theta[j * 4 + c];
      continue;
    }
    const std::size_t j =
        static_cast<std::size_t>(std::upper_bound(from.begin(), from.end(), k) - from.begin()) - 1;
    const double s = static_cast<double>(k - from[j]) / static_cast<double>(from[j + 1] - from[j]);
    for (std::size_t c = 0; c < 4; ++c) {
      out[i * 4 + c] = (1 - s) * theta[j * 4 + c] + s * theta[(j + 1) * 4 + c];
    }
  }
  return out;
}

namespace {

// |R| per robot and axis: the largest output any shipped coordinator can produce, or more if a
// start's own R went further.
double BoundRLimit(const ClaimRig& claim, const std::vector<CoordinatorRun>& starts) {
  double limit = ShippedRLimit(claim.setup().coordinator_params);
  for (const CoordinatorRun& s : starts) {
    for (const Compensation& r : s.r) {
      limit = std::max({limit, r[0].cwiseAbs().maxCoeff(), r[1].cwiseAbs().maxCoeff()});
    }
  }
  return limit;
}

// The per-robot limit [robot][axis]: the fuzzy start's own peaks + `margin`.
std::array<std::array<double, 2>, 2> RobotPeakLimit(const std::vector<CoordinatorRun>& starts,
                                                    double margin) {
  const CoordinatorRun* fuzzy = nullptr;
  for (const CoordinatorRun& s : starts) {
    if (s.name == coord::CoordinatorTypeName(coord::CoordinatorType::kFuzzy)) fuzzy = &s;
  }
  if (!fuzzy) {
    throw Error(ExitCode::kSoftware,
                "ComputeBound: the per-robot limit is the fuzzy start's peaks: no fuzzy start");
  }
  std::array<std::array<double, 2>, 2> limit{};
  for (std::size_t i = 0; i < 2; ++i) {
    for (std::size_t a = 0; a < 2; ++a) limit[i][a] = fuzzy->metrics.peak_e[i][a] + margin;
  }
  return limit;
}

// The optimisation of one claim run: the state its passes and stages share.
class BoundSearch {
 public:
  BoundSearch(const ClaimRig& claim, const OracleSettings& settings, const OracleNote& note,
              OracleResult& result, BestTracker& best)
      : claim_(claim), settings_(settings), note_(note), result_(result), best_(best) {}

  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  bool all_converged() const { return all_converged_; }

  // One pass of stages on `pass_knots` from θ (updated in place).
  void RunPass(const CoordinatorRun& start, double scale, const std::vector<long>& pass_knots,
               const OracleSettings& pass, const std::string& grid_name,
               std::vector<double>& theta) {
    WindowProblem problem(claim_, start, pass_knots, result_.r_limit, settings_.threads,
                          result_.robot_peak_limit, settings_.robot_peak_weight);
    std::vector<std::pair<Objective, double>> stages;
    for (double p : pass.p_schedule) stages.emplace_back(Objective::kPNorm, p);
    if (pass.outside_stage) stages.emplace_back(Objective::kOutside, 0.0);
    for (const auto& [objective, p] : stages) {
      if (settings_.max_seconds > 0 && Elapsed() > settings_.max_seconds) {
        result_.cut_short = true;
        break;
      }
      // Nothing left for the outside stage when some R already stays inside ±ε throughout.
      if (objective == Objective::kOutside && best_.by_time.metrics.time_outside == 0.0) continue;
      RunStage(problem, start.name, objective, p, scale, pass.iterations_per_stage, grid_name,
               theta);
    }
    result_.evaluations += problem.evaluations();
  }

 private:
  void RunStage(WindowProblem& problem, const std::string& start_name, Objective objective,
                double p, double scale, int iterations, const std::string& grid_name,
                std::vector<double>& theta) {
    const std::string label = start_name + "+optimised";
    auto* cost = new WindowCost(problem, objective, p, scale, claim_.scenario().epsilon,
                                settings_.fd_step, best_, label);
    ceres::Problem ceres_problem;
    // R is clamped to ±R_limit in Schedule; the bounds on θ are there for what they do to
    // the trust region: with bounds Ceres adds a projected line search to each step, which
    // costs about one more Jacobian per iteration but measured far better (elbow_flexion,
    // coarse grid: 1.42 mm with it, 2.69 mm without, at 2386 against 691 windows).
    ceres_problem.AddResidualBlock(cost, nullptr, theta.data());
    for (int i = 0; i < problem.parameters(); ++i) {
      ceres_problem.SetParameterLowerBound(theta.data(), i, -2 * result_.r_limit);
      ceres_problem.SetParameterUpperBound(theta.data(), i, 2 * result_.r_limit);
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    options.max_num_iterations = iterations;
    options.function_tolerance = 1e-5;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &ceres_problem, &summary);
    WindowProblem::Evaluation end;
    problem.Evaluate(theta.data(), end, false);
    best_.Offer(label, end.metrics, end.r);
    OracleStage stage;
    stage.start = start_name;
    stage.grid = grid_name;
    stage.objective = objective == Objective::kPNorm ? "p=" + Num(p) : "outside";
    stage.iterations = static_cast<int>(summary.iterations.size()) - 1;
    stage.termination = ceres::TerminationTypeToString(summary.termination_type);
    stage.converged = summary.termination_type == ceres::CONVERGENCE;
    stage.max_abs_ea = end.metrics.max_abs_ea;
    stage.time_outside = end.metrics.time_outside;
    stage.seconds = Elapsed();
    all_converged_ = all_converged_ && stage.converged;
    if (note_) {
      note_("bound: " + claim_.scenario().name + " from " + start_name + " (" + grid_name +
            " grid) " + stage.objective + ": " + std::to_string(stage.iterations) +
            " iterations, " + stage.termination + ", max |e_A| " +
            Num(stage.max_abs_ea * 1e3, "%.3f") + " mm, outside " +
            Num(stage.time_outside * 1e3, "%.0f") + " ms");
    }
    result_.stages.push_back(stage);
  }

  const ClaimRig& claim_;
  const OracleSettings& settings_;
  const OracleNote& note_;
  OracleResult& result_;
  BestTracker& best_;
  const std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  bool all_converged_ = true;
};

}  // namespace

OracleResult ComputeBound(const ClaimRig& claim, const std::vector<CoordinatorRun>& starts,
                          const OracleSettings& settings, const OracleNote& note) {
  if (starts.empty()) throw Error(ExitCode::kSoftware, "ComputeBound: no start");
  OracleResult result;
  BestTracker best;
  BoundSearch search(claim, settings, note, result, best);
  result.r_limit = BoundRLimit(claim, starts);
  if (settings.robot_peak_margin) {
    result.robot_peak_limit = RobotPeakLimit(starts, *settings.robot_peak_margin);
    best.robot_limit = result.robot_peak_limit;
  }
  // Every start replayed through the override (θ = 0): a coordinator's own result, reproduced;
  // only those meeting the per-robot limit (if any) are results and optimised.
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const WindowMetrics m = ReplayCompensation(claim, starts[i], starts[i].r);
    ++result.evaluations;
    result.starts.emplace_back(starts[i].name, m);
    best.Offer(starts[i].name, m, starts[i].r);
    if (best.Feasible(m)) order.emplace_back(m.max_abs_ea, i);
  }
  std::sort(order.begin(), order.end());
  if (order.empty()) {  // only with a per-robot limit: no known R in the set, so no result
    throw Error(ExitCode::kDataError,
                "bound: " + claim.scenario().name +
                    ": no start coordinator keeps each robot's own peak error within the fuzzy "
                    "coordinator's + " +
                    Num(*settings.robot_peak_margin * 1e3) +
                    " mm: the restricted oracle has no feasible start");
  }

  const OracleSettings coarse = CoarseOracleSettings();
  const int n_opt = std::min<int>(settings.starts_to_optimise, static_cast<int>(order.size()));
  for (int s = 0; s < n_opt && !result.cut_short; ++s) {
    const CoordinatorRun& start = starts[order[U(s)].second];
    // Scale: the start's true max, so residuals are O(1).
    const double scale = std::max(1e-6, order[U(s)].first);
    // The first tick R may leave the start's: the onset, or that start's detection.
    std::optional<Detection> detection;
    if (settings.hold_until_detection) {
      detection = DetectLoadChange(claim, start, settings.detection_sigmas);
    }
    const long first = detection ? detection->tick : claim.onset();
    if (s == 0) {
      result.free_from = first;
      result.detection = detection;
    }
    if (first >= claim.window_end() - 1) continue;  // never detected: R stays the start's
    const std::vector<long> knots = KnotTicks(claim, settings, first);
    if (s == 0) {
      result.knots = static_cast<int>(knots.size());
      result.parameters = result.knots * 4;
    }
    std::vector<double> theta;
    if (settings.coarse_first) {
      const std::vector<long> coarse_knots = KnotTicks(claim, coarse, first);
      OracleSettings coarse_pass = coarse;
      coarse_pass.outside_stage = false;  // the fine pass has the outside stage
      std::vector<double> coarse_theta(coarse_knots.size() * 4, 0.0);
      search.RunPass(start, scale, coarse_knots, coarse_pass, "coarse", coarse_theta);
      theta = CarryCorrection(coarse_theta, coarse_knots, knots);
    } else {
      theta.assign(knots.size() * 4, 0.0);
    }
    if (!result.cut_short) {
      search.RunPass(start, scale, knots, settings, settings.coarse_first ? "fine" : "grid", theta);
    }
  }
  result.by_max = best.by_max;
  result.by_time = best.by_time;
  result.converged = search.all_converged() && !result.cut_short && !result.stages.empty();
  result.seconds = search.Elapsed();
  return result;
}

}  // namespace fhc::tune

namespace fhc::tune {
namespace {

std::string Mm(double m) { return Num(m * 1e3, "%.4f"); }
std::string Ms(double s) { return Num(s * 1e3, "%.0f"); }

void MetricsYaml(std::string& out, const std::string& indent, const WindowMetrics& m) {
  out += indent + "max_abs_e_a_mm: " + Mm(m.max_abs_ea) + "  # true e_A, both axes\n";
  out += indent + "time_outside_epsilon_ms: " + Ms(m.time_outside) + "\n";
  out += indent + "measured_max_abs_e_a_mm: " + Mm(m.measured_max_abs_ea) + "\n";
  out += indent + "measured_time_outside_epsilon_ms: " + Ms(m.measured_time_outside) + "\n";
  out += indent + "compensated_ms: " + Ms(m.compensated_time) + "\n";
  out += indent + "peak_e1_mm: [" + Mm(m.peak_e[0][0]) + ", " + Mm(m.peak_e[0][1]) + "]\n";
  out += indent + "peak_e2_mm: [" + Mm(m.peak_e[1][0]) + ", " + Mm(m.peak_e[1][1]) + "]\n";
}

}  // namespace

namespace {

// What R may reach and where that limit comes from.
std::string RLimitYaml(const ClaimRig& claim, const OracleResult& r) {
  const coord::CoordinatorParams<double>& cp = claim.setup().coordinator_params;
  return "r_limit_mm: " + Mm(r.r_limit) +
         "  # |R_i| per robot and axis: " + ShippedRLimitSource(cp) +
         ", the largest output any shipped coordinator (none, crisp, fuzzy, predictive) can "
         "produce\n" +
         "r_limit_of: {crisp_fuzzy_r_max_plus_output_width_mm: " + Mm(cp.r_max + cp.output_width) +
         ", predictive_r_limit_mm: " + Mm(cp.predictive.r_limit) + "}\n";
}

std::string PredictiveStartYaml(const coord::PredictiveParams& pp) {
  return "predictive_start: {lookahead_s: " + Num(pp.lookahead) +
         ", rate_filter_tau_s: " + Num(pp.rate_filter_tau) +
         ", engage_ratio: " + Num(pp.engage_ratio) + ", release_ratio: " + Num(pp.release_ratio) +
         ", dwell_s: " + Num(pp.dwell) + ", gain: " + Num(pp.gain) +
         ", response_time_s: " + Num(pp.response_time) + ", lead: " + Num(pp.lead) +
         ", fade_s: " + Num(pp.fade) + ", r_limit_mm: " + Num(pp.r_limit * 1e3) +
         ", share_floor_mm: " + Num(pp.share_floor * 1e3) +
         ", disturbance_gain: " + Num(pp.disturbance_gain) +
         "}  # control.coordinator.predictive.* of the predictive start\n";
}

std::string GridAndSolverYaml(const OracleSettings& s, const OracleResult& r) {
  std::string out = "grid: {fine_step_ms: " + Num(s.fine_step * 1e3) +
                    ", fine_span_ms: " + Num(s.fine_span * 1e3) +
                    ", coarse_step_ms: " + Num(s.coarse_step * 1e3) +
                    ", knots: " + std::to_string(r.knots) +
                    ", parameters: " + std::to_string(r.parameters) + "}\n";
  std::string p;
  for (double v : s.p_schedule) p += (p.empty() ? "" : ", ") + Num(v);
  out += "solver: {method: levenberg_marquardt, p_schedule: [" + p +
         "], outside_stage: " + (s.outside_stage ? "true" : "false") +
         ", iterations_per_stage: " + std::to_string(s.iterations_per_stage) +
         ", fd_step_mm: " + Num(s.fd_step * 1e3) +
         ", starts_optimised: " + std::to_string(s.starts_to_optimise) +
         ", coarse_first: " + (s.coarse_first ? "true" : "false") + "}\n";
  return out;
}

// The causal bound's restrictions; empty for the bound itself.
std::string RestrictedYaml(const ClaimRig& claim, const OracleSettings& s, const OracleResult& r) {
  if (!s.hold_until_detection && !s.robot_peak_margin) return "";
  std::string out = "restricted: {hold_until_detection: " +
                    std::string(s.hold_until_detection ? "true" : "false") +
                    ", free_from_s: " + Num(r.free_from * claim.period());
  if (r.detection) {
    out += ", detection_sigmas: " + Num(r.detection->sigmas) + ", noise_sigma_mm: [" +
           Mm(r.detection->sigma[0]) + ", " + Mm(r.detection->sigma[1]) + "]";
  }
  if (r.robot_peak_limit) {
    const auto& l = *r.robot_peak_limit;
    out += ", robot_peak_margin_mm: " + Mm(*s.robot_peak_margin) + ", robot_peak_limit_mm: [[" +
           Mm(l[0][0]) + ", " + Mm(l[0][1]) + "], [" + Mm(l[1][0]) + ", " + Mm(l[1][1]) + "]]";
  }
  return out + "}\n";
}

// The results: both bounds, every start's own run and every stage.
std::string ResultsYaml(const OracleResult& r) {
  std::string out = "bound_by_max:\n  start: " + r.by_max.start + "\n";
  MetricsYaml(out, "  ", r.by_max.metrics);
  out += "bound_by_time:\n  start: " + r.by_time.start + "\n";
  MetricsYaml(out, "  ", r.by_time.metrics);
  out += "starts:\n";
  for (const auto& [name, m] : r.starts) {
    out += "  " + name + ":\n";
    MetricsYaml(out, "    ", m);
  }
  out += "stages:\n";
  for (const OracleStage& st : r.stages) {
    out += "  - {start: " + st.start + ", grid: " + st.grid + ", objective: \"" + st.objective +
           "\", iterations: " + std::to_string(st.iterations) + ", termination: " + st.termination +
           ", max_abs_e_a_mm: " + Mm(st.max_abs_ea) +
           ", time_outside_epsilon_ms: " + Ms(st.time_outside) +
           ", seconds: " + Num(st.seconds, "%.2f") + "}\n";
  }
  return out;
}

}  // namespace

std::string DescribeRestrictions(const ClaimRig& claim, const OracleSettings& s,
                                 const OracleResult& r) {
  if (!s.hold_until_detection && !s.robot_peak_margin) return "";
  std::string out = "restricted (the causal bound, not the bound):";
  if (r.detection && r.detection->tick >= claim.window_end()) {
    out += " the load change was never detected (R is its start coordinator's throughout)";
  } else if (r.detection) {
    out +=
        " R held at its start coordinator's until the load change was detected " +
        Num((static_cast<double>(r.free_from) * claim.period() - claim.load_time()) * 1e3, "%.1f") +
        " ms after it (measured e_A " + Num(r.detection->sigmas) +
        "σ out of its pre-load noise, σ " + Num(r.detection->sigma[0] * 1e3, "%.3f") + " / " +
        Num(r.detection->sigma[1] * 1e3, "%.3f") + " mm)";
  }
  if (s.robot_peak_margin) {
    out += std::string(r.detection ? ";" : "") +
           " each robot's own peak error per axis at most the fuzzy coordinator's + " +
           Num(*s.robot_peak_margin * 1e3, "%.2f") + " mm";
  }
  return out;
}

std::string BoundYaml(const ClaimRig& claim, const OracleSettings& s, const OracleResult& r) {
  const ClaimScenario& sc = claim.scenario();
  std::string out =
      s.hold_until_detection || s.robot_peak_margin
          ? "# fhc-tune bound: the causal bound, the optimal-control oracle restricted as "
            "`restricted:` says (README \"How much of the gap is information\")\n"
          : "# fhc-tune bound: the optimal-control oracle (README \"The bound\")\n";
  out += "scenario: \"" + sc.name + "\"\n";
  out += "description: \"" + DescribeScenario(sc) + "\"\n";
  out += "exercise: " + sc.exercise + "\n";
  out += "epsilon_mm: " + Num(sc.epsilon * 1e3) + "\n";
  out += "plant: sim  # the default simulated rig's truth and default controllers\n";
  out += "noise_seed: " + std::to_string(claim.rig().seed) + "\n";
  out += "load_change: {time_s: " + Num(claim.load_time()) +
         ", joint: elbow, torque_nm: " + Num(claim.load_torque()) + "}\n";
  out += "window_s: [" + Num(claim.window_begin() * claim.period()) + ", " +
         Num(claim.window_end() * claim.period()) + "]\n";
  out += "onset_s: " + Num(claim.onset() * claim.period()) +
         "  # R may differ from its start coordinator's from this tick on\n";
  out += RLimitYaml(claim, r);
  out += PredictiveStartYaml(claim.setup().coordinator_params.predictive);
  out += GridAndSolverYaml(s, r);
  out += RestrictedYaml(claim, s, r);
  out += std::string("converged: ") + (r.converged ? "true" : "false") +
         "  # true only if every stage ended in Ceres CONVERGENCE\n";
  out += std::string("cut_short: ") + (r.cut_short ? "true" : "false") + "\n";
  out += "evaluations: " + std::to_string(r.evaluations) + "  # simulated windows\n";
  out += "seconds: " + Num(r.seconds, "%.2f") + "\n";
  return out + ResultsYaml(r);
}

std::string BoundCsv(const ClaimRig& claim, const OracleSettings& s, const OracleResult& r) {
  std::string out = "# fhc-tune bound: " + DescribeScenario(claim.scenario()) + "\n";
  if (const std::string restricted = DescribeRestrictions(claim, s, r); !restricted.empty()) {
    out += "# " + restricted + "\n";
  }
  out += "# by_max from " + r.by_max.start + ": max |e_A| " + Mm(r.by_max.metrics.max_abs_ea) +
         " mm; by_time from " + r.by_time.start + ": " + Ms(r.by_time.metrics.time_outside) +
         " ms outside ε; converged: " + (r.converged ? "true" : "false") +
         (r.cut_short ? " (cut short)" : "") + "\n";
  out += "t,max_R1_x,max_R1_y,max_R2_x,max_R2_y,time_R1_x,time_R1_y,time_R2_x,time_R2_y\n";
  char buf[320];
  for (std::size_t i = 0; i < r.by_max.r.size(); ++i) {
    const Compensation& a = r.by_max.r[i];
    const Compensation& b = r.by_time.r[i];
    std::snprintf(buf, sizeof buf, "%.3f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                  static_cast<double>(claim.window_begin() + static_cast<long>(i)) * claim.period(),
                  a[0][0], a[0][1], a[1][0], a[1][1], b[0][0], b[0][1], b[1][0], b[1][1]);
    out += buf;
  }
  return out;
}

}  // namespace fhc::tune
