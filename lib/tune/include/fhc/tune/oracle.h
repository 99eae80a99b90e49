// The bound: an offline optimal-control oracle for what any coordinator acting
// only through the robots' references can reach at an exercise's load change, on the
// closed-loop simulated rig.
//
// Decision variables: the compensations R1(t), R2(t) (2 axes each, [m]) added to the robots'
// references exactly where the coordinator's outputs go (rig::CompensationOverride: the R of
// tick k acts in tick k's command, the coordinator's own information delay). R is
//     R(k) = clamp(R_start(k) + Σ_j θ_j·φ_j(k), ±R_limit)
// with R_start the per-tick output of a start coordinator (every coordinator fhc ships: none
// = zero, crisp, fuzzy, predictive; the run up to the window is that coordinator's, so every
// start is a causal coordinator's run and the oracle at θ = 0 reproduces it bit for bit) and
// φ_j piecewise-linear hat functions on knots from the first tick whose reading can show the
// load change (the onset: R may not anticipate it) to the window's end. R_limit is the
// largest output any shipped coordinator can produce (ShippedRLimit: the paper's R_max + W,
// the predictive coordinator's r_limit), or the largest |R| of a start if that is larger.
//
// Objective: the true |e_A| = |(p1 − p2) − (x1d − x2d)| of the plant's cuff positions p_i
// (not the noisy measured one the coordinator sees), both axes, every tick of the claim
// window (0.5 s before to 1.5 s after the load change). max is not smooth: Levenberg–
// Marquardt minimises Σ_k,a (|e_A|/s)^p, p continued over a schedule (8, 16, 32: ‖e_A‖_p →
// max as p → ∞), then Σ max(0, |e_A| − ε)² (depth and time outside ±ε) from that result. The
// TRUE max and time outside of every evaluated R are tracked and the best kept, so the
// result is never worse than a start (a real coordinator): the bound is the best R the
// oracle found (a local optimum from several starts), not a proof that nothing does better.
//
// Speed: the window is simulated from a snapshot of the whole loop and plant (copies) taken
// at the window's start; the Jacobian is by forward differences, each column simulated only
// from the knot where its hat function starts (earlier ticks cannot change), on `threads`
// threads with common random numbers (the snapshot carries the noise generator).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fhc/control/trajectory.h"
#include "fhc/coord/coordinator.h"
#include "fhc/experiment/control_setup.h"
#include "fhc/experiment/exercise.h"
#include "fhc/model/rig.h"

namespace fhc::tune {

/// One claim run: a shipped exercise with its load change on the default simulated rig and
/// controllers, the coordinator's ε and the variant knobs of README "The bound".
struct ClaimScenario {
  std::string name;                   ///< label, e.g. "elbow_flexion/eps2"
  std::string exercise;               ///< a shipped exercise name
  double epsilon = 3e-3;              ///< ε [m]
  std::optional<double> load_torque;  ///< [N·m] replaces the torque of every torque load event
  std::optional<std::uint64_t> seed;  ///< the sim's sensor-noise seed instead of the default
  double before = 0.5;                ///< window start before the (first) load change [s]
  double after = 1.5;                 ///< window end after it [s]
};

/// "EXERCISE[/epsN|/loadX|/seedN]" (the shared variant names): epsN = ε N mm, loadX = the
/// load change's torque X N·m, seedN = noise seed N. Throws fhc::Error(kUsage) otherwise.
ClaimScenario ParseClaimScenario(const std::string& name);

/// "elbow_flexion, eps 2 mm, load +3.5 N·m at 10 s, seed 2, sim truth (default rig)".
std::string DescribeScenario(const ClaimScenario& scenario);

/// Everything a claim run needs, built once. Not movable: loops point to its trajectory.
class ClaimRig {
 public:
  /// Throws fhc::Error(kConfig) for an unknown exercise, one without a load change, a bad ε
  /// or a window outside the exercise.
  explicit ClaimRig(const ClaimScenario& scenario);
  ClaimRig(const ClaimRig&) = delete;
  ClaimRig& operator=(const ClaimRig&) = delete;

  const ClaimScenario& scenario() const noexcept { return scenario_; }
  const model::RigParams& rig() const noexcept { return rig_; }
  const experiment::ControlSetup& setup() const noexcept { return setup_; }
  const control::Trajectory& trajectory() const noexcept { return trajectory_; }
  const Eigen::Vector2d& arm_start() const noexcept { return arm_start_; }
  double period() const noexcept { return 1.0 / setup_.rate_hz; }
  double load_time() const noexcept { return load_time_; }
  double load_torque() const noexcept { return load_torque_; }
  long window_begin() const noexcept { return window_begin_; }  ///< first scored tick
  long window_end() const noexcept { return window_end_; }      ///< one past the last
  /// The first tick whose reading follows the load change (reading instant > its time).
  long onset() const noexcept { return onset_; }

 private:
  ClaimScenario scenario_;
  experiment::Exercise exercise_;
  model::RigParams rig_;
  control::Trajectory trajectory_;
  experiment::ControlSetup setup_;
  Eigen::Vector2d arm_start_ = Eigen::Vector2d::Zero();
  double load_time_ = 0;
  double load_torque_ = 0;
  long window_begin_ = 0, window_end_ = 0, onset_ = 0;
};

/// The claim window's numbers of one run.
struct WindowMetrics {
  double max_abs_ea = 0;           ///< true |e_A|, max over ticks and both axes [m]
  double time_outside = 0;         ///< [s] true |e_A| > ε on either axis
  double measured_max_abs_ea = 0;  ///< the measured e_A the coordinator sees [m]
  double measured_time_outside = 0;
  double compensated_time = 0;                    ///< [s] R1 or R2 nonzero
  std::array<std::array<double, 2>, 2> peak_e{};  ///< [robot][axis] max |x_i − x_i^d| [m]
};

using Compensation = std::array<Eigen::Vector2d, 2>;  ///< {R1, R2} of one tick [m]

struct LoopSnapshot;  // the whole loop + plant state at a tick (oracle.cpp)

/// A coordinator's own closed run from tick 0 to the window's end.
struct CoordinatorRun {
  std::string name;  ///< "none", "crisp", "fuzzy", "predictive"
  WindowMetrics metrics;
  std::vector<Compensation> r;  ///< its R at every window tick [window_begin, window_end)
  /// The measured e_A it saw at every window tick (what a causal coordinator acts on) [m].
  std::vector<Eigen::Vector2d> measured_ea;
  std::shared_ptr<const LoopSnapshot> at_window_begin;
};

/// When an ideal causal detector sees the load change in a run: the first tick from the onset
/// on at which the measured e_A of either axis leaves the pre-load noise band, |e_A − μ| >
/// sigmas·σ, with μ and σ the mean and standard deviation of that run's measured e_A over the
/// window's pre-load ticks [window_begin, onset). Not any coordinator's own threshold: the
/// earliest a rule that must first see e_A grow out of the sensor noise could act.
struct Detection {
  long tick = 0;                                    ///< window_end when it never leaves the band
  double sigmas = 3;                                ///< the band's half-width in σ
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();   ///< μ per axis [m]
  Eigen::Vector2d sigma = Eigen::Vector2d::Zero();  ///< σ per axis [m]
};
Detection DetectLoadChange(const ClaimRig& rig, const CoordinatorRun& run, double sigmas = 3.0);

CoordinatorRun RunCoordinator(const ClaimRig& rig, coord::CoordinatorType type);

/// Every coordinator fhc ships, in the claim table's order: none, crisp, fuzzy, predictive.
std::vector<coord::CoordinatorType> ShippedCoordinators();
/// RunCoordinator of each shipped coordinator (with the rig's default parameters and ε): the
/// oracle's starts.
std::vector<CoordinatorRun> RunShippedCoordinators(const ClaimRig& rig);

/// The largest |R_i| (per robot and axis) any shipped coordinator can output with these
/// parameters [m]: max(R_max + W of the paper's tables, predictive.r_limit).
double ShippedRLimit(const coord::CoordinatorParams<double>& params);
/// Which coordinator sets ShippedRLimit, e.g. "predictive.r_limit".
std::string ShippedRLimitSource(const coord::CoordinatorParams<double>& params);

struct OracleSettings {
  double fine_step = 0.01;    ///< knot spacing right after the onset [s]
  double fine_span = 0.4;     ///< ... for this long [s]
  double coarse_step = 0.05;  ///< knot spacing afterwards [s]
  double fd_step = 1e-4;      ///< forward-difference step on a knot value [m]
  std::vector<double> p_schedule = {8, 16, 32};
  int iterations_per_stage = 6;
  bool outside_stage = true;   ///< the Σ max(0, |e_A| − ε)² stage after the max stages
  int starts_to_optimise = 1;  ///< the best (smallest true max) starts are optimised
  /// Continuation over the grid: first optimise on the coarse grid (CoarseOracleSettings'
  /// knots, p schedule and iterations), then carry that R onto this grid (its knots contain
  /// the coarse ones, so the correction is represented exactly) and optimise on it.
  bool coarse_first = false;
  int threads = 2;
  double max_seconds = 0;  ///< 0: no limit; else stop (marked not converged) after this
  // Restrictions to what a causal coordinator could do that also keeps each robot's own peak
  // error near the fuzzy coordinator's (the "causal bound"; both off by default: the bound).
  /// R stays the start coordinator's until the start run's DetectLoadChange tick (instead of
  /// the onset): the knots begin there.
  bool hold_until_detection = false;
  double detection_sigmas = 3.0;
  /// Set: each robot's own peak error per axis (WindowMetrics::peak_e) may exceed the fuzzy
  /// start's by at most this [m] (the claim table uses 0.2 mm). Only R meeting it count as results
  /// (and only starts meeting it are optimised); the optimiser sees it as a penalty residual
  /// robot_peak_weight·max(0, |e_i| − limit)/scale per robot, axis and tick.
  std::optional<double> robot_peak_margin;
  double robot_peak_weight = 3.0;
};

/// The coarse grid (fhc-tune bound --grid coarse, the claim-table test): knots every 20 ms
/// for 0.3 s after the onset, then 100 ms; p = 8, 32, 4 iterations each; the best start only.
OracleSettings CoarseOracleSettings();
/// The fine grid (fhc-tune bound --grid fine, the default; bench/oracle_time.sh): the coarse
/// grid first, then knots every 10 ms for 0.4 s, then 50 ms, p = 8, 16, 32, 6 iterations each.
OracleSettings FineOracleSettings();

/// The knot ticks of a grid: from the onset every fine_step for fine_span, then every
/// coarse_step, the last at the window's last tick. The fine grid's contain the coarse grid's.
std::vector<long> KnotTicks(const ClaimRig& rig, const OracleSettings& settings);
/// The same from tick `first` (≥ the onset) instead of the onset.
std::vector<long> KnotTicks(const ClaimRig& rig, const OracleSettings& settings, long first);

/// The grid continuation: the knot values (4 per knot: R1 x, R1 y, R2 x, R2 y) on `to` of the
/// piecewise-linear correction θ on `from` (held constant outside `from`'s span); when `to`
/// contains every knot of `from` the correction is the same at every tick.
std::vector<double> CarryCorrection(const std::vector<double>& theta, const std::vector<long>& from,
                                    const std::vector<long>& to);

struct OracleStage {
  std::string start;      ///< the start coordinator
  std::string grid;       ///< "coarse" (the continuation's first pass) or "fine"
  std::string objective;  ///< "p=8", …, "outside"
  int iterations = 0;
  std::string termination;  ///< Ceres' termination type
  bool converged = false;
  double max_abs_ea = 0;  ///< true max after the stage [m]
  double time_outside = 0;
  double seconds = 0;  ///< wall time since ComputeBound started, at the stage's end
};

struct OracleSolution {
  std::string start;  ///< "crisp", "crisp+optimised", …
  WindowMetrics metrics;
  std::vector<Compensation> r;  ///< per window tick
};

struct OracleResult {
  OracleSolution by_max;   ///< the smallest true max |e_A| found
  OracleSolution by_time;  ///< the smallest true time outside ε found (ties: smaller max)
  std::vector<OracleStage> stages;
  std::vector<std::pair<std::string, WindowMetrics>> starts;  ///< each start replayed
  bool converged = false;  ///< every stage ended in Ceres CONVERGENCE and none was cut short
  bool cut_short = false;  ///< max_seconds reached
  long evaluations = 0;    ///< simulated windows (each full or partial run counts once)
  int knots = 0;
  int parameters = 0;
  double r_limit = 0;  ///< [m]
  /// The first tick R may differ from the optimised start's: the onset, or with
  /// hold_until_detection that start's detection (then `detection` says how it was found).
  long free_from = 0;
  std::optional<Detection> detection;
  /// With robot_peak_margin: the per-robot, per-axis limits [robot][axis] [m] every result
  /// meets (ComputeBound throws kDataError when no start meets them: no known member).
  std::optional<std::array<std::array<double, 2>, 2>> robot_peak_limit;
  double seconds = 0;  ///< wall time
};

/// Progress notes (one line per stage); may be empty.
using OracleNote = std::function<void(const std::string&)>;

OracleResult ComputeBound(const ClaimRig& rig, const std::vector<CoordinatorRun>& starts,
                          const OracleSettings& settings, const OracleNote& note = {});

/// Replays `r` (per window tick) from `start`'s snapshot through the override and scores it:
/// with start.r it reproduces start.metrics exactly (the identity tests check).
WindowMetrics ReplayCompensation(const ClaimRig& rig, const CoordinatorRun& start,
                                 const std::vector<Compensation>& r);

/// The bound's defining property: by max and by time it is not above any start coordinator's
/// own result (its starts include the coordinators) that lies in its feasible set (with
/// robot_peak_margin: the starts within result.robot_peak_limit; the others are no results).
/// Throws fhc::Error(kSoftware) naming the coordinator and both numbers otherwise — a bound
/// above a real coordinator is a bug in the replay, the override or the tracking of the best,
/// never a result.
void CheckBoundNotAboveStarts(const OracleResult& result,
                              const std::vector<CoordinatorRun>& starts);

/// Per-robot peak limits [robot][axis] [m] (OracleResult::robot_peak_limit).
using RobotPeakLimits = std::array<std::array<double, 2>, 2>;
/// Whether `m` keeps each robot's own peak error per axis within `limit` (none: true).
bool WithinRobotPeakLimit(const WindowMetrics& m, const std::optional<RobotPeakLimits>& limit);

/// One line saying how the oracle was restricted — "restricted (the causal bound, not the
/// bound): …" with the detection and the per-robot margin — or "" for the bound itself. For
/// every human-readable output of a restricted run (stdout, bound_r.csv's header).
std::string DescribeRestrictions(const ClaimRig& rig, const OracleSettings& settings,
                                 const OracleResult& result);

}  // namespace fhc::tune

namespace fhc::tune {

/// bound.yaml: provenance (scenario, ε, plant, load, grid, solver), the bound's numbers by
/// max and by time with their start, each start coordinator's numbers, every stage's Ceres
/// termination, `converged` and `cut_short`.
std::string BoundYaml(const ClaimRig& rig, const OracleSettings& settings,
                      const OracleResult& result);
/// bound_r.csv: t [s], then R1_x, R1_y, R2_x, R2_y [m] of the max-optimal R and the same four
/// of the time-optimal one, one row per window tick; '#' header lines name the provenance
/// and, for a restricted run, the restrictions (DescribeRestrictions).
std::string BoundCsv(const ClaimRig& rig, const OracleSettings& settings,
                     const OracleResult& result);

}  // namespace fhc::tune
