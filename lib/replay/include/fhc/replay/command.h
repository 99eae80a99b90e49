// fhc-replay's library side: the option table, the parsing of ε lists and ranges, and the
// dispatch to RunSweep (apps/fhc-replay.cpp only calls RunReplay).
#pragma once

#include <iosfwd>
#include <string_view>

#include "fhc/cli/options.h"
#include "fhc/core/status.h"

namespace fhc::replay {

inline constexpr std::string_view kReplayTool = "fhc-replay";

/// The option table (its --help text is the tool's manual).
const cli::OptionTable& ReplayOptions();

/// Parse argv, run the sweep, print the table on `out`, notes and progress on `err`.
/// Returns kOk; throws fhc::Error (usage 64, bad data 65, missing input 66, cannot create
/// 73, I/O 74, config 78) for cli::RunTool to report.
ExitCode RunReplay(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace fhc::replay
