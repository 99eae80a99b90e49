// fhc-tune's command line in-process, for the tests of tests/commands (its subcommands
// bound, export, eval and import are its first argument).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "fhc/commands/commands.h"
#include "run_command.h"

namespace fhc::commands {

using Outcome = testing::CliOutcome;
using testing::ReadAll;

/// fhc-tune ARGS...: its exit code (or its fhc::Error's code and text), stdout and stderr.
inline Outcome RunCli(std::vector<std::string> args) {
  return testing::RunCommand(RunTune, "fhc-tune", std::move(args));
}

}  // namespace fhc::commands
