// The command-line conventions every tool shares (DESIGN §10, README "Command-line
// conventions"): one short-flag table, --help that says the same, typo suggestions, -v,
// and the man pages and completions generated from the same tables.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "fhc/cli/run.h"
#include "fhc/cli/short_flags.h"
#include "fhc/commands/commands.h"
#include "fhc/commands/docs.h"

namespace fhc::commands {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct Outcome {
  int code = 0;
  std::string out, err;
};

// One tool in-process as its main runs it (through cli::RunTool), stdout and stderr caught.
Outcome RunTool(CommandFunction command, std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::ostringstream out, err;
  Outcome r;
  testing::internal::CaptureStderr();
  r.code = cli::RunTool(args[0].substr(0, args[0].find(' ')), [&] {
    return command(static_cast<int>(args.size()), argv.data(), out, err);
  });
  r.err = testing::internal::GetCapturedStderr() + err.str();
  r.out = out.str();
  return r;
}

fs::path Scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("fhc_commands_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}

// Every option table of every tool: the tool's and each subcommand's.
std::vector<const cli::OptionTable*> AllTables() {
  std::vector<const cli::OptionTable*> tables;
  for (const ToolInfo& tool : Tools()) {
    tables.push_back(tool.table);
    for (const Subcommand& sub : tool.subcommands) {
      if (sub.table != nullptr) tables.push_back(sub.table);
    }
  }
  return tables;
}

TEST(ShortFlags, EveryToolsTableAgreesWithTheOneTable) {
  ASSERT_EQ(Tools().size(), 5u);
  for (const cli::OptionTable* table : AllTables()) {
    EXPECT_THAT(cli::ShortFlagViolations(table->specs()), testing::IsEmpty()) << table->tool();
  }
  // The table itself: one entry per letter and per long name.
  std::map<char, int> letters;
  std::map<std::string_view, int> names;
  for (const cli::ShortFlag& f : cli::kShortFlags) {
    EXPECT_EQ(++letters[f.letter], 1) << f.letter;
    EXPECT_EQ(++names[f.long_name], 1) << f.long_name;
  }
}

TEST(ShortFlags, ALetterAgainstTheTableIsCaught) {
  const cli::OptionSpec specs[] = {
      {"epsilon", 'e', cli::Arg::kRequired, "MM", "tolerance"},
      {"size", 'z', cli::Arg::kRequired, "WxH", "size"},
      {"out", 'o', cli::Arg::kRequired, "DIR", "output"},
  };
  const std::vector<std::string> v = cli::ShortFlagViolations(specs);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], "-e is --epsilon, but the short-flag table says -e is --exercise");
  EXPECT_THAT(v[1], HasSubstr("-z (--size) is not in the short-flag table"));
}

// What --help prints, read back: every "-X, --name" pair of every tool and subcommand is
// the table's, and every option of the table is listed.
TEST(ShortFlags, EachToolsHelpShowsTheTablesLetters) {
  const std::regex pair(R"(^  -(.), --([a-z-]+))");
  for (const ToolInfo& tool : Tools()) {
    std::vector<std::vector<std::string>> invocations = {{std::string(tool.name), "--help"}};
    for (const Subcommand& sub : tool.subcommands) {
      if (sub.table != nullptr)
        invocations.push_back({std::string(tool.name), std::string(sub.name), "--help"});
    }
    for (const std::vector<std::string>& args : invocations) {
      const Outcome r = RunTool(tool.run, args);
      ASSERT_EQ(r.code, 0) << args[1] << r.err;
      std::istringstream lines(r.out);
      std::string line;
      int pairs = 0;
      while (std::getline(lines, line)) {
        std::smatch m;
        if (!std::regex_search(line, m, pair)) continue;
        ++pairs;
        const cli::ShortFlag* f = cli::FindShortFlag(m[1].str()[0]);
        ASSERT_NE(f, nullptr) << tool.name << ": " << line;
        EXPECT_EQ(f->long_name, m[2].str()) << tool.name << ": " << line;
      }
      EXPECT_GE(pairs, 3) << "-h, -q, -v at least: " << r.out;
    }
  }
}

// README.md "Command-line conventions" shows exactly this table.
TEST(ShortFlags, TheReadmeShowsTheTable) {
  std::ifstream in(fs::path(FHC_SOURCE_DIR) / "README.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string readme = text.str();
  const std::size_t at = readme.find("## Command-line conventions");
  ASSERT_NE(at, std::string::npos);
  const std::string section = readme.substr(at, readme.find("\n## ", at + 1) - at);
  const std::regex row(R"(\| `-(.)` \| `--([a-z-]+)` \|)");
  std::map<char, std::string> shown;
  for (std::sregex_iterator it(section.begin(), section.end(), row), end; it != end; ++it) {
    shown[(*it)[1].str()[0]] = (*it)[2].str();
  }
  std::map<char, std::string> expected;
  for (const cli::ShortFlag& f : cli::kShortFlags) expected[f.letter] = std::string(f.long_name);
  EXPECT_EQ(shown, expected);
}

TEST(Typos, AnUnknownLongOptionNamesTheNearest) {
  const Outcome r = RunTool(RunReplay, {"fhc-replay", "--epsiln", "3"});
  EXPECT_EQ(r.code, 64);
  EXPECT_THAT(r.err, HasSubstr("fhc-replay: error: unknown option '--epsiln' (did you mean "
                               "'--epsilon'?)\nTry 'fhc-replay --help' for more information.\n"));
  const Outcome plot = RunTool(RunPlot, {"fhc-plot", "session", "s", "--ot", "x"});
  EXPECT_THAT(plot.err, HasSubstr("unknown option '--ot' (did you mean '--out'?)"));
  const Outcome far = RunTool(RunTune, {"fhc-tune", "--temperature", "3"});
  EXPECT_THAT(far.err, HasSubstr("unknown option '--temperature'\n"));
}

TEST(Typos, DomainUsageErrorsGetTheHelpHintToo) {
  // replay::ParseEpsilonList throws fhc::Error(kUsage), not a cli type.
  const Outcome r = RunTool(RunReplay, {"fhc-replay", "s", "--epsilon", "0", "--out", "x"});
  EXPECT_EQ(r.code, 64);
  EXPECT_THAT(r.err, HasSubstr("fhc-replay: error: --epsilon: the tolerance ε = 0 mm is outside "
                               "the plausible range [0.05, 50] mm\n"
                               "Try 'fhc-replay --help'"));
  // Out of the one ε range (coord::kEpsilonQuantity), with the same hint.
  const Outcome big = RunTool(RunReplay, {"fhc-replay", "s", "--epsilon", "200", "--out", "x"});
  EXPECT_EQ(big.code, 64);
  EXPECT_THAT(big.err, HasSubstr("fhc-replay: error: --epsilon: the tolerance ε = 200 mm is "
                                 "outside the plausible range [0.05, 50] mm"));
}

// Lengths and times on every command line take a unit as config values do; a bare number
// keeps its documented unit, and one that is implausible in it is refused with the
// spelling that would be plausible.
TEST(Units, EpsilonAndDurationOptionsTakeUnitsAndCatchUnitSlips) {
  for (const auto& [tool, command] : std::vector<std::pair<std::string, CommandFunction>>{
           {"fhc-capture", RunCapture}, {"fhc-replay", RunReplay}}) {
    SCOPED_TRACE(tool);
    std::vector<std::string> args = {tool, "--epsilon", "0.003", "--out", "x"};
    if (tool == "fhc-replay") args.insert(args.begin() + 1, "s");
    if (tool == "fhc-capture") args.insert(args.end(), {"--exercise", "elbow_flexion"});
    const Outcome slip = RunTool(command, args);
    EXPECT_EQ(slip.code, 64);
    EXPECT_THAT(slip.err,
                HasSubstr(tool + ": error: --epsilon: the tolerance ε = 0.003 mm is outside the "
                                 "plausible range [0.05, 50] mm; did you mean '0.003 m'? (a bare "
                                 "number is in mm)\n"));
  }
  const Outcome plot =
      RunTool(RunPlot, {"fhc-plot", "session", "s", "--epsilon", "80", "--out", "x"});
  EXPECT_EQ(plot.code, 64);
  EXPECT_THAT(plot.err, HasSubstr("--epsilon: the tolerance ε = 80 mm is outside the plausible "
                                  "range [0.05, 50] mm; did you mean '80 um'?"));
  const Outcome unit = RunTool(
      RunCapture, {"fhc-capture", "--exercise", "elbow_flexion", "--epsilon", "3 s", "--out", "x"});
  EXPECT_EQ(unit.code, 64);
  EXPECT_THAT(unit.err, HasSubstr("--epsilon: '3 s': unit 's' does not convert to m"));
  const Outcome dur = RunTool(RunCapture, {"fhc-capture", "--exercise", "elbow_flexion",
                                           "--duration", "2 mm", "--out", "x"});
  EXPECT_EQ(dur.code, 64);
  EXPECT_THAT(dur.err, HasSubstr("--duration: '2 mm': unit 'mm' does not convert to s"));
}

TEST(Units, CaptureRecordsTheSameEpsilonWhateverTheSpelling) {
  // "3", "3mm", "3 mm", "0.003 m" and "3000um" are one ε, to the bit, in the session.
  std::string first;
  for (const char* spelling : {"3", "3mm", "3 mm", "0.003 m", "3000um"}) {
    SCOPED_TRACE(spelling);
    const fs::path dir =
        fs::temp_directory_path() / ("fhc_units_" + std::to_string(getpid()) + "_" +
                                     std::to_string(std::hash<std::string>{}(spelling)));
    fs::remove_all(dir);
    const Outcome r =
        RunTool(RunCapture, {"fhc-capture", "--exercise", "elbow_flexion", "--duration", "50 ms",
                             "--pace", "free", "--epsilon", spelling, "--out", dir.string(), "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
    std::ifstream yaml(dir / "session.yaml");
    std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
    const std::smatch m = [&] {
      std::smatch match;
      std::regex_search(text, match, std::regex("\n +epsilon: ([^\n]+)\n"));
      return match;
    }();
    ASSERT_FALSE(m.empty()) << text;
    EXPECT_EQ(m[1].str(), "0.003");
    EXPECT_NE(text.find("duration: 0.05"), std::string::npos);
    fs::remove_all(dir);
  }
}

// -v: the resolved inputs (options given and defaults) and step timings on stderr, and
// nothing of it without -v.
TEST(Verbose, ShowsResolvedInputsAndStepTimesOnStderr) {
  const fs::path csv = Scratch("excitation.csv");
  const Outcome fit = RunTool(RunFit, {"fhc-fit", "excitation", "--out", csv.string(), "-v"});
  ASSERT_EQ(fit.code, 0) << fit.err;
  EXPECT_THAT(fit.err, HasSubstr("fhc-fit: --out = " + csv.string() + "\n"));
  EXPECT_THAT(fit.err, HasSubstr("fhc-fit: --duration = 20 (default)\n"));
  EXPECT_THAT(fit.err, testing::ContainsRegex("fhc-fit: step excitation: [0-9.]+ s\n"));
  EXPECT_THAT(fit.err, testing::ContainsRegex("fhc-fit: total: [0-9.]+ s\n"));

  const std::string prefix = Scratch("coordinator").string();
  const Outcome tune = RunTool(RunTune, {"fhc-tune", "export", "control", "--out", prefix, "-v"});
  ASSERT_EQ(tune.code, 0) << tune.err;
  EXPECT_THAT(tune.err, HasSubstr("fhc-tune: argument: control\n"));
  EXPECT_THAT(tune.err, HasSubstr("fhc-tune: --format = fll (default)\n"));
  EXPECT_THAT(tune.err, testing::ContainsRegex("fhc-tune: step export: [0-9.]+ s"));
  EXPECT_THAT(tune.out, HasSubstr(prefix + "_engaged.fll\n"));

  const Outcome plot = RunTool(RunPlot, {"fhc-plot", "mf", "--out", Scratch("mf").string(),
                                         "--format", "svg", "--size", "1000x700", "-v"});
  ASSERT_EQ(plot.code, 0) << plot.err;
  EXPECT_THAT(plot.err, HasSubstr("fhc-plot: command: fhc-plot mf\n"));
  EXPECT_THAT(plot.err, HasSubstr("fhc-plot: --format = svg\n"));
  EXPECT_THAT(plot.err, testing::ContainsRegex("fhc-plot: step render: [0-9.]+ s"));

  const Outcome quiet = RunTool(RunTune, {"fhc-tune", "export", "control", "--out", prefix});
  EXPECT_EQ(quiet.err, "");
}

TEST(Verbose, CaptureAndReplayShowTheirInputsAndSteps) {
  const fs::path session = Scratch("session");
  const Outcome capture =
      RunTool(RunCapture, {"fhc-capture", "-e", "elbow_flexion", "-d", "0.5", "--pace", "free",
                           "-o", session.string(), "-q", "-v"});
  ASSERT_EQ(capture.code, 0) << capture.err;
  EXPECT_THAT(capture.err, HasSubstr("fhc-capture: --exercise = elbow_flexion\n"));
  EXPECT_THAT(capture.err, HasSubstr("fhc-capture: --rig = configs/rig/sim.yaml (default)\n"));
  EXPECT_THAT(capture.err, testing::ContainsRegex("fhc-capture: step capture: [0-9.]+ s"));
  EXPECT_THAT(capture.err, HasSubstr("fhc-capture: session: " + session.string()));
  EXPECT_EQ(capture.out, "") << "-q";

  const Outcome replay = RunTool(RunReplay, {"fhc-replay", session.string(), "-E", "1,2", "-o",
                                             Scratch("replay").string(), "-q", "-v"});
  ASSERT_EQ(replay.code, 0) << replay.err;
  EXPECT_THAT(replay.err, HasSubstr("fhc-replay: argument: " + session.string() + "\n"));
  EXPECT_THAT(replay.err, HasSubstr("fhc-replay: --epsilon = 1,2\n"));
  EXPECT_THAT(replay.err, HasSubstr("fhc-replay: --mode = signal (default)\n"));
  EXPECT_THAT(replay.err, HasSubstr("fhc-replay: ε [mm]: 1, 2\n"));
  EXPECT_THAT(replay.err, HasSubstr("fhc-replay: runs: 2\n"));
  EXPECT_THAT(replay.err, testing::ContainsRegex("fhc-replay: step sweep: [0-9.]+ s"));
}

TEST(Docs, ManPagesHaveTheSectionsAndEveryOption) {
  for (const ToolInfo& tool : Tools()) {
    const std::string man = ManPage(tool);
    for (const char* section : {".SH NAME", ".SH SYNOPSIS", ".SH DESCRIPTION", ".SH OPTIONS",
                                ".SH EXIT STATUS", ".SH SEE ALSO"}) {
      EXPECT_THAT(man, HasSubstr(section)) << tool.name;
    }
    for (const cli::OptionSpec& s : tool.table->specs()) {
      std::string name = "\\-\\-";
      for (char c : s.long_name) name += c == '-' ? std::string("\\-") : std::string(1, c);
      EXPECT_THAT(man, HasSubstr(name)) << tool.name;
    }
  }
  EXPECT_THAT(ManPage(Info(Tool::kReplay)),
              HasSubstr("\\fB\\-E\\fR, \\fB\\-\\-epsilon\\fR \\fILIST\\fR"));
  EXPECT_THAT(ManPage(Info(Tool::kPlot)), HasSubstr(".SS \"Options of fhc\\-plot paper\""));
}

TEST(Docs, CompletionsOfferEveryOptionAndTheSubcommands) {
  const std::string replay = BashCompletion(Info(Tool::kReplay));
  EXPECT_THAT(replay, HasSubstr("--epsilon -E"));
  EXPECT_THAT(replay, HasSubstr("complete -o filenames -o bashdefault -F _fhc_replay fhc-replay"));
  EXPECT_THAT(
      BashCompletion(Info(Tool::kPlot)),
      HasSubstr("subs=\"paper session mf sweep cohort fit arm export report cohort-report\""));
  EXPECT_THAT(BashCompletion(Info(Tool::kTune)), HasSubstr("subs=\"export eval import bound\""));
  EXPECT_THAT(BashCompletion(Info(Tool::kCapture)), Not(HasSubstr("subs=")));
}

}  // namespace
}  // namespace fhc::commands
