// fhc-plot: everything lives in lib/commands (commands.h); this main only dispatches.
#include "fhc/commands/commands.h"

int main(int argc, char** argv) {
  return fhc::commands::Main(fhc::commands::Tool::kPlot, argc, argv);
}
