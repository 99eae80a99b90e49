// The tuning objective: closed-loop rollouts of whole exercises on a rig model,
// scored per exercise by three terms, all integrals over the scored window [t0, t1]:
//   outside  = ∫ Σ_axes max(0, |e_A| − ε)² dt   — time and depth outside the tolerance (eq. 5)
//   tracking = ∫ Σ_robots Σ_axes e_i² dt         — tracking error of both cuffs (eq. 1)
//   effort   = ∫ Σ_axes (R1² + R2²) dt           — compensation the coordinator injects
// each in m²·s. J = Σ_exercises Σ_terms weight·term.
//
// How the rollout cost is made smooth enough for finite differences:
//  * common random numbers: every rollout of an exercise starts from the same plant state
//    with the same sensor-noise seed, so two parameter vectors see identical noise and the
//    difference of their costs is the effect of the parameters alone;
//  * frozen learning: one warm-up repetition of the exercise with the paper-shaped default
//    coordinator trains the feedforward networks (feedback-error learning), then learning is
//    frozen and every rollout starts from a copy of that trained controller, so a parameter
//    change cannot act through a different learning history;
//  * the cost integrates over thousands of ticks, so each switch event that moves by one
//    tick changes it by O(1/ticks) of its size: central differences with a step of a few
//    percent of ε average over many such events.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fhc/config/binder.h"
#include "fhc/coord/params.h"
#include "fhc/experiment/exercise.h"
#include "fhc/experiment/trajectory_check.h"
#include "fhc/model/rig.h"
#include "fhc/rig/control_loop.h"
#include "fhc/tune/shape.h"

namespace fhc::tune {

/// The three terms of one exercise (SI: m²·s) and the largest |e_A| in the window [m].
struct ObjectiveTerms {
  double outside = 0;
  double tracking = 0;
  double effort = 0;
  double max_e_a = 0;
};

struct TuneWeights {
  double outside = 100.0;
  double tracking = 1.0;
  double effort = 0.1;
};

/// The scored part of each exercise. end = 0: the exercise's whole duration.
struct ScoreWindow {
  double start = 0.0;  ///< [s] the loop runs from 0; ticks before start are not scored
  double end = 0.0;    ///< [s] the run stops here
};

/// How the shape is searched: Levenberg–Marquardt on central-difference Jacobians, then a
/// compass polish at the finite-difference step (lm); or a derivative-free compass (pattern)
/// search from the start in the same box, on the same rollouts (compass, the baseline).
enum class TuneMethod { kLm, kCompass };
constexpr auto EnumNames(TuneMethod) {
  return std::array{std::pair{std::string_view("lm"), TuneMethod::kLm},
                    std::pair{std::string_view("compass"), TuneMethod::kCompass}};
}

struct SolverSettings {
  TuneMethod method = TuneMethod::kLm;
  int max_iterations = 30;
  /// Central-difference step in scaled units (h: absolute; lengths: multiples of ε).
  double fd_step = 0.08;
  int threads = 2;
  /// Ceres stops when the relative cost decrease of a step is below this.
  double function_tolerance = 1e-4;
  /// Compass search: polls (each 2n trial shapes, clamped into the box) at most; the search
  /// (lm's polish too) ends when no poll at the finite-difference step lowers J by more than
  /// function_tolerance (a discrete KKT point), or here, marked not converged.
  int max_polls = 60;
  /// Compass search's first step (scaled units); it halves after every poll without a better
  /// shape, down to fd_step.
  double compass_step = 0.5;
};

/// configs/tune.yaml.
struct TuneSettings {
  TuneWeights weights;
  ShapeBounds bounds;
  ScoreWindow window;
  SolverSettings solver;
};

/// J of one exercise's terms.
double WeightedCost(const ObjectiveTerms& t, const TuneWeights& w) noexcept;

/// One exercise prepared for rollouts: its trajectory, rig, start posture and the trained
/// controller (warm-up done, learning frozen).
class TuneCase {
 public:
  /// Builds the trajectory, checks it as capture does (experiment::CheckTrajectory: every row
  /// and sample reachable, inside the software joint range and speed `limits`) and runs the
  /// warm-up repetition. Throws fhc::Error: kConfig for a trajectory the robots cannot follow
  /// (naming the exercise, the row or time and why), a bad window or setup; kDataError when
  /// the warm-up repetition still leaves a robot's workspace.
  TuneCase(const experiment::Exercise& exercise, const model::RigParams& rig,
           const experiment::ControlSetup& setup, const ScoreWindow& window,
           const experiment::TrajectoryLimits& limits = {});
  /// A case whose rig is already as the rollout runs it (`rig_as_run`: the exercise's load
  /// events and arm attachment, or a recorded session's plant and estimated load, applied),
  /// e.g. a recorded session's (session_case.h). `name` labels it in the report, `label` in
  /// messages ("session DIR"). `span` > 0 ends the exercise there (a session that did not run
  /// to its end is scored over what it recorded), 0 = the exercise's duration.
  TuneCase(std::string name, std::string label, const experiment::Exercise& exercise,
           const model::RigParams& rig_as_run, const experiment::ControlSetup& setup,
           const ScoreWindow& window, const experiment::TrajectoryLimits& limits, double span);
  ~TuneCase();
  TuneCase(TuneCase&&) noexcept;
  TuneCase& operator=(TuneCase&&) noexcept;

  /// One closed-loop rollout with the fuzzy coordinator shaped by `params` — or, when the
  /// case's control setup selects the predictive coordinator, the predictive one with
  /// params.predictive (on the setup's loop timing). Thread-safe: each call owns its loop and
  /// plant.
  ObjectiveTerms Rollout(const coord::CoordinatorParams<double>& params) const;

  const std::string& name() const;
  long ticks() const;
  /// The coordinator its rollouts run (TunedCoordinator::kPredictive iff the setup's type is
  /// predictive) and the control period [s].
  TunedCoordinator coordinator() const;
  double period() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Rollouts of every (point, case) pair on `threads` threads; result[point][case].
std::vector<std::vector<ObjectiveTerms>> EvaluateParallel(
    std::span<const TuneCase> cases, const std::vector<coord::CoordinatorParams<double>>& points,
    int threads);

template <class V>
void Visit(V& v, TuneWeights& w) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("outside", w.outside, Unit("1"), Range(0, 1e9), kOptional,
          "weight of ∫ max(0, |e_A| − ε)² dt (tolerance violation, eq. 5)");
  v.Field("tracking", w.tracking, Unit("1"), Range(0, 1e9), kOptional,
          "weight of ∫ Σ e_i² dt over both robots and axes (eq. 1)");
  v.Field("effort", w.effort, Unit("1"), Range(0, 1e9), kOptional,
          "weight of ∫ (R1² + R2²) dt (compensation effort)");
}
template <class V>
void Visit(V& v, PredictiveBounds& b) {
  using config::kOptional;
  static constexpr const char* kDocs[kNumPredictiveParams] = {
      "[lower, upper] of the look-ahead T in multiples of 10 ms (lower − fd_step >= the period)",
      "[lower, upper] of the engage ratio κ (upper + fd_step <= 1)",
      "[lower, upper] of the release ratio h_p (upper + fd_step < κ's lower − fd_step)",
      "[lower, upper] of the gain K",
      "[lower, upper] of the response time τ_c in multiples of 10 ms (lower − fd_step >= the "
      "period)"};
  for (int j = 0; j < kNumPredictiveParams; ++j) {
    v.Field(kPredictiveParamNames[static_cast<std::size_t>(j)],
            b.range[static_cast<std::size_t>(j)], kOptional, kDocs[j]);
  }
}
template <class V>
void Visit(V& v, ShapeBounds& b) {
  using config::kOptional;
  static constexpr const char* kDocs[kNumShapeParams] = {
      "[lower, upper] of h (release at h·ε)",
      "[lower, upper] of δ in multiples of ε (keep upper < 0.5)",
      "[lower, upper] of the e_i slope s in multiples of ε",
      "[lower, upper] of the e_A slope w in multiples of ε (Fig. 5)",
      "[lower, upper] of R_max in multiples of ε (Fig. 6)",
      "[lower, upper] of the output half-width W in multiples of ε"};
  for (int k = 0; k < kNumShapeParams; ++k) {
    v.Field(kShapeParamNames[static_cast<std::size_t>(k)], b.range[static_cast<std::size_t>(k)],
            kOptional, kDocs[k]);
  }
  v.Section("predictive", b.predictive, kOptional,
            "boxes of the predictive coordinator's tuned parameters (control type predictive)");
}
template <class V>
void Visit(V& v, ScoreWindow& w) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("start", w.start, Unit("s"), Range(0, 1e5), kOptional,
          "score from this time on (the loop always runs from 0)");
  v.Field("end", w.end, Unit("s"), Range(0, 1e5), kOptional,
          "stop each run here (0: the exercise's duration)");
}
template <class V>
void Visit(V& v, SolverSettings& s) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("method", s.method, kOptional,
          "lm (Levenberg–Marquardt, then a compass polish at fd_step) or compass (derivative-free "
          "pattern search in the same box: the baseline)");
  v.Field("max_iterations", s.max_iterations, Range(0, 1000), kOptional,
          "Levenberg–Marquardt iterations");
  v.Field("fd_step", s.fd_step, Unit("1"), Range(1e-4, 0.5), kOptional,
          "central-difference step, scaled units (h absolute, lengths × ε)");
  v.Field("threads", s.threads, Range(1, 64), kOptional, "parallel rollouts");
  v.Field("function_tolerance", s.function_tolerance, Unit("1"), Range(0, 1), kOptional,
          "stop when a step lowers the cost by less than this fraction");
  v.Field("max_polls", s.max_polls, Range(0, 10000), kOptional,
          "compass search (and lm's polish): polls at most, each 2n trial shapes");
  v.Field("compass_step", s.compass_step, Unit("1"), Range(1e-4, 10), kOptional,
          "compass search: first step, scaled units (halves down to fd_step)");
}
template <class V>
void Visit(V& v, TuneSettings& s) {
  using config::kOptional;
  v.Section("weights", s.weights, kOptional, "objective weights (terms in m²·s)");
  v.Section("bounds", s.bounds, kOptional, "boxes of the shape parameters (ε is fixed)");
  v.Section("window", s.window, kOptional, "the scored part of every exercise");
  v.Section("solver", s.solver, kOptional, "Ceres settings");
}

}  // namespace fhc::tune
