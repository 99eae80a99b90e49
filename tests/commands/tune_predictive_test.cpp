// fhc-tune on a control config selecting the predictive coordinator, in-process: a short tune
// does not raise J and prints its verdict, its coordinator.yaml is a control coordinator
// section of type predictive that reproduces the tuned J exactly, and bad bounds, parameters
// or free sets are refused with their exit codes before anything runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "fhc/experiment/resolve.h"
#include "fhc/tune/objective.h"
#include "fhc/tune/run_tune.h"
#include "fhc/tune/tuner.h"
#include "tune_cli.h"

namespace fhc::commands {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  return testing::RemovedTempPath("fhc_tune_predictive_test_" + name);
}

// The report's row of one exercise: "| NAME | J | outside | … |", each cell "before → after".
std::vector<std::pair<std::string, std::string>> Row(const std::string& report,
                                                     const std::string& name) {
  EXPECT_NE(report.find("| " + name + " | "), std::string::npos) << report;
  return ArrowCells(report, name);
}

const std::vector<std::string> kWindow = {"--exercise",       "elbow_flexion", "--set",
                                          "window.start=9.5", "--set",         "window.end=11"};

std::vector<std::string> With(std::vector<std::string> extra) {
  std::vector<std::string> a = kWindow;
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

TEST(TunePredictiveCommand, ShortTuneLowersJPrintsItsVerdictAndWritesAPredictiveSection) {
  const fs::path dir = TempDir("run");
  const Outcome o = RunCli(
      With({"--set", "control.coordinator.type=predictive", "--set", "solver.max_iterations=2",
            "--set", "solver.max_polls=3", "--out", (dir / "tune").string()}));
  ASSERT_EQ(o.code, ExitCode::kOk) << o.message;
  const std::string report = ReadAll(dir / "tune" / "report.md");
  EXPECT_NE(report.find("Coordinator: predictive, ε = 3 mm, start parameters from"),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("## Predictive parameters (ε = 3.000 mm, fixed)"), std::string::npos);
  for (const char* p : {"| lookahead [ms] |", "| engage_ratio |", "| release_ratio |", "| gain |",
                        "| response_time [ms] |"}) {
    EXPECT_NE(report.find(p), std::string::npos) << p;
  }
  EXPECT_NE(report.find("Kept at the control config's values: rate_filter_tau 5 ms, dwell"),
            std::string::npos);
  EXPECT_NE(report.find("**Verdict: "), std::string::npos);
  EXPECT_NE((o.out + o.err).find("convergence: "), std::string::npos)  // the verdict, printed
      << o.out << o.err;
  const auto row = Row(report, "elbow_flexion");
  ASSERT_EQ(row.size(), 5u);
  EXPECT_LE(std::stod(row[0].second), std::stod(row[0].first)) << report;  // J
  // No fuzzy engine for the predictive coordinator.
  EXPECT_FALSE(fs::exists(dir / "tune" / "tuned_engaged.fll"));

  // coordinator.yaml is a control file with a predictive coordinator section.
  const fs::path yaml = dir / "tune" / "coordinator.yaml";
  const std::string text = ReadAll(yaml);
  EXPECT_NE(text.find("# coordinator: predictive, epsilon 3 mm"), std::string::npos) << text;
  experiment::ConfigSources sources;
  sources.control_file = yaml;
  sources.exercise = "elbow_flexion";
  const experiment::ResolvedConfig resolved = experiment::ResolveConfig(sources);
  EXPECT_EQ(resolved.config.control.coordinator, coord::CoordinatorType::kPredictive);
  EXPECT_EQ(resolved.config.control.coordinator_params.epsilon, 3e-3);

  // export keeps refusing it: not a fuzzy engine.
  const Outcome ex = RunCli({"export", yaml.string(), "--out", (dir / "x").string()});
  EXPECT_EQ(ex.code, ExitCode::kConfig);
  EXPECT_NE(ex.message.find("not a fuzzy engine"), std::string::npos) << ex.message;
}

// The identity: coordinator.yaml's section, loaded back as a control config, is the tuned
// coordinator bit for bit, and a rollout with it on the tune's case (its warm-up trained under
// the start coordinator) reproduces the tuned terms exactly. (Used as the whole control config
// of a new tune, the warm-up would run under the tuned coordinator, train the feedforward
// networks differently and score another J.)
TEST(TunePredictiveCommand, CoordinatorFileReproducesTheTunedTermsExactly) {
  experiment::ConfigSources sources;
  sources.overrides = {"control.coordinator.type=predictive"};
  const experiment::CaptureConfig config = experiment::ResolveConfig(sources).config;
  tune::TuneSettings settings;
  settings.window = {9.5, 11.0};
  settings.solver.max_iterations = 2;
  settings.solver.max_polls = 3;
  std::vector<tune::TuneCase> cases;
  cases.emplace_back(experiment::LoadExercise("elbow_flexion"), config.sim.rig, config.control,
                     settings.window);
  const tune::TuneResult r =
      tune::Tune(cases, config.control.coordinator_params, tune::kPredictiveFree, settings);
  EXPECT_EQ(r.coordinator, tune::TunedCoordinator::kPredictive);
  EXPECT_LE(r.cost_after, r.cost_before);
  EXPECT_FALSE(r.verdict.empty());
  EXPECT_EQ(r.tuned.epsilon, config.control.coordinator_params.epsilon);  // ε is the therapist's
  EXPECT_EQ(r.tuned.predictive.dwell, config.control.coordinator_params.predictive.dwell);
  EXPECT_NE(r.tuned.predictive.gain, config.control.coordinator_params.predictive.gain);

  const fs::path dir = TempDir("identity");
  fs::create_directories(dir);
  const fs::path yaml = dir / "coordinator.yaml";
  tune::WriteText(yaml,
                  tune::CoordinatorYaml(r.tuned, {"test"}, tune::TunedCoordinator::kPredictive));
  experiment::ConfigSources back;
  back.control_file = yaml;
  const experiment::ControlSetup loaded = experiment::ResolveConfig(back).config.control;
  ASSERT_EQ(loaded.coordinator, coord::CoordinatorType::kPredictive);
  const coord::CoordinatorParams<double>& p = loaded.coordinator_params;
  for (int k = tune::kNumShapeParams; k < tune::kNumTunableParams; ++k) {
    EXPECT_EQ(tune::GetShape(p, k), tune::GetShape(r.tuned, k)) << tune::ParamName(k);
  }
  const tune::ObjectiveTerms again = cases[0].Rollout(p);
  EXPECT_EQ(again.outside, r.after[0].outside);
  EXPECT_EQ(again.tracking, r.after[0].tracking);
  EXPECT_EQ(again.effort, r.after[0].effort);
  EXPECT_EQ(again.max_e_a, r.after[0].max_e_a);
}

TEST(TunePredictiveCommand, BadBoundsParametersAndFreeSetsAreRefused) {
  const std::string out = TempDir("bad").string();
  const std::vector<std::string> pred = {"--set", "control.coordinator.type=predictive"};
  auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = pred;
    a.insert(a.end(), extra.begin(), extra.end());
    a.insert(a.end(), {"--out", out});
    return RunCli(With(a));
  };
  // release_ratio's box reaches engage_ratio's: not a hysteresis everywhere (78).
  Outcome o = run({"--set", "bounds.predictive.release_ratio=[0.1, 0.45]"});
  EXPECT_EQ(o.code, ExitCode::kConfig);
  EXPECT_NE(o.message.find("must stay below bounds.predictive.engage_ratio"), std::string::npos)
      << o.message;
  // A look-ahead box whose stencil reaches below the loop period (1 ms = 0.1 × 10 ms).
  o = run({"--set", "bounds.predictive.lookahead=[0.15, 5]"});
  EXPECT_EQ(o.code, ExitCode::kConfig);
  EXPECT_NE(o.message.find(">= the loop period"), std::string::npos) << o.message;
  // engage_ratio's upper side past 1 − fd_step; an empty box.
  EXPECT_EQ(run({"--set", "bounds.predictive.engage_ratio=[0.5, 0.95]"}).code, ExitCode::kConfig);
  EXPECT_EQ(run({"--set", "bounds.predictive.gain=[4, 2]"}).code, ExitCode::kConfig);
  // A start value outside its box, and an inconsistent start (release >= engage).
  o = run({"--set", "control.coordinator.predictive.gain=9"});
  EXPECT_EQ(o.code, ExitCode::kConfig);
  EXPECT_NE(o.message.find("predictive.gain"), std::string::npos) << o.message;
  EXPECT_EQ(run({"--set", "control.coordinator.predictive.release_ratio=0.6"}).code,
            ExitCode::kConfig);
  // Free sets: a kept parameter, an unknown one, ε, nothing left (64).
  o = run({"--free", "dwell"});
  EXPECT_EQ(o.code, ExitCode::kUsage);
  EXPECT_NE(o.message.find("not tunable"), std::string::npos) << o.message;
  o = run({"--free", "disturbance_gain"});
  EXPECT_EQ(o.code, ExitCode::kUsage);
  EXPECT_NE(o.message.find("not tunable"), std::string::npos) << o.message;
  EXPECT_EQ(run({"--free", "r_max"}).code, ExitCode::kUsage);  // a fuzzy shape parameter
  EXPECT_EQ(run({"--free", "epsilon"}).code, ExitCode::kUsage);
  EXPECT_EQ(run({"--free", "gain", "--fix", "gain"}).code, ExitCode::kUsage);
  // A predictive name on the fuzzy coordinator.
  EXPECT_EQ(RunCli(With({"--free", "lookahead", "--out", out})).code, ExitCode::kUsage);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace fhc::commands
