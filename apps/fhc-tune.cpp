// fhc-tune: shape the fuzzy coordinator's membership functions for a rig (DESIGN §9).
// Everything lives in lib/tune (command.h); this main only dispatches.
#include <iostream>

#include "fhc/cli/run.h"
#include "fhc/tune/command.h"

int main(int argc, char** argv) {
  return fhc::cli::RunTool(fhc::tune::kTuneTool,
                           [&] { return fhc::tune::RunTune(argc, argv, std::cout, std::cerr); });
}
