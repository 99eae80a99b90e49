// fhc/core/suggest.h and split.h: the typo suggestions of config validation and the
// command line, and comma-separated option lists.
#include "fhc/core/suggest.h"

#include <gtest/gtest.h>

#include <string_view>

#include "fhc/core/split.h"
#include "fhc/core/status.h"

namespace fhc {
namespace {

TEST(Suggest, EditDistanceCountsTranspositionsAsOneEdit) {
  EXPECT_EQ(EditDistance("gear_ratio", "gear_ratio"), 0u);
  EXPECT_EQ(EditDistance("gear_ratoi", "gear_ratio"), 1u);
  EXPECT_EQ(EditDistance("", "abc"), 3u);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
}

TEST(Suggest, NamesTheNearestWhenATypoAwayElseListsAll) {
  constexpr std::string_view kNames[] = {"epsilon", "epsilon-range", "mode", "out"};
  EXPECT_EQ(Nearest("epsiln", kNames), "epsilon");
  EXPECT_EQ(SuggestNearest("epsiln", kNames), " (did you mean 'epsilon'?)");
  EXPECT_EQ(Nearest("coordinator", kNames), "");
  EXPECT_EQ(SuggestNearest("coordinator", kNames), " (valid: epsilon, epsilon-range, mode, out)");
  EXPECT_EQ(SuggestNearest("x", std::span<const std::string_view>()), "");
}

TEST(SplitList, SplitsTrimsAndRejectsEmptyItemsAsUsageErrors) {
  EXPECT_EQ(SplitList("1, 2,3", "epsilon"), (std::vector<std::string>{"1", "2", "3"}));
  try {
    SplitList("1,,3", "epsilon");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUsage);
    EXPECT_EQ(std::string(e.what()), "--epsilon: empty item in list '1,,3'");
  }
}

}  // namespace
}  // namespace fhc
