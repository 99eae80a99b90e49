// fhc-replay: replay recorded sessions with other tolerances ε (DESIGN §9).
// Everything lives in lib/replay (command.h); this main only dispatches.
#include <iostream>

#include "fhc/cli/run.h"
#include "fhc/replay/command.h"

int main(int argc, char** argv) {
  return fhc::cli::RunTool(fhc::replay::kReplayTool, [&] {
    return fhc::replay::RunReplay(argc, argv, std::cout, std::cerr);
  });
}
