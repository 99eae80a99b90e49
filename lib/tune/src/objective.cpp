#include "fhc/tune/objective.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "fhc/core/status.h"
#include "fhc/fuzzy/spec.h"
#include "fhc/rig/sim_daq.h"
#include "fhc/rig/sim_run.h"

namespace fhc::tune {

double WeightedCost(const ObjectiveTerms& t, const TuneWeights& w) noexcept {
  return w.outside * t.outside + w.tracking * t.tracking + w.effort * t.effort;
}

struct TuneCase::Impl {
  std::string name;
  control::Trajectory trajectory;
  model::RigParams rig;
  Eigen::Vector2d arm_start;
  long ticks = 0;
  long score_from = 0;
  double period = 1e-3;
  bool predictive = false;
  coord::LoopTiming timing;
  // The trained controller every rollout copies. Built after `trajectory`, which it points
  // to; Impl lives on the heap, so that address never changes.
  std::optional<rig::ControlLoop> warm;
};

TuneCase::TuneCase(const experiment::Exercise& exercise, const model::RigParams& rig,
                   const experiment::ControlSetup& setup, const ScoreWindow& window,
                   const experiment::TrajectoryLimits& limits)
    : TuneCase(exercise.name, "exercise '" + exercise.name + "'", exercise,
               experiment::RigForExercise(rig, exercise), setup, window, limits, 0.0) {}

TuneCase::TuneCase(std::string name, std::string label, const experiment::Exercise& exercise,
                   const model::RigParams& rig_as_run, const experiment::ControlSetup& setup,
                   const ScoreWindow& window, const experiment::TrajectoryLimits& limits,
                   double span)
    : impl_(std::make_unique<Impl>()) {
  Impl& c = *impl_;
  c.name = std::move(name);
  c.trajectory = experiment::MakeTrajectory(exercise, rig_as_run.arm, setup.rate_hz);
  experiment::CheckTrajectory(c.trajectory, setup, limits,
                              exercise.csv.empty() ? label : exercise.csv.string());
  c.rig = rig_as_run;
  c.period = 1.0 / setup.rate_hz;
  c.rig.control_period = c.period;
  c.predictive = setup.coordinator == coord::CoordinatorType::kPredictive;
  c.timing = experiment::CoordinatorTimingFor(setup);
  const double duration = span > 0.0 ? span : experiment::ExerciseDuration(exercise, c.trajectory);
  const double end = window.end > 0 ? window.end : duration;
  if (!(end <= duration + 0.5 * c.period)) {
    throw Error(ExitCode::kConfig, "tune: window.end = " + fuzzy::FormatNumber(end) +
                                       " s is past the end of " + label + " (" +
                                       fuzzy::FormatNumber(duration) + " s" +
                                       (span > 0.0 ? " recorded" : "") + ")");
  }
  if (!(window.start >= 0 && window.start < end)) {
    throw Error(ExitCode::kConfig, "tune: window.start = " + fuzzy::FormatNumber(window.start) +
                                       " s must lie in [0, end = " + fuzzy::FormatNumber(end) +
                                       " s) for " + label);
  }
  c.ticks = std::lround(end / c.period);
  c.score_from = std::lround(window.start / c.period);
  c.arm_start = experiment::StartArmAngles(exercise, rig_as_run.arm, c.trajectory);
  c.warm.emplace(setup, c.trajectory);

  // Warm-up repetition with the configured coordinator and learning as configured; the
  // taught path itself is checked here, once, since it does not depend on the shape.
  rig::SimDaq daq(c.rig);
  const rig::SimRunResult run = rig::RunOnSim(daq, *c.warm, c.arm_start, c.ticks);
  if (run.desired_unreachable_ticks > 0) {
    throw Error(ExitCode::kDataError, "tune: " + label +
                                          " leaves the robots' workspace: the taught " +
                                          "trajectory is unreachable in " +
                                          std::to_string(run.desired_unreachable_ticks) + " of " +
                                          std::to_string(c.ticks) + " ticks");
  }
  for (int r = 0; r < 2; ++r) c.warm->robot(r).SetLearningEnabled(false);
}

TuneCase::~TuneCase() = default;
TuneCase::TuneCase(TuneCase&&) noexcept = default;
TuneCase& TuneCase::operator=(TuneCase&&) noexcept = default;

const std::string& TuneCase::name() const { return impl_->name; }
long TuneCase::ticks() const { return impl_->ticks; }
TunedCoordinator TuneCase::coordinator() const {
  return impl_->predictive ? TunedCoordinator::kPredictive : TunedCoordinator::kFuzzy;
}
double TuneCase::period() const { return impl_->period; }

ObjectiveTerms TuneCase::Rollout(const coord::CoordinatorParams<double>& params) const {
  const Impl& c = *impl_;
  rig::ControlLoop loop = *c.warm;
  loop.coordinator() =
      c.predictive ? coord::Coordinator(coord::CoordinatorType::kPredictive, params, c.timing)
                   : coord::Coordinator(coord::CoordinatorType::kFuzzy, params);
  rig::SimDaq daq(c.rig);
  ObjectiveTerms t;
  long k = 0;
  const double eps = params.epsilon;
  rig::RunOnSim(daq, loop, c.arm_start, c.ticks, [&](const session::TickRecord& r) {
    if (k++ < c.score_from) return;
    for (std::size_t a = 0; a < 2; ++a) {
      const double ea = std::abs(r.coord.e_a[a]);
      const double over = std::max(0.0, ea - eps);
      t.outside += over * over;
      t.max_e_a = std::max(t.max_e_a, ea);
      for (const session::RobotRecord& robot : r.robot) {
        const double e = robot.x[a] - robot.xd[a];
        t.tracking += e * e;
      }
      t.effort += r.coord.r1[a] * r.coord.r1[a] + r.coord.r2[a] * r.coord.r2[a];
    }
  });
  // Rectangle rule: the integrand is sampled once per control period.
  t.outside *= c.period;
  t.tracking *= c.period;
  t.effort *= c.period;
  return t;
}

std::vector<std::vector<ObjectiveTerms>> EvaluateParallel(
    std::span<const TuneCase> cases, const std::vector<coord::CoordinatorParams<double>>& points,
    int threads) {
  const std::size_t n_cases = cases.size();
  const std::size_t tasks = points.size() * n_cases;
  std::vector<std::vector<ObjectiveTerms>> result(points.size(),
                                                  std::vector<ObjectiveTerms>(n_cases));
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < tasks; i = next++) {
      try {
        result[i / n_cases][i % n_cases] = cases[i % n_cases].Rollout(points[i / n_cases]);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  const std::size_t n_threads =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), tasks);
  std::vector<std::thread> pool;
  for (std::size_t i = 1; i < n_threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  return result;
}

}  // namespace fhc::tune
