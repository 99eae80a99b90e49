// fhc-tune --session on sessions recorded with the predictive coordinator (fhc-capture
// --coordinator predictive on the simulated rig, in-process, the same Run… functions the tools
// call). Oracles:
//  - a short tune through the CLI does not raise J, prints its verdict and writes a
//    coordinator.yaml of type predictive;
//  - identity: that coordinator.yaml, loaded back as a control config, re-run on the session's
//    own case (its recorded config, loop period and IMC λ, warm-up under the recorded
//    coordinator) reproduces the report's tuned terms digit for digit;
//  - refusals: sessions of two coordinator types (78, naming both), predictive sessions whose
//    parameters differ (65, naming the parameter), a kept parameter in --free (64).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "fhc/experiment/resolve.h"
#include "fhc/replay/closed_replay.h"
#include "fhc/tune/objective.h"
#include "fhc/tune/session_case.h"
#include "tune_cli.h"

namespace fhc::commands {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

Outcome Tune(std::vector<std::string> args) { return RunCli(std::move(args)); }

fs::path Root() {
  static const fs::path root =
      fs::temp_directory_path() / ("fhc_tune_predictive_sessions_" + std::to_string(::getpid()));
  return root;
}

// 11 s sessions around the load change at t = 10 s, scored over [9.5, 11] s.
fs::path Capture(const std::string& name, const std::string& exercise,
                 const std::vector<std::string>& extra) {
  return CaptureSession(Root() / name, exercise, extra);
}

const std::vector<std::string> kWindow = {"--set", "window.start=9.5", "--set", "window.end=11"};

// The cells of the report's row `label` in the tuning table: {default, tuned} as printed.
std::vector<std::pair<std::string, std::string>> Cells(const std::string& report,
                                                       const std::string& label) {
  const std::size_t tables = report.find("## Tuning ");
  if (tables == std::string::npos) return {};
  return ArrowCells(report, label, tables);
}

std::string Fixed(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

class TunePredictiveSessions : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(Root());
    fs::create_directories(Root());
    const std::vector<std::string> pred = {"--coordinator", "predictive", "--set",
                                           "subject.id=P01"};
    elbow_ = Capture("pred_elbow", "elbow_flexion", pred);
    reach_ = Capture("pred_reach", "combined_reach", pred);
    fuzzy_ = Capture("fuzzy_elbow", "elbow_flexion", {"--set", "subject.id=P01"});
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }
  static fs::path elbow_, reach_, fuzzy_;
};
fs::path TunePredictiveSessions::elbow_, TunePredictiveSessions::reach_,
    TunePredictiveSessions::fuzzy_;

TEST_F(TunePredictiveSessions, TunedOnASessionHeldOutOnAnotherAndTheFileReproducesTheTerms) {
  const fs::path out = Root() / "tuned";
  const Outcome o =
      Tune(With({"--session", elbow_.string(), "--validate-session", reach_.string(), "--set",
                 "solver.max_iterations=2", "--set", "solver.max_polls=3", "--out", out.string()},
                kWindow));
  // Exit 0 exactly when the report says the held-out J went down, 65 when it did not.
  ASSERT_TRUE(o.code == ExitCode::kOk || o.code == ExitCode::kDataError) << o.message << o.err;
  const std::string report = ReadAll(out / "report.md");
  EXPECT_EQ(o.code == ExitCode::kOk,
            report.find("Held-out objective: improved") != std::string::npos)
      << report;
  EXPECT_THAT(report, HasSubstr("Subject: P01."));
  EXPECT_THAT(report, HasSubstr("Coordinator: predictive, ε = 3 mm, start parameters: the "
                                "coordinator the sessions were recorded with."));
  EXPECT_THAT(report, HasSubstr("| training | " + elbow_.string() + " | elbow_flexion | complete"));
  EXPECT_THAT(report, HasSubstr("| held out | " + reach_.string() + " | combined_reach"));
  EXPECT_THAT(report, HasSubstr("## Predictive parameters (ε = 3.000 mm, fixed)"));
  for (const char* p : {"| lookahead [ms] |", "| engage_ratio |", "| release_ratio |", "| gain |",
                        "| response_time [ms] |"}) {
    EXPECT_THAT(report, HasSubstr(p));
  }
  EXPECT_THAT(report, HasSubstr("**Verdict: "));
  EXPECT_THAT(o.out, HasSubstr("convergence: "));
  EXPECT_THAT(o.out, HasSubstr("ceres: "));
  EXPECT_FALSE(fs::exists(out / "tuned_engaged.fll"));  // no fuzzy engine

  // Tuned J ≤ start J on the training session.
  const auto row = Cells(report, elbow_.string());
  ASSERT_EQ(row.size(), 5u) << report;
  EXPECT_LE(std::stod(row[0].second), std::stod(row[0].first)) << report;
  EXPECT_NE(row[0].second, row[0].first) << report;  // the tune moved (the identity means more)
  EXPECT_GT(std::stod(row[1].first) + std::stod(row[3].first), 0);  // the coordinator has work

  // coordinator.yaml: a control coordinator section of type predictive saying what it was
  // tuned on; loaded back, it runs the predictive coordinator with the tuned values.
  const fs::path yaml = out / "coordinator.yaml";
  const std::string text = ReadAll(yaml);
  EXPECT_THAT(text, HasSubstr("# tuned on sessions of subject P01: " + elbow_.string()));
  EXPECT_THAT(text, HasSubstr("# held out: " + reach_.string()));
  EXPECT_THAT(text, HasSubstr("# coordinator: predictive, epsilon 3 mm"));
  experiment::ConfigSources back;
  back.control_file = yaml;
  const experiment::ControlSetup loaded = experiment::ResolveConfig(back).config.control;
  ASSERT_EQ(loaded.coordinator, coord::CoordinatorType::kPredictive);
  const coord::CoordinatorParams<double>& p = loaded.coordinator_params;

  // The identity: the session's own case (recorded config, its warm-up under the recorded
  // coordinator) rolled out with the file's coordinator prints the report's tuned terms.
  const replay::SessionTruthPlant truth;
  const tune::SessionCaseSource s = tune::ReadSessionCase({elbow_, "", &truth}, {});
  const experiment::CaptureConfig& c = s.setup.config;
  ASSERT_EQ(c.control.coordinator, coord::CoordinatorType::kPredictive);
  EXPECT_EQ(p.predictive.dwell, c.control.coordinator_params.predictive.dwell);  // kept
  const tune::TuneCase session("s", "session", c.exercise, s.rig, c.control, {9.5, 11.0},
                               {c.safety.joint_margin, c.safety.max_joint_speed}, s.span);
  ASSERT_EQ(session.coordinator(), tune::TunedCoordinator::kPredictive);
  const tune::ObjectiveTerms again = session.Rollout(p);
  EXPECT_EQ(row[1].second, Fixed(again.outside * 1e6, 4));
  EXPECT_EQ(row[2].second, Fixed(again.tracking * 1e6, 4));
  EXPECT_EQ(row[3].second, Fixed(again.effort * 1e6, 4));
  EXPECT_EQ(row[4].second, Fixed(again.max_e_a * 1e3, 3));
  // ... and the recorded coordinator prints the start column (a different coordinator would
  // not: the tune moved J).
  const tune::ObjectiveTerms start = session.Rollout(c.control.coordinator_params);
  EXPECT_EQ(row[3].first, Fixed(start.effort * 1e6, 4));
  EXPECT_EQ(row[4].first, Fixed(start.max_e_a * 1e3, 3));
}

TEST_F(TunePredictiveSessions, SessionsOfTwoCoordinatorsOrTwoParameterSetsAreRefused) {
  const std::string out = (Root() / "refused").string();
  auto tune = [&](std::vector<std::string> args) {
    return Tune(With(With(args, {"--set", "solver.max_iterations=0", "--out", out}), kWindow));
  };
  // Predictive and fuzzy sessions in one tune, either way round and in either role.
  Outcome o = tune({"--session", elbow_.string(), "--validate-session", fuzzy_.string()});
  EXPECT_EQ(o.code, ExitCode::kConfig) << o.message;
  EXPECT_THAT(o.message, HasSubstr(fuzzy_.string() + ": recorded with the fuzzy coordinator, but " +
                                   elbow_.string() + " with the predictive one"));
  o = tune({"--session", fuzzy_.string(), "--session", reach_.string()});
  EXPECT_EQ(o.code, ExitCode::kConfig) << o.message;
  EXPECT_THAT(o.message, HasSubstr(reach_.string() +
                                   ": recorded with the predictive coordinator, "
                                   "but " +
                                   fuzzy_.string() + " with the fuzzy one"));
  // Two predictive sessions recorded with different gains: no common start.
  const fs::path gain = Capture("pred_gain2", "combined_reach",
                                {"--coordinator", "predictive", "--set", "subject.id=P01", "--set",
                                 "control.coordinator.predictive.gain=2"});
  o = tune({"--session", elbow_.string(), "--session", gain.string()});
  EXPECT_EQ(o.code, ExitCode::kDataError) << o.message;
  EXPECT_THAT(o.message, HasSubstr(gain.string() +
                                   ": recorded with control.coordinator.predictive.gain = 2, but " +
                                   elbow_.string() + " with 4"));
  // ... which --set makes agree (scored, not searched).
  o = tune({"--session", elbow_.string(), "--session", gain.string(), "--set",
            "control.coordinator.predictive.gain=4"});
  EXPECT_EQ(o.code, ExitCode::kOk) << o.message;
  fs::remove_all(out);
  // A kept predictive parameter, and a fuzzy shape parameter, as a free one.
  o = tune({"--session", elbow_.string(), "--free", "dwell"});
  EXPECT_EQ(o.code, ExitCode::kUsage) << o.message;
  EXPECT_THAT(o.message, HasSubstr("not tunable"));
  EXPECT_EQ(tune({"--session", elbow_.string(), "--free", "r_max"}).code, ExitCode::kUsage);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace fhc::commands
