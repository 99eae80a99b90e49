// fhc-tune on recorded sessions: sessions captured by fhc-capture in the test (in-process, the
// same Run… functions the tools call), tuned and held out with fhc-tune --session. Oracles:
//  - identity: a session captured from a shipped exercise on the simulated truth, tuned on that
//    truth, is the exercise tuned on the rig config: its rollout terms at the start shape are
//    bit-identical (same trajectory, rig, noise seed, controllers and warm-up);
//  - the estimated-load path: the same session on a plant.yaml holding the sim robots' own
//    dynamics with the load estimated from the log scores within a few percent of the truth;
//  - refusals: each with its code and message;
//  - rollouts do not allocate per tick (allocations do not grow with the ticks rolled out).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "alloc_counter.h"
#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "fhc/experiment/resolve.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/model/rig.h"
#include "fhc/replay/fitted_plant.h"
#include "fhc/tune/objective.h"
#include "fhc/tune/session_case.h"
#include "sim_truth_plant.h"
#include "tune_cli.h"

namespace fhc::commands {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path Root() {
  // One per process: ctest runs each test in its own process, two at a time.
  static const fs::path root =
      fs::temp_directory_path() / ("fhc_tune_sessions_test_" + std::to_string(::getpid()));
  return root;
}

// Short sessions around the exercises' load change at t = 10 s: 11 s captured, scored over
// [9.5, 11] s, one Levenberg–Marquardt iteration over two shape parameters — seconds, not
// minutes, and the coordinator engages in the window.
const std::vector<std::string> kShort = {"--set",         "window.start=9.5", "--set",
                                         "window.end=11", "--free",           "r_max,band_slope"};

fs::path Capture(const std::string& name, const std::string& exercise,
                 const std::vector<std::string>& extra = {}) {
  return CaptureSession(Root() / name, exercise, extra);
}

// J of the report's row `label` (tuning or held-out table): {default, tuned} in mm²·s.
std::pair<double, double> RowJ(const std::string& report, const std::string& label) {
  const std::size_t tables = report.find("## Tuning ");
  if (tables == std::string::npos) return {-1, -1};
  const std::size_t at = report.find("| " + label + " | ", tables);
  if (at == std::string::npos) return {-1, -1};
  const std::string rest = report.substr(at + label.size() + 4);
  const double before = std::stod(rest);
  const double after = std::stod(rest.substr(rest.find("→ ") + std::string("→ ").size()));
  return {before, after};
}

class TuneSessions : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(Root());
    fs::create_directories(Root());
    p01_a_ = Capture("p01_a", "elbow_flexion", {"--set", "subject.id=P01"});
    p01_b_ = Capture("p01_b", "shoulder_sweep", {"--set", "subject.id=P01"});
    p01_c_ = Capture("p01_c", "combined_reach", {"--set", "subject.id=P01"});
    p02_ = Capture("p02", "combined_reach", {"--set", "subject.id=P02"});
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }
  static fs::path p01_a_, p01_b_, p01_c_, p02_;
};
fs::path TuneSessions::p01_a_, TuneSessions::p01_b_, TuneSessions::p01_c_, TuneSessions::p02_;

TEST_F(TuneSessions, TwoSessionsTunedAndValidatedOnAThirdOfTheSameSubject) {
  const fs::path out = Root() / "tuned";
  const Outcome o =
      RunCli(With({"--session", p01_a_.string(), "--session", p01_b_.string(), "--validate-session",
                   p01_c_.string(), "--set", "solver.max_iterations=1", "--out", out.string()},
                  kShort));
  // Exit 0 exactly when the report says the held-out J went down, 65 when it did not.
  ASSERT_TRUE(o.code == ExitCode::kOk || o.code == ExitCode::kDataError) << o.message << o.err;
  const std::string text = ReadAll(out / "report.md");
  const bool improved = text.find("Held-out objective: improved") != std::string::npos;
  EXPECT_EQ(o.code == ExitCode::kOk, improved) << text;
  // The report names the subject, the sessions with their roles, exercises and plant, and ε.
  EXPECT_THAT(text, HasSubstr("Subject: P01."));
  EXPECT_THAT(text, HasSubstr("Coordinator: fuzzy, ε = 3 mm"));
  for (const fs::path& s : {p01_a_, p01_b_}) {
    EXPECT_THAT(text, HasSubstr("| training | " + s.string() + " |"));
  }
  EXPECT_THAT(text, HasSubstr("| held out | " + p01_c_.string() + " | combined_reach | complete"));
  EXPECT_THAT(text, HasSubstr("session sim truth"));
  // Training: the tuned J is never above the paper-shaped start; the held-out J is reported.
  for (const fs::path& s : {p01_a_, p01_b_}) {
    const auto [before, after] = RowJ(text, s.string());
    ASSERT_GT(before, 0) << text;
    EXPECT_LE(after, before) << s;
  }
  const auto [held_before, held_after] = RowJ(text, p01_c_.string());
  EXPECT_GT(held_before, 0) << text;
  EXPECT_GT(held_after, 0) << text;
  EXPECT_THAT(text, HasSubstr("## Held-out session\n"));
  // coordinator.yaml says what it was tuned on, and fhc-capture reads it as a control file.
  const std::string yaml = ReadAll(out / "coordinator.yaml");
  EXPECT_THAT(yaml, HasSubstr("# tuned on sessions of subject P01: " + p01_a_.string()));
  EXPECT_THAT(yaml, HasSubstr("# held out: " + p01_c_.string()));
  experiment::ConfigSources sources;
  sources.control_file = out / "coordinator.yaml";
  EXPECT_EQ(experiment::ResolveConfig(sources).config.control.coordinator_params.epsilon, 3e-3);
}

// A session captured from elbow_flexion on the simulated truth is elbow_flexion on the rig
// config: the same terms to the bit at the start shape, from the library and from the CLI.
TEST_F(TuneSessions, SessionOfAShippedExerciseScoresAsTheExercise) {
  tune::ScoreWindow window{9.5, 11.0};
  const experiment::ResolvedConfig config = experiment::ResolveConfig({});
  const experiment::CaptureConfig& c = config.config;
  const tune::TuneCase exercise(experiment::LoadExercise("elbow_flexion"), c.sim.rig, c.control,
                                window, {c.safety.joint_margin, c.safety.max_joint_speed});
  const replay::SessionTruthPlant truth;
  const tune::SessionCaseSource s = tune::ReadSessionCase({p01_a_, "", &truth}, {});
  const experiment::CaptureConfig& sc = s.setup.config;
  const tune::TuneCase session("s", "session", sc.exercise, s.rig, sc.control, window,
                               {sc.safety.joint_margin, sc.safety.max_joint_speed}, s.span);
  ASSERT_EQ(session.ticks(), exercise.ticks());
  const tune::ObjectiveTerms a = exercise.Rollout(c.control.coordinator_params);
  const tune::ObjectiveTerms b = session.Rollout(sc.control.coordinator_params);
  EXPECT_GT(a.outside, 0);  // the window holds the load change: the coordinator has work
  EXPECT_EQ(a.outside, b.outside);
  EXPECT_EQ(a.tracking, b.tracking);
  EXPECT_EQ(a.effort, b.effort);
  EXPECT_EQ(a.max_e_a, b.max_e_a);

  const std::vector<std::string> start = With({"--set", "solver.max_iterations=0"}, kShort);
  const Outcome ex =
      RunCli(With({"--exercise", "elbow_flexion", "--out", (Root() / "id_ex").string()}, start));
  const Outcome se =
      RunCli(With({"--session", p01_a_.string(), "--out", (Root() / "id_se").string()}, start));
  ASSERT_EQ(ex.code, ExitCode::kOk) << ex.message;
  ASSERT_EQ(se.code, ExitCode::kOk) << se.message;
  auto total = [](const std::string& out) {
    const std::size_t at = out.find("\nTotal J ");
    return at == std::string::npos ? std::string() : out.substr(at, out.find(';', at) - at);
  };
  EXPECT_FALSE(total(ex.out).empty());
  EXPECT_EQ(total(ex.out), total(se.out));
}

// plant.yaml holding the sim truth's own dynamics.
fs::path TruePlant() {
  const fs::path file = Root() / "true_plant.yaml";
  ident::WritePlantFile(file, testing::SimTruthPlant());
  return file;
}

// The "default" side of each cell of the report's row `label`: J, outside, tracking, effort
// (mm²·s), max |e_A| (mm).
std::vector<double> RowCells(const std::string& report, const std::string& label) {
  std::vector<double> cells;
  const std::size_t tables = report.find("## Tuning ");
  const std::size_t at = report.find("| " + label + " | ", tables);
  if (tables == std::string::npos || at == std::string::npos) return cells;
  const std::size_t from = at + label.size() + 4;
  std::stringstream row(report.substr(from, report.find('\n', at) - from));
  for (std::string cell; std::getline(row, cell, '|');) {
    if (cell.find("→") != std::string::npos) cells.push_back(std::stod(cell));
  }
  return cells;
}

// The estimated-load path (what hardware sessions get): on the sim robots' own dynamics the
// load estimated from the log stands in for the arm model. It is a first-order counterfactual
// (the arm pushes as it did in the recording, whatever the rollout's controllers do), so it
// does not reproduce J to the bit; the bars are closed replay's (README, fhc-replay): RMS
// tracking over the 1.5 s window within 0.1 mm (closed replay with the estimate reproduces
// tracking within 0.05–0.07 mm RMS) and max |e_A| within 0.3 mm. Measured: 0.03 mm, 0.15 mm.
// J itself differs by ~20 %: its outside term is 100 × the square of a 0.6–0.8 mm excursion
// past ε, which the 0.15 mm moves.
TEST_F(TuneSessions, EstimatedLoadOnTheTruePlantScoresAsTheArmModel) {
  const std::vector<std::string> start = With({"--set", "solver.max_iterations=0"}, kShort);
  const Outcome arm =
      RunCli(With({"--session", p01_a_.string(), "--out", (Root() / "load_arm").string()}, start));
  const Outcome est = RunCli(With({"--session", p01_a_.string(), "--plant", TruePlant().string(),
                                   "--load", "estimated", "--out", (Root() / "load_est").string()},
                                  start));
  ASSERT_EQ(arm.code, ExitCode::kOk) << arm.message;
  ASSERT_EQ(est.code, ExitCode::kOk) << est.message;
  const std::vector<double> a = RowCells(arm.out, p01_a_.string());
  const std::vector<double> e = RowCells(est.out, p01_a_.string());
  ASSERT_EQ(a.size(), 5u) << arm.out;
  ASSERT_EQ(e.size(), 5u) << est.out;
  const double window = 1.5;  // s
  EXPECT_NEAR(std::sqrt(e[2] / window), std::sqrt(a[2] / window), 0.1);
  EXPECT_NEAR(e[4], a[4], 0.3);
  EXPECT_GT(e[1], 0);  // the coordinator still has work in the window
  EXPECT_THAT(est.out, HasSubstr("fitted plant " + (Root() / "true_plant.yaml").string() +
                                 " (load: estimated)"));
}

TEST_F(TuneSessions, RolloutsDoNotAllocatePerTick) {
  const replay::SessionTruthPlant truth;
  const replay::FittedPlant estimated(TruePlant(), replay::LoadSource::kEstimated);
  for (const replay::PlantSource* plant : {static_cast<const replay::PlantSource*>(&truth),
                                           static_cast<const replay::PlantSource*>(&estimated)}) {
    const tune::SessionCaseSource s = tune::ReadSessionCase({p01_a_, "", plant}, {});
    const experiment::CaptureConfig& c = s.setup.config;
    auto allocations = [&](double end) {
      const tune::TuneCase tc("s", "session", c.exercise, s.rig, c.control, {0.0, end},
                              {c.safety.joint_margin, c.safety.max_joint_speed}, s.span);
      testing_alloc::StartCounting();
      tc.Rollout(c.control.coordinator_params);
      return testing_alloc::StopCounting();
    };
    // 1,000 more ticks, not one allocation more.
    EXPECT_EQ(allocations(1.0), allocations(2.0)) << plant->Name();
  }
}

TEST_F(TuneSessions, UsageErrors) {
  const std::string out = (Root() / "usage").string();
  const std::string a = p01_a_.string(), c = p01_c_.string();
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--exercise", "elbow_flexion", "--session", a}, "give --exercise or --session, not both"},
      {{"--session", a, "--validate", "combined_reach"}, "--validate-session"},
      {{"--exercise", "elbow_flexion", "--validate-session", c},
       "--validate-session needs --session"},
      {{"--session", a, "--rig", "sim"}, "--rig and --control do not apply to --session"},
      {{"--session", a, "--control", "control"}, "--rig and --control do not apply to --session"},
      {{"--session", a, "--load", "estimated"}, "--load needs --session and --plant FILE"},
      {{"--exercise", a}, "is a recorded session: tune on it with --session"},
      {{"--session", a, "--validate-session", a}, "is both a training and a held-out session"},
  };
  for (const Case& k : cases) {
    const Outcome o = RunCli(With(With(k.args, {"--out", out}), kShort));
    EXPECT_EQ(o.code, ExitCode::kUsage) << k.message;
    EXPECT_THAT(o.message, HasSubstr(k.message));
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(TuneSessions, SessionsThatCannotBeTunedOnAreRefused) {
  const std::string out = (Root() / "refused").string();
  auto refused = [&](std::vector<std::string> args, ExitCode code, const std::string& message) {
    const Outcome o = RunCli(With(With(kShort, {"--out", out}), args));
    EXPECT_EQ(o.code, code) << o.message;
    EXPECT_THAT(o.message, HasSubstr(message));
    EXPECT_FALSE(fs::exists(out)) << message;
  };
  // A held-out session of another subject, and training sessions of two subjects.
  refused({"--session", p01_a_.string(), "--validate-session", p02_.string()}, ExitCode::kDataError,
          p02_.string() + ": held-out session of subject 'P02', but " + p01_a_.string() +
              " is of subject 'P01'");
  refused({"--session", p01_a_.string(), "--session", p02_.string()}, ExitCode::kDataError,
          "training session of subject 'P02'");
  // A session recorded without a subject among sessions of one.
  const fs::path anon = Capture("anon", "combined_reach");
  refused({"--session", p01_a_.string(), "--validate-session", anon.string()}, ExitCode::kDataError,
          "held-out session of subject none recorded");
  // Another ε (the therapist's tolerance is not the tuning's to change).
  const fs::path eps2 = Capture("eps2", "combined_reach", {"--set", "subject.id=P01", "-E", "2"});
  refused({"--session", p01_a_.string(), "--validate-session", eps2.string()}, ExitCode::kDataError,
          eps2.string() + ": recorded with control.coordinator.epsilon = 2 mm, but " +
              p01_a_.string() + " with 3 mm");
  // A teach-in session: no controllers to re-run.
  const fs::path teach = Root() / "teach";
  ASSERT_EQ(testing::RunCommand(RunCapture, "fhc-capture",
                                {"--exercise", "elbow_flexion", "-d", "1", "--teach", "--pace",
                                 "free", "-q", "--out", teach.string()})
                .code,
            ExitCode::kOk);
  refused({"--session", teach.string()}, ExitCode::kDataError,
          teach.string() +
              ": a teach-in session (drives off, no controllers) cannot be re-run: "
              "tuning needs the controllers it ran with");
  // A session whose config has no exercise (session.yaml edited: the section removed).
  const fs::path noex = Root() / "noex";
  fs::copy(p01_b_, noex, fs::copy_options::recursive);
  {
    std::ifstream in(noex / "session.yaml");
    std::string line, kept;
    bool skipping = false;
    while (std::getline(in, line)) {
      if (line == "  exercise:") {
        skipping = true;
        continue;
      }
      if (skipping && line.rfind("    ", 0) == 0) continue;
      skipping = false;
      kept += line + "\n";
    }
    std::ofstream(noex / "session.yaml") << kept;
  }
  refused({"--session", noex.string()}, ExitCode::kDataError,
          noex.string() +
              ": the session's config has no exercise (no waypoints, no trajectory "
              "CSV): tuning re-runs the exercise the session followed");
  // No such session; a scored window past what the session recorded.
  refused({"--session", (Root() / "nowhere").string()}, ExitCode::kNoInput, "no such session");
  refused({"--session", p01_a_.string(), "--set", "window.end=12"}, ExitCode::kConfig,
          "window.end = 12 s is past the end of session " + p01_a_.string());
}

// --manifest FILE [--subject ID]: the rows of one subject, those tagged `validate` held out,
// each on its row's plant. The oracle is the command line with the same sessions as --session
// / --validate-session and the row's --plant: the same report tables.
TEST_F(TuneSessions, ManifestRowsTuneAsTheSameSessionsOnTheCommandLine) {
  const fs::path plant = TruePlant();
  const fs::path manifest = Root() / "cohort.csv";
  std::ofstream(manifest) << "session,subject,plant,tags\n"
                          << "p01_a,P01," << plant.filename().string() << ",\n"
                          << "p01_c,P01,,validate\n"
                          << "p02,P02,,\n";
  const std::vector<std::string> start = With({"--set", "solver.max_iterations=0"}, kShort);
  const Outcome m = RunCli(With({"--manifest", manifest.string(), "--subject", "P01", "--out",
                                 (Root() / "m_manifest").string()},
                                start));
  ASSERT_TRUE(m.code == ExitCode::kOk || m.code == ExitCode::kDataError) << m.message;
  const Outcome c =
      RunCli(With({"--session", p01_a_.string(), "--plant", plant.string(), "--validate-session",
                   p01_c_.string(), "--out", (Root() / "m_cli").string()},
                  start));
  ASSERT_EQ(m.code, c.code) << c.message;
  auto tables = [](const std::string& out) {  // from the tuning table on (paths are the same)
    const std::size_t at = out.find("## Tuning sessions");
    const std::size_t end = out.find("\nTotal J");
    return at == std::string::npos ? std::string() : out.substr(at, end - at);
  };
  EXPECT_FALSE(tables(m.out).empty()) << m.out;
  EXPECT_EQ(tables(m.out), tables(c.out));
  EXPECT_THAT(m.out, HasSubstr("| training | " + p01_a_.string() +
                               " | elbow_flexion | complete | whole exercise | fitted plant " +
                               plant.string()))
      << m.out;
  EXPECT_THAT(m.out, HasSubstr("fitted plant " + plant.string()));
  EXPECT_THAT(m.out, HasSubstr("| held out | " + p01_c_.string() + " |"));
}

TEST_F(TuneSessions, ManifestRefusals) {
  const fs::path manifest = Root() / "two_subjects.csv";
  std::ofstream(manifest) << "session,subject,tags\np01_a,P01,\np02,P02,\n";
  const std::string out = (Root() / "m_refused").string();
  auto tune = [&](std::vector<std::string> args) {
    return RunCli(With(With(args, {"--out", out}), kShort));
  };
  const Outcome two = tune({"--manifest", manifest.string()});
  EXPECT_EQ(two.code, ExitCode::kDataError);
  EXPECT_THAT(two.message, HasSubstr("lists the subjects P01, P02: fhc-tune tunes one subject's "
                                     "coordinator; choose one with --subject ID"));
  const Outcome none = tune({"--manifest", manifest.string(), "--subject", "P03"});
  EXPECT_EQ(none.code, ExitCode::kDataError);
  EXPECT_THAT(none.message, HasSubstr("no rows of subject 'P03' (the subjects listed: P01, P02)"));
  const fs::path held = Root() / "all_held.csv";
  std::ofstream(held) << "session,subject,tags\np01_a,P01,validate\n";
  const Outcome all = tune({"--manifest", held.string()});
  EXPECT_EQ(all.code, ExitCode::kDataError);
  EXPECT_THAT(all.message, HasSubstr("is tagged 'validate': nothing to tune on"));
  // A manifest's subject the session contradicts (p02 was recorded with P02).
  const fs::path wrong = Root() / "wrong_subject.csv";
  std::ofstream(wrong) << "session,subject\np02,P01\n";
  const Outcome w = tune({"--manifest", wrong.string()});
  EXPECT_EQ(w.code, ExitCode::kDataError);
  EXPECT_THAT(w.message, HasSubstr("recorded with subject 'P02' but the manifest says 'P01'"));
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--manifest", manifest.string(), "--session", p01_a_.string()},
        {"--manifest", manifest.string(), "--validate-session", p01_c_.string()},
        {"--manifest", manifest.string(), "--exercise", "elbow_flexion"},
        {"--subject", "P01", "--session", p01_a_.string()}}) {
    const Outcome o = tune(args);
    EXPECT_EQ(o.code, ExitCode::kUsage) << args[2];
  }
  const fs::path planted = Root() / "planted.csv";
  std::ofstream(planted) << "session,subject,plant\np01_a,P01," << TruePlant().filename().string()
                         << "\n";
  const Outcome both = tune({"--manifest", planted.string(), "--plant", TruePlant().string()});
  EXPECT_EQ(both.code, ExitCode::kUsage);
  EXPECT_THAT(both.message, HasSubstr("give --plant or a manifest's plant column, not both"));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace fhc::commands
