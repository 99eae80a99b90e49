// fhc-tune's command line: `fhc-tune [options]` tunes, `fhc-tune export CONFIG
// --format fll|fis` exports the coordinator of a control/coordinator file. apps/fhc-tune.cpp
// only dispatches here, so the whole command is testable in-process.
#pragma once

#include <iosfwd>

#include "fhc/core/status.h"

namespace fhc::tune {

inline constexpr const char* kTuneTool = "fhc-tune";

/// Runs the command; throws fhc::Error (printed by cli::RunTool) on failure.
ExitCode RunTune(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace fhc::tune
