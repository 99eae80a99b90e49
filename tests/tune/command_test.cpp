// fhc-tune's command line in-process: bad input gives clear messages and exit codes
// (issue 9 item 4), and a short run writes files the other tools read.
#include "fhc/tune/command.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fhc/core/status.h"
#include "fhc/rig/config.h"

namespace fhc::tune {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  ExitCode code = ExitCode::kOk;
  std::string message;
  std::string out;
};

Outcome RunCli(std::vector<std::string> args) {
  args.insert(args.begin(), "fhc-tune");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::ostringstream out, err;
  Outcome o;
  try {
    o.code = RunTune(static_cast<int>(args.size()), argv.data(), out, err);
  } catch (const Error& e) {
    o.code = e.code();
    o.message = e.what();
  }
  o.out = out.str();
  return o;
}

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("fhc_tune_test_" + name);
  fs::remove_all(dir);
  return dir;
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
  const Outcome plant =
      RunCli({"--exercise", "elbow_flexion", "--plant", "other.yaml", "--out", "x"});
  EXPECT_EQ(plant.code, ExitCode::kUsage);
  EXPECT_NE(plant.message.find("--plant"), std::string::npos) << plant.message;
  EXPECT_EQ(RunCli({"export", "control", "--format", "xml"}).code, ExitCode::kUsage);
}

TEST(TuneCommand, UnknownExerciseIsMissingInput) {
  const Outcome o = RunCli({"--exercise", "no_such_exercise", "--out", TempDir("noex").string()});
  EXPECT_EQ(o.code, ExitCode::kNoInput) << o.message;
}

TEST(TuneCommand, ExerciseLeavingTheWorkspaceIsADataError) {
  const fs::path dir = TempDir("far");
  fs::create_directories(dir);
  const fs::path ex = dir / "too_far.yaml";
  std::ofstream(ex) << "name: too_far\nduration: 3\nwaypoints:\n"
                       "  - {angles: [0.3, 1.2], move_time: 1, dwell_time: 0.2}\n"
                       "  - {angles: [2.5, 1.2], move_time: 2, dwell_time: 0.2}\n";
  const Outcome o = RunCli({"--exercise", ex.string(), "--out", (dir / "out").string()});
  EXPECT_EQ(o.code, ExitCode::kDataError) << o.message;
  EXPECT_NE(o.message.find("workspace"), std::string::npos) << o.message;
}

TEST(TuneCommand, ShortRunWritesFilesTheOtherToolsRead) {
  const fs::path dir = TempDir("run");
  const Outcome o =
      RunCli({"--exercise", "elbow_flexion", "--validate", "shoulder_sweep", "--set",
              "window.start=9.5", "--set", "window.end=11", "--set", "solver.max_iterations=1",
              "--free", "r_max,band_slope", "-q", "--out", dir.string()});
  ASSERT_EQ(o.code, ExitCode::kOk) << o.message;
  for (const char* f : {"coordinator.yaml", "tuned.fll", "tuned.fis", "report.md"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  // coordinator.yaml is a control file fhc-capture --control accepts.
  rig::ConfigSources sources;
  sources.control_file = dir / "coordinator.yaml";
  sources.exercise = "elbow_flexion";
  const rig::ResolvedConfig resolved = rig::ResolveConfig(sources);
  EXPECT_EQ(resolved.config.control.coordinator, coord::CoordinatorType::kFuzzy);
  EXPECT_EQ(resolved.config.control.coordinator_params.epsilon, 3e-3);
  // Refuses to overwrite without --force.
  EXPECT_EQ(RunCli({"--exercise", "elbow_flexion", "--out", dir.string()}).code,
            ExitCode::kCantCreate);
  // export reads it back as an engine.
  const Outcome fll = RunCli({"export", (dir / "coordinator.yaml").string(), "--format", "fll"});
  ASSERT_EQ(fll.code, ExitCode::kOk) << fll.message;
  std::ifstream written(dir / "tuned.fll");
  const std::string text((std::istreambuf_iterator<char>(written)),
                         std::istreambuf_iterator<char>());
  EXPECT_EQ(fll.out, text);
  EXPECT_NE(text.find("Engine:"), std::string::npos);
}

}  // namespace
}  // namespace fhc::tune
