// fhc-plot: figures from sessions, sweeps and configs (DESIGN §9). Everything lives in
// lib/plot (plot_command.h); this main only dispatches.
#include <iostream>

#include "fhc/cli/run.h"
#include "fhc/plot/plot_command.h"

int main(int argc, char** argv) {
  return fhc::cli::RunTool(fhc::plot::kPlotTool,
                           [&] { return fhc::plot::RunPlot(argc, argv, std::cout, std::cerr); });
}
