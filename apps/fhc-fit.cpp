// fhc-fit: Ceres identification of each robot's dynamics from an excitation session
// (DESIGN §9). Everything lives in lib/ident (run_fit.h); this main only dispatches.
#include "fhc/cli/run.h"
#include "fhc/ident/run_fit.h"

int main(int argc, char** argv) {
  return fhc::cli::RunTool("fhc-fit", [&] { return fhc::ident::RunFit(argc, argv); });
}
