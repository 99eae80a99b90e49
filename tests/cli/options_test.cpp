#include "fhc/cli/options.h"

#include <gtest/gtest.h>

namespace fhc::cli {
namespace {

constexpr OptionSpec kSpecs[] = {
    {"epsilon", 'e', Arg::kRequired, "MM", "coordination tolerance ε in mm", "3"},
    {"out", 'o', Arg::kRequired, "DIR", "output directory"},
    {"set", 0, Arg::kRequired, "KEY=VALUE", "override a config value", "", true},
    {"force", 0, Arg::kNone, "", "overwrite an existing session"},
    {"jobs", 'j', Arg::kOptional, "N", "parallel jobs"},
};

OptionTable Table() {
  return OptionTable("fhc-test", "[options] SESSION...", "A tool used by the tests.", kSpecs);
}

TEST(OptionTable, ParsesLongShortAttachedAndPositionalsInAnyOrder) {
  const ParsedArgs a =
      Table().Parse({"fhc-test", "s1", "--epsilon", "2.5", "-oout", "--set", "a.b=1", "s2",
                     "--set=c=2", "--force", "-j4", "--", "--literal"});
  EXPECT_DOUBLE_EQ(*a.GetDouble("epsilon"), 2.5);
  EXPECT_EQ(*a.Get("out"), "out");
  EXPECT_EQ(a.GetAll("set"), (std::vector<std::string>{"a.b=1", "c=2"}));
  EXPECT_TRUE(a.Has("force"));
  EXPECT_EQ(*a.GetInt("jobs"), 4);
  EXPECT_EQ(a.positionals(), (std::vector<std::string>{"s1", "s2", "--literal"}));
  EXPECT_FALSE(a.help());
}

TEST(OptionTable, CommonOptionsAreAlwaysThere) {
  const ParsedArgs a = Table().Parse({"fhc-test", "-h", "-q", "--verbose", "--version"});
  EXPECT_TRUE(a.help());
  EXPECT_TRUE(a.quiet());
  EXPECT_TRUE(a.verbose());
  EXPECT_TRUE(a.version());
}

TEST(OptionTable, RejectsBadArgvWithUsageErrorsThatNameTheCulprit) {
  struct Case {
    std::vector<std::string> argv;
    std::string expected_fragment;
  };
  const std::vector<Case> cases = {
      {{"fhc-test", "--nope"}, "--nope"},
      {{"fhc-test", "-x"}, "-x"},
      {{"fhc-test", "--epsilon"}, "--epsilon"},
      {{"fhc-test", "-e"}, "-e"},
      {{"fhc-test", "--epsilon", "1", "--epsilon", "2"}, "more than once"},
      {{"fhc-test", "--force=yes"}, "--force"},
  };
  for (const Case& c : cases) {
    try {
      Table().Parse(c.argv);
      ADD_FAILURE() << "no error for " << c.argv.back();
    } catch (const UsageError& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage);
      EXPECT_NE(std::string(e.what()).find(c.expected_fragment), std::string::npos)
          << "message '" << e.what() << "' should mention " << c.expected_fragment;
    }
  }
}

TEST(OptionTable, TypedGettersRejectGarbage) {
  const ParsedArgs a = Table().Parse({"fhc-test", "--epsilon", "3mm", "-j", "x"});
  EXPECT_THROW(a.GetDouble("epsilon"), UsageError);
  const ParsedArgs b = Table().Parse({"fhc-test", "--epsilon", "nan", "--jobs=2.5"});
  EXPECT_THROW(b.GetDouble("epsilon"), UsageError);
  EXPECT_THROW(b.GetInt("jobs"), UsageError);
  EXPECT_FALSE(b.GetDouble("out").has_value());
}

TEST(OptionTable, ParseCanRunRepeatedly) {
  // getopt keeps global state; a second parse must not inherit the first's position.
  for (int i = 0; i < 3; ++i) {
    const ParsedArgs a = Table().Parse({"fhc-test", "--out", "d", "p"});
    EXPECT_EQ(*a.Get("out"), "d");
    EXPECT_EQ(a.positionals().size(), 1u);
  }
}

TEST(OptionTable, HelpListsEveryOptionWithArgumentAndDefault) {
  const OptionTable table = Table();
  const std::string help = table.HelpText(80);
  EXPECT_NE(help.find("Usage: fhc-test [options] SESSION..."), std::string::npos);
  for (const OptionSpec& s : table.specs()) {
    EXPECT_NE(help.find("--" + std::string(s.long_name)), std::string::npos) << s.long_name;
  }
  EXPECT_NE(help.find("-e, --epsilon MM"), std::string::npos);
  EXPECT_NE(help.find("(default: 3)"), std::string::npos);
  EXPECT_NE(help.find("--jobs[=N]"), std::string::npos);
  EXPECT_NE(help.find("[repeatable]"), std::string::npos);
  // No line is wider than asked (counting UTF-8 code points).
  std::size_t start = 0;
  while (start < help.size()) {
    std::size_t end = help.find('\n', start);
    if (end == std::string::npos) end = help.size();
    std::size_t width = 0;
    for (std::size_t i = start; i < end; ++i)
      width += (static_cast<unsigned char>(help[i]) & 0xC0) != 0x80;
    EXPECT_LE(width, 80u) << help.substr(start, end - start);
    start = end + 1;
  }
}

TEST(OptionTable, AnUnknownLongOptionNamesTheNearestWhenATypoAway) {
  auto message = [](std::vector<std::string> argv) {
    try {
      Table().Parse(argv);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({"fhc-test", "--epsiln", "3"}),
            "unknown option '--epsiln' (did you mean '--epsilon'?)");
  EXPECT_EQ(message({"fhc-test", "--froce"}), "unknown option '--froce' (did you mean '--force'?)");
  EXPECT_EQ(message({"fhc-test", "--verbsoe"}),
            "unknown option '--verbsoe' (did you mean '--verbose'?)");
  EXPECT_EQ(message({"fhc-test", "--coordinator", "x"}), "unknown option '--coordinator'");
  EXPECT_EQ(message({"fhc-test", "-x"}), "unknown option '-x'");
}

TEST(SplitList, SplitsAndRejectsEmptyItems) {
  EXPECT_EQ(SplitList("1, 2,3", "epsilon"), (std::vector<std::string>{"1", "2", "3"}));
  EXPECT_THROW(SplitList("1,,3", "epsilon"), UsageError);
  EXPECT_THROW(SplitList("", "epsilon"), UsageError);
}

}  // namespace
}  // namespace fhc::cli
