// fhc-replay and fhc-plot sweep at lab scale, end to end as subprocesses on sessions the
// test records with fhc-capture on the simulated rig (2 s, free-running):
//  - summary.csv states every run's status and cause and the replayed session's status;
//    fhc-plot sweep refuses runs that are not complete (or draws them marked), draws one
//    line per session and refuses a summary whose rows it cannot group;
//  - sessions of one name in different directories get distinct, readable run ids;
//  - --jobs defaults to the CPUs the process may use (taskset, Slurm);
//  - --keep summary|failed drop the samples of all runs or of the complete ones, and the
//    summary is the same as with every sample kept;
//  - SIGTERM or SIGKILL mid-sweep, then --resume: the summary equals an uninterrupted
//    sweep's byte for byte, and no run is computed twice;
//  - a session's subject (--set subject.id=...) reaches every summary row.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_process.h"
#include "fhc/core/cpus.h"
#include "fhc/session/summary_csv.h"

namespace {

namespace fs = std::filesystem;
using fhc::session::ReadSummaryCsv;
using fhc::session::SummaryRow;
using fhc::testing_cli::Run;
using fhc::testing_cli::Slurp;
using fhc::testing_cli::Tool;
using ::testing::HasSubstr;

fs::path Root() {
  static const fs::path root = fhc::testing_cli::ScratchRoot("replay_scale");
  return root;
}

fhc::testing_cli::Result Fhc(const std::string& tool, std::vector<std::string> args,
                             const std::string& tag) {
  return fhc::testing_cli::RunTool(Root(), tool, std::move(args), tag);
}

// A 2 s elbow flexion session; `extra` options go to fhc-capture (e.g. a tight safety limit).
fs::path Capture(const std::string& rel, std::vector<std::string> extra = {}, int expect = 0) {
  const fs::path dir = Root() / "sessions" / rel;
  std::vector<std::string> args = {"--exercise", "elbow_flexion", "-d", "2", "--pace", "free", "-q",
                                   "--out",      dir.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = Fhc("fhc-capture", args, "capture_" + dir.filename().string());
  EXPECT_EQ(r.code, expect) << r.err;
  return dir;
}

class ReplayScale : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(Root());
    fs::create_directories(Root());
    good_ = Capture("good");
    other_ = Capture("other");
    // |e_A| reaches 0.26 mm within 2 ms: a 0.2 mm twist limit stops the session there.
    stopped_ = Capture("stopped", {"--set", "safety.twist_limit=0.0002"}, 3);
    p01_ = Capture("p01/day1");
    p02_ = Capture("p02/day1");
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }
  static inline fs::path good_, other_, stopped_, p01_, p02_;
};

TEST_F(ReplayScale, SummaryStatesEachRunsStatusAndTheSourceSessionsStatus) {
  const fs::path out = Root() / "status";
  auto r = Fhc("fhc-replay", {good_.string(), stopped_.string(), "-E", "1,2", "-o", out.string()},
               "status");
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<SummaryRow> rows = ReadSummaryCsv(out / "summary.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const SummaryRow& row : rows) {
    EXPECT_EQ(row.status, "complete") << row.run_dir;  // signal mode computes every tick
    EXPECT_EQ(fs::path(row.source).filename(), row.session);
    EXPECT_TRUE(fs::path(row.source).is_absolute()) << row.source;
  }
  EXPECT_EQ(rows[0].source_status, "complete");
  EXPECT_EQ(rows[2].source_status, "safety_stop");
  EXPECT_FALSE(rows[2].Complete());

  // Closed mode under the tight twist limit: the runs themselves stop, and say why.
  const fs::path closed = Root() / "status_closed";
  r = Fhc("fhc-replay",
          {good_.string(), "-E", "1", "--mode", "closed", "--set", "safety.twist_limit=0.0002",
           "-o", closed.string()},
          "status_closed");
  ASSERT_EQ(r.code, 0) << r.err;
  rows = ReadSummaryCsv(closed / "summary.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].status, "safety_stop");
  EXPECT_THAT(rows[0].cause, HasSubstr("twist"));
  EXPECT_EQ(rows[0].source_status, "complete");
}

TEST_F(ReplayScale, PlotSweepRefusesIncompleteRunsOrDrawsThemMarked) {
  const fs::path out = Root() / "plot_incomplete";
  auto r = Fhc("fhc-replay",
               {good_.string(), stopped_.string(), "-E", "1,2,3", "-o", out.string(), "-q"},
               "plot_incomplete");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = (out / "summary.csv").string();
  r = Fhc("fhc-plot", {"sweep", csv, "-o", (Root() / "fig_refused").string()}, "plot_refused");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("3 of 6 runs are not complete"));
  EXPECT_THAT(r.err, HasSubstr("stopped-fuzzy-eps1mm (complete, session safety_stop)"));
  EXPECT_THAT(r.err, HasSubstr("--include-incomplete"));
  EXPECT_FALSE(fs::exists(Root() / "fig_refused" / "sweep_tracking.svg"));

  const fs::path figs = Root() / "fig_marked";
  r = Fhc("fhc-plot",
          {"sweep", csv, "--include-incomplete", "--format", "svg", "-o", figs.string()},
          "plot_marked");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("3 runs not complete"));
  const std::string svg = Slurp(figs / "sweep_tracking.svg");
  EXPECT_THAT(svg, HasSubstr("(stopped) [not complete]"));
  EXPECT_THAT(svg, HasSubstr("(good)"));
}

// Two sessions give two lines, named in the legend; rows the plot cannot tell apart (two
// sweeps of sessions of one name, concatenated, without the source column) are refused
// instead of being joined into one zig-zag line.
TEST_F(ReplayScale, PlotSweepDrawsOneLinePerSessionAndRefusesRowsItCannotGroup) {
  const fs::path out = Root() / "two";
  auto r = Fhc("fhc-replay",
               {good_.string(), other_.string(), "-E", "1,2,3", "-o", out.string(), "-q"}, "two");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path figs = Root() / "fig_two";
  r = Fhc("fhc-plot",
          {"sweep", (out / "summary.csv").string(), "--format", "svg", "-o", figs.string()},
          "plot_two");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string svg = Slurp(figs / "sweep_tracking.svg");
  EXPECT_THAT(svg, HasSubstr("RMS e"));
  EXPECT_THAT(svg, HasSubstr("(good)"));
  EXPECT_THAT(svg, HasSubstr("(other)"));

  // The same session's name in two sweeps, concatenated with the session path hidden.
  std::string text = Slurp(out / "summary.csv");
  std::string rows = text.substr(text.find('\n') + 1);
  std::string renamed = rows;
  for (std::size_t at = 0; (at = renamed.find("other,", at)) != std::string::npos;) {
    renamed.replace(at, 6, "good,");
  }
  std::string header = text.substr(0, text.find('\n') + 1);
  header.replace(header.find(",source,"), 8, ",origin,");
  const fs::path mixed = Root() / "mixed.csv";
  std::ofstream(mixed) << header << renamed;
  r = Fhc("fhc-plot", {"sweep", mixed.string(), "-o", (Root() / "fig_mixed").string()},
          "plot_mixed");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("cannot group rows 1 and 4"));
}

TEST_F(ReplayScale, SessionsOfOneNameGetRunIdsFromTheirParentDirectories) {
  const fs::path out = Root() / "namesakes";
  auto r = Fhc("fhc-replay", {p01_.string(), p02_.string(), "-E", "1,2", "-o", out.string()},
               "namesakes");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<SummaryRow> rows = ReadSummaryCsv(out / "summary.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].session, "p01_day1");
  EXPECT_EQ(rows[0].run_dir, "p01_day1-fuzzy-eps1mm");
  EXPECT_EQ(rows[0].source, fs::absolute(p01_).string());
  EXPECT_EQ(rows[3].session, "p02_day1");
  EXPECT_EQ(rows[3].run_dir, "p02_day1-fuzzy-eps2mm");
  EXPECT_EQ(rows[3].source, fs::absolute(p02_).string());
  for (const SummaryRow& row : rows) {
    EXPECT_TRUE(fs::exists(out / row.run_dir / "session.yaml")) << row.run_dir;
  }
  // Alone, a session keeps its plain name.
  r = Fhc("fhc-replay", {p01_.string(), "-E", "1", "-o", (Root() / "alone").string(), "-q"},
          "alone");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(Root() / "alone" / "day1-fuzzy-eps1mm"));
  // One session twice (as two spellings of its path) is a usage error, and nothing is made.
  r = Fhc("fhc-replay",
          {p01_.string(), (p01_ / ".." / "day1").string(), "-E", "1", "-o",
           (Root() / "twice").string()},
          "twice");
  EXPECT_EQ(r.code, 64);
  EXPECT_THAT(r.err, HasSubstr("are the same session"));
  EXPECT_FALSE(fs::exists(Root() / "twice"));
}

// The jobs a sweep starts by default, as -v reports them, under a launcher prefix.
std::string DefaultJobs(const fs::path& session, const std::vector<std::string>& prefix,
                        const std::string& tag) {
  const fhc::testing_cli::Result r = Run(
      {Tool("fhc-replay"), session.string(), "-E", "1,2,3", "-v", "-o", (Root() / tag).string()},
      Root() / tag, prefix);
  EXPECT_EQ(r.code, 0) << r.err;
  const std::string key = "fhc-replay: jobs: ";
  const std::size_t at = r.err.find(key);
  if (at == std::string::npos) return "(no jobs line in: " + r.err + ")";
  return r.err.substr(at + key.size(), r.err.find('\n', at) - at - key.size());
}

TEST_F(ReplayScale, JobsDefaultToTheCpusTheProcessMayUse) {
  const std::vector<std::string> no_slurm = {"env", "-u", "SLURM_CPUS_PER_TASK", "-u",
                                             "SLURM_CPUS_ON_NODE"};
  std::vector<std::string> pinned = no_slurm;
  for (const char* a : {"taskset", "-c", "0"}) pinned.push_back(a);
  EXPECT_EQ(DefaultJobs(good_, pinned, "jobs_taskset"), "1");
  std::vector<std::string> slurm = no_slurm;
  slurm.push_back("SLURM_CPUS_PER_TASK=1");
  EXPECT_EQ(DefaultJobs(good_, slurm, "jobs_slurm"), "1");
  // Unconfined, the count is this test's own mask (the machine's CPUs unless the test
  // itself runs pinned).
  ::unsetenv("SLURM_CPUS_PER_TASK");
  ::unsetenv("SLURM_CPUS_ON_NODE");
  EXPECT_EQ(DefaultJobs(good_, no_slurm, "jobs_free"), std::to_string(fhc::UsableCpus()));
}

// The run directories of a sweep that have a samples.csv.
std::vector<std::string> RunsWithSamples(const fs::path& out) {
  std::vector<std::string> runs;
  for (const SummaryRow& row : ReadSummaryCsv(out / "summary.csv")) {
    EXPECT_TRUE(fs::exists(out / row.run_dir / "session.yaml")) << row.run_dir;
    if (fs::exists(out / row.run_dir / "samples.csv")) runs.push_back(row.run_dir);
  }
  return runs;
}

TEST_F(ReplayScale, KeepSummaryOrFailedDropsSamplesButNotTheSummary) {
  auto sweep = [&](const std::string& tag, std::vector<std::string> extra) {
    std::vector<std::string> args = {good_.string(), stopped_.string(),      "-E", "1,2", "-q",
                                     "-o",           (Root() / tag).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = Fhc("fhc-replay", args, tag);
    EXPECT_EQ(r.code, 0) << r.err;
    return Root() / tag;
  };
  const fs::path all = sweep("keep_samples", {});
  const fs::path summary = sweep("keep_summary", {"--keep", "summary"});
  const fs::path failed = sweep("keep_failed", {"--keep", "failed"});
  EXPECT_EQ(RunsWithSamples(all).size(), 4u);
  EXPECT_TRUE(RunsWithSamples(summary).empty());
  EXPECT_EQ(RunsWithSamples(failed),
            (std::vector<std::string>{"stopped-fuzzy-eps1mm", "stopped-fuzzy-eps2mm"}));
  const std::string reference = Slurp(all / "summary.csv");
  EXPECT_EQ(Slurp(summary / "summary.csv"), reference);
  EXPECT_EQ(Slurp(failed / "summary.csv"), reference);
  EXPECT_THAT(Slurp(summary / "good-fuzzy-eps1mm" / "session.yaml"), HasSubstr("samples: 2001"));

  // Closed mode: a run that stops keeps its samples under --keep failed, a complete one not.
  for (const char* limit : {"0.0002", "0.015"}) {
    const std::string tag = std::string("keep_failed_closed_") + limit;
    const auto r =
        Fhc("fhc-replay",
            {good_.string(), "-E", "1", "--mode", "closed", "--keep", "failed", "--set",
             std::string("safety.twist_limit=") + limit, "-q", "-o", (Root() / tag).string()},
            tag);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(RunsWithSamples(Root() / tag).size(), std::string(limit) == "0.0002" ? 1u : 0u)
        << limit;
  }
  const auto bad =
      Fhc("fhc-replay",
          {good_.string(), "-E", "1", "--keep", "some", "-o", (Root() / "keep_bad").string()},
          "keep_bad");
  EXPECT_EQ(bad.code, 64);
  EXPECT_THAT(bad.err, HasSubstr("--keep: 'some' is not one of samples, summary, failed"));
}

// The complete run directories of a sweep (partial ones start with a dot) with the
// modification time of their session.yaml.
std::map<std::string, fs::file_time_type> RunDirs(const fs::path& out) {
  std::map<std::string, fs::file_time_type> runs;
  if (!fs::exists(out)) return runs;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (e.is_directory() && name[0] != '.') {
      runs[name] = fs::last_write_time(e.path() / "session.yaml");
    }
  }
  return runs;
}

// A closed sweep of 20 ε on one core, stopped by `sig` once `after` runs are done, then
// resumed: the result equals the uninterrupted sweep's and every run was computed once.
void ExpectResumeCompletes(const fs::path& session, int sig, std::size_t after,
                           const std::string& tag) {
  auto args = [&](const fs::path& out) {
    return std::vector<std::string>{Tool("fhc-replay"),
                                    session.string(),
                                    "--epsilon-range",
                                    "0.5:0.5:10",
                                    "--mode",
                                    "closed",
                                    "--jobs",
                                    "1",
                                    "-o",
                                    out.string()};
  };
  const fs::path reference = Root() / (tag + "_reference");
  ASSERT_EQ(Run(args(reference), Root() / (tag + "_reference")).code, 0);

  const fs::path out = Root() / tag;
  const fhc::testing_cli::Child child = fhc::testing_cli::Spawn(args(out), Root() / tag);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (RunDirs(out).size() < after && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ::kill(child.pid, sig);
  const int code = fhc::testing_cli::Wait(child.pid);
  ASSERT_EQ(code, sig == SIGKILL ? 128 + SIGKILL : 130) << Slurp(child.err);
  const std::map<std::string, fs::file_time_type> before = RunDirs(out);
  ASSERT_GE(before.size(), after);
  ASSERT_LT(before.size(), 20u) << "the sweep ended before the signal: nothing to resume";
  if (sig != SIGKILL) {
    // A consistent summary of the runs that finished, each a complete run directory.
    const std::vector<SummaryRow> rows = ReadSummaryCsv(out / "summary.csv");
    EXPECT_EQ(rows.size(), before.size());
    for (const SummaryRow& row : rows) EXPECT_TRUE(before.count(row.run_dir)) << row.run_dir;
    EXPECT_THAT(Slurp(child.err), HasSubstr("--resume"));
  }

  if (sig == SIGKILL) {
    // Killed between creating a run's partial directory and its session.yaml: the resumed
    // sweep discards what it left.
    for (const auto& [name, mtime] : RunDirs(reference)) {
      if (before.count(name)) continue;
      fs::create_directories(out / (".partial-" + name));
      std::ofstream(out / (".partial-" + name) / "samples.csv") << "t,tick\n";
      break;
    }
  }
  std::vector<std::string> resume = args(out);
  resume.push_back("--resume");
  const auto r = Run(resume, Root() / (tag + "_resume"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr(std::to_string(20 - before.size()) + " runs computed, " +
                               std::to_string(before.size()) + " kept from an earlier sweep"));
  EXPECT_EQ(Slurp(out / "summary.csv"), Slurp(reference / "summary.csv"));
  const std::map<std::string, fs::file_time_type> final_runs = RunDirs(out);
  EXPECT_EQ(final_runs.size(), 20u);
  for (const auto& [name, mtime] : before) {
    EXPECT_EQ(final_runs.at(name), mtime) << name << " was computed again";
  }
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_NE(e.path().filename().string()[0], '.') << "left behind: " << e.path();
  }
}

TEST_F(ReplayScale, SigtermThenResumeEqualsAnUninterruptedSweep) {
  ExpectResumeCompletes(good_, SIGTERM, 3, "resume_term");
}

TEST_F(ReplayScale, SigkillThenResumeEqualsAnUninterruptedSweep) {
  ExpectResumeCompletes(good_, SIGKILL, 5, "resume_kill");
}

// Runs made with other options are not kept: --resume recomputes them.
TEST_F(ReplayScale, ResumeRecomputesRunsMadeWithOtherOptions) {
  const fs::path out = Root() / "resume_other";
  auto sweep = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {good_.string(), "-E", "1,2", "-o", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return Fhc("fhc-replay", args, "resume_other");
  };
  ASSERT_EQ(sweep({}).code, 0);
  auto r = sweep({"--resume", "--set", "control.coordinator.release_ratio=0.3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("2 runs computed, 0 kept"));
  r = sweep({"--resume", "--set", "control.coordinator.release_ratio=0.3"});
  EXPECT_THAT(r.err, HasSubstr("0 runs computed, 2 kept"));
  EXPECT_EQ(sweep({}).code, 73) << "without --resume or --force an existing sweep is kept";
  EXPECT_EQ(sweep({"--resume", "--force"}).code, 64);
}

TEST_F(ReplayScale, SubjectOfTheSessionReachesEverySummaryRow) {
  const fs::path p =
      Capture("subject/p07", {"--set", "subject.id=P07", "--set", "subject.group=stroke", "--set",
                              "subject.notes=left arm, week 2"});
  const fs::path out = Root() / "subject_sweep";
  const auto r =
      Fhc("fhc-replay",
          {p.string(), good_.string(), "-E", "1,2", "-q", "--mode", "closed", "-o", out.string()},
          "subject_sweep");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<SummaryRow> rows = ReadSummaryCsv(out / "summary.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (int i : {0, 1}) {
    EXPECT_EQ(rows[i].subject_id, "P07");
    EXPECT_EQ(rows[i].subject_group, "stroke");
  }
  EXPECT_EQ(rows[2].subject_id, "") << "a session without a subject";
  EXPECT_THAT(Slurp(p / "session.yaml"), HasSubstr("notes: left arm, week 2"));

  // Validated at capture: an id that cannot name a row or file, and keys that do not exist.
  for (const char* bad : {"subject.id=P 07", "subject.group=a/b", "patient=P01"}) {
    const fs::path dir = Root() / "sessions" / "bad_subject";
    const auto c = Fhc("fhc-capture",
                       {"--exercise", "elbow_flexion", "-d", "1", "--pace", "free", "-q", "--set",
                        bad, "--out", dir.string()},
                       "bad_subject");
    EXPECT_EQ(c.code, 78) << bad;
    EXPECT_FALSE(fs::exists(dir)) << bad;
  }
}

// The summary-only fast paths (signal: the records stream from the coordinator into the
// metrics; closed: the loop's records are not kept) give summary rows and run summaries
// byte for byte those of the runs that write every sample, for every coordinator, and for a
// closed run that ends in a safety stop.
TEST_F(ReplayScale, SummaryOnlyRunsStateTheSameRowsAsRunsThatKeepTheirSamples) {
  auto sweep = [&](const std::string& tag, std::vector<std::string> extra) {
    std::vector<std::string> args = {good_.string(),
                                     stopped_.string(),
                                     "-E",
                                     "0.5,3",
                                     "-q",
                                     "--coordinator",
                                     "fuzzy,crisp,none",
                                     "-o",
                                     (Root() / tag).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = Fhc("fhc-replay", args, tag);
    EXPECT_EQ(r.code, 0) << r.err;
    return Root() / tag;
  };
  // The run summary in session.yaml without the loop timings (wall-clock measurements of
  // this machine: latency, busy time, overruns).
  auto summary_of = [](const fs::path& run) {
    const std::string yaml = Slurp(run / "session.yaml");
    const std::size_t at = yaml.find("\nsummary:");
    EXPECT_NE(at, std::string::npos) << run;
    std::istringstream lines(at == std::string::npos ? std::string() : yaml.substr(at));
    std::string kept, line;
    std::getline(lines, line);  // the newline before "summary:"
    std::getline(lines, line);  // "summary:"
    while (std::getline(lines, line) && line.rfind("  ", 0) == 0) {  // its entries
      if (line.find("latency") == std::string::npos && line.find("busy") == std::string::npos &&
          line.find("overrun") == std::string::npos) {
        kept += line + "\n";
      }
    }
    EXPECT_THAT(kept, HasSubstr("rms_e1_x_m")) << run;
    return kept;
  };
  for (const std::string mode : {"signal", "closed"}) {
    std::vector<std::string> extra = {"--mode", mode};
    if (mode == "closed") {
      // Stops some closed runs (the twist limit), so both statuses are compared.
      extra.insert(extra.end(), {"--set", "safety.twist_limit=0.0025"});
    }
    std::vector<std::string> with_samples = extra, summary_only = extra;
    summary_only.insert(summary_only.end(), {"--keep", "summary"});
    const fs::path all = sweep("fast_all_" + mode, with_samples);
    const fs::path fast = sweep("fast_summary_" + mode, summary_only);
    EXPECT_TRUE(RunsWithSamples(fast).empty()) << mode;
    const std::string reference = Slurp(all / "summary.csv");
    EXPECT_EQ(Slurp(fast / "summary.csv"), reference) << mode;
    const std::vector<SummaryRow> rows = ReadSummaryCsv(all / "summary.csv");
    ASSERT_EQ(rows.size(), 12u) << mode;
    for (const SummaryRow& row : rows) {
      EXPECT_EQ(summary_of(fast / row.run_dir), summary_of(all / row.run_dir)) << row.run_dir;
    }
  }
}

}  // namespace
