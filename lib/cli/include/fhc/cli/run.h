// The one place that turns errors into exit codes, so every apps/*.cpp main stays thin:
//
//   int main(int argc, char** argv) {
//     return fhc::cli::RunTool(fhc::replay::kReplayTool, [&] {
//       return fhc::replay::RunReplay(argc, argv, std::cout, std::cerr);
//     });
//   }
//
// The body's ExitCode becomes the exit status. fhc::Error prints "tool: error: message" (plus
// a --help hint for kUsage) and exits with its code; std::bad_alloc prints "out of memory";
// any other exception is a bug (EX_SOFTWARE) and says so.
#pragma once

#include <functional>
#include <string_view>

#include "fhc/core/status.h"

namespace fhc::cli {

int RunTool(std::string_view tool, const std::function<ExitCode()>& body) noexcept;

}  // namespace fhc::cli
