// Cohort scale, end to end as subprocesses on sessions the test records with fhc-capture on
// the simulated rig (2 s, free-running):
//  - fhc-replay --shard K/N partitions the run list by its documented rule, and
//    fhc-replay merge of the N shard directories gives the summary.csv of one unsharded
//    process byte for byte;
//  - merge refuses gaps, overlaps, shards of other sweeps and directories that are not
//    shards, with exit 65 and a message naming them;
//  - shards stopped by SIGKILL or SIGTERM at random points, then --resume: the merge equals
//    the unsharded summary, and no run was computed twice.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "cli_process.h"
#include "fhc/session/summary_csv.h"

namespace {

namespace fs = std::filesystem;
using fhc::session::ReadSummaryCsv;
using fhc::session::SummaryRow;
using fhc::testing_cli::Slurp;
using fhc::testing_cli::Tool;
using ::testing::HasSubstr;

fs::path Root() {
  static const fs::path root = fhc::testing_cli::ScratchRoot("cohort");
  return root;
}

fhc::testing_cli::Result Fhc(const std::string& tool, std::vector<std::string> args,
                             const std::string& tag) {
  return fhc::testing_cli::RunTool(Root(), tool, std::move(args), tag);
}

fs::path Capture(const std::string& rel) {
  const fs::path dir = Root() / "sessions" / rel;
  const auto r =
      Fhc("fhc-capture",
          {"--exercise", "elbow_flexion", "-d", "2", "--pace", "free", "-q", "--out", dir.string()},
          "capture_" + dir.filename().string());
  EXPECT_EQ(r.code, 0) << r.err;
  return dir;
}

// The complete run directories (partial ones start with a dot) with the modification time
// of their session.yaml.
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

// "N runs computed" of fhc-replay's stderr.
std::size_t ComputedRuns(const std::string& err) {
  std::smatch m;
  if (!std::regex_search(err, m, std::regex("([0-9]+) runs computed"))) {
    ADD_FAILURE() << "no count of runs computed in: " << err;
    return 0;
  }
  return std::stoul(m[1]);
}

class Cohort : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(Root());
    fs::create_directories(Root());
    good_ = Capture("good");
    p01_ = Capture("p01/day1");
    p02_ = Capture("p02/day1");
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }

  // fhc-replay over the three sessions with `extra` options into `out`.
  static std::vector<std::string> Sweep(const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {
        Tool("fhc-replay"), good_.string(), p01_.string(), p02_.string(), "-E",
        "1,2,3,4,5",        "-c",           "none,fuzzy",  "-o",          out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  static inline fs::path good_, p01_, p02_;
};

TEST_F(Cohort, ShardsFollowTheRuleAndMergeToTheUnshardedSummary) {
  const fs::path single = Root() / "single";
  ASSERT_EQ(fhc::testing_cli::Run(Sweep(single, {"-q"}), single).code, 0);
  const std::vector<SummaryRow> all = ReadSummaryCsv(single / "summary.csv");
  ASSERT_EQ(all.size(), 30u);  // 3 sessions × 2 coordinators × 5 ε

  std::vector<std::string> merge = {Tool("fhc-replay"), "merge"};
  for (int k = 1; k <= 4; ++k) {
    const fs::path shard = Root() / ("shard" + std::to_string(k));
    const auto r =
        fhc::testing_cli::Run(Sweep(shard, {"--shard", std::to_string(k) + "/4"}), shard);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_THAT(r.err, HasSubstr("(shard " + std::to_string(k) + " of 4, 30 runs in all)"));
    // Run k of the unsharded list (0-based) is in shard (k mod 4) + 1, in the same order.
    const std::vector<SummaryRow> rows = ReadSummaryCsv(shard / "summary.csv");
    std::vector<std::string> expected, got;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (i % 4 == static_cast<std::size_t>(k - 1)) expected.push_back(all[i].run_dir);
    }
    for (const SummaryRow& row : rows) got.push_back(row.run_dir);
    EXPECT_EQ(got, expected) << "shard " << k;
    EXPECT_EQ(RunDirs(shard).size(), expected.size());
    merge.push_back(shard.string());
  }
  // The shards in any order: the merge follows the run list.
  std::swap(merge[2], merge[5]);
  const fs::path merged = Root() / "merged";
  merge.insert(merge.end(), {"--out", merged.string()});
  const auto r = fhc::testing_cli::Run(merge, Root() / "merge");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("merged 30 runs of 4 shards"));
  EXPECT_EQ(Slurp(merged / "summary.csv"), Slurp(single / "summary.csv"));
  EXPECT_EQ(fhc::testing_cli::Run(merge, Root() / "merge_again").code, 73)
      << "an existing summary is kept";
  merge.push_back("--force");
  EXPECT_EQ(fhc::testing_cli::Run(merge, Root() / "merge_force").code, 0);
}

TEST_F(Cohort, MergeRefusesGapsOverlapsAndShardsOfOtherSweeps) {
  std::vector<fs::path> shards;
  for (int k = 1; k <= 3; ++k) {
    shards.push_back(Root() / ("refuse" + std::to_string(k)));
    ASSERT_EQ(fhc::testing_cli::Run(
                  Sweep(shards.back(), {"-q", "--shard", std::to_string(k) + "/3"}), shards.back())
                  .code,
              0);
  }
  auto merge = [&](std::vector<fs::path> dirs, const std::string& tag) {
    std::vector<std::string> args = {"merge"};
    for (const fs::path& d : dirs) args.push_back(d.string());
    args.insert(args.end(), {"--out", (Root() / ("merged_" + tag)).string()});
    return Fhc("fhc-replay", args, "merge_" + tag);
  };
  auto r = merge({shards[0], shards[2]}, "gap");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("10 of 30 runs are in no shard"));
  EXPECT_THAT(r.err, HasSubstr("complete shard(s) 2 of 3"));
  EXPECT_FALSE(fs::exists(Root() / "merged_gap" / "summary.csv"));

  r = merge({shards[0], shards[1], shards[2], shards[1]}, "overlap");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("is in two shards"));

  // Another ε list, another shard count, an unsharded sweep: not shards of this sweep.
  const fs::path other_eps = Root() / "refuse_other_eps";
  std::vector<std::string> args = Sweep(other_eps, {"-q", "--shard", "2/3"});
  args[5] = "1,2,3,4,6";
  ASSERT_EQ(fhc::testing_cli::Run(args, other_eps).code, 0);
  r = merge({shards[0], other_eps, shards[2]}, "other_eps");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("are shards of different sweeps"));
  EXPECT_THAT(r.err, HasSubstr("epsilon_m"));

  const fs::path other_n = Root() / "refuse_other_n";
  ASSERT_EQ(fhc::testing_cli::Run(Sweep(other_n, {"-q", "--shard", "2/2"}), other_n).code, 0);
  r = merge({shards[0], other_n}, "other_n");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("shard counts 2 and 3"));

  const fs::path unsharded = Root() / "refuse_unsharded";
  ASSERT_EQ(fhc::testing_cli::Run(Sweep(unsharded, {"-q"}), unsharded).code, 0);
  r = merge({unsharded}, "unsharded");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("not a shard (no shard.yaml"));

  r = merge({Root() / "no_such_shard"}, "missing");
  EXPECT_EQ(r.code, 66);
  r = Fhc("fhc-replay", {"merge", "--out", (Root() / "m").string()}, "merge_none");
  EXPECT_EQ(r.code, 64);
  r = Fhc("fhc-replay", {"merge", shards[0].string(), "-E", "1", "--out", "x"}, "merge_eps");
  EXPECT_EQ(r.code, 64);
  EXPECT_THAT(r.err, HasSubstr("--epsilon does not apply to merge"));
  for (const char* bad : {"4/3", "0/3", "1/0", "x", "1/2/3", "-1/3"}) {
    r = Fhc("fhc-replay",
            {good_.string(), "-E", "1", "--shard", bad, "-o", (Root() / "bad_shard").string()},
            "bad_shard");
    EXPECT_EQ(r.code, 64) << bad;
    EXPECT_THAT(r.err, HasSubstr("--shard")) << bad;
  }
}

// Closed sweeps in 3 shards, each stopped by a signal once a random number of its runs is
// done (SIGKILL, SIGTERM, SIGKILL), then resumed: the merge equals an unsharded sweep's
// summary, and each run was computed exactly once (kept runs untouched; computed counts add
// up to the list).
TEST_F(Cohort, ShardsKilledAtRandomPointsResumeAndMergeToTheUnshardedSummary) {
  auto sweep = [&](const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {Tool("fhc-replay"),
                                     good_.string(),
                                     "--epsilon-range",
                                     "0.5:0.5:12",
                                     "--mode",
                                     "closed",
                                     "--jobs",
                                     "1",
                                     "-o",
                                     out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  const fs::path single = Root() / "kill_single";
  ASSERT_EQ(fhc::testing_cli::Run(sweep(single, {"-q"}), single).code, 0);
  const std::size_t total = ReadSummaryCsv(single / "summary.csv").size();
  ASSERT_EQ(total, 24u);

  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const int signals[] = {SIGKILL, SIGTERM, SIGKILL};
  std::size_t computed = 0;
  std::vector<std::string> merge = {Tool("fhc-replay"), "merge"};
  for (int k = 1; k <= 3; ++k) {
    const fs::path out = Root() / ("kill_shard" + std::to_string(k));
    const std::vector<std::string> args = sweep(out, {"--shard", std::to_string(k) + "/3"});
    const std::size_t after = std::uniform_int_distribution<std::size_t>(0, 7)(rng);
    const auto child = fhc::testing_cli::Spawn(args, out.string() + "_first");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (RunDirs(out).size() < after && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ::kill(child.pid, signals[k - 1]);
    const int code = fhc::testing_cli::Wait(child.pid);
    // The shard may have finished before the signal arrived (0); a SIGTERM that arrives
    // before fhc-replay installed its handler (at once after the start) kills it as SIGKILL
    // would (128 + SIGTERM), which --resume handles the same way.
    const bool killed = code == 128 + SIGKILL || code == 128 + SIGTERM;
    EXPECT_TRUE(code == 0 || code == 130 || killed) << code;
    const std::map<std::string, fs::file_time_type> before = RunDirs(out);
    ASSERT_LE(before.size(), 8u);

    std::vector<std::string> resume = args;
    resume.push_back("--resume");
    const auto r = fhc::testing_cli::Run(resume, out.string() + "_resume");
    ASSERT_EQ(r.code, 0) << r.err;
    // Runs computed: by the first process (its run directories; SIGTERM and a finished
    // shard also say so) and by the resumed one (it says so).
    const std::size_t first = before.size();
    if (!killed) {
      EXPECT_EQ(ComputedRuns(Slurp(child.err)), first);
    }
    EXPECT_THAT(r.err, HasSubstr(std::to_string(before.size()) + " kept from an earlier sweep"));
    computed += first + ComputedRuns(r.err);
    for (const auto& [name, mtime] : before) {
      EXPECT_EQ(RunDirs(out).at(name), mtime) << name << " was computed again";
    }
    merge.push_back(out.string());
  }
  EXPECT_EQ(computed, total);
  const fs::path merged = Root() / "kill_merged";
  merge.insert(merge.end(), {"--out", merged.string()});
  const auto r = fhc::testing_cli::Run(merge, Root() / "kill_merge");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Slurp(merged / "summary.csv"), Slurp(single / "summary.csv"));
}

// Signal mode on a session longer than the rows a sweep holds (65536: here 70 s at 1 kHz)
// streams it in passes of 64 runs. SIGTERM once the first pass is published abandons the
// pass in flight: no partial run directory is left, the runs of the first pass stay as they
// were, and --resume computes exactly the rest, to the summary of an uninterrupted sweep.
TEST_F(Cohort, SigtermDuringAStreamedSignalPassLeavesOnlyWholeRunsAndResumes) {
  const fs::path dir = Root() / "sessions" / "long70";
  const auto cap = Fhc(
      "fhc-capture",
      {"--exercise", "elbow_flexion", "-d", "70", "--pace", "free", "-q", "--out", dir.string()},
      "capture_long70");
  ASSERT_EQ(cap.code, 0) << cap.err;
  auto sweep = [&](const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {Tool("fhc-replay"), dir.string(), "--epsilon-range",
                                     "0.1:0.1:12.8",     "--keep",     "summary",
                                     "--jobs",           "2",          "-o",
                                     out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  const fs::path single = Root() / "stream_single";
  ASSERT_EQ(fhc::testing_cli::Run(sweep(single, {"-q"}), single).code, 0);
  ASSERT_EQ(ReadSummaryCsv(single / "summary.csv").size(), 128u);

  const fs::path out = Root() / "stream_term";
  const auto child = fhc::testing_cli::Spawn(sweep(out, {}), out.string() + "_first");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (RunDirs(out).empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ::kill(child.pid, SIGTERM);
  const int code = fhc::testing_cli::Wait(child.pid);
  const std::map<std::string, fs::file_time_type> before = RunDirs(out);
  // The second pass may have finished before the signal (0, 128 runs); else 130 with the
  // first pass's 64 runs and nothing of the second.
  ASSERT_TRUE(code == 0 || code == 130) << code << ": " << Slurp(child.err);
  EXPECT_EQ(before.size(), code == 0 ? 128u : 64u);
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path() << " left behind";
  }
  if (code == 130) {
    EXPECT_EQ(ReadSummaryCsv(out / "summary.csv").size(), 64u);
    EXPECT_THAT(Slurp(child.err), HasSubstr("--resume"));
  }

  std::vector<std::string> resume = sweep(out, {"--resume"});
  const auto r = fhc::testing_cli::Run(resume, out.string() + "_resume");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(ComputedRuns(r.err), 128u - before.size());
  for (const auto& [name, mtime] : before) {
    EXPECT_EQ(RunDirs(out).at(name), mtime) << name << " was computed again";
  }
  EXPECT_EQ(Slurp(out / "summary.csv"), Slurp(single / "summary.csv"));
}

}  // namespace
