// The one place that turns errors into exit codes, so every apps/*.cpp main stays thin:
//
//   int main(int argc, char** argv) {
//     return fhc::cli::RunTool("fhc-replay", [&] { return fhc::replay::RunReplay(argc, argv); });
//   }
//
// fhc::Error prints "tool: error: message" and exits with its code; any other exception is a
// bug (EX_SOFTWARE) and says so.
#pragma once

#include <functional>
#include <string_view>

#include "fhc/core/status.h"

namespace fhc::cli {

int RunTool(std::string_view tool, const std::function<ExitCode()>& body) noexcept;

}  // namespace fhc::cli
