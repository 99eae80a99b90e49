// gzip-compressed samples end to end, on sessions the test records with fhc-capture:
//  - fhc-capture --compress and fhc-replay --compress store samples.csv.gz that gzip(1) (an
//    independent implementation) decompresses and checks;
//  - a compressed session, and a session compressed by gzip(1), replay to the same summary
//    as the plain session; fhc-plot draws a compressed run;
//  - both samples files in one session, a truncated and a corrupt gzip are refused with 65
//    naming the file, by fhc-replay and fhc-plot.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_process.h"

namespace {

namespace fs = std::filesystem;
using fhc::testing_cli::Slurp;
using fhc::testing_cli::Tool;
using ::testing::HasSubstr;

fs::path Root() {
  static const fs::path root = fhc::testing_cli::ScratchRoot("gz");
  return root;
}

fhc::testing_cli::Result Fhc(const std::string& tool, std::vector<std::string> args,
                             const std::string& tag) {
  return fhc::testing_cli::RunTool(Root(), tool, std::move(args), tag);
}

int Shell(const std::string& command) { return std::system(command.c_str()); }

fs::path Capture(const std::string& rel, std::vector<std::string> extra = {}) {
  const fs::path dir = Root() / rel;
  std::vector<std::string> args = {"--exercise", "elbow_flexion", "-d", "2", "--pace", "free", "-q",
                                   "--out",      dir.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = Fhc("fhc-capture", args, "capture_" + dir.filename().string());
  EXPECT_EQ(r.code, 0) << r.err;
  return dir;
}

// The summary of a closed 2-ε sweep of `session` into `out` (the source column removed: the
// sessions compared live in different directories).
std::string ClosedSummary(const fs::path& session, const fs::path& out,
                          std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {session.string(), "-E", "1,3",        "--mode",
                                   "closed",         "-o", out.string(), "-q"};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = Fhc("fhc-replay", args, out.filename().string());
  EXPECT_EQ(r.code, 0) << r.err;
  std::string text = Slurp(out / "summary.csv");
  const std::string source = fs::absolute(session).lexically_normal().string();
  for (std::size_t at; (at = text.find(source)) != std::string::npos;)
    text.erase(at, source.size());
  return text;
}

class Compressed : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(Root());
    fs::create_directories(Root());
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }
};

TEST_F(Compressed, CaptureAndReplayWriteGzipThatGzipReadsAndEveryToolReads) {
  const fs::path gz = Capture("a/s", {"--compress"});
  EXPECT_FALSE(fs::exists(gz / "samples.csv"));
  ASSERT_TRUE(fs::exists(gz / "samples.csv.gz"));
  EXPECT_EQ(Shell("gzip -t '" + (gz / "samples.csv.gz").string() + "'"), 0);

  // The same session decompressed by gzip(1): the plain copy replays to the same summary.
  const fs::path plain = Root() / "b" / "s";
  fs::create_directories(plain);
  fs::copy_file(gz / "session.yaml", plain / "session.yaml");
  ASSERT_EQ(Shell("gzip -dc '" + (gz / "samples.csv.gz").string() + "' > '" +
                  (plain / "samples.csv").string() + "'"),
            0);
  EXPECT_THAT(Slurp(plain / "samples.csv"), HasSubstr("t,tick,"));
  const std::string from_plain = ClosedSummary(plain, Root() / "sweep_plain");
  EXPECT_EQ(ClosedSummary(gz, Root() / "sweep_gz"), from_plain);

  // Compressed by gzip(1) instead: read as well.
  const fs::path by_gzip = Root() / "c" / "s";
  fs::create_directories(by_gzip);
  fs::copy_file(plain / "session.yaml", by_gzip / "session.yaml");
  fs::copy_file(plain / "samples.csv", by_gzip / "samples.csv");
  ASSERT_EQ(Shell("gzip '" + (by_gzip / "samples.csv").string() + "'"), 0);
  EXPECT_EQ(ClosedSummary(by_gzip, Root() / "sweep_by_gzip"), from_plain);

  // Replay --compress: the runs' samples compressed, the summary byte for byte the same, and
  // a compressed run is a session the tools read.
  const fs::path sweep = Root() / "sweep_compress";
  EXPECT_EQ(ClosedSummary(plain, sweep, {"--compress"}), from_plain);
  const fs::path run = sweep / "s-fuzzy-eps1mm";
  EXPECT_FALSE(fs::exists(run / "samples.csv"));
  EXPECT_EQ(Shell("gzip -t '" + (run / "samples.csv.gz").string() + "'"), 0);
  // Its text is a samples.csv like the plain run's: the same header and rows (closed runs
  // differ only in the loop-timing columns, so rows are counted, not compared).
  const fs::path unpacked = Root() / "unpacked.csv";
  ASSERT_EQ(
      Shell("gzip -dc '" + (run / "samples.csv.gz").string() + "' > '" + unpacked.string() + "'"),
      0);
  const std::string packed_text = Slurp(unpacked);
  const std::string plain_text = Slurp(Root() / "sweep_plain" / "s-fuzzy-eps1mm" / "samples.csv");
  EXPECT_EQ(packed_text.substr(0, packed_text.find('\n')),
            plain_text.substr(0, plain_text.find('\n')));
  EXPECT_EQ(std::count(packed_text.begin(), packed_text.end(), '\n'),
            std::count(plain_text.begin(), plain_text.end(), '\n'));
  EXPECT_GT(plain_text.size(), 2 * fs::file_size(run / "samples.csv.gz"));
  const auto r =
      Fhc("fhc-plot", {"session", run.string(), "-o", (Root() / "fig").string(), "-q"}, "plot_gz");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(Root() / "fig" / "connection_error.svg"));
}

TEST_F(Compressed, AmbiguousTruncatedAndCorruptSamplesAreRefusedNamingTheFile) {
  const fs::path gz = Capture("d/s", {"--compress"});
  const std::string bytes = Slurp(gz / "samples.csv.gz");
  auto session_with = [&](const std::string& name, const std::string& data) {
    const fs::path dir = Root() / name;
    fs::create_directories(dir);
    fs::copy_file(gz / "session.yaml", dir / "session.yaml", fs::copy_options::overwrite_existing);
    std::ofstream(dir / "samples.csv.gz", std::ios::binary) << data;
    return dir;
  };
  std::string corrupt = bytes;
  for (std::size_t i = corrupt.size() / 2; i < corrupt.size() / 2 + 64; ++i) corrupt[i] ^= 0x5a;
  const struct {
    fs::path dir;
    std::string message;
  } cases[] = {
      {session_with("truncated", bytes.substr(0, bytes.size() / 2)), "truncated gzip data"},
      {session_with("corrupt", corrupt), "corrupt gzip data"},
      {session_with("notgzip", "t,tick\n"), "not gzip data"},
  };
  for (const auto& c : cases) {
    for (const std::string tool : {"fhc-replay", "fhc-plot"}) {
      const std::vector<std::string> args =
          tool == "fhc-replay" ? std::vector<std::string>{c.dir.string(),
                                                          "-E",
                                                          "1",
                                                          "-o",
                                                          (Root() / "out_bad").string(),
                                                          "-q"}
                               : std::vector<std::string>{"session", c.dir.string(), "-o",
                                                          (Root() / "fig_bad").string(), "-q"};
      const auto r = Fhc(tool, args, "bad_" + c.dir.filename().string());
      EXPECT_EQ(r.code, 65) << tool << " " << c.dir << r.err;
      EXPECT_THAT(r.err, HasSubstr((c.dir / "samples.csv.gz").string() + ": " + c.message)) << tool;
    }
  }
  // Both files: which one is the session's is not for a tool to guess.
  const fs::path both = session_with("both", bytes);
  std::ofstream(both / "samples.csv") << "t,tick\n";
  const auto r =
      Fhc("fhc-replay", {both.string(), "-E", "1", "-o", (Root() / "o").string()}, "both");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("holds both samples.csv and samples.csv.gz: ambiguous"));
  EXPECT_FALSE(fs::exists(Root() / "o" / "summary.csv"));
}

}  // namespace
