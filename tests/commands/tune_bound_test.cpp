// fhc-tune bound's command line in-process: usage and data errors with their exit codes, a
// run cut short by --time-limit is marked so in both files (not passed off as converged), and
// the causal bound (--hold-until-detection, --robot-peak-margin) says so everywhere and keeps
// its restrictions.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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
  // The bound itself: nothing says restricted.
  EXPECT_EQ(csv.find("restricted"), std::string::npos) << csv.substr(0, 400);
  EXPECT_EQ(yaml.find("restricted"), std::string::npos);
  std::istringstream lines(csv);
  std::string line;
  int rows = 0;
  while (std::getline(lines, line)) rows += !line.empty() && line[0] != '#' && line[0] != 't';
  EXPECT_EQ(rows, 2000);  // one per window tick, 9.5 s to 11.5 s
  EXPECT_FALSE(fs::exists(dir / "bound.yaml.tmp"));
}

// The numbers after `key` (the first occurrence at or after `from`) up to the end of its line,
// e.g. {x, y} of "peak_e1_mm: [x, y]" or {a, b, c, d} of "robot_peak_limit_mm: [[a, b], [c, d]]".
std::vector<double> NumbersAfter(const std::string& text, const std::string& key,
                                 std::size_t from = 0) {
  std::vector<double> values;
  const std::size_t at = text.find(key, from);
  if (at == std::string::npos) return values;
  const std::size_t end = text.find('\n', at);
  const char* p = text.c_str() + at + key.size();
  const char* stop = text.c_str() + (end == std::string::npos ? text.size() : end);
  while (p < stop) {
    char* next = nullptr;
    const double v = std::strtod(p, &next);
    if (next == p) {
      ++p;
      continue;
    }
    values.push_back(v);
    p = next;
  }
  return values;
}

TEST(TuneBoundCommand, TheCausalBoundSaysItIsRestrictedAndKeepsItsRestrictions) {
  const fs::path dir = TempDir("causal");
  // Cut short before the first stage (a stage runs whole once begun: ≈ 5 s plain, minutes
  // under the sanitizers, and this test runs there): the restricted set's best start, with
  // the detection and limits the optimiser would get. The optimised causal bound's
  // restrictions are OracleCausalBound.LiesBetweenTheBoundAndThePredictiveCoordinator's.
  const Outcome o =
      RunBound({"--exercise", "elbow_flexion", "--grid", "coarse", "--hold-until-detection",
                "--robot-peak-margin", "0.2", "--time-limit", "0.001", "--out", dir.string()});
  ASSERT_EQ(o.code, ExitCode::kOk) << o.message << o.err;
  const std::string yaml = ReadAll(dir / "bound.yaml");
  EXPECT_EQ(yaml.rfind("# fhc-tune bound: the causal bound", 0), 0u) << yaml.substr(0, 200);
  EXPECT_NE(yaml.find("restricted: {hold_until_detection: true, free_from_s: "), std::string::npos)
      << yaml;
  EXPECT_NE(yaml.find("robot_peak_margin_mm: 0.2000"), std::string::npos) << yaml;
  // The detection (R free from) follows the load change's onset, by less than the window.
  const std::vector<double> onset = NumbersAfter(yaml, "onset_s: ");
  const std::vector<double> free_from = NumbersAfter(yaml, "free_from_s: ");
  ASSERT_FALSE(onset.empty());
  ASSERT_FALSE(free_from.empty());
  EXPECT_GT(free_from[0], onset[0]);
  EXPECT_LT(free_from[0], onset[0] + 0.1);  // an ideal detector: within 100 ms of the load
  // Both results keep each robot's own peak within fuzzy's + 0.2 mm (the yaml's 4 digits).
  const std::vector<double> limit = NumbersAfter(yaml, "robot_peak_limit_mm: ");
  ASSERT_EQ(limit.size(), 4u) << yaml;
  const std::vector<double> fuzzy_e1 = NumbersAfter(yaml, "peak_e1_mm: ", yaml.find("  fuzzy:\n"));
  const std::vector<double> fuzzy_e2 = NumbersAfter(yaml, "peak_e2_mm: ", yaml.find("  fuzzy:\n"));
  ASSERT_EQ(fuzzy_e1.size(), 2u);
  ASSERT_EQ(fuzzy_e2.size(), 2u);
  for (std::size_t a = 0; a < 2; ++a) {  // limit = fuzzy's own peak + the margin
    EXPECT_NEAR(limit[a], fuzzy_e1[a] + 0.2, 1e-4);
    EXPECT_NEAR(limit[2 + a], fuzzy_e2[a] + 0.2, 1e-4);
  }
  for (const char* which : {"bound_by_max:\n", "bound_by_time:\n"}) {
    const std::size_t at = yaml.find(which);
    ASSERT_NE(at, std::string::npos) << which;
    const std::vector<double> e1 = NumbersAfter(yaml, "peak_e1_mm: ", at);
    const std::vector<double> e2 = NumbersAfter(yaml, "peak_e2_mm: ", at);
    ASSERT_EQ(e1.size(), 2u);
    ASSERT_EQ(e2.size(), 2u);
    for (std::size_t a = 0; a < 2; ++a) {
      EXPECT_LE(e1[a], limit[a]) << which;
      EXPECT_LE(e2[a], limit[2 + a]) << which;
    }
  }
  // The predictive coordinator is in the restricted set: the causal bound is not above it.
  const std::vector<double> bound =
      NumbersAfter(yaml, "max_abs_e_a_mm: ", yaml.find("bound_by_max:"));
  const std::vector<double> pred =
      NumbersAfter(yaml, "max_abs_e_a_mm: ", yaml.find("  predictive:\n"));
  ASSERT_FALSE(bound.empty());
  ASSERT_FALSE(pred.empty());
  EXPECT_LE(bound[0], pred[0]);
  // The CSV's header and stdout say it is restricted, and how.
  const std::string csv = ReadAll(dir / "bound_r.csv");
  EXPECT_NE(csv.find("\n# restricted (the causal bound, not the bound): R held at its start "
                     "coordinator's until the load change was detected "),
            std::string::npos)
      << csv.substr(0, 600);
  EXPECT_NE(csv.find("fuzzy coordinator's + 0.20 mm\n"), std::string::npos) << csv.substr(0, 600);
  EXPECT_EQ(o.out.rfind("causal bound on elbow_flexion", 0), 0u) << o.out;
  EXPECT_NE(o.out.find("\nrestricted (the causal bound, not the bound): "), std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("| causal bound (max, from "), std::string::npos) << o.out;
  EXPECT_EQ(o.out.find("| bound ("), std::string::npos) << o.out;
}

TEST(TuneBoundCommand, ABadRobotPeakMarginIsAUsageErrorNamingTheOption) {
  const std::string out = TempDir("margin").string();
  for (const char* bad : {"-0.1", "nan", "inf", "0.2mm", ""}) {
    const Outcome o =
        RunBound({"--exercise", "elbow_flexion", "--robot-peak-margin", bad, "--out", out});
    EXPECT_EQ(o.code, ExitCode::kUsage) << bad;
    EXPECT_NE(o.message.find("--robot-peak-margin"), std::string::npos) << bad << ": " << o.message;
  }
  // The restrictions belong to bound: a tune refuses them rather than ignoring them.
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--hold-until-detection"},
        std::vector<std::string>{"--robot-peak-margin", "0.2"}}) {
    const Outcome o = RunCli(With({"--exercise", "elbow_flexion", "--out", out}, extra));
    EXPECT_EQ(o.code, ExitCode::kUsage) << extra[0];
    EXPECT_NE(o.message.find(extra[0] + " applies only to bound"), std::string::npos) << o.message;
  }
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace fhc::commands
