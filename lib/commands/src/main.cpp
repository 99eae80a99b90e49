// The one main of every tool, apart from the registry (tools.cpp) so that an app that calls
// it links only its own command.
#include <iostream>

#include "fhc/cli/run.h"
#include "fhc/commands/commands.h"

namespace fhc::commands {

int Main(std::string_view name, CommandFunction run, int argc, char** argv) {
  return cli::RunTool(name, [&] { return run(argc, argv, std::cout, std::cerr); });
}

}  // namespace fhc::commands
