// fhc-tune bound's command line in-process: usage and data errors with their exit codes, and a
// run cut short by --time-limit is marked so in both files (not passed off as converged).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "tune_cli.h"

namespace fhc::commands {
namespace {

namespace fs = std::filesystem;

Outcome RunBound(std::vector<std::string> args) {
  args.insert(args.begin(), "bound");
  return RunCli(std::move(args));
}

fs::path TempDir(const std::string& name) {
  return testing::RemovedTempPath("fhc_tune_bound_test_" + name);
}

TEST(TuneBoundCommand, BadCommandLinesAreUsageErrors) {
  const std::string out = TempDir("usage").string();
  EXPECT_EQ(RunBound({"--out", out}).code, ExitCode::kUsage);  // no --exercise
  EXPECT_EQ(
      RunBound({"--exercise", "elbow_flexion", "--exercise", "shoulder_sweep", "--out", out}).code,
      ExitCode::kUsage);
  EXPECT_EQ(RunBound({"--exercise", "elbow_flexion"}).code, ExitCode::kUsage);  // no --out
  EXPECT_EQ(RunBound({"--exercise", "elbow_flexion", "--grid", "medium", "--out", out}).code,
            ExitCode::kUsage);
  EXPECT_EQ(RunBound({"--exercise", "elbow_flexion", "--epsilon", "0.003", "--out", out}).code,
            ExitCode::kUsage);  // 0.003 mm: a unit slip
  EXPECT_EQ(
      RunBound({"--exercise", "elbow_flexion", "--validate", "combined_reach", "--out", out}).code,
      ExitCode::kUsage);  // a tune option bound does not take
  EXPECT_FALSE(fs::exists(out));
}

TEST(TuneBoundCommand, AnUnknownExerciseIsMissingInputAndAFullDirectoryIsRefused) {
  // As for every --exercise: not a shipped name (nor a file) is missing input.
  EXPECT_EQ(RunBound({"--exercise", "no_such", "--out", TempDir("unknown").string()}).code,
            ExitCode::kNoInput);
  const fs::path full = TempDir("full");
  fs::create_directories(full);
  std::ofstream(full / "keep.txt") << "x";
  const Outcome o = RunBound({"--exercise", "elbow_flexion", "--out", full.string()});
  EXPECT_EQ(o.code, ExitCode::kCantCreate);
  EXPECT_NE(o.message.find("--force"), std::string::npos) << o.message;
}

TEST(TuneBoundCommand, ARunCutShortIsMarkedAndNamesItsProvenance) {
  const fs::path dir = TempDir("cut");
  const Outcome o =
      RunBound({"--exercise", "elbow_flexion", "--epsilon", "2", "--load-torque", "3.5", "--seed",
                "2", "--time-limit", "0.001", "--out", dir.string(), "-q"});
  ASSERT_EQ(o.code, ExitCode::kOk) << o.message;
  const std::string yaml = ReadAll(dir / "bound.yaml");
  EXPECT_NE(yaml.find("cut_short: true"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("converged: false"), std::string::npos);
  EXPECT_NE(yaml.find("epsilon_mm: 2\n"), std::string::npos);
  EXPECT_NE(yaml.find("torque_nm: 3.5"), std::string::npos);
  EXPECT_NE(yaml.find("noise_seed: 2\n"), std::string::npos);
  EXPECT_NE(yaml.find("plant: sim"), std::string::npos);
  // Cut short before any stage, the bound is the best start, a real coordinator's run.
  // (the predictive coordinator's, the lowest of the four on this run).
  EXPECT_NE(yaml.find("bound_by_max:\n  start: predictive\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("  predictive:\n"), std::string::npos) << yaml;  // the 4th start
  EXPECT_NE(yaml.find("predictive_start: {lookahead_s: 0.04, "), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("r_limit_mm: 10.0000  # |R_i| per robot and axis: predictive.r_limit"),
            std::string::npos)
      << yaml;
  const std::string csv = ReadAll(dir / "bound_r.csv");
  EXPECT_NE(csv.find("(cut short)"), std::string::npos);
  std::istringstream lines(csv);
  std::string line;
  int rows = 0;
  while (std::getline(lines, line)) rows += !line.empty() && line[0] != '#' && line[0] != 't';
  EXPECT_EQ(rows, 2000);  // one per window tick, 9.5 s to 11.5 s
  EXPECT_FALSE(fs::exists(dir / "bound.yaml.tmp"));
}

}  // namespace
}  // namespace fhc::commands
