// The bound (issue 20): the optimal-control oracle on the claim runs. Identities first (the
// override reproduces a coordinator's run bit for bit; the oracle never changes R before the
// load change is observable and stays within the limit), then the claim table with the
// "bound" row beside none / crisp / fuzzy on the 13 shared claim runs, each asserting that
// the bound is not above the best real coordinator (a bound above one is a bug).
#include "fhc/tune/oracle.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "../rig/claim_runs.h"
#include "fhc/core/status.h"

namespace fhc::tune {
namespace {

TEST(OracleReplay, TheOverrideReproducesEachCoordinatorsRunBitForBit) {
  const ClaimRig claim(ParseClaimScenario("elbow_flexion"));
  for (auto type : {coord::CoordinatorType::kNone, coord::CoordinatorType::kCrisp,
                    coord::CoordinatorType::kFuzzy}) {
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
OracleSettings TestSettings() {
  OracleSettings s = CoarseOracleSettings();
  s.threads = 2;
  return s;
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
  int improved = 0;
  for (std::string_view name : claim::kClaimRunNames) {
    const ClaimScenario scenario = ParseClaimScenario(std::string(name));
    const ClaimRig claim(scenario);
    std::vector<CoordinatorRun> runs;
    for (auto type : {coord::CoordinatorType::kNone, coord::CoordinatorType::kCrisp,
                      coord::CoordinatorType::kFuzzy}) {
      runs.push_back(RunCoordinator(claim, type));
    }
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
    row(scenario.name, "bound (max)", bound.by_max.metrics);
    row(scenario.name, "bound (time)", bound.by_time.metrics);
    std::printf("|   | (oracle: from %s, %d knots, %ld windows, %.1f s%s) |\n",
                bound.by_max.start.c_str(), bound.knots, bound.evaluations, seconds,
                bound.converged ? "" : ", not converged");
    std::fflush(stdout);
    // The bound is the best R found from starts that include every coordinator: above one is
    // a bug (in the replay, the override or the tracking of the best).
    EXPECT_LE(bound.by_max.metrics.max_abs_ea, best_max) << scenario.name;
    EXPECT_LE(bound.by_time.metrics.time_outside, best_time) << scenario.name;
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
  }
  // The optimiser must do something: it beats the best coordinator on most claim runs.
  EXPECT_GE(improved, 10);
}

}  // namespace
}  // namespace fhc::tune
