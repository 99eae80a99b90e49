// The bound: the optimal-control oracle on the claim runs. Identities first (the
// override reproduces a coordinator's run bit for bit; the oracle never changes R before the
// load change is observable and stays within the limit), then the claim table with the
// "bound" row beside none / crisp / fuzzy / predictive on the 13 shared claim runs, each
// asserting that the bound is not above any real coordinator (a bound above one is a bug), and
// the targets for the predictive coordinator against the bound.
#include "fhc/tune/oracle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "../rig/claim_runs.h"
#include "fhc/core/status.h"

namespace fhc::tune {
namespace {

TEST(OracleReplay, TheOverrideReproducesEachCoordinatorsRunBitForBit) {
  const ClaimRig claim(ParseClaimScenario("elbow_flexion"));
  for (coord::CoordinatorType type : ShippedCoordinators()) {
    const CoordinatorRun run = RunCoordinator(claim, type);
    const WindowMetrics replay = ReplayCompensation(claim, run, run.r);
    // Same loop state, same R in the same ticks: the same IEEE results, not merely close.
    EXPECT_EQ(replay.max_abs_ea, run.metrics.max_abs_ea) << run.name;
    EXPECT_EQ(replay.time_outside, run.metrics.time_outside) << run.name;
    EXPECT_EQ(replay.measured_max_abs_ea, run.metrics.measured_max_abs_ea) << run.name;
    EXPECT_EQ(replay.peak_e, run.metrics.peak_e) << run.name;
    if (type != coord::CoordinatorType::kNone) {
      // The override is live: dropping the coordinator's R changes the run.
      std::vector<Compensation> zero(
          run.r.size(), Compensation{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()});
      EXPECT_NE(ReplayCompensation(claim, run, zero).max_abs_ea, run.metrics.max_abs_ea);
    }
  }
}

TEST(OracleScenario, VariantNamesParseAndBadOnesAreRefused) {
  const ClaimScenario e = ParseClaimScenario("elbow_flexion/eps2");
  EXPECT_EQ(e.exercise, "elbow_flexion");
  EXPECT_EQ(e.epsilon, 2e-3);
  EXPECT_EQ(*ParseClaimScenario("combined_reach/load-2").load_torque, -2.0);
  EXPECT_EQ(*ParseClaimScenario("shoulder_sweep/seed3").seed, 3u);
  EXPECT_THROW(ParseClaimScenario("elbow_flexion/stiff4"), Error);
  EXPECT_THROW(ParseClaimScenario("elbow_flexion/eps"), Error);
  EXPECT_THROW(ClaimRig(ParseClaimScenario("no_such_exercise")), Error);  // kNoInput
  const ClaimRig claim(ParseClaimScenario("elbow_flexion/load3.5"));
  EXPECT_EQ(claim.load_torque(), 3.5);
  EXPECT_EQ(claim.window_begin(), 9500);
  EXPECT_EQ(claim.onset(), 10001);  // the reading at t = 10 s cannot show the load yet
  EXPECT_EQ(claim.window_end(), 11500);
}

// The modest grid of the default run (fhc-tune bound --grid coarse); the bench uses the
// finer default grid.
// The piecewise-linear correction of θ on `knots` at tick k (component c), held outside.
double Correction(const std::vector<double>& theta, const std::vector<long>& knots, long k,
                  std::size_t c) {
  if (k <= knots.front()) return theta[c];
  if (k >= knots.back()) return theta[(knots.size() - 1) * 4 + c];
  std::size_t j = 0;
  while (knots[j + 1] < k) ++j;
  const double s = static_cast<double>(k - knots[j]) / static_cast<double>(knots[j + 1] - knots[j]);
  return theta[j * 4 + c] + s * (theta[(j + 1) * 4 + c] - theta[j * 4 + c]);
}

TEST(OracleGrid, TheFineKnotsContainTheCoarseOnesAndTheCarriedCorrectionIsTheSame) {
  const ClaimRig claim(ParseClaimScenario("shoulder_sweep"));
  const std::vector<long> coarse = KnotTicks(claim, CoarseOracleSettings());
  const std::vector<long> fine = KnotTicks(claim, FineOracleSettings());
  EXPECT_EQ(coarse.size(), 28u);
  EXPECT_EQ(fine.size(), 63u);
  EXPECT_EQ(coarse.front(), claim.onset());
  EXPECT_EQ(fine.back(), claim.window_end() - 1);
  EXPECT_TRUE(std::includes(fine.begin(), fine.end(), coarse.begin(), coarse.end()));
  // A rough correction (values up to ±8 mm, signs alternating) carried onto the fine grid is
  // the same correction at every tick of the window after the onset.
  std::vector<double> theta(coarse.size() * 4);
  for (std::size_t i = 0; i < theta.size(); ++i) {
    theta[i] = (i % 2 ? -1.0 : 1.0) * 1e-3 * static_cast<double>((i * 7) % 9);
  }
  const std::vector<double> carried = CarryCorrection(theta, coarse, fine);
  ASSERT_EQ(carried.size(), fine.size() * 4);
  double worst = 0;
  for (long k = claim.onset(); k < claim.window_end(); ++k) {
    for (std::size_t c = 0; c < 4; ++c) {
      worst = std::max(worst,
                       std::abs(Correction(carried, fine, k, c) - Correction(theta, coarse, k, c)));
    }
  }
  EXPECT_LT(worst, 1e-17);  // rounding only (the values are ~1e-3)
  EXPECT_THROW(CarryCorrection({1.0}, coarse, fine), Error);  // not 4 values per knot
  // Onto a grid that skips coarse knots the carry is only an interpolation: it differs.
  const std::vector<long> sparse = {coarse.front(), coarse[5], coarse.back()};
  const std::vector<double> lossy = CarryCorrection(theta, coarse, sparse);
  EXPECT_GT(
      std::abs(Correction(lossy, sparse, coarse[2], 1) - Correction(theta, coarse, coarse[2], 1)),
      1e-4);
}

// The worst predictive ÷ bound ratio measured on the 13 claim runs (coarse grid from the
// predictive start, with the disturbance estimate: 1.99 on elbow_flexion/load-2; the K = 3
// design's worst was 2.02), with a little room (README "The bound"): the target "within 10 %"
// (1.10) holds on 4 of them against this run's bound.
constexpr double kWorstRatioMeasured = 2.1;

OracleSettings TestSettings() {
  OracleSettings s = CoarseOracleSettings();
  s.threads = 2;
  return s;
}

// The peak of robot i's own error over both axes exceeding the fuzzy coordinator's, m.
double WorstPeakExcess(const WindowMetrics& m, const WindowMetrics& fuzzy) {
  double worst = -1;
  for (std::size_t i = 0; i < 2; ++i) {
    for (std::size_t a = 0; a < 2; ++a)
      worst = std::max(worst, m.peak_e[i][a] - fuzzy.peak_e[i][a]);
  }
  return worst;
}

TEST(OracleBound, ClaimTableWithTheBoundRowOnEveryClaimRun) {
  std::printf(
      "\n| run | coordinator | max abs(e_A) true mm | time outside ε true ms | max abs(e_A) "
      "measured mm | peak e1 x/y mm | peak e2 x/y mm |\n|---|---|---|---|---|---|---|\n");
  auto row = [](const std::string& run, const std::string& who, const WindowMetrics& m) {
    std::printf("| %s | %s | %.2f | %.0f | %.2f | %.2f / %.2f | %.2f / %.2f |\n", run.c_str(),
                who.c_str(), m.max_abs_ea * 1e3, m.time_outside * 1e3, m.measured_max_abs_ea * 1e3,
                m.peak_e[0][0] * 1e3, m.peak_e[0][1] * 1e3, m.peak_e[1][0] * 1e3,
                m.peak_e[1][1] * 1e3);
  };
  struct Target {
    std::string run;
    double ratio = 0;        // predictive's max ÷ the bound's (true e_A)
    double peak_excess = 0;  // m, over fuzzy
    double epsilon = 0, predictive_max = 0, bound_max = 0;
  };
  std::vector<Target> targets;
  int improved = 0;
  for (std::string_view name : claim::kClaimRunNames) {
    const ClaimScenario scenario = ParseClaimScenario(std::string(name));
    const ClaimRig claim(scenario);
    const std::vector<CoordinatorRun> runs = RunShippedCoordinators(claim);
    ASSERT_EQ(runs.size(), 4u);
    const auto t0 = std::chrono::steady_clock::now();
    const OracleResult bound = ComputeBound(claim, runs, TestSettings());
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double best_max = 1e9, best_time = 1e9;
    for (const CoordinatorRun& r : runs) {
      row(scenario.name, r.name, r.metrics);
      best_max = std::min(best_max, r.metrics.max_abs_ea);
      best_time = std::min(best_time, r.metrics.time_outside);
    }
    row(scenario.name, "**bound (max)**", bound.by_max.metrics);
    row(scenario.name, "bound (time)", bound.by_time.metrics);
    std::printf("|   | (oracle: from %s, %d knots, R within ±%.1f mm, %ld windows, %.1f s%s) |\n",
                bound.by_max.start.c_str(), bound.knots, bound.r_limit * 1e3, bound.evaluations,
                seconds, bound.converged ? "" : ", not converged");
    std::fflush(stdout);
    // The limit is the largest output of every shipped coordinator (the predictive one's).
    EXPECT_GE(bound.r_limit, claim.setup().coordinator_params.predictive.r_limit);
    EXPECT_GE(bound.r_limit, claim.setup().coordinator_params.r_max +
                                 claim.setup().coordinator_params.output_width);
    // The bound is the best R found from starts that include every coordinator: above one is
    // a bug (in the replay, the override or the tracking of the best). The command's check
    // (exit 70) is this function.
    EXPECT_LE(bound.by_max.metrics.max_abs_ea, best_max) << scenario.name;
    EXPECT_LE(bound.by_time.metrics.time_outside, best_time) << scenario.name;
    EXPECT_NO_THROW(CheckBoundNotAboveStarts(bound, runs)) << scenario.name;
    // Each start replayed through the override is its coordinator's own run.
    for (std::size_t i = 0; i < runs.size(); ++i) {
      EXPECT_EQ(bound.starts[i].second.max_abs_ea, runs[i].metrics.max_abs_ea) << scenario.name;
    }
    // Causal and within the limit: before the load change is observable R is the start's.
    const CoordinatorRun* start = nullptr;
    for (const CoordinatorRun& r : runs) {
      if (bound.by_max.start.rfind(r.name, 0) == 0) start = &r;
    }
    ASSERT_NE(start, nullptr) << bound.by_max.start;
    for (long k = claim.window_begin(); k < claim.window_end(); ++k) {
      const std::size_t i = static_cast<std::size_t>(k - claim.window_begin());
      for (int robot = 0; robot < 2; ++robot) {
        const Eigen::Vector2d& r = bound.by_max.r[i][static_cast<std::size_t>(robot)];
        ASSERT_LE(r.cwiseAbs().maxCoeff(), bound.r_limit) << scenario.name << " tick " << k;
        if (k < claim.onset()) {
          ASSERT_EQ(r, start->r[i][static_cast<std::size_t>(robot)])
              << scenario.name << " tick " << k;
        }
      }
    }
    if (bound.by_max.metrics.max_abs_ea < best_max) ++improved;

    // The targets for the predictive coordinator, against the bound (true e_A on
    // both sides: the same quantity).
    const WindowMetrics& none = runs[0].metrics;
    const WindowMetrics& fuzzy = runs[2].metrics;
    const WindowMetrics& pred = runs[3].metrics;
    ASSERT_EQ(runs[3].name, "predictive");
    // Time outside ε never higher than without coordination (true and measured e_A).
    EXPECT_LE(pred.time_outside, none.time_outside) << scenario.name;
    EXPECT_LE(pred.measured_time_outside, none.measured_time_outside) << scenario.name;
    // ≤ ε wherever the bound is.
    if (bound.by_max.metrics.max_abs_ea <= scenario.epsilon) {
      EXPECT_LE(pred.max_abs_ea, scenario.epsilon) << scenario.name;
      EXPECT_LE(pred.measured_max_abs_ea, scenario.epsilon) << scenario.name;
    }
    targets.push_back({scenario.name, pred.max_abs_ea / bound.by_max.metrics.max_abs_ea,
                       WorstPeakExcess(pred, fuzzy), scenario.epsilon, pred.max_abs_ea,
                       bound.by_max.metrics.max_abs_ea});
  }
  // The optimiser must do something: it beats the best coordinator (predictive, the start) on
  // most claim runs.
  EXPECT_GE(improved, 10);

  // What holds and by how much the rest misses (README "The bound").
  std::printf(
      "\n| run | predictive max true mm | bound mm | predictive ÷ bound | within 10 %% | peak "
      "excess over fuzzy mm | within 0.2 mm |\n|---|---|---|---|---|---|---|\n");
  int within_ratio = 0, within_peak = 0;
  double worst_ratio = 0, worst_peak = -1;
  for (const Target& t : targets) {
    const bool ratio_ok = t.ratio <= 1.10;
    const bool peak_ok = t.peak_excess <= 0.2e-3;
    within_ratio += ratio_ok;
    within_peak += peak_ok;
    worst_ratio = std::max(worst_ratio, t.ratio);
    worst_peak = std::max(worst_peak, t.peak_excess);
    std::printf("| %s | %.2f | %.2f | %.2f | %s | %+.2f | %s |\n", t.run.c_str(),
                t.predictive_max * 1e3, t.bound_max * 1e3, t.ratio, ratio_ok ? "yes" : "**no**",
                t.peak_excess * 1e3, peak_ok ? "yes" : "**no**");
  }
  std::printf(
      "within 10 %% of the bound: %d of %zu (worst %.2f×); per-robot peak within fuzzy + 0.2 mm: "
      "%d of %zu (worst %+.2f mm)\n",
      within_ratio, targets.size(), worst_ratio, within_peak, targets.size(), worst_peak * 1e3);
  // "Within 10 % of the bound" holds on 4 of 13: the worst ratio is asserted with the margin
  // measured (README), so a regression of the coordinator (or of the oracle) shows. The
  // per-robot peak target holds on every run (worst +0.13 mm, elbow_flexion/load3.5).
  EXPECT_LE(worst_ratio, kWorstRatioMeasured);
  EXPECT_LE(worst_peak, 0.2e-3);
}

// The causal bound (README "The bound": how much of the gap is information): the oracle with
// R held at the start's until an ideal detector sees the load change in the measured e_A, and
// each robot's own peak error within the fuzzy coordinator's + 0.2 mm.
OracleSettings CausalSettings(bool hold, bool robot) {
  OracleSettings s = TestSettings();
  s.hold_until_detection = hold;
  if (robot) s.robot_peak_margin = 0.2e-3;
  return s;
}

// The oracle's optimum moves by up to 8 % with its grid (README: fine ÷ coarse −1 … −8 %), so a
// smaller feasible set can still land in a better local optimum than the unrestricted run
// did; "≥ the bound" is asserted within this tolerance.
constexpr double kLocalOptimumTolerance = 0.10;

// What the restricted oracle must satisfy, whatever it found: R is the start's bit for bit
// until the detection tick, every result meets the per-robot limit, and it is not above the
// start (predictive: a causal coordinator meeting the per-robot target, so inside the set).
void ExpectRestricted(const ClaimRig& claim, const std::vector<CoordinatorRun>& runs,
                      const OracleSettings& settings, const OracleResult& causal) {
  const CoordinatorRun& pred = runs[3];
  ASSERT_EQ(pred.name, "predictive");
  ASSERT_EQ(causal.by_max.r.size(), pred.r.size());
  const CoordinatorRun* start = nullptr;
  for (const CoordinatorRun& r : runs) {
    if (causal.by_max.start.rfind(r.name, 0) == 0) start = &r;
  }
  ASSERT_NE(start, nullptr) << causal.by_max.start;
  const long held_until = settings.hold_until_detection ? causal.free_from : claim.onset();
  if (settings.hold_until_detection) {
    EXPECT_EQ(causal.free_from, DetectLoadChange(claim, *start, settings.detection_sigmas).tick);
    EXPECT_GT(causal.free_from, claim.onset());
  }
  for (long k = claim.window_begin(); k < held_until; ++k) {
    const std::size_t i = static_cast<std::size_t>(k - claim.window_begin());
    for (std::size_t robot = 0; robot < 2; ++robot) {
      ASSERT_EQ(causal.by_max.r[i][robot], start->r[i][robot]) << "tick " << k;
    }
  }
  if (settings.robot_peak_margin) {
    ASSERT_TRUE(causal.robot_peak_limit);
    for (std::size_t i = 0; i < 2; ++i) {
      for (std::size_t a = 0; a < 2; ++a) {
        EXPECT_EQ((*causal.robot_peak_limit)[i][a],
                  runs[2].metrics.peak_e[i][a] + *settings.robot_peak_margin);
        EXPECT_LE(causal.by_max.metrics.peak_e[i][a], (*causal.robot_peak_limit)[i][a]);
        // The predictive coordinator keeps each robot within fuzzy's + margin: it is in the set.
        EXPECT_LE(pred.metrics.peak_e[i][a], (*causal.robot_peak_limit)[i][a]);
      }
    }
  }
  EXPECT_LE(causal.by_max.metrics.max_abs_ea, pred.metrics.max_abs_ea);
  EXPECT_NO_THROW(CheckBoundNotAboveStarts(causal, {pred}));
}

// Default run: one exercise, coarse grid, both restrictions.
TEST(OracleCausalBound, LiesBetweenTheBoundAndThePredictiveCoordinator) {
  const ClaimRig claim(ParseClaimScenario("elbow_flexion"));
  const std::vector<CoordinatorRun> runs = RunShippedCoordinators(claim);
  // The detector: the predictive run's measured e_A before the load is noise of ~0.1 mm, and
  // the load shows in it within a few ms, before the predictive coordinator acts on it.
  const Detection d = DetectLoadChange(claim, runs[3]);
  EXPECT_GT(d.sigma.minCoeff(), 0.0);
  EXPECT_LT(d.sigma.maxCoeff(), 0.3e-3);
  EXPECT_GT(d.tick, claim.onset());
  EXPECT_LT(d.tick, claim.onset() + 50);  // within 50 ms of the load change
  long engaged = claim.window_end();
  for (long k = claim.window_end() - 1; k >= claim.window_begin(); --k) {
    const Compensation& r = runs[3].r[static_cast<std::size_t>(k - claim.window_begin())];
    if (r[0].squaredNorm() + r[1].squaredNorm() == 0.0) continue;
    engaged = k;
  }
  EXPECT_LT(d.tick, engaged);
  // A run that never leaves the band is never detected.
  CoordinatorRun quiet = runs[3];
  for (long k = claim.onset(); k < claim.window_end(); ++k) {
    quiet.measured_ea[static_cast<std::size_t>(k - claim.window_begin())] = d.mean;
  }
  EXPECT_EQ(DetectLoadChange(claim, quiet).tick, claim.window_end());

  const OracleResult bound = ComputeBound(claim, runs, TestSettings());
  const OracleSettings settings = CausalSettings(true, true);
  const OracleResult causal = ComputeBound(claim, runs, settings);
  std::printf(
      "elbow_flexion: predictive %.3f mm, bound %.3f mm, causal bound %.3f mm (from %s, "
      "R free from %.1f ms after the load, σ %.3f / %.3f mm)\n",
      runs[3].metrics.max_abs_ea * 1e3, bound.by_max.metrics.max_abs_ea * 1e3,
      causal.by_max.metrics.max_abs_ea * 1e3, causal.by_max.start.c_str(),
      (static_cast<double>(causal.free_from) * claim.period() - claim.load_time()) * 1e3,
      causal.detection->sigma[0] * 1e3, causal.detection->sigma[1] * 1e3);
  ExpectRestricted(claim, runs, settings, causal);
  // bound.yaml says what restricted it.
  const std::string yaml = BoundYaml(claim, settings, causal);
  EXPECT_NE(yaml.find("restricted: {hold_until_detection: true, free_from_s: "), std::string::npos)
      << yaml;
  EXPECT_NE(yaml.find("robot_peak_margin_mm: 0.2000"), std::string::npos) << yaml;
  EXPECT_EQ(BoundYaml(claim, TestSettings(), bound).find("restricted:"), std::string::npos);
  // A per-robot limit no start meets: no known member of the set, no result (not a number).
  OracleSettings impossible = settings;
  impossible.robot_peak_margin = -0.1;  // every robot's peak 100 mm below fuzzy's
  try {
    ComputeBound(claim, runs, impossible);
    ADD_FAILURE() << "no error for an empty restricted set";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_NE(std::string(e.what()).find("no feasible start"), std::string::npos) << e.what();
  }
  // A smaller feasible set: not below the bound (within the optimiser's tolerance) ...
  EXPECT_GE(causal.by_max.metrics.max_abs_ea,
            (1 - kLocalOptimumTolerance) * bound.by_max.metrics.max_abs_ea);
  // ... and the optimiser still finds better than the predictive coordinator inside it.
  EXPECT_LT(causal.by_max.metrics.max_abs_ea, runs[3].metrics.max_abs_ea);
}

// The 13 claim runs (README "The bound", causal-bound table): the bound, each restriction
// alone (on the three shipped exercises) and both (everywhere). Each oracle run is a local
// optimum; an R found under a restriction is also in every larger set, so each set's best
// known value is the minimum over the runs whose R lie in it (the columns marked *): bound* =
// min of all, hold* = min(hold, causal), robots* = min(robots, causal). The raw runs are printed
// beside them. Long (32 coarse oracle runs, ~10 min wall on the shared 2 cores):
//   build/tests/tune/fhc_oracle_tests --gtest_also_run_disabled_tests
//     --gtest_filter='OracleCausalBound.DISABLED_*'
TEST(OracleCausalBound, DISABLED_ClaimTableWithTheCausalBound) {
  std::printf(
      "\n| claim run | predictive | bound (raw) | hold until detection (raw) | robots ≤ fuzzy + "
      "0.2 mm (raw) | **causal bound** (both) | detected after | bound* | hold* | robots* | "
      "predictive ÷ bound* | predictive ÷ causal | gap the restrictions explain |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<double> by_bound, by_causal;
  int below_bound = 0;
  for (std::string_view name : claim::kClaimRunNames) {
    const ClaimScenario scenario = ParseClaimScenario(std::string(name));
    const ClaimRig claim(scenario);
    const std::vector<CoordinatorRun> runs = RunShippedCoordinators(claim);
    const bool shipped = scenario.name.find('/') == std::string::npos;
    const OracleResult bound = ComputeBound(claim, runs, TestSettings());
    std::optional<OracleResult> hold, robot;
    if (shipped) {
      hold = ComputeBound(claim, runs, CausalSettings(true, false));
      robot = ComputeBound(claim, runs, CausalSettings(false, true));
      ExpectRestricted(claim, runs, CausalSettings(true, false), *hold);
      ExpectRestricted(claim, runs, CausalSettings(false, true), *robot);
    }
    const OracleSettings both = CausalSettings(true, true);
    const OracleResult causal = ComputeBound(claim, runs, both);
    ExpectRestricted(claim, runs, both, causal);
    const double c = causal.by_max.metrics.max_abs_ea;
    if (c < bound.by_max.metrics.max_abs_ea) ++below_bound;  // the unrestricted run's optimum
    double bound_best = std::min(bound.by_max.metrics.max_abs_ea, c);
    double hold_best = c, robot_best = c;
    if (shipped) {
      hold_best = std::min(hold_best, hold->by_max.metrics.max_abs_ea);
      robot_best = std::min(robot_best, robot->by_max.metrics.max_abs_ea);
      bound_best = std::min({bound_best, hold_best, robot_best});
    }
    const double pred = runs[3].metrics.max_abs_ea;
    auto mm = [](const std::optional<OracleResult>& r) {
      char buf[32];
      if (!r) return std::string("");
      std::snprintf(buf, sizeof buf, "%.2f", r->by_max.metrics.max_abs_ea * 1e3);
      return std::string(buf);
    };
    auto best = [&](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.2f", v * 1e3);
      return shipped ? std::string(buf) : std::string("");
    };
    std::printf(
        "| %s | %.2f | %.2f | %s | %s | **%.2f** | %.1f ms | %.2f | %s | %s | %.2f× | %.2f× | "
        "%.0f %% |\n",
        scenario.name.c_str(), pred * 1e3, bound.by_max.metrics.max_abs_ea * 1e3, mm(hold).c_str(),
        mm(robot).c_str(), c * 1e3,
        (static_cast<double>(causal.free_from) * claim.period() - claim.load_time()) * 1e3,
        bound_best * 1e3, best(hold_best).c_str(), best(robot_best).c_str(), pred / bound_best,
        pred / c, 100 * (c - bound_best) / (pred - bound_best));
    std::fflush(stdout);
    by_bound.push_back(pred / bound_best);
    by_causal.push_back(pred / c);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  std::printf(
      "predictive ÷ bound*: median %.2f× (%.2f–%.2f); predictive ÷ causal bound: median "
      "%.2f× (%.2f–%.2f); the causal run below the unrestricted run on %d of %zu\n",
      median(by_bound), *std::min_element(by_bound.begin(), by_bound.end()),
      *std::max_element(by_bound.begin(), by_bound.end()), median(by_causal),
      *std::min_element(by_causal.begin(), by_causal.end()),
      *std::max_element(by_causal.begin(), by_causal.end()), below_bound, by_causal.size());
}

TEST(OracleBound, ABoundAboveAStartIsAnInternalError) {
  // CheckBoundNotAboveStarts is what turns a broken oracle into exit 70, not into a number.
  CoordinatorRun start;
  start.name = "predictive";
  start.metrics.max_abs_ea = 1.0e-3;
  start.metrics.time_outside = 0.0;
  OracleResult result;
  result.by_max.metrics.max_abs_ea = 1.0e-3;  // equal: fine
  result.by_time.metrics.time_outside = 0.0;
  EXPECT_NO_THROW(CheckBoundNotAboveStarts(result, {start}));
  result.by_max.metrics.max_abs_ea = 1.0001e-3;
  try {
    CheckBoundNotAboveStarts(result, {start});
    ADD_FAILURE() << "no error for a bound above the start";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kSoftware);
    EXPECT_NE(std::string(e.what()).find("predictive"), std::string::npos) << e.what();
  }
  result.by_max.metrics.max_abs_ea = 0.5e-3;
  result.by_time.metrics.time_outside = 0.001;
  EXPECT_THROW(CheckBoundNotAboveStarts(result, {start}), Error);
}

TEST(OracleBound, ARestrictedBoundIsCheckedOnlyAgainstTheStartsInItsSet) {
  // A start whose robot 2 (axis y) peaks above the per-robot limit is no member of the
  // restricted set: a causal bound above it is a result, not a broken oracle.
  CoordinatorRun start;
  start.name = "crisp";
  start.metrics.max_abs_ea = 1.0e-3;
  start.metrics.peak_e[1][1] = 2.0e-3;
  OracleResult result;
  result.by_max.metrics.max_abs_ea = 1.5e-3;
  result.robot_peak_limit = RobotPeakLimits{{{3e-3, 3e-3}, {3e-3, 1.9e-3}}};
  EXPECT_FALSE(WithinRobotPeakLimit(start.metrics, result.robot_peak_limit));
  EXPECT_NO_THROW(CheckBoundNotAboveStarts(result, {start}));
  // At the limit it is a member (≤), and the bound above it is an internal error again.
  (*result.robot_peak_limit)[1][1] = 2.0e-3;
  EXPECT_TRUE(WithinRobotPeakLimit(start.metrics, result.robot_peak_limit));
  EXPECT_THROW(CheckBoundNotAboveStarts(result, {start}), Error);
  // Without a limit every start is in the set.
  result.robot_peak_limit.reset();
  EXPECT_TRUE(WithinRobotPeakLimit(start.metrics, result.robot_peak_limit));
  EXPECT_THROW(CheckBoundNotAboveStarts(result, {start}), Error);
}

TEST(OracleBound, TheLimitIsTheLargestOutputOfAnyShippedCoordinator) {
  coord::CoordinatorParams<double> p;
  EXPECT_EQ(ShippedRLimit(p), p.predictive.r_limit);  // 10 mm > R_max + W = 6 mm
  EXPECT_EQ(ShippedRLimitSource(p), "predictive.r_limit");
  p.predictive.r_limit = 4e-3;
  EXPECT_EQ(ShippedRLimit(p), p.r_max + p.output_width);
  EXPECT_EQ(ShippedCoordinators().size(), 4u);
}

}  // namespace
}  // namespace fhc::tune
