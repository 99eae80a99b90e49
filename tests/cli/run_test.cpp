#include "fhc/cli/run.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "fhc/cli/options.h"

namespace fhc::cli {
namespace {

TEST(RunTool, MapsErrorsToTheirExitCodesAndMessages) {
  testing::internal::CaptureStderr();
  EXPECT_EQ(RunTool("fhc-x", [] { return ExitCode::kOk; }), 0);
  EXPECT_EQ(RunTool("fhc-x", []() -> ExitCode { throw Error(ExitCode::kConfig, "bad key"); }), 78);
  EXPECT_EQ(RunTool("fhc-x", []() -> ExitCode { throw UsageError("no --out"); }), 64);
  EXPECT_EQ(RunTool("fhc-x", []() -> ExitCode { throw std::logic_error("oops"); }), 70);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("fhc-x: error: bad key\n"), std::string::npos) << err;
  EXPECT_NE(err.find("fhc-x: error: no --out\nTry 'fhc-x --help'"), std::string::npos) << err;
  EXPECT_NE(err.find("internal error: oops"), std::string::npos) << err;
}

TEST(RunTool, AnyUsageErrorGetsTheHelpHint) {
  // Domain libraries throw fhc::Error(kUsage, ...), not cli::UsageError: same message.
  testing::internal::CaptureStderr();
  EXPECT_EQ(RunTool("fhc-x", []() -> ExitCode { throw Error(ExitCode::kUsage, "bad ε"); }), 64);
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            "fhc-x: error: bad ε\nTry 'fhc-x --help' for more information.\n");
}

}  // namespace
}  // namespace fhc::cli
