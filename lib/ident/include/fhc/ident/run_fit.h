// fhc-fit's command line (apps/fhc-fit.cpp only dispatches here):
//   fhc-fit SESSION [--validate SESSION2] [--robot 1|2|both] [--method oe|ee]
//           [--fix PARAM=VALUE]... [--free PARAM]... --out plant.yaml
#pragma once

#include <string>
#include <vector>

#include "fhc/core/status.h"

namespace fhc::ident {

/// Parse, fit, print the table on stdout and progress on stderr, write plant.yaml.
ExitCode RunFit(const std::vector<std::string>& argv);
ExitCode RunFit(int argc, char** argv);

/// The --help text (also the README's source for the torque-scale paragraph).
std::string FitHelpText();

}  // namespace fhc::ident
