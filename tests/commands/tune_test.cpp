// fhc-tune's command line in-process: bad input gives clear messages and exit codes,
// and a short run writes files the other tools read.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "fhc/experiment/resolve.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/model/rig.h"
#include "sim_truth_plant.h"
#include "tune_cli.h"

namespace fhc::commands {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  return testing::RemovedTempPath("fhc_tune_test_" + name);
}

TEST(TuneCommand, InfeasibleBoundsAreAConfigError) {
  const Outcome o = RunCli({"--exercise", "elbow_flexion", "--set", "bounds.r_max=[2, 1]", "--out",
                            TempDir("bounds").string()});
  EXPECT_EQ(o.code, ExitCode::kConfig);
  EXPECT_NE(o.message.find("bounds.r_max = [2, 1]"), std::string::npos) << o.message;
}

TEST(TuneCommand, UsageErrors) {
  EXPECT_EQ(RunCli({"--out", "x"}).code, ExitCode::kUsage);  // no exercise
  const Outcome eps = RunCli({"--exercise", "elbow_flexion", "--free", "epsilon", "--out", "x"});
  EXPECT_EQ(eps.code, ExitCode::kUsage);
  EXPECT_NE(eps.message.find("never tuned"), std::string::npos) << eps.message;
  EXPECT_EQ(RunCli({"export", "control", "--format", "xml", "--out", "x"}).code, ExitCode::kUsage);
  const Outcome method =
      RunCli({"--exercise", "elbow_flexion", "--method", "nelder-mead", "--out", "x"});
  EXPECT_EQ(method.code, ExitCode::kUsage);
  EXPECT_NE(method.message.find("--method must be lm or compass"), std::string::npos)
      << method.message;
  EXPECT_EQ(RunCli({"export", "control", "--method", "compass", "--out", "x"}).code,
            ExitCode::kUsage);
}

// --method compass reaches the search and says so: stdout's convergence / ceres / at bound
// lines, the report's method and verdict, and a warning on stderr exactly when it is not
// converged.
TEST(TuneCommand, CompassMethodReportsItsVerdict) {
  const fs::path dir = TempDir("compass");
  const Outcome o = RunCli({"--exercise", "elbow_flexion", "--set", "window.start=9.5", "--set",
                            "window.end=11", "--set", "solver.max_polls=3", "--free", "r_max",
                            "--method", "compass", "--out", dir.string()});
  ASSERT_EQ(o.code, ExitCode::kOk) << o.message;
  const std::size_t at = o.out.find("\nconvergence: ");
  ASSERT_NE(at, std::string::npos) << o.out;
  const std::string verdict = o.out.substr(at + 14, o.out.find('\n', at + 1) - at - 14);
  EXPECT_NE(o.out.find("\nceres: COMPASS\n"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("\nat bound: "), std::string::npos) << o.out;
  const std::string report = ReadAll(dir / "report.md");
  EXPECT_NE(report.find("Method: compass (derivative-free compass search: "), std::string::npos);
  EXPECT_NE(report.find("**Verdict: " + verdict + ".**"), std::string::npos) << verdict;
  const bool converged = verdict.rfind("converged", 0) == 0;
  EXPECT_TRUE(converged || verdict.rfind("NOT converged", 0) == 0) << verdict;
  EXPECT_EQ(o.err.find("warning: NOT converged") != std::string::npos, !converged) << o.err;
}

TEST(TuneCommand, UnknownExerciseIsMissingInput) {
  const Outcome o = RunCli({"--exercise", "no_such_exercise", "--out", TempDir("noex").string()});
  EXPECT_EQ(o.code, ExitCode::kNoInput) << o.message;
}

// plant.yaml holding the sim truth's own dynamics (times `inertia` on every inertia
// parameter), or with robot 2's gear ratios changed.
fs::path WritePlant(const fs::path& dir, bool other_rig, double inertia = 1.0) {
  ident::PlantFile plant = testing::SimTruthPlant();
  for (ident::RobotFit& fit : plant.robots) {
    for (const int p : {ident::kP1, ident::kP2, ident::kP3, ident::kJr2})
      fit.estimate[static_cast<std::size_t>(p)] *= inertia;
    if (other_rig && fit.robot == 1) fit.structure.gear_ratio = {100.0, 50.0};
  }
  const fs::path file =
      dir / (other_rig ? "other_plant.yaml" : "plant_" + std::to_string(inertia) + ".yaml");
  ident::WritePlantFile(file, plant);
  return file;
}

TEST(TuneCommand, PlantFromAnotherRigIsADataError) {
  const fs::path dir = TempDir("plant");
  fs::create_directories(dir);
  const Outcome o = RunCli({"--exercise", "elbow_flexion", "--plant",
                            WritePlant(dir, true).string(), "--out", (dir / "out").string()});
  EXPECT_EQ(o.code, ExitCode::kDataError) << o.message;
  EXPECT_NE(o.message.find("gear_ratio"), std::string::npos) << o.message;
  EXPECT_EQ(RunCli({"--exercise", "elbow_flexion", "--plant", (dir / "missing.yaml").string(),
                    "--out", (dir / "out").string()})
                .code,
            ExitCode::kNoInput);
}

TEST(TuneCommand, PlantFileRolloutsRunOnTheIdentifiedModel) {
  // A plant.yaml with the simulated robots' own parameters stands in for them (J within
  // 5 %: the identified model is the rig's up to the square roots that map k, e back to Kt,
  // G, and the switch makes J rough at the percent level); one with four times their inertia
  // must change J far beyond that roughness, which shows the file is really used. (Four
  // or ten times their Coulomb friction changes J by only 3 %: the controllers take it.)
  const fs::path dir = TempDir("plant_same");
  fs::create_directories(dir);
  const std::vector<std::string> common = {"--exercise", "elbow_flexion",
                                           "--set",      "window.start=9.5",
                                           "--set",      "window.end=10.5",
                                           "--set",      "solver.max_iterations=0",
                                           "--free",     "r_max"};
  auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = common;
    a.insert(a.end(), extra.begin(), extra.end());
    const Outcome o = RunCli(a);
    EXPECT_EQ(o.code, ExitCode::kOk) << o.message;
    const std::size_t at = o.out.find("Total J ");
    return at == std::string::npos ? -1.0 : std::stod(o.out.substr(at + 8));
  };
  const double j_sim = run({"--out", (dir / "sim").string()});
  const double j_file =
      run({"--plant", WritePlant(dir, false).string(), "--out", (dir / "file").string()});
  const double j_sticky =
      run({"--plant", WritePlant(dir, false, 4.0).string(), "--out", (dir / "sticky").string()});
  ASSERT_GT(j_sim, 0);
  EXPECT_NEAR(j_file, j_sim, 0.05 * j_sim);
  EXPECT_GT(std::abs(j_sticky - j_sim), 0.2 * j_sim) << j_sticky << " vs " << j_sim;
}

// Refused at load with the code and message capture gives the same exercise (78).
TEST(TuneCommand, ExerciseLeavingTheWorkspaceIsRefusedAsCaptureRefusesIt) {
  const fs::path dir = TempDir("far");
  fs::create_directories(dir);
  const fs::path ex = dir / "too_far.yaml";
  std::ofstream(ex) << "name: too_far\nduration: 3\nwaypoints:\n"
                       "  - {angles: [0.3, 1.2], move_time: 1, dwell_time: 0.2}\n"
                       "  - {angles: [2.5, 1.2], move_time: 2, dwell_time: 0.2}\n";
  const Outcome o = RunCli({"--exercise", ex.string(), "--out", (dir / "out").string()});
  EXPECT_EQ(o.code, ExitCode::kConfig) << o.message;
  EXPECT_NE(o.message.find("exercise 'too_far': at t = "), std::string::npos) << o.message;
  EXPECT_NE(o.message.find("the trajectory is refused (nothing was run)"), std::string::npos)
      << o.message;
}

TEST(TuneCommand, ShortRunWritesFilesTheOtherToolsRead) {
  const fs::path dir = TempDir("run");
  const Outcome o =
      RunCli({"--exercise", "elbow_flexion", "--validate", "shoulder_sweep", "--set",
              "window.start=9.5", "--set", "window.end=11", "--set", "solver.max_iterations=1",
              "--free", "r_max,band_slope", "-q", "--out", dir.string()});
  ASSERT_EQ(o.code, ExitCode::kOk) << o.message;
  for (const char* f : {"coordinator.yaml", "tuned_engaged.fll", "tuned_disengaged.fll",
                        "tuned_engaged.fis", "tuned_disengaged.fis", "tuned.yaml", "report.md"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  // coordinator.yaml is a control file fhc-capture --control accepts.
  experiment::ConfigSources sources;
  sources.control_file = dir / "coordinator.yaml";
  sources.exercise = "elbow_flexion";
  const experiment::ResolvedConfig resolved = experiment::ResolveConfig(sources);
  EXPECT_EQ(resolved.config.control.coordinator, coord::CoordinatorType::kFuzzy);
  EXPECT_EQ(resolved.config.control.coordinator_params.epsilon, 3e-3);
  // Refuses to overwrite without --force.
  EXPECT_EQ(RunCli({"--exercise", "elbow_flexion", "--out", dir.string()}).code,
            ExitCode::kCantCreate);
  // export reads it back: the same engines (only the sidecar's name in the description
  // differs with the prefix).
  const Outcome fll = RunCli({"export", (dir / "coordinator.yaml").string(), "--format", "fll,fis",
                              "--out", (dir / "again").string()});
  ASSERT_EQ(fll.code, ExitCode::kOk) << fll.message;
  for (const char* f : {"_engaged.fll", "_disengaged.fll", "_engaged.fis", "_disengaged.fis"}) {
    std::string text = ReadAll(dir / ("tuned" + std::string(f)));
    const std::size_t at = text.find("tuned.yaml");
    ASSERT_NE(at, std::string::npos) << f;
    text.replace(at, 5, "again");
    EXPECT_EQ(ReadAll(dir / ("again" + std::string(f))), text) << f;
  }
}

}  // namespace
}  // namespace fhc::commands
