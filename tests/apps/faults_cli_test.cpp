// Faults at the command line, as a subprocess, on sessions the test records:
//  - an I/O error while recording (a file-size limit: every write past it fails with
//    EFBIG, as a full disk fails with ENOSPC) ends the run at once with exit 74 and status
//    io_error, and session.yaml's counts are the rows samples.csv holds; the readers refuse
//    or warn; a replay run whose write fails is not 'complete' either;
//  - every catchable fatal signal stops a realtime capture safely: exit 130, status
//    interrupted with the signal's name, 0 V in the last tick; SIGPIPE is ignored;
//  - a second run into an output directory another run holds refuses with 73 and
//    removes nothing, not even with --force.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "cli_test_util.h"
#include "fhc/session/session.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace fhc_cli_test;
using fhc::session::ReadSession;
using fhc::session::Session;
using fhc::session::SessionStatus;

const fhc::session::SessionEvent* FindEvent(const Session& s, const std::string& kind) {
  for (const auto& e : s.metadata.events) {
    if (e.kind == kind) return &e;
  }
  return nullptr;
}

// What every session cut by an I/O error must satisfy: status io_error, its counts (samples,
// summary samples and duration) those of the rows on disk, the rows consecutive from tick 0
// and none partial, the error and the last row kept named in an io_error event.
void ExpectTruthfulIoError(const fs::path& dir) {
  const Session s = ReadSession(dir);  // throws if samples disagrees with the rows
  EXPECT_EQ(s.metadata.status, SessionStatus::kIoError);
  EXPECT_FALSE(s.truncated_last_row) << "the partial row must be cut off";
  ASSERT_FALSE(s.records.empty());
  EXPECT_EQ(s.metadata.samples, static_cast<std::int64_t>(s.records.size()));
  // Every summary counts the samples; captures give the duration too (signal replays not).
  EXPECT_EQ(s.metadata.summary.at("samples"), static_cast<double>(s.records.size()));
  if (s.metadata.summary.count("duration_s")) {
    EXPECT_EQ(s.metadata.summary.at("duration_s"), s.records.back().t);
  }
  for (std::size_t k = 0; k < s.records.size(); ++k) {
    ASSERT_EQ(s.records[k].tick, static_cast<std::int64_t>(k));
  }
  const fhc::session::SessionEvent* e = FindEvent(s, "io_error");
  ASSERT_NE(e, nullptr);
  EXPECT_THAT(e->detail.at("message"), HasSubstr("File too large"));
  EXPECT_EQ(e->detail.at("last_tick"), std::to_string(s.records.back().tick));
  EXPECT_EQ(e->detail.at("rows"), std::to_string(s.records.size()));
  EXPECT_THAT(s.warnings, testing::Contains(HasSubstr("cut short by an I/O error")));
}

// The row count a 1 MB limit leaves: far fewer than the exercise's 4001 ticks.
constexpr rlim_t kLimit = 1'000'000;

TEST(CaptureIoError, FileSizeLimitGivesStatusIoErrorAndTruthfulCounts) {
  const fs::path dir = Temp("efbig_free");
  fs::remove_all(dir);
  const Result r = RunTool({"--exercise", "elbow_flexion", "--pace", "free", "--out", dir.string()},
                           "efbig", {kLimit, true});
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_THAT(r.err, HasSubstr("fhc-capture: error: " + (dir / "samples.csv").string() +
                               ": write: File too large: the session is closed with status "
                               "io_error"));
  EXPECT_THAT(r.err, HasSubstr("0 V written"));
  ExpectTruthfulIoError(dir);
  const Session s = ReadSession(dir);
  EXPECT_LT(s.records.size(), 4001u);
  EXPECT_LE(fs::file_size(dir / "samples.csv"), kLimit);
  EXPECT_FALSE(fs::exists(dir / "session.yaml.tmp"));
  const fhc::session::SessionEvent* trip = FindEvent(s, "safety_trip");
  ASSERT_NE(trip, nullptr);
  EXPECT_EQ(trip->detail.at("cause"), "io_error");

  // Readers: replay refuses it unless told, plot says what it is.
  const fs::path replay = Temp("efbig_replay");
  fs::remove_all(replay);
  const Result refused =
      RunTool({dir.string(), "--epsilon", "3", "--out", replay.string()}, "rp", {}, kReplayTool);
  EXPECT_EQ(refused.code, 65) << refused.err;
  EXPECT_THAT(refused.err, HasSubstr("cut short by an I/O error"));
  EXPECT_THAT(refused.err, HasSubstr("--allow-unfinished"));
  const Result allowed =
      RunTool({dir.string(), "--epsilon", "3", "--allow-unfinished", "--out", replay.string()},
              "rp2", {}, kReplayTool);
  EXPECT_EQ(allowed.code, 0) << allowed.err;
  EXPECT_THAT(allowed.err, HasSubstr("cut short by an I/O error"));
  const fs::path figures = Temp("efbig_plot");
  const Result plot =
      RunTool({"session", dir.string(), "--out", figures.string()}, "plot", {}, kPlotTool);
  EXPECT_EQ(plot.code, 0) << plot.err;
  EXPECT_THAT(plot.err, HasSubstr("warning: "));
  EXPECT_THAT(plot.err, HasSubstr("cut short by an I/O error (write: File too large)"));
  fs::remove_all(dir);
  fs::remove_all(replay);
  fs::remove_all(figures);
}

// Paced at 1 kHz, the run stops within the writer's flush interval (50 ms) of the failure,
// not at the end of the exercise; SIGXFSZ left at its default makes no difference (the
// capture blocks it: the write fails with EFBIG instead of killing the process).
TEST(CaptureIoError, RealtimeCaptureStopsAtOnce) {
  for (bool ignored : {true, false}) {
    SCOPED_TRACE(ignored ? "SIGXFSZ ignored" : "SIGXFSZ default");
    const fs::path dir = Temp("efbig_rt");
    fs::remove_all(dir);
    const auto start = std::chrono::steady_clock::now();
    const Result r = RunTool({"--exercise", "elbow_flexion", "--duration", "20", "--out",
                              dir.string(), "--set", "safety.max_consecutive_overruns=1000000"},
                             "efbig_rt", {600'000, ignored});
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(r.code, 74) << r.err;
    EXPECT_LT(wall, 10.0) << "the capture ran on after the failure";
    ExpectTruthfulIoError(dir);
    const Session s = ReadSession(dir);
    const fhc::session::SessionEvent* trip = FindEvent(s, "safety_trip");
    ASSERT_NE(trip, nullptr);
    EXPECT_EQ(trip->detail.at("cause"), "io_error");
    // The stop came within 200 ticks (ms) of the last row kept: one flush interval (50 ms)
    // plus scheduling slack on a shared machine.
    const long stopped = std::stol(trip->detail.at("tick"));
    EXPECT_GT(stopped, s.records.back().tick);
    EXPECT_LE(stopped - s.records.back().tick, 200);
    fs::remove_all(dir);
  }
}

// A replay run whose samples.csv cannot be written is io_error with truthful counts, in
// both modes, and the sweep exits 74.
TEST(ReplayIoError, ARunWhoseWriteFailsIsNotComplete) {
  const fs::path source = Temp("replay_source");
  fs::remove_all(source);
  ASSERT_EQ(
      RunTool({"--exercise", "elbow_flexion", "--pace", "free", "-q", "--out", source.string()})
          .code,
      0);
  for (const char* mode : {"closed", "signal"}) {
    SCOPED_TRACE(mode);
    const fs::path out = Temp(std::string("replay_efbig_") + mode);
    fs::remove_all(out);
    const Result r = RunTool({source.string(), "--mode", mode, "--epsilon", "3", "--jobs", "1",
                              "-q", "--out", out.string()},
                             std::string("replay_") + mode, {kLimit, true}, kReplayTool);
    EXPECT_EQ(r.code, 74) << r.err;
    EXPECT_THAT(r.err, HasSubstr("fhc-replay: error: "));
    EXPECT_THAT(r.err, HasSubstr("status io_error"));
    // Runs are computed in OUT/.partial-RUN and renamed only when complete: the failed run
    // never appears under its final name, and its partial directory tells the truth.
    const std::string run = source.filename().string() + "-fuzzy-eps3mm";
    EXPECT_FALSE(fs::exists(out / run));
    ExpectTruthfulIoError(out / (".partial-" + run));
    EXPECT_FALSE(fs::exists(out / "summary.csv"));
    fs::remove_all(out);
  }
  fs::remove_all(source);
}

// ---- Signals: each catchable fatal signal, sent from outside after the loop started.

struct StopSignal {
  int number;
  const char* name;
};

class CaptureSignal : public ::testing::TestWithParam<StopSignal> {};

const std::vector<std::string> kTolerant = {"--set", "safety.max_consecutive_overruns=1000000"};

TEST_P(CaptureSignal, StopsSafelyWithStatusInterruptedAndTheSignalsName) {
  const StopSignal sig = GetParam();
  const fs::path dir = Temp(std::string("sig_") + sig.name);
  fs::remove_all(dir);
  std::vector<std::string> args = {"--exercise", "elbow_flexion", "--duration",
                                   "10",         "--out",         dir.string()};
  args.insert(args.end(), kTolerant.begin(), kTolerant.end());
  const Child c = Spawn(args, sig.name);
  ASSERT_TRUE(WaitForFile(dir / "session.yaml", std::chrono::seconds(10))) << Slurp(c.err);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(kill(c.pid, sig.number), 0);
  EXPECT_EQ(Wait(c.pid), 130) << Slurp(c.err);
  EXPECT_THAT(Slurp(c.err), HasSubstr(std::string("(") + sig.name + "), value"));
  const Session s = ReadSession(dir);
  EXPECT_EQ(s.metadata.status, SessionStatus::kInterrupted);
  EXPECT_EQ(s.metadata.samples, static_cast<std::int64_t>(s.records.size()));
  ASSERT_FALSE(s.records.empty());
  EXPECT_GT(s.records.back().t, 0.3);
  EXPECT_LT(s.records.back().t, 5.0) << "the run went on after the signal";
  const fhc::session::TickRecord& last = s.records.back();
  EXPECT_EQ(last.loop.fault, 1) << "fault code 1 = interrupt";
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) EXPECT_EQ(last.robot[r].u[j], 0.0) << "drives at 0 V";
  }
  const fhc::session::SessionEvent* trip = FindEvent(s, "safety_trip");
  ASSERT_NE(trip, nullptr);
  EXPECT_EQ(trip->detail.at("cause"), "interrupt");
  EXPECT_EQ(trip->detail.at("signal"), sig.name);
  EXPECT_EQ(trip->detail.at("value"), std::to_string(sig.number));
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Each, CaptureSignal,
    ::testing::Values(StopSignal{SIGHUP, "SIGHUP"}, StopSignal{SIGINT, "SIGINT"},
                      StopSignal{SIGTERM, "SIGTERM"}, StopSignal{SIGQUIT, "SIGQUIT"},
                      StopSignal{SIGXFSZ, "SIGXFSZ"}, StopSignal{SIGUSR1, "SIGUSR1"},
                      StopSignal{SIGUSR2, "SIGUSR2"}, StopSignal{SIGALRM, "SIGALRM"},
                      StopSignal{SIGXCPU, "SIGXCPU"}, StopSignal{SIGVTALRM, "SIGVTALRM"}),
    [](const ::testing::TestParamInfo<StopSignal>& info) { return std::string(info.param.name); });

// SIGPIPE does not stop a capture (a write to a closed pipe fails with EPIPE instead).
TEST(CaptureSignal, SigpipeIsIgnored) {
  const fs::path dir = Temp("sigpipe");
  fs::remove_all(dir);
  std::vector<std::string> args = {"--exercise", "elbow_flexion", "--duration", "1.5",
                                   "-q",         "--out",         dir.string()};
  args.insert(args.end(), kTolerant.begin(), kTolerant.end());
  const Child c = Spawn(args, "sigpipe");
  ASSERT_TRUE(WaitForFile(dir / "session.yaml", std::chrono::seconds(10))) << Slurp(c.err);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(kill(c.pid, SIGPIPE), 0);
  EXPECT_EQ(Wait(c.pid), 0) << Slurp(c.err);
  const Session s = ReadSession(dir);
  EXPECT_EQ(s.metadata.status, SessionStatus::kComplete);
  EXPECT_EQ(s.records.size(), 1501u);
  fs::remove_all(dir);
}

// ---- Locks: one run per output directory.

// A lock the test holds on `dir`, as a running fhc tool would.
struct HeldLock {
  int fd;
  explicit HeldLock(const fs::path& dir) : fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY)) {
    EXPECT_GE(fd, 0);
    EXPECT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  }
  ~HeldLock() { ::close(fd); }
};

TEST(OutputLock, ASecondCaptureIntoTheSameDirectoryRefusesAndRemovesNothing) {
  const fs::path dir = Temp("lock_capture");
  fs::remove_all(dir);
  std::vector<std::string> first = {"--exercise", "elbow_flexion", "--duration", "2",
                                    "-q",         "--out",         dir.string()};
  first.insert(first.end(), kTolerant.begin(), kTolerant.end());
  const Child a = Spawn(first, "lock_a");
  ASSERT_TRUE(WaitForFile(dir / "session.yaml", std::chrono::seconds(10))) << Slurp(a.err);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::vector<std::string> second = {"--exercise", "elbow_flexion", "--duration",
                                           "0.5",        "--pace",        "free",
                                           "-q",         "--out",         dir.string()};
  const Result plain = RunTool(second, "lock_b");
  EXPECT_EQ(plain.code, 73) << plain.err;
  EXPECT_THAT(plain.err, HasSubstr("a session already exists here"));
  std::vector<std::string> forced = second;
  forced.push_back("--force");
  const Result force = RunTool(forced, "lock_c");
  EXPECT_EQ(force.code, 73) << force.err;
  EXPECT_THAT(force.err, HasSubstr("fhc-capture: error: " + dir.string() +
                                   ": another fhc run is writing into this directory"));
  EXPECT_EQ(Wait(a.pid), 0) << Slurp(a.err);
  const Session s = ReadSession(dir);  // the first run's session, whole
  EXPECT_EQ(s.metadata.status, SessionStatus::kComplete);
  EXPECT_EQ(s.records.size(), 2001u);
  // Once the first run has ended, --force replaces its session.
  EXPECT_EQ(RunTool(forced, "lock_d").code, 0);
  EXPECT_EQ(ReadSession(dir).records.size(), 501u);
  fs::remove_all(dir);
}

// A held lock (as a run in progress holds it) is refused with --force, before anything is
// removed; a replay sweep refuses an output directory another sweep holds.
TEST(OutputLock, HeldDirectoriesAreRefusedByCaptureAndReplay) {
  const fs::path dir = Temp("lock_held");
  fs::remove_all(dir);
  const std::vector<std::string> capture = {"--exercise", "elbow_flexion", "--duration", "0.5",
                                            "--pace",     "free",          "-q",         "--force",
                                            "--out",      dir.string()};
  ASSERT_EQ(RunTool(capture).code, 0);
  const std::string before = Slurp(dir / "samples.csv");
  const fs::path out = Temp("lock_replay");
  fs::remove_all(out);
  fs::create_directories(out);
  {
    HeldLock held(dir);
    const Result r = RunTool(capture, "held_capture");
    EXPECT_EQ(r.code, 73) << r.err;
    EXPECT_THAT(r.err, HasSubstr("another fhc run is writing into this directory"));
    EXPECT_EQ(Slurp(dir / "samples.csv"), before);

    HeldLock held_out(out);
    const Result rp = RunTool({dir.string(), "--epsilon", "2,3", "-q", "--out", out.string()},
                              "held_replay", {}, kReplayTool);
    EXPECT_EQ(rp.code, 73) << rp.err;
    EXPECT_THAT(rp.err, HasSubstr("fhc-replay: error: " + out.string() +
                                  ": another fhc run is writing into this directory"));
    EXPECT_TRUE(fs::is_empty(out));
  }
  const Result rp = RunTool({dir.string(), "--epsilon", "2,3", "-q", "--out", out.string()},
                            "free_replay", {}, kReplayTool);
  EXPECT_EQ(rp.code, 0) << rp.err;
  EXPECT_TRUE(fs::exists(out / "summary.csv"));
  fs::remove_all(dir);
  fs::remove_all(out);
}

// fhc-plot holds the same lock on its --out directory while it writes figures: with the lock
// held elsewhere it refuses (73) and writes no figure; once released the same call draws.
TEST(OutputLock, AHeldFigureDirectoryIsRefusedByPlot) {
  const fs::path out = Temp("lock_plot");
  fs::remove_all(out);
  fs::create_directories(out);
  const std::vector<std::string> mf = {"mf", "--out", out.string(), "-q"};
  {
    HeldLock held(out);
    const Result r = RunTool(mf, "held_plot", {}, kPlotTool);
    EXPECT_EQ(r.code, 73) << r.err;
    EXPECT_THAT(r.err, HasSubstr("fhc-plot: error: " + out.string() +
                                 ": another fhc run is writing into this directory"));
    EXPECT_TRUE(fs::is_empty(out));
  }
  const Result r = RunTool(mf, "free_plot", {}, kPlotTool);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "fig05_input_membership.png"));
  fs::remove_all(out);
}

// fhc-tune holds it on its --out directory while it tunes and writes.
TEST(OutputLock, AHeldTuneDirectoryIsRefusedByTune) {
  const fs::path out = Temp("lock_tune");
  fs::remove_all(out);
  fs::create_directories(out);
  HeldLock held(out);
  const Result r = RunTool(
      {"--exercise", "elbow_flexion", "--set", "window.start=9.5", "--set", "window.end=10.5",
       "--set", "solver.max_iterations=1", "--force", "-q", "--out", out.string()},
      "held_tune", {}, std::string(FHC_BINARY_DIR) + "/apps/fhc-tune");
  EXPECT_EQ(r.code, 73) << r.err;
  EXPECT_THAT(r.err, HasSubstr("fhc-tune: error: " + out.string() +
                               ": another fhc run is writing into this directory"));
  EXPECT_TRUE(fs::is_empty(out));
  fs::remove_all(out);
}

// A symlink planted at the sweep's temporary summary name, or (with --force) at summary.csv
// itself, is never written through: its victim is untouched.
TEST(OutputPaths, ASymlinkPlantedAtTheSummaryIsNotFollowed) {
  const fs::path session = Temp("plant_src");
  fs::remove_all(session);
  ASSERT_EQ(RunTool({"--exercise", "elbow_flexion", "--duration", "0.5", "--pace", "free", "-q",
                     "--out", session.string()})
                .code,
            0);
  const fs::path out = Temp("plant_out");
  const fs::path victim = Temp("plant_victim.txt");
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(victim) << "precious";
  fs::create_symlink(victim, out / "summary.csv.tmp");
  const std::vector<std::string> args = {session.string(), "--epsilon", "3", "-q",
                                         "--out",          out.string()};
  Result r = RunTool(args, "plant_tmp", {}, kReplayTool);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Slurp(victim), "precious");
  EXPECT_FALSE(fs::is_symlink(out / "summary.csv"));
  fs::remove(out / "summary.csv");
  fs::create_symlink(victim, out / "summary.csv");
  std::vector<std::string> forced = args;
  forced.push_back("--force");
  r = RunTool(forced, "plant_final", {}, kReplayTool);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Slurp(victim), "precious");
  EXPECT_FALSE(fs::is_symlink(out / "summary.csv"));
  EXPECT_THAT(Slurp(out / "summary.csv"), HasSubstr("epsilon_mm"));
  fs::remove_all(session);
  fs::remove_all(out);
  fs::remove(victim);
}

// The exit code of a child that must end within `seconds`; -1 (and the child killed) if it
// blocks.
int WaitAtMost(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  Wait(pid);
  return -1;
}

// A FIFO or a directory where a reader expects a file is refused at once with 65, naming
// what it is, instead of blocking forever (FIFO) or failing as an internal error.
TEST(InputPaths, AFifoOrADirectoryWhereAFileBelongsIsRefusedAtOnce) {
  const fs::path session = Temp("fifo_src");
  fs::remove_all(session);
  ASSERT_EQ(RunTool({"--exercise", "elbow_flexion", "--duration", "0.3", "--pace", "free", "-q",
                     "--out", session.string()})
                .code,
            0);
  const fs::path out = Temp("fifo_out");
  struct Case {
    const char* name;
    fs::path path;
    bool fifo;
    std::vector<std::string> args;
    std::string message;
  };
  const fs::path plant = Temp("fifo_plant.yaml");
  const std::vector<Case> cases = {
      {"samples_fifo", session / "samples.csv", true, {}, "samples.csv: is a FIFO, not a"},
      {"samples_dir", session / "samples.csv", false, {}, "samples.csv: is a directory, not a"},
      {"yaml_fifo", session / "session.yaml", true, {}, "session.yaml: is a FIFO, not a"},
      {"plant_fifo",
       plant,
       true,
       {"--mode", "closed", "--plant", plant.string()},
       "fifo_plant.yaml: is a FIFO, not a plant file"},
      {"plant_dir",
       plant,
       false,
       {"--mode", "closed", "--plant", plant.string()},
       "fifo_plant.yaml: is a directory, not a plant file"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path saved = Temp("fifo_saved");
    const bool existed = fs::exists(c.path);
    if (existed) fs::rename(c.path, saved);
    if (c.fifo) {
      ASSERT_EQ(mkfifo(c.path.c_str(), 0644), 0);
    } else {
      fs::create_directory(c.path);
    }
    fs::remove_all(out);
    std::vector<std::string> args = {session.string(), "--epsilon", "3", "-q",
                                     "--out",          out.string()};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Child child = Spawn(args, c.name, {}, kReplayTool);
    EXPECT_EQ(WaitAtMost(child.pid, 20), 65) << Slurp(child.err);
    EXPECT_THAT(Slurp(child.err), HasSubstr(c.message));
    fs::remove_all(c.path);
    if (existed) fs::rename(saved, c.path);
  }
  fs::remove_all(session);
  fs::remove_all(out);
}

// A relative --out without a parent ("S") is created in the working directory.
TEST(OutputLock, ARelativeOutWithoutAParentIsCreated) {
  const fs::path here = fs::current_path();
  const fs::path work = Temp("relative");
  fs::remove_all(work);
  fs::create_directories(work);
  fs::current_path(work);  // the child inherits it
  const Result r = RunTool(
      {"--exercise", "elbow_flexion", "--duration", "0.2", "--pace", "free", "-q", "--out", "S"},
      "relative");
  fs::current_path(here);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(ReadSession(work / "S").records.size(), 201u);
  fs::remove_all(work);
}

// --force on a symlinked --out removes the link only: the session it points to stays.
TEST(OutputLock, ForceOnASymlinkRemovesOnlyTheLink) {
  const fs::path target = Temp("link_target");
  const fs::path link = Temp("link");
  fs::remove_all(target);
  fs::remove_all(link);
  const std::vector<std::string> args = {"--exercise", "elbow_flexion", "--duration", "0.5",
                                         "--pace",     "free",          "-q"};
  std::vector<std::string> first = args;
  first.insert(first.end(), {"--out", target.string()});
  ASSERT_EQ(RunTool(first).code, 0);
  const std::string before = Slurp(target / "samples.csv");
  fs::create_directory_symlink(target, link);
  std::vector<std::string> second = args;
  second.insert(second.end(), {"--duration", "0.3", "--force", "--out", link.string()});
  second.erase(second.begin() + 2, second.begin() + 4);  // the first --duration
  const Result r = RunTool(second, "link");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::is_symlink(link));
  EXPECT_EQ(ReadSession(link).records.size(), 301u);
  EXPECT_EQ(Slurp(target / "samples.csv"), before);
  fs::remove_all(target);
  fs::remove_all(link);
}

}  // namespace
