// Cohort manifests end to end: fhc-replay --manifest on sessions (and a plant fitted by
// fhc-fit) the test makes. The oracle is the positional command line: a manifest's sweep
// equals, row for row, the sweeps of its sessions given one by one with the row's --plant.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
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
  static const fs::path root = fhc::testing_cli::ScratchRoot("manifest");
  return root;
}

fhc::testing_cli::Result Fhc(const std::string& tool, std::vector<std::string> args,
                             const std::string& tag) {
  return fhc::testing_cli::RunTool(Root(), tool, std::move(args), tag);
}

fs::path Capture(const std::string& rel, std::vector<std::string> extra = {},
                 const std::string& exercise = "elbow_flexion") {
  const fs::path dir = Root() / rel;
  std::vector<std::string> args = {"--exercise", exercise, "--pace",    "free",
                                   "-q",         "--out",  dir.string()};
  if (exercise == "elbow_flexion") args.insert(args.end(), {"-d", "2"});
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = Fhc("fhc-capture", args, "capture_" + dir.filename().string());
  EXPECT_EQ(r.code, 0) << r.err;
  return dir;
}

// The manifest `text` written as Root()/cohort/NAME (its relative paths start there).
fs::path Manifest(const std::string& name, const std::string& text) {
  const fs::path file = Root() / "cohort" / name;
  std::ofstream(file) << text;
  return file;
}

class ManifestCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(Root());
    fs::create_directories(Root() / "cohort");
    s1_ = Capture("cohort/s1", {"--set", "subject.id=P01"});
    s2_ = Capture("cohort/s2");
    // A plant fitted on the default excitation, as the README's fit step makes it.
    const fs::path exc = Root() / "exc.csv";
    ASSERT_EQ(Fhc("fhc-fit", {"excitation", "--out", exc.string(), "-q"}, "exc").code, 0);
    const fs::path exc_session = Capture("exc_session", {}, exc.string());
    plant_ = Root() / "cohort" / "rig1" / "plant.yaml";
    fs::create_directories(plant_.parent_path());
    const auto fit = Fhc("fhc-fit", {exc_session.string(), "--out", plant_.string(), "-q"}, "fit");
    ASSERT_EQ(fit.code, 0) << fit.err;
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }
  static inline fs::path s1_, s2_, plant_;
};

TEST_F(ManifestCli, ClosedReplayRunsEachRowOnItsPlantAsTheCommandLineWould) {
  const fs::path manifest = Manifest("cohort.csv",
                                     "# two sessions of the cohort\n"
                                     "session,subject,plant,tags\n"
                                     "s1,P01,rig1/plant.yaml,\"baseline;week 1\"\n"
                                     "s2,,,\n");
  const fs::path out = Root() / "from_manifest";
  auto r = Fhc(
      "fhc-replay",
      {"--manifest", manifest.string(), "-E", "1,3", "--mode", "closed", "-q", "-o", out.string()},
      "from_manifest");
  ASSERT_EQ(r.code, 0) << r.err;
  // The oracle: each session alone, s1 with the row's --plant.
  const fs::path one = Root() / "one", two = Root() / "two";
  ASSERT_EQ(Fhc("fhc-replay",
                {s1_.string(), "-E", "1,3", "--mode", "closed", "--plant", plant_.string(), "-q",
                 "-o", one.string()},
                "one")
                .code,
            0);
  ASSERT_EQ(Fhc("fhc-replay",
                {s2_.string(), "-E", "1,3", "--mode", "closed", "-q", "-o", two.string()}, "two")
                .code,
            0);
  const std::string a = Slurp(one / "summary.csv"), b = Slurp(two / "summary.csv");
  EXPECT_EQ(Slurp(out / "summary.csv"), a + b.substr(b.find('\n') + 1));
  EXPECT_THAT(Slurp(out / "s1-fuzzy-eps1mm" / "session.yaml"), HasSubstr("plant.yaml"));

  // The manifest's subject reaches the rows of a session recorded without one.
  const fs::path named = Manifest("named.csv", "session,subject\ns2,P02\n");
  r = Fhc("fhc-replay",
          {"--manifest", named.string(), "-E", "1", "-q", "-o", (Root() / "named").string()},
          "named");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<SummaryRow> rows = ReadSummaryCsv(Root() / "named" / "summary.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].subject_id, "P02");
}

// Two plant.yaml texts token for token, numbers within 1e-9 relative.
bool SamePlantText(const std::string& a, const std::string& b) {
  auto tokens = [](std::string text) {
    for (char& c : text) {
      if (c == '[' || c == ']' || c == ',' || c == '\n') c = ' ';
    }
    std::vector<std::string> out;
    std::stringstream in(text);
    for (std::string t; in >> t;) out.push_back(t);
    return out;
  };
  const std::vector<std::string> x = tokens(a), y = tokens(b);
  if (x.size() != y.size()) return false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] == y[i]) continue;
    char* end_x = nullptr;
    char* end_y = nullptr;
    const double u = std::strtod(x[i].c_str(), &end_x), v = std::strtod(y[i].c_str(), &end_y);
    if (*end_x != '\0' || *end_y != '\0' || !(std::abs(u - v) <= 1e-9 * std::abs(v))) {
      ADD_FAILURE() << x[i] << " vs " << y[i];
      return false;
    }
  }
  return true;
}

// fhc-fit --manifest: each row's session fitted into the plant its row names, the same file
// as fhc-fit SESSION --out; refusals before any fit.
TEST_F(ManifestCli, FitWritesEachRowsPlantAsTheCommandLineWould) {
  const fs::path rigs =
      Manifest("rigs.csv", "session,plant,tags\n../exc_session,rig1m/plant.yaml,\n");
  const auto r = Fhc("fhc-fit", {"--manifest", rigs.string(), "-q"}, "fit_manifest");
  ASSERT_EQ(r.code, 0) << r.err;
  // Equal but for the last bits of numbers: the fit's two Ceres threads sum Jacobian blocks
  // in the order they finish (two direct fits differ the same way).
  EXPECT_TRUE(SamePlantText(Slurp(Root() / "cohort" / "rig1m" / "plant.yaml"), Slurp(plant_)));
  EXPECT_THAT(r.out, HasSubstr("plant: " + (Root() / "cohort" / "rig1m" / "plant.yaml").string() +
                               " (session " + (Root() / "exc_session").string() + ")"));
  EXPECT_THAT(r.out, HasSubstr("verdict: accepted"));
  // Again without --force: the plant exists (73), nothing is fitted.
  const auto again = Fhc("fhc-fit", {"--manifest", rigs.string(), "-q"}, "fit_again");
  EXPECT_EQ(again.code, 73);
  EXPECT_THAT(again.err, HasSubstr("rig1m/plant.yaml exists (use --force to overwrite it)"));
  struct Refusal {
    std::string text;
    int code;
    std::string message;
  };
  for (const Refusal& k : {
           Refusal{"session,plant\n../exc_session,\n", 65, "rows.csv:2: no plant"},
           Refusal{"session,plant\n../exc_session,p.yaml\ns1,p.yaml\n", 65,
                   "rows.csv:3: plant " + (Root() / "cohort" / "p.yaml").string() +
                       " already has a session (line 2)"},
           Refusal{"session,plant,tags\ns1,p.yaml,validate\n", 65,
                   "has a held-out session but none to fit"},
       }) {
    const fs::path file = Manifest("rows.csv", k.text);
    const auto o = Fhc("fhc-fit", {"--manifest", file.string(), "-q"}, "fit_refused");
    EXPECT_EQ(o.code, k.code) << k.message;
    EXPECT_THAT(o.err, HasSubstr(k.message));
  }
  EXPECT_EQ(Fhc("fhc-fit", {"--manifest", rigs.string(), "--out", "x.yaml"}, "fit_out").code, 64);
  EXPECT_EQ(Fhc("fhc-fit", {s1_.string(), "--manifest", rigs.string()}, "fit_pos").code, 64);
}

TEST_F(ManifestCli, BadManifestsAreRefusedWithTheirLine) {
  const struct {
    std::string text;
    int code;
    std::string message;
  } cases[] = {
      {"session,subject\ns1,P09\n", 65, "recorded with subject 'P01' but the manifest says 'P09'"},
      {"sesion,subject\ns1,P01\n", 65, ":1: unknown column 'sesion' (did you mean 'session'?)"},
      {"session,subject\ns1,P01\ns2\n", 65, ":3: 1 fields, the header has 2"},
      {"session,subject\ns1,P 01\n", 65, ":2: subject 'P 01'"},
      {"session\ns1\nnope\n", 66, ":3: session "},
      {"session,plant\ns1,rig9/plant.yaml\n", 66, ":2: plant "},
      {"session\ns1\n./s1\n", 65, ":3: session "},
      {"subject\nP01\n", 65, ":1: no 'session' column"},
      {"session\n", 65, "no sessions listed"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const fs::path file = Manifest("bad" + std::to_string(i++) + ".csv", c.text);
    const auto r = Fhc(
        "fhc-replay",
        {"--manifest", file.string(), "-E", "1", "-q", "-o", (Root() / "bad_out").string()}, "bad");
    EXPECT_EQ(r.code, c.code) << c.text << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.text;
  }
  EXPECT_EQ(Fhc("fhc-replay",
                {"--manifest", (Root() / "missing.csv").string(), "-E", "1", "-o",
                 (Root() / "m").string()},
                "missing")
                .code,
            66);
  const auto both = Fhc("fhc-replay",
                        {s1_.string(), "--manifest", (Root() / "cohort" / "bad0.csv").string(),
                         "-E", "1", "-o", (Root() / "m").string()},
                        "both");
  EXPECT_EQ(both.code, 64);
  EXPECT_THAT(both.err, HasSubstr("not both"));
}

}  // namespace
