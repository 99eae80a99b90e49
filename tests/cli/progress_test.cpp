#include "fhc/cli/progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace fhc::cli {
namespace {

// Plain mode (what a log file or CI sees) prints one line per 10% step, never repeats a
// step, and always ends with 100%.
TEST(ProgressBar, PlainModePrintsEachDecileOnce) {
  testing::internal::CaptureStderr();
  {
    ProgressBar bar("work", 1000, ProgressBar::Mode::kPlain);
    for (int i = 0; i <= 1000; ++i) bar.Update(static_cast<std::uint64_t>(i));
  }
  const std::string out = testing::internal::GetCapturedStderr();
  int lines = 0;
  for (char c : out) lines += c == '\n';
  EXPECT_EQ(lines, 11) << out;  // 0%, 10%, ..., 100%
  EXPECT_NE(out.find("work: 100%"), std::string::npos) << out;
}

TEST(ProgressBar, SilentModePrintsNothing) {
  testing::internal::CaptureStderr();
  {
    ProgressBar bar("work", 10, ProgressBar::Mode::kSilent);
    bar.Update(5);
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST(ProgressBar, TerminalModeRedrawsOneLine) {
  testing::internal::CaptureStderr();
  {
    ProgressBar bar("fit", 4, ProgressBar::Mode::kTerminal);
    bar.SetStatus("iter 3");
    bar.Update(2);
  }
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_NE(out.find("\rfit ["), std::string::npos);
  EXPECT_NE(out.find("100%"), std::string::npos);
  EXPECT_NE(out.find("iter 3"), std::string::npos);
  EXPECT_EQ(out.back(), '\n');
}

}  // namespace
}  // namespace fhc::cli
