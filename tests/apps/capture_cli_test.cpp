// fhc-capture end to end, as a subprocess:
//  - a capture from the command line records a session that reads back with the options'
//    values in its resolved config;
//  - SIGKILL at random times during a realtime capture leaves a session that opens, is
//    reported unfinished, has no corrupt row and lost at most the last 200 ms;
//  - SIGINT / SIGTERM stop it with status interrupted, 0 V in the last tick, exit code 130
//    (every other stop signal: faults_cli_test.cpp);
//  - malformed arguments and configs give a clear message and the documented exit code,
//    never a crash and never a session directory.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_test_util.h"
#include "fhc/session/session.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace fhc_cli_test;

TEST(CaptureCli, HelpListsEveryOptionAndTheExitCodes) {
  const Result r = RunTool({"--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* o : {"--exercise", "--rig", "--control", "--coordinator", "--epsilon",
                        "--duration", "--pace", "--set", "--teach", "--out", "--force"}) {
    EXPECT_THAT(r.out, HasSubstr(o));
  }
  EXPECT_THAT(r.out, HasSubstr("3 safety stop"));
  EXPECT_THAT(r.out, HasSubstr("130 interrupted"));
}

TEST(CaptureCli, RecordsASessionWithTheOptionsInItsResolvedConfig) {
  const fs::path dir = Temp("e2e");
  fs::remove_all(dir);
  const Result r = RunTool({"--exercise", "shoulder_sweep", "--duration", "1.5", "--pace", "free",
                            "--coordinator", "crisp", "--epsilon", "4", "--set",
                            "safety.twist_limit=25 mm", "--out", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("status    complete"));
  EXPECT_THAT(r.out, HasSubstr("samples   1501"));
  EXPECT_THAT(r.out, HasSubstr("max |e_A|"));
  EXPECT_THAT(r.out, HasSubstr("RMS error"));
  EXPECT_THAT(r.out, HasSubstr("overruns"));
  const fhc::session::Session s = fhc::session::ReadSession(dir);
  // The on-screen summary names the coordinator and ε it ran with, and its fractions are
  // the ones session.yaml records.
  char coord[160];
  std::snprintf(coord, sizeof coord,
                "coord     crisp, ε = 4 mm; |e_A| outside ±ε %.2f %% of ticks, engaged %.2f %%",
                100 * s.metadata.summary.at("frac_outside"),
                100 * s.metadata.summary.at("engaged_frac"));
  EXPECT_THAT(r.out, HasSubstr(coord));
  EXPECT_EQ(s.records.size(), 1501u);
  EXPECT_EQ(s.metadata.status, fhc::session::SessionStatus::kComplete);
  EXPECT_EQ(s.metadata.tool, "fhc-capture");
  const YAML::Node& config = s.metadata.config;
  EXPECT_EQ(config["control"]["coordinator"]["type"].as<std::string>(), "crisp");
  EXPECT_EQ(config["control"]["coordinator"]["epsilon"].as<double>(), 4 * 1e-3);
  EXPECT_EQ(config["safety"]["twist_limit"].as<double>(), 25 * 1e-3);
  EXPECT_EQ(config["exercise"]["name"].as<std::string>(), "shoulder_sweep");
  EXPECT_TRUE(s.metadata.summary.count("rms_e1_x_m"));
  EXPECT_TRUE(s.metadata.summary.count("latency_us_p99.9"));
  fs::remove_all(dir);
}

// Realtime captures in these tests tolerate long overrun bursts: the test machine is shared
// and what is tested here is crash and signal safety, not the machine's latency.
const std::vector<std::string> kTolerant = {"--set", "safety.max_consecutive_overruns=1000000"};

TEST(CaptureCli, SigkillDuringARealtimeCaptureLosesAtMostTheLast200ms) {
  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> kill_ms(150, 1500);
  constexpr int kTrials = 6;
  for (int trial = 0; trial < kTrials; ++trial) {
    const int after = kill_ms(rng);
    SCOPED_TRACE("trial " + std::to_string(trial) + ", kill " + std::to_string(after) +
                 " ms after the session opened, seed " + std::to_string(seed));
    const fs::path dir = Temp("kill" + std::to_string(trial));
    fs::remove_all(dir);
    std::vector<std::string> args = {"--exercise", "combined_reach", "--duration", "5",
                                     "--pace",     "realtime",       "--out",      dir.string()};
    args.insert(args.end(), kTolerant.begin(), kTolerant.end());
    const Child c = Spawn(args, "kill");
    ASSERT_TRUE(WaitForFile(dir / "session.yaml", std::chrono::seconds(10))) << Slurp(c.err);
    std::this_thread::sleep_for(std::chrono::milliseconds(after));
    const double killed_at = NowEpochSeconds();
    ASSERT_EQ(kill(c.pid, SIGKILL), 0);
    ASSERT_EQ(Wait(c.pid), 128 + SIGKILL) << "the capture ended on its own: " << Slurp(c.err);

    const fhc::session::Session s = fhc::session::ReadSession(dir);  // no corrupt row
    EXPECT_TRUE(s.unfinished());
    ASSERT_FALSE(s.records.empty());
    for (std::size_t k = 0; k < s.records.size(); ++k) {
      ASSERT_EQ(s.records[k].tick, static_cast<std::int64_t>(k)) << "rows must be consecutive";
    }
    // What the child had recorded at the kill: the time since its session opened (an upper
    // bound: tick 0 comes a little after the open). The writer flushes every 50 ms.
    const double recorded = killed_at - IsoToEpochSeconds(s.metadata.start_time_utc);
    const double lost = recorded - s.records.back().t;
    EXPECT_LE(lost, 0.2) << "recorded " << recorded << " s, on disk up to " << s.records.back().t;
    RecordProperty("lost_ms_trial_" + std::to_string(trial), static_cast<int>(lost * 1e3));
    fs::remove_all(dir);
  }
}

void ExpectInterruptedBy(int signal) {
  const fs::path dir = Temp("sig" + std::to_string(signal));
  fs::remove_all(dir);
  std::vector<std::string> args = {"--exercise", "elbow_flexion", "--duration",
                                   "10",         "--out",         dir.string()};
  args.insert(args.end(), kTolerant.begin(), kTolerant.end());
  const Child c = Spawn(args, "sig");
  ASSERT_TRUE(WaitForFile(dir / "session.yaml", std::chrono::seconds(10))) << Slurp(c.err);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  ASSERT_EQ(kill(c.pid, signal), 0);
  EXPECT_EQ(Wait(c.pid), 130) << Slurp(c.err);
  EXPECT_THAT(Slurp(c.out), HasSubstr("status    interrupted"));
  const fhc::session::Session s = fhc::session::ReadSession(dir);
  EXPECT_EQ(s.metadata.status, fhc::session::SessionStatus::kInterrupted);
  ASSERT_FALSE(s.records.empty());
  EXPECT_GT(s.records.back().t, 0.4);
  EXPECT_LT(s.records.back().t, 5.0);
  const fhc::session::TickRecord& last = s.records.back();
  EXPECT_EQ(last.loop.fault, 1) << "fault code 1 = interrupt";
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) EXPECT_EQ(last.robot[r].u[j], 0.0) << "drives at 0 V";
  }
  bool logged = false;
  for (const auto& e : s.metadata.events) {
    logged |= e.kind == "safety_trip" && e.detail.at("cause") == "interrupt" &&
              e.detail.at("value") == std::to_string(signal);
  }
  EXPECT_TRUE(logged);
  EXPECT_EQ(s.metadata.samples, static_cast<std::int64_t>(s.records.size()));
  fs::remove_all(dir);
}

TEST(CaptureCli, SigintStopsWithStatusInterruptedAndZeroVolts) { ExpectInterruptedBy(SIGINT); }
TEST(CaptureCli, SigtermStopsWithStatusInterruptedAndZeroVolts) { ExpectInterruptedBy(SIGTERM); }

TEST(CaptureCli, SafetyTripExitsWithCodeThree) {
  const fs::path dir = Temp("trip");
  fs::remove_all(dir);
  const Result r = RunTool({"--exercise", "elbow_flexion", "--duration", "2", "--pace", "free",
                            "--set", "sim.faults.sensor_rail.time=0.5", "--out", dir.string()});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_THAT(r.out, HasSubstr("status    safety_stop (adc_rail, robot 1 joint 1"));
  const fhc::session::Session s = fhc::session::ReadSession(dir);
  EXPECT_EQ(s.metadata.status, fhc::session::SessionStatus::kSafetyStop);
  EXPECT_EQ(s.records.back().tick, 500);
  fs::remove_all(dir);
}

// An IMC command driven out of robot 1's workspace (fault injection: a 1 m shift) trips in
// the tick it happens with 0 V; -q still prints the safety stop (and nothing else).
TEST(CaptureCli, UnreachableCommandTripsInItsTickAndQuietStillSaysSo) {
  const fs::path dir = Temp("unreachable");
  fs::remove_all(dir);
  const Result r =
      RunTool({"--exercise", "elbow_flexion", "--duration", "2", "--pace", "free", "--set",
               "sim.faults.command_offset.time=0.5", "--set",
               "sim.faults.command_offset.offset=[1 m, 0 m]", "-q", "--out", dir.string()});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_THAT(r.err, HasSubstr("fhc-capture: safety stop at t = 0.500 s (tick 500): "
                               "command_unreachable, robot 1 command at ("));
  EXPECT_THAT(r.err, HasSubstr("out of reach"));
  const fhc::session::Session s = fhc::session::ReadSession(dir);
  EXPECT_EQ(s.metadata.status, fhc::session::SessionStatus::kSafetyStop);
  ASSERT_FALSE(s.records.empty());
  EXPECT_EQ(s.records.back().tick, 500);
  EXPECT_EQ(s.records.back().loop.fault, 11);
  for (int rb = 0; rb < 2; ++rb)
    for (int j = 0; j < 2; ++j) EXPECT_EQ(s.records.back().robot[rb].u[j], 0.0);
  bool event = false;
  for (const fhc::session::SessionEvent& e : s.metadata.events) {
    event = event || (e.kind == "safety_trip" && e.detail.at("cause") == "command_unreachable" &&
                      e.detail.at("robot") == "1");
  }
  EXPECT_TRUE(event);
  fs::remove_all(dir);
}

// A taught CSV with one bad row anywhere is refused before anything runs, naming the file,
// the row (line and time) and why: unreachable in the middle, at the end, or too fast.
TEST(CaptureCli, TrajectoryWithOneBadRowAnywhereIsRefusedAtLoad) {
  const std::string good = Slurp(FHC_SOURCE_DIR "/tests/apps/data/short.csv");
  std::vector<std::string> lines;
  std::stringstream in(good);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 51u);
  // Row i (1-based data row) is line i + 1; set its x1d (and optionally y1d).
  auto with_row = [&](std::size_t row, const std::string& x1d, const std::string& dy) {
    std::vector<std::string> out = lines;
    std::stringstream cells(out[row]);
    std::vector<std::string> c;
    for (std::string v; std::getline(cells, v, ',');) c.push_back(v);
    if (!x1d.empty()) c[1] = x1d;
    if (!dy.empty()) c[2] = std::to_string(std::stod(c[2]) + std::stod(dy));
    out[row] = c[0] + "," + c[1] + "," + c[2] + "," + c[3] + "," + c[4];
    std::string text;
    for (const std::string& l : out) text += l + "\n";
    return text;
  };
  struct Case {
    const char* name;
    std::string csv;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"middle", with_row(25, "5", ""),
       "bad_middle.csv:26: row 25 (t = 0.48 s): robot 1: cuff position (5, "},
      {"end", with_row(50, "5", ""), "bad_end.csv:51: row 50 (t = 0.98 s): robot 1: cuff position"},
      // 3 cm in 20 ms and back: about 2.5 m/s at the cuff.
      {"fast", with_row(30, "", "0.03"), "above safety.max_joint_speed = 3 rad/s"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path csv = Temp(std::string("bad_") + c.name + ".csv");
    std::ofstream(csv) << c.csv;
    const fs::path dir = Temp(std::string("bad_row_") + c.name);
    fs::remove_all(dir);
    const Result r =
        RunTool({"--exercise", csv.string(), "--pace", "free", "-q", "--out", dir.string()});
    EXPECT_EQ(r.code, 78) << r.err;
    EXPECT_THAT(r.err, HasSubstr("fhc-capture: error: " + csv.parent_path().string()));
    EXPECT_THAT(r.err, HasSubstr(c.message));
    EXPECT_THAT(r.err, HasSubstr("the trajectory is refused"));
    EXPECT_FALSE(fs::exists(dir));
    fs::remove(csv);
  }
  if (!HasFailure()) {
    // The unmodified file runs (the check is not what refuses).
    const fs::path dir = Temp("good_rows");
    const Result ok = RunTool({"--exercise", FHC_SOURCE_DIR "/tests/apps/data/short.csv", "--pace",
                               "free", "-q", "--out", dir.string(), "--force"});
    EXPECT_EQ(ok.code, 0) << ok.err;
    fs::remove_all(dir);
  }
}

// The documented identification path: the excitation fhc-fit writes runs as it is, with the
// arm detached (the CSV says so), without extra flags.
TEST(CaptureCli, ExcitationWrittenByFhcFitRunsWithTheArmDetached) {
  const fs::path csv = Temp("exc.csv");
  const fs::path dir = Temp("exc_run");
  fs::remove_all(dir);
  const std::string fit = std::string(FHC_BINARY_DIR) + "/apps/fhc-fit";
  ASSERT_EQ(std::system((fit + " excitation --out " + csv.string() + " -q").c_str()), 0);
  // The arm flag first (what fhc-capture reads), then the design's comment lines, then the data.
  const std::string text = Slurp(csv);
  EXPECT_THAT(text, ::testing::StartsWith("# arm_attached: false\n# design: hand"));
  EXPECT_THAT(text, ::testing::HasSubstr("\nt,x1d,y1d,x2d,y2d\n0,"));
  const Result r = RunTool(
      {"--exercise", csv.string(), "--duration", "3", "--pace", "free", "--out", dir.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("status    complete"));
  const fhc::session::Session s = fhc::session::ReadSession(dir);
  EXPECT_FALSE(s.metadata.config["exercise"]["arm_attached"].as<bool>());
  // A CSV without the line runs with the arm attached (README), as a taught one should.
  const fs::path dir2 = Temp("csv_default");
  const Result d = RunTool({"--exercise", FHC_SOURCE_DIR "/tests/apps/data/short.csv", "--pace",
                            "free", "-q", "--out", dir2.string(), "--force"});
  EXPECT_EQ(d.code, 0) << d.err;
  EXPECT_TRUE(
      fhc::session::ReadSession(dir2).metadata.config["exercise"]["arm_attached"].as<bool>());
  fs::remove(csv);
  fs::remove_all(dir);
  fs::remove_all(dir2);
}

// An empty config file is refused, not taken as "all defaults".
TEST(CaptureCli, AnEmptyConfigFileIsRefused) {
  for (const char* text : {"", "# nothing but a comment\n\n"}) {
    for (const char* option : {"--rig", "--control"}) {
      SCOPED_TRACE(std::string(option) + " '" + text + "'");
      const fs::path file = Temp("empty.yaml");
      std::ofstream(file) << text;
      const fs::path dir = Temp("empty_run");
      fs::remove_all(dir);
      const Result r = RunTool({"--exercise", "elbow_flexion", "--duration", "0.2", "--pace",
                                "free", option, file.string(), "-q", "--out", dir.string()});
      EXPECT_EQ(r.code, 78);
      EXPECT_THAT(r.err, HasSubstr("fhc-capture: error: " + file.string() +
                                   ": the config file is empty (no keys)"));
      EXPECT_FALSE(fs::exists(dir));
      fs::remove(file);
    }
  }
}

// A realtime capture shows its progress on stderr about once per second (not with -q), and
// an overrun-burst stop says why and what to do about it.
TEST(CaptureCli, RealtimeShowsProgressAndExplainsAnOverrunBurst) {
  const fs::path dir = Temp("rt_progress");
  fs::remove_all(dir);
  std::vector<std::string> args = {"--exercise", "elbow_flexion", "--duration",
                                   "2.5",        "--out",         dir.string()};
  args.insert(args.end(), kTolerant.begin(), kTolerant.end());
  const Result r = RunTool(args);
  EXPECT_EQ(r.code, 0) << r.err;
  std::size_t lines = 0;
  for (std::size_t at = r.err.find(" / 2.5 s, "); at != std::string::npos;
       at = r.err.find(" / 2.5 s, ", at + 1)) {
    ++lines;
  }
  EXPECT_THAT(r.err, testing::ContainsRegex(
                         "fhc-capture: [0-9.]+ / 2\\.5 s, [0-9]+ overruns, wake latency p99 "
                         "[0-9]+ us \\(last second\\), max [0-9]+ us\n"));
  EXPECT_GE(lines, 2u) << r.err;
  args.push_back("-q");
  args.push_back("--force");
  const Result quiet = RunTool(args);
  EXPECT_EQ(quiet.code, 0) << quiet.err;
  EXPECT_THAT(quiet.err, testing::Not(HasSubstr("wake latency p99")));

  const Result burst =
      RunTool({"--exercise", "elbow_flexion", "--duration", "1", "--set",
               "sim.faults.overrun_burst.time=0.3", "--set", "sim.faults.overrun_burst.ticks=40",
               "-q", "--force", "--out", dir.string()});
  EXPECT_EQ(burst.code, 3) << burst.err;
  EXPECT_THAT(burst.err, HasSubstr("overrun_burst"));
  EXPECT_THAT(burst.err, HasSubstr("missed 10 deadlines in a row"));
  EXPECT_THAT(burst.err, HasSubstr("Remedies: --pace free"));
  EXPECT_THAT(burst.err, HasSubstr("isolcpus"));
  fs::remove_all(dir);
}

TEST(CaptureCli, TeachWritesATrajectoryThatRunsAsAnExercise) {
  const fs::path dir = Temp("teach");
  const fs::path run = Temp("teach_run");
  fs::remove_all(dir);
  fs::remove_all(run);
  const Result t = RunTool({"--teach", "--exercise", "elbow_flexion", "--duration", "2", "--pace",
                            "free", "--out", dir.string()});
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_THAT(t.out, HasSubstr("taught    "));
  const Result r = RunTool(
      {"--exercise", (dir / "trajectory.csv").string(), "--pace", "free", "--out", run.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("status    complete"));
  fs::remove_all(dir);
  fs::remove_all(run);
}

// ---- Bad input: the message, the exit code, and no session directory left behind.

struct BadArgs {
  const char* name;
  std::vector<std::string> args;  // "@OUT" is replaced by the output directory
  int code;
  std::string message;
  std::string rig_yaml = {};  // written to a file passed as --rig when non-empty
};

class BadInput : public ::testing::TestWithParam<BadArgs> {};

TEST_P(BadInput, GivesItsExitCodeAndMessageAndNoSession) {
  const BadArgs& b = GetParam();
  const fs::path out = Temp(std::string("bad_") + b.name);
  fs::remove_all(out);
  std::vector<std::string> args;
  for (const std::string& a : b.args) args.push_back(a == "@OUT" ? out.string() : a);
  if (!b.rig_yaml.empty()) {
    const fs::path rig = Temp(std::string("bad_") + b.name + "_rig.yaml");
    std::ofstream(rig) << b.rig_yaml;
    args.push_back("--rig");
    args.push_back(rig.string());
  }
  const Result r = RunTool(args, b.name);
  EXPECT_EQ(r.code, b.code) << r.err;
  EXPECT_THAT(r.err, HasSubstr("fhc-capture: error: "));
  EXPECT_THAT(r.err, HasSubstr(b.message));
  EXPECT_FALSE(fs::exists(out)) << "a partial session was left in " << out;
}

const std::vector<std::string> kOk = {"--exercise", "elbow_flexion", "--duration", "0.2",
                                      "--pace",     "free",          "--out",      "@OUT"};
std::vector<std::string> Ok(std::vector<std::string> extra) {
  std::vector<std::string> a = kOk;
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(
        BadArgs{"no_args", {}, 64, "--out DIR is required"},
        BadArgs{"no_exercise", {"--out", "@OUT"}, 64, "--exercise NAME|FILE is required"},
        BadArgs{"unknown_option", Ok({"--epsilonn", "3"}), 64, "unknown option '--epsilonn'"},
        BadArgs{"positional", Ok({"extra"}), 64, "unexpected argument 'extra'"},
        BadArgs{"missing_value", {"--exercise", "elbow_flexion", "--out"}, 64, "needs a value"},
        BadArgs{"coordinator", Ok({"--coordinator", "fuzy"}), 64, "--coordinator: 'fuzy'"},
        BadArgs{"epsilon_text", Ok({"--epsilon", "abc"}), 64, "--epsilon: 'abc' is not a number"},
        BadArgs{"epsilon_negative", Ok({"--epsilon", "-1"}), 64, "--epsilon: the tolerance"},
        BadArgs{"duration_zero",
                {"--exercise", "elbow_flexion", "--duration", "0", "--out", "@OUT"},
                64,
                "--duration: the duration = 0 s is outside"},
        BadArgs{"pace",
                {"--exercise", "elbow_flexion", "--pace", "slow", "--out", "@OUT"},
                64,
                "--pace: 'slow'"},
        BadArgs{"repeated", Ok({"--pace", "free"}), 64, "more than once"},
        BadArgs{"set_no_equals", Ok({"--set", "loop.rate_hz"}), 64, "loop.rate_hz"},
        BadArgs{"unknown_exercise",
                {"--exercise", "elbow_flexon", "--out", "@OUT"},
                66,
                "built-in: elbow_flexion, shoulder_sweep, combined_reach"},
        BadArgs{"missing_csv",
                {"--exercise", "/nonexistent/taught.csv", "--out", "@OUT"},
                66,
                "/nonexistent/taught.csv"},
        BadArgs{"missing_rig", Ok({"--rig", "/nonexistent/rig.yaml"}), 66, "/nonexistent/rig.yaml"},
        BadArgs{"missing_control", Ok({"--control", "nosuch"}), 66, "nosuch"},
        BadArgs{"set_unknown_key", Ok({"--set", "safety.twist_limt=0.01"}), 78,
                "did you mean 'twist_limit'"},
        BadArgs{"quiet_still_prints_errors", Ok({"-q", "--set", "safety.twist_limt=0.01"}), 78,
                "did you mean 'twist_limit'"},
        BadArgs{"set_range", Ok({"--set", "safety.twist_limit=2"}), 78, "out of range"},
        BadArgs{"set_type", Ok({"--set", "loop.sched_fifo=maybe"}), 78, "loop.sched_fifo"},
        BadArgs{"set_unit", Ok({"--set", "loop.rate_hz=1 mm"}), 78, "loop.rate_hz"},
        BadArgs{"rig_malformed", Ok({}), 78, "_rig.yaml", "loop: [1, 2\n"},
        BadArgs{"rig_unknown_key", Ok({}), 78, "did you mean 'loop'", "lop: {}\n"},
        BadArgs{"rig_wrong_type", Ok({}), 78, "_rig.yaml:2: safety.frozen_time",
                "safety:\n  frozen_time: long\n"},
        BadArgs{"rig_backend", Ok({}), 78, "unknown DAQ backend 'pxi2501'", "backend: pxi2501\n"},
        BadArgs{"hardware_free_pace", Ok({}), 78, "'free' runs only on the sim", "backend: d2k\n"},
        BadArgs{"hardware_missing_library",
                {"--exercise", "elbow_flexion", "--duration", "0.2", "--out", "@OUT"},
                69,
                "libfhc_no_such_dask.so",
                "backend: d2k\ndaq: {d2k: {library: libfhc_no_such_dask.so}}\n"},
        BadArgs{
            "teach_csv",
            {"--teach", "--exercise", FHC_SOURCE_DIR "/tests/apps/data/short.csv", "--out", "@OUT"},
            64,
            "--teach on the sim needs an exercise with waypoints"},
        BadArgs{"out_unwritable",
                {"--exercise", "elbow_flexion", "--duration", "0.2", "--pace", "free", "--out",
                 "/proc/fhc_cannot_create/session"},
                73,
                "/proc/fhc_cannot_create/session"},
        BadArgs{"out_under_a_file",
                {"--exercise", "elbow_flexion", "--duration", "0.2", "--pace", "free", "--out",
                 FHC_SOURCE_DIR "/CMakeLists.txt/session"},
                73,
                "CMakeLists.txt/session"}),
    [](const ::testing::TestParamInfo<BadArgs>& info) { return std::string(info.param.name); });

TEST(CaptureCli, AnExistingSessionIsKeptWithoutForceAndReplacedWithIt) {
  const fs::path dir = Temp("exists");
  fs::remove_all(dir);
  const std::vector<std::string> args = Ok({});
  std::vector<std::string> a;
  for (const std::string& s : args) a.push_back(s == "@OUT" ? dir.string() : s);
  ASSERT_EQ(RunTool(a).code, 0);
  const std::string before = Slurp(dir / "samples.csv");
  const Result again = RunTool(a);
  EXPECT_EQ(again.code, 73);
  EXPECT_THAT(again.err, HasSubstr("a session already exists here (use --force"));
  EXPECT_EQ(Slurp(dir / "samples.csv"), before) << "the old session must be untouched";
  a.push_back("--force");
  EXPECT_EQ(RunTool(a).code, 0);
  // A directory that is not a session is never deleted, even with --force.
  const fs::path other = Temp("not_a_session");
  fs::create_directories(other);
  std::ofstream(other / "thesis.tex") << "precious";
  for (std::string& s : a) {
    if (s == dir.string()) s = other.string();
  }
  const Result refused = RunTool(a);
  EXPECT_EQ(refused.code, 73);
  EXPECT_THAT(refused.err, HasSubstr("is not a session"));
  EXPECT_TRUE(fs::exists(other / "thesis.tex"));
  fs::remove_all(dir);
  fs::remove_all(other);
}

}  // namespace
