// fhc-replay: fidelity of both modes, monotone sanity on an
// exercise with a load change, bad input, parallel = serial. The sessions replayed are real
// fhc-capture sessions of the simulated rig (rig::CaptureWith, free-running), 3 s long with
// the sudden load change at 1.5 s, so the whole binary runs in seconds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "exit_code.h"
#include "fhc/cli/run.h"
#include "fhc/commands/commands.h"
#include "fhc/experiment/resolve.h"
#include "fhc/model/rig.h"
#include "fhc/replay/signal_replay.h"
#include "fhc/replay/sweep.h"
#include "fhc/rig/capture.h"
#include "fhc/rig/sim_daq.h"
#include "fhc/session/metrics.h"
#include "fhc/session/session.h"
#include "fhc/session/summary_csv.h"

namespace fhc::replay {
namespace {

using ::fhc::testing::CodeOf;

namespace fs = std::filesystem;
using coord::CoordinatorType;
using session::ComputeMetrics;
using ::testing::HasSubstr;

fs::path TestRoot() {
  static const fs::path root =
      fs::temp_directory_path() / ("fhc_replay_test_" + std::to_string(::getpid()));
  return root;
}

// The loop timing columns are wall-clock measurements of the recording machine; every
// other column is a function of the config and the seed.
bool IsTimingColumn(const session::Column& c) {
  return c.name == "latency_us" || c.name == "busy_us" || c.name == "overruns";
}

// First column and tick where two record sequences differ bitwise (NaN == NaN by bits),
// or "" when they are identical. `only` restricts the comparison to those columns.
std::string FirstDifference(const std::vector<session::TickRecord>& a,
                            const std::vector<session::TickRecord>& b,
                            const std::vector<std::string>& only = {}) {
  if (a.size() != b.size()) {
    return "sizes " + std::to_string(a.size()) + " vs " + std::to_string(b.size());
  }
  for (const session::Column& c : session::Columns(true)) {
    if (IsTimingColumn(c)) continue;
    if (!only.empty() && std::find(only.begin(), only.end(), c.name) == only.end()) continue;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const double x = session::ColumnValue(a[k], c);
      const double y = session::ColumnValue(b[k], c);
      if (std::bit_cast<std::uint64_t>(x) != std::bit_cast<std::uint64_t>(y)) {
        std::ostringstream s;
        s.precision(17);
        s << c.name << " at tick " << k << ": " << x << " vs " << y;
        return s.str();
      }
    }
  }
  return "";
}

// A capture of the default exercise (elbow flexion) shortened to 3 s, its load change (the
// elbow torsion spring engaging) moved from 10 s to 1.5 s so it happens mid-motion.
experiment::CaptureConfig ShortExerciseConfig(CoordinatorType type, double epsilon) {
  experiment::CaptureConfig c = experiment::DefaultCaptureConfig(model::DefaultRigParams());
  c.exercise = experiment::BuiltinExercise("elbow_flexion");
  c.exercise.duration = 3.0;
  for (model::LoadEvent& e : c.exercise.load_events) e.time = 1.5;
  c.loop.pace = experiment::Pace::kFree;
  c.control.coordinator = type;
  c.control.coordinator_params.epsilon = epsilon;
  return c;
}

fs::path Capture(const std::string& name, const experiment::CaptureConfig& config) {
  experiment::ResolvedConfig resolved;
  resolved.config = config;
  resolved.resolved = config::WriteConfig(config);
  const fs::path dir = TestRoot() / "sessions" / name;
  rig::SimDaq device(experiment::SimRigFor(config));
  const rig::CaptureResult r =
      rig::CaptureWith(resolved, device, &device, dir, /*force=*/true, /*teach=*/false);
  EXPECT_EQ(r.status, session::SessionStatus::kComplete) << name;
  return dir;
}

class Replay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(TestRoot());
    fuzzy_ = Capture("fuzzy", ShortExerciseConfig(CoordinatorType::kFuzzy, 1.5e-3));
    crisp_ = Capture("crisp", ShortExerciseConfig(CoordinatorType::kCrisp, 2e-3));
    predictive_ = Capture("predictive", ShortExerciseConfig(CoordinatorType::kPredictive, 1.5e-3));
  }
  static void TearDownTestSuite() { fs::remove_all(TestRoot()); }

  static ReplayResult Sweep(const std::string& out, std::vector<fs::path> sessions,
                            std::vector<double> eps, ReplayMode mode,
                            std::vector<CoordinatorType> coordinators = {}, unsigned jobs = 1) {
    ReplayRequest r;
    r.sessions = std::move(sessions);
    r.epsilons = std::move(eps);
    r.mode = mode;
    r.coordinators = std::move(coordinators);
    r.out = TestRoot() / "out" / out;
    r.jobs = jobs;
    return RunSweep(r);
  }
  static std::vector<session::TickRecord> Records(const fs::path& dir) {
    return session::ReadSession(dir).records;
  }

  static inline fs::path fuzzy_;
  static inline fs::path crisp_;
  static inline fs::path predictive_;  // fhc's coordinator: its timing comes from the session
};

// Fidelity: a closed-mode replay of a sim session with its own ε and coordinator
// reproduces every logged sample exactly (all columns but the loop timings, bit for bit).
TEST_F(Replay, ClosedModeWithTheLoggedEpsilonReproducesTheSessionBitForBit) {
  for (const fs::path& source : {fuzzy_, crisp_, predictive_}) {
    const session::Session logged = session::ReadSession(source);
    const double eps = logged.metadata.config["control"]["coordinator"]["epsilon"].as<double>();
    const ReplayResult r = Sweep("closed_fidelity_" + source.filename().string(), {source}, {eps},
                                 ReplayMode::kClosed);
    ASSERT_EQ(r.runs.size(), 1u);
    const std::vector<session::TickRecord> replayed = Records(r.runs[0].dir);
    EXPECT_EQ(FirstDifference(logged.records, replayed), "") << source;
    // Non-trivial: the coordinator did intervene in the logged session.
    EXPECT_GT(r.runs[0].metrics.engaged_frac, 0.0) << source;
    EXPECT_GT(r.runs[0].metrics.switches, 0) << source;
  }
}

// Fidelity: signal mode with the logged ε and coordinator gives the logged R1, R2,
// engagement and shifted references exactly; another ε changes them (the replay computes).
TEST_F(Replay, SignalModeWithTheLoggedEpsilonReproducesRAndEngagement) {
  const std::vector<std::string> coordinator_columns = {
      "R1_x",      "R1_y",    "R2_x",    "R2_y",    "engaged_x",
      "engaged_y", "r1_xref", "r1_yref", "r2_xref", "r2_yref"};
  for (const fs::path& source : {fuzzy_, crisp_, predictive_}) {
    const session::Session logged = session::ReadSession(source);
    const double eps = logged.metadata.config["control"]["coordinator"]["epsilon"].as<double>();
    const ReplayResult r = Sweep("signal_fidelity_" + source.filename().string(), {source},
                                 {eps, 4 * eps}, ReplayMode::kSignal);
    ASSERT_EQ(r.runs.size(), 2u);
    for (const std::string& name : coordinator_columns) {
      ASSERT_NE(session::FindColumn(name), nullptr) << name;
    }
    EXPECT_EQ(FirstDifference(logged.records, Records(r.runs[0].dir)), "") << source;
    EXPECT_NE(FirstDifference(logged.records, Records(r.runs[1].dir), coordinator_columns), "")
        << source;
    EXPECT_GT(r.runs[0].metrics.engaged_frac, r.runs[1].metrics.engaged_frac) << source;
  }
}

// Monotone sanity: on the exercise with the load change the engaged fraction does not
// grow with ε (closed and signal mode), and far above the largest |e_A| the coordinator
// never engages and the closed-loop run equals the uncoordinated one bit for bit.
TEST_F(Replay, EngagementDoesNotGrowWithEpsilonAndVanishesFarAboveTheLargestError) {
  const std::vector<double> eps = {1e-3, 2e-3, 3e-3, 4e-3, 6e-3, 90e-3};
  for (ReplayMode mode : {ReplayMode::kClosed, ReplayMode::kSignal}) {
    const ReplayResult r =
        Sweep(std::string("monotone_") + std::string(config::EnumName(mode)), {fuzzy_}, eps, mode,
              {CoordinatorType::kFuzzy, CoordinatorType::kCrisp});
    ASSERT_EQ(r.runs.size(), 2 * eps.size());
    for (std::size_t c = 0; c < 2; ++c) {
      const RunResult* runs = &r.runs[c * eps.size()];
      EXPECT_GT(runs[0].metrics.engaged_frac, 0.0);
      for (std::size_t i = 1; i < eps.size(); ++i) {
        EXPECT_LE(runs[i].metrics.engaged_frac, runs[i - 1].metrics.engaged_frac)
            << config::EnumName(mode) << " " << coord::CoordinatorTypeName(runs[i].coordinator)
            << " eps " << runs[i].epsilon;
      }
      const RunResult& far = runs[eps.size() - 1];
      ASSERT_LT(far.metrics.max_e_a, 0.5 * far.epsilon);  // "far above" holds
      EXPECT_EQ(far.metrics.engaged_frac, 0.0);
      EXPECT_EQ(far.metrics.switches, 0);
      EXPECT_EQ(far.metrics.rms_r, 0.0);
    }
  }
  const ReplayResult far = Sweep("far_vs_none", {fuzzy_}, {90e-3}, ReplayMode::kClosed,
                                 {CoordinatorType::kFuzzy, CoordinatorType::kNone});
  ASSERT_EQ(far.runs.size(), 2u);
  EXPECT_EQ(FirstDifference(Records(far.runs[0].dir), Records(far.runs[1].dir)), "");
}

// Parallel = serial: a parallel sweep gives the same numbers and records as a serial one.
TEST_F(Replay, ParallelSweepsEqualSerialOnes) {
  const std::vector<double> eps = {1.5e-3, 2.5e-3, 3.5e-3};
  for (ReplayMode mode : {ReplayMode::kSignal, ReplayMode::kClosed}) {
    const std::string m(config::EnumName(mode));
    const ReplayResult serial = Sweep("serial_" + m, {fuzzy_, crisp_}, eps, mode,
                                      {CoordinatorType::kFuzzy, CoordinatorType::kCrisp}, 1);
    const ReplayResult parallel = Sweep("parallel_" + m, {fuzzy_, crisp_}, eps, mode,
                                        {CoordinatorType::kFuzzy, CoordinatorType::kCrisp}, 3);
    ASSERT_EQ(serial.runs.size(), 12u);
    EXPECT_EQ(SummaryCsv(serial), SummaryCsv(parallel));
    for (std::size_t i = 0; i < serial.runs.size(); ++i) {
      EXPECT_EQ(FirstDifference(Records(serial.runs[i].dir), Records(parallel.runs[i].dir)), "")
          << serial.runs[i].dir.filename();
    }
  }
}

// Shared per-session state: the closed runs of a sweep share their session's plant, trajectory,
// trajectory checks and desired joint motion (ClosedSession, built once per session by the
// first worker that needs it). External oracle: every run equals, bit for bit, a fresh
// capture of its own config set up from scratch (rig::CaptureWith, nothing shared). And the
// summary rows of a two-session sweep are byte-identical whether it runs serially or on two
// workers, summary-only or with samples, or as one single-run sweep per session,
// coordinator and ε (a session state of its own for every run).
TEST_F(Replay, ClosedRunsFromSharedSessionStateEqualFreshCapturesAndPerRunSetUp) {
  const std::vector<fs::path> sessions = {fuzzy_, crisp_};
  const std::vector<double> eps = {1e-3, 2.5e-3, 4e-3};
  const std::vector<CoordinatorType> types = {CoordinatorType::kFuzzy, CoordinatorType::kCrisp,
                                              CoordinatorType::kPredictive};
  auto sweep = [&](const std::string& out, std::vector<fs::path> from, std::vector<double> e,
                   std::vector<CoordinatorType> c, unsigned jobs, KeepSamples keep) {
    ReplayRequest r;
    r.sessions = std::move(from);
    r.epsilons = std::move(e);
    r.mode = ReplayMode::kClosed;
    r.coordinators = std::move(c);
    r.out = TestRoot() / "out" / out;
    r.jobs = jobs;
    r.keep = keep;
    return RunSweep(r);
  };
  const ReplayResult with_samples =
      sweep("shared_samples", sessions, eps, types, 2, KeepSamples::kSamples);
  ASSERT_EQ(with_samples.runs.size(), sessions.size() * types.size() * eps.size());
  std::size_t i = 0;
  for (const fs::path& source : sessions) {
    for (CoordinatorType type : types) {
      for (double e : eps) {
        const RunResult& run = with_samples.runs[i++];
        ASSERT_EQ(run.coordinator, type);
        ASSERT_EQ(run.epsilon, e);
        const std::string name = "fresh_" + std::string(coord::CoordinatorTypeName(type)) + "_" +
                                 std::to_string(e) + "_" + source.filename().string();
        const std::vector<session::TickRecord> fresh =
            Records(Capture(name, ShortExerciseConfig(type, e)));
        EXPECT_EQ(FirstDifference(fresh, Records(run.dir)), "") << run.dir.filename();
        EXPECT_EQ(ComputeMetrics(fresh, e).rms_r, run.metrics.rms_r) << run.dir.filename();
      }
    }
  }
  // Non-trivial: the coordinators and ε give different runs.
  EXPECT_NE(with_samples.runs[0].metrics.switches, with_samples.runs[1].metrics.switches);
  EXPECT_NE(with_samples.runs[0].metrics.rms_r, with_samples.runs[3].metrics.rms_r);

  const std::string expected = SummaryCsv(with_samples);
  EXPECT_EQ(SummaryCsv(sweep("shared_serial", sessions, eps, types, 1, KeepSamples::kSummary)),
            expected);
  const ReplayResult parallel =
      sweep("shared_parallel", sessions, eps, types, 2, KeepSamples::kSummary);
  EXPECT_EQ(SummaryCsv(parallel), expected);
  std::ifstream written(parallel.summary_csv, std::ios::binary);
  std::stringstream text;
  text << written.rdbuf();
  EXPECT_EQ(text.str(), expected);
  std::string one_by_one = session::FormatSummaryCsv({});
  for (const fs::path& source : sessions) {
    for (CoordinatorType type : types) {
      for (double e : eps) {
        const ReplayResult single =
            sweep("single", {source}, {e}, {type}, 1, KeepSamples::kSummary);
        EXPECT_FALSE(single.runs.empty()) << source << " " << e;
        one_by_one += SummaryCsv(single).substr(session::FormatSummaryCsv({}).size());
        fs::remove_all(TestRoot() / "out" / "single");
      }
    }
  }
  EXPECT_EQ(one_by_one, expected);
}

// Signal mode streams a long session from disk, all runs of a group fed from one pass, in
// chunks of 4096 records: a 10 s session (10001 rows, three chunks) streamed (nothing held)
// over 20 ε with samples (two groups of at most 16 runs) and without, and held in memory,
// gives, run by run, the records and metrics of the in-memory replay of the whole loaded
// session (ReplaySignal, the oracle).
TEST_F(Replay, StreamedSignalSweepEqualsTheInMemoryReplayOfTheLoadedSession) {
  experiment::CaptureConfig config = ShortExerciseConfig(CoordinatorType::kFuzzy, 1.5e-3);
  config.exercise.duration = 10.0;
  const fs::path source = Capture("ten_seconds", config);
  const session::Session logged = session::ReadSession(source);
  ASSERT_EQ(logged.records.size(), 10001u);
  std::vector<double> eps;
  for (int i = 1; i <= 20; ++i) eps.push_back(0.25e-3 * i);
  auto sweep = [&](const std::string& out, KeepSamples keep, std::size_t hold) {
    ReplayRequest r;
    r.sessions = {source};
    r.epsilons = eps;
    r.out = TestRoot() / "out" / out;
    r.jobs = 2;
    r.keep = keep;
    r.signal_hold_rows = hold;
    return RunSweep(r);
  };
  // Streamed from disk (nothing held), and held in memory (the default for a short one).
  const ReplayResult kept = sweep("streamed_samples", KeepSamples::kSamples, 0);
  const ReplayResult summary = sweep("streamed_summary", KeepSamples::kSummary, 0);
  const ReplayResult held = sweep("held_summary", KeepSamples::kSummary, 20000);
  ASSERT_EQ(kept.runs.size(), eps.size());
  ASSERT_EQ(summary.runs.size(), eps.size());
  ASSERT_EQ(held.runs.size(), eps.size());
  EXPECT_EQ(SummaryCsv(held), SummaryCsv(summary));
  for (std::size_t i = 0; i < eps.size(); ++i) {
    coord::CoordinatorParams<double> params = config.control.coordinator_params;
    params.epsilon = eps[i];
    const std::vector<session::TickRecord> want =
        ReplaySignal(logged.records, CoordinatorType::kFuzzy, params);
    EXPECT_EQ(FirstDifference(Records(kept.runs[i].dir), want), "") << eps[i];
    const session::RunMetrics m = ComputeMetrics(want, eps[i]);
    for (const ReplayResult* r : {&kept, &summary}) {
      EXPECT_EQ(r->runs[i].metrics.samples, 10001);
      EXPECT_EQ(r->runs[i].metrics.rms_r, m.rms_r) << eps[i];
      EXPECT_EQ(r->runs[i].metrics.engaged_frac, m.engaged_frac) << eps[i];
      EXPECT_EQ(r->runs[i].metrics.switches, m.switches) << eps[i];
      EXPECT_EQ(r->runs[i].metrics.max_e_a, m.max_e_a) << eps[i];
    }
    EXPECT_FALSE(fs::exists(summary.runs[i].dir / "samples.csv"));
  }
  EXPECT_EQ(SummaryCsv(kept), SummaryCsv(summary));
  // Nothing left beside the run directories (no partial ones).
  for (const auto& e : fs::directory_iterator(TestRoot() / "out" / "streamed_samples")) {
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
  }
}

// summary.csv carries the columns fhc-plot's sweep reader binds by name, one row per run.
TEST_F(Replay, SummaryCsvHasOneRowPerRunWithThePlotColumns) {
  const ReplayResult r = Sweep("summary", {crisp_}, {2e-3, 5e-3}, ReplayMode::kSignal);
  std::ifstream in(r.summary_csv);
  std::string header, row1, row2, extra;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  EXPECT_FALSE(std::getline(in, extra));
  for (const char* c :
       {"epsilon_mm", "coordinator", "rms_e1_x_mm", "rms_e2_y_mm", "max_e1_y_mm", "max_eA_mm",
        "frac_outside", "engaged_frac", "switches", "rms_R_mm", "session", "mode"}) {
    EXPECT_THAT(header, HasSubstr(c));
  }
  EXPECT_THAT(row1, ::testing::StartsWith("crisp,signal,crisp,2,"));
  EXPECT_THAT(row2, ::testing::StartsWith("crisp,signal,crisp,5,"));
  // Recomputed from the run's own records: the row is the run's, not the source's.
  const session::Session run = session::ReadSession(r.runs[1].dir);
  EXPECT_EQ(run.metadata.tool, "fhc-replay");
  EXPECT_EQ(run.metadata.config["replay"]["mode"].as<std::string>(), "signal");
  EXPECT_EQ(run.metadata.summary.at("engaged_frac"),
            ComputeMetrics(run.records, 5e-3).engaged_frac);
}

// A session whose name holds a comma and quotes: its rows are quoted (RFC 4180) and read
// back by the one summary.csv reader with the name, the metrics and the ε the runs used.
TEST_F(Replay, HostileSessionNameRoundTripsThroughSummaryCsv) {
  const fs::path hostile = TestRoot() / "sessions" / "left, \"right\"";
  fs::remove_all(hostile);
  fs::copy(crisp_, hostile, fs::copy_options::recursive);
  const ReplayResult r = Sweep("hostile", {hostile}, {2e-3, 5e-3}, ReplayMode::kSignal);
  const std::vector<session::SummaryRow> rows = session::ReadSummaryCsv(r.summary_csv);
  ASSERT_EQ(rows.size(), r.runs.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].session, "left, \"right\"");
    EXPECT_EQ(rows[i].run_dir, r.runs[i].dir.filename().string());
    EXPECT_EQ(rows[i].mode, "signal");
    EXPECT_EQ(rows[i].switches, static_cast<double>(r.runs[i].metrics.switches));
    EXPECT_EQ(rows[i].engaged_frac, r.runs[i].metrics.engaged_frac);
    EXPECT_NEAR(rows[i].epsilon_m, r.runs[i].epsilon, 1e-15);
  }
}

// ---- Bad input gives a clear message and the documented exit code.

TEST(ReplayEpsilon, ListsAndRangesParseInMillimetres) {
  EXPECT_EQ(ParseEpsilonList("1, 2.5,3", "epsilon"), (std::vector<double>{1e-3, 2.5e-3, 3e-3}));
  const std::vector<double> range = ParseEpsilonRange("0.5:0.5:6", "epsilon-range");
  ASSERT_EQ(range.size(), 12u);
  EXPECT_EQ(range.front(), 0.5e-3);
  EXPECT_EQ(range.back(), 6e-3);
  // 0.1 steps: (0.3 − 0.1)/0.1 = 1.9999999999999998 in doubles; the stop still counts.
  EXPECT_EQ(ParseEpsilonRange("0.1:0.1:0.3", "epsilon-range"),
            (std::vector<double>{0.1e-3, 0.2e-3, 0.3e-3}));
  EXPECT_EQ(RunName("s", CoordinatorType::kFuzzy, 2.5e-3), "s-fuzzy-eps2.5mm");
  // Units as config values take them; the same doubles as the bare mm spelling.
  EXPECT_EQ(ParseEpsilonList("2mm, 0.003 m,3000um,2.5 mm", "epsilon"),
            (std::vector<double>{2e-3, 3e-3, 3e-3, 2.5e-3}));
  EXPECT_EQ(ParseEpsilonRange("0.5mm:0.5mm:0.006m", "epsilon-range"), range);
}

TEST(ReplayEpsilon, NonPositiveOrNonNumericEpsilonIsAUsageError) {
  for (const char* bad : {"0", "-1", "abc", "1,,2", "nan", "inf", "200", "0.003", "2 s", ""}) {
    std::string message;
    EXPECT_EQ(CodeOf([&] { ParseEpsilonList(bad, "epsilon"); }, &message), ExitCode::kUsage) << bad;
    EXPECT_THAT(message, HasSubstr("--epsilon")) << bad;
  }
  for (const char* bad : {"1:0:3", "3:1:1", "1:2", "1:x:3", "1:1:2:3", "0:1:3"}) {
    EXPECT_EQ(CodeOf([&] { ParseEpsilonRange(bad, "epsilon-range"); }), ExitCode::kUsage) << bad;
  }
}

TEST_F(Replay, MissingCorruptIncompatibleAndUnfinishedSessionsAreRefused) {
  const fs::path root = TestRoot() / "bad";
  fs::create_directories(root);
  auto sweep = [&](const fs::path& s, bool allow_unfinished = false) {
    ReplayRequest r;
    r.sessions = {s};
    r.epsilons = {2e-3};
    r.out = root / ("out_" + s.filename().string() + (allow_unfinished ? "_allow" : ""));
    r.allow_unfinished = allow_unfinished;
    return RunSweep(r);
  };
  auto copy = [&](const std::string& name) {
    const fs::path dir = root / name;
    fs::copy(fuzzy_, dir, fs::copy_options::recursive);
    return dir;
  };
  auto edit = [](const fs::path& file, const std::string& from, const std::string& to) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    const std::size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    std::ofstream(file, std::ios::trunc) << s;
  };
  std::string message;

  EXPECT_EQ(CodeOf([&] { sweep(root / "no_such_session"); }, &message), ExitCode::kNoInput);
  EXPECT_THAT(message, HasSubstr("no_such_session"));

  const fs::path corrupt = copy("corrupt");
  {
    // Row 10 (not the last, which a reader may drop as truncated) gets a non-number tick.
    std::ifstream in(corrupt / "samples.csv");
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    in.close();
    ASSERT_GT(lines.size(), 20u);
    const std::size_t comma = lines[10].find(',');
    lines[10] =
        lines[10].substr(0, comma) + ",oops" + lines[10].substr(lines[10].find(',', comma + 1));
    std::ofstream rewritten(corrupt / "samples.csv", std::ios::trunc);
    for (const std::string& line : lines) rewritten << line << '\n';
  }
  EXPECT_EQ(CodeOf([&] { sweep(corrupt); }, &message), ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("samples.csv"));

  const fs::path columns = copy("wrong_columns");
  edit(columns / "samples.csv", "eA_x", "eA_z");
  EXPECT_EQ(CodeOf([&] { sweep(columns); }, &message), ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("eA_z"));

  const fs::path unfinished = copy("unfinished");
  edit(unfinished / "session.yaml", "status: complete", "status: recording");
  EXPECT_EQ(CodeOf([&] { sweep(unfinished); }, &message), ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("--allow-unfinished"));
  const ReplayResult allowed = sweep(unfinished, true);
  ASSERT_EQ(allowed.runs.size(), 1u);
  ASSERT_FALSE(allowed.notes.empty());
  EXPECT_THAT(allowed.notes[0], HasSubstr("unfinished session"));

  // Existing output is not overwritten without --force.
  EXPECT_EQ(CodeOf([&] { sweep(unfinished, true); }, &message), ExitCode::kCantCreate);
  EXPECT_THAT(message, HasSubstr("--force"));
}

// A session cut short is re-run in closed mode over the span it recorded, not the whole
// exercise, and the run's note says so (before, a 1.24 s session re-ran all 10 s).
TEST_F(Replay, ClosedModeOfACutShortSessionRunsItsRecordedSpanAndSaysSo) {
  const fs::path dir = TestRoot() / "cut_short";
  fs::remove_all(dir);
  fs::copy(fuzzy_, dir, fs::copy_options::recursive);
  std::vector<std::string> lines;
  {
    std::ifstream in(dir / "samples.csv");
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  ASSERT_GT(lines.size(), 402u);
  {
    std::ofstream out(dir / "samples.csv", std::ios::trunc);
    for (std::size_t i = 0; i <= 400; ++i) out << lines[i] << '\n';  // header + 400 rows
  }
  std::string yaml;
  {
    std::ifstream in(dir / "session.yaml");
    std::stringstream text;
    text << in.rdbuf();
    yaml = text.str();
  }
  const std::size_t at = yaml.find("status: complete");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 16, "status: recording");
  std::ofstream(dir / "session.yaml", std::ios::trunc) << yaml;

  ReplayRequest r;
  r.sessions = {dir};
  r.epsilons = {2e-3};
  r.mode = ReplayMode::kClosed;
  r.allow_unfinished = true;
  r.out = TestRoot() / "out_cut_short";
  fs::remove_all(r.out);
  const ReplayResult result = RunSweep(r);
  ASSERT_EQ(result.runs.size(), 1u);
  EXPECT_EQ(result.runs[0].metrics.samples, 400);
  EXPECT_THAT(result.runs[0].note, HasSubstr("recorded span only (0-0.399 s of a session "
                                             "'recording')"));
}

TEST_F(Replay, ClosedModeRefusesSessionsWithoutSimulatedTruth) {
  const fs::path root = TestRoot() / "hardware";
  fs::create_directories(root);
  const fs::path dir = root / "comedi_session";
  fs::copy(fuzzy_, dir, fs::copy_options::recursive);
  std::ifstream in(dir / "session.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::size_t at = s.find("\n  backend: sim");
  ASSERT_NE(at, std::string::npos);
  s.replace(at, 15, "\n  backend: comedi");
  const std::size_t pace = s.find("pace: free");
  ASSERT_NE(pace, std::string::npos);
  s.replace(pace, 10, "pace: realtime");  // hardware runs realtime (capture's own rule)
  std::ofstream(dir / "session.yaml", std::ios::trunc) << s;
  std::string message;
  EXPECT_EQ(CodeOf([&] { Sweep("hw_closed", {dir}, {2e-3}, ReplayMode::kClosed); }, &message),
            ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("comedi"));
  // Signal mode needs no plant.
  EXPECT_EQ(Sweep("hw_signal", {dir}, {2e-3}, ReplayMode::kSignal).runs.size(), 1u);
}

// A session whose config lacks the exercise is a data error naming what is missing, not a
// usage error pointing at an --exercise option fhc-replay does not have.
TEST_F(Replay, ClosedModeOfASessionWithoutItsExerciseIsADataError) {
  const fs::path dir = TestRoot() / "no_exercise";
  fs::create_directories(dir.parent_path());
  fs::copy(fuzzy_, dir, fs::copy_options::recursive);
  std::ifstream in(dir / "session.yaml");
  std::string line, kept;
  bool in_exercise = false;
  while (std::getline(in, line)) {
    if (line.rfind("  exercise:", 0) == 0) {
      in_exercise = true;
      continue;
    }
    if (in_exercise && line.rfind("    ", 0) == 0) continue;
    in_exercise = false;
    kept += line + "\n";
  }
  in.close();
  ASSERT_EQ(kept.find("waypoints"), std::string::npos);
  std::ofstream(dir / "session.yaml", std::ios::trunc) << kept;
  std::string message;
  EXPECT_EQ(CodeOf([&] { Sweep("no_ex", {dir}, {2e-3}, ReplayMode::kClosed); }, &message),
            ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("the session's config has no exercise"));
  EXPECT_THAT(message, Not(HasSubstr("--exercise")));
}

// The command line: documented exit codes through cli::RunTool, the table on stdout.
int RunCli(std::vector<std::string> args, std::string* out_text = nullptr) {
  args.insert(args.begin(), "fhc-replay");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::ostringstream out, err;
  const int code = cli::RunTool("fhc-replay", [&] {
    return commands::RunReplay(static_cast<int>(args.size()), argv.data(), out, err);
  });
  if (out_text) *out_text = out.str();
  return code;
}

TEST_F(Replay, CommandLineRunsASweepAndReportsErrorsWithExitCodes) {
  std::string out;
  EXPECT_EQ(RunCli({"--help"}, &out), 0);
  EXPECT_THAT(out, HasSubstr("--epsilon-range"));
  const std::string dir = (TestRoot() / "out" / "cli").string();
  EXPECT_EQ(RunCli({fuzzy_.string(), "--epsilon-range", "1:1:3", "--coordinator", "crisp,fuzzy",
                    "--out", dir, "--jobs", "2"},
                   &out),
            0);
  EXPECT_THAT(out, HasSubstr("fuzzy"));
  EXPECT_EQ(RunCli({fuzzy_.string(), "--epsilon", "2", "--out", dir + "_q", "-q"}, &out), 0);
  EXPECT_EQ(out, "") << "-q prints only errors";
  EXPECT_EQ(RunCli({fuzzy_.string(), "--epsilon", "2", "--load", "estimated", "--out", dir + "_l"}),
            64)
      << "--load without --plant";
  EXPECT_EQ(RunCli({fuzzy_.string(), "--epsilon", "2", "--mode", "closed", "--plant",
                    "/nonexistent/plant.yaml", "--out", dir + "_p"}),
            66);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "summary.csv"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "fuzzy-crisp-eps2mm" / "samples.csv"));
  EXPECT_EQ(RunCli({fuzzy_.string(), "--epsilon", "2", "--out", dir, "-q"}), 73);  // exists
  EXPECT_EQ(RunCli({fuzzy_.string(), "--epsilon", "0", "--out", dir}), 64);
  EXPECT_EQ(RunCli({fuzzy_.string(), "--epsilon", "2"}), 64);  // no --out
  EXPECT_EQ(RunCli({fuzzy_.string(), "--epsilon", "2", "--mode", "open", "--out", dir}), 64);
  EXPECT_EQ(RunCli({fuzzy_.string(), "--epsilon", "2", "--coordinator", "soft", "--out", dir}), 64);
  EXPECT_EQ(RunCli({"/nonexistent/session", "--epsilon", "2", "--out", dir + "_x"}), 66);
  EXPECT_EQ(RunCli({fuzzy_.string(), "--epsilon", "2", "--set",
                    "control.coordinator.release_ratio=7", "--out", dir + "_y"}),
            78);
}

}  // namespace
}  // namespace fhc::replay
