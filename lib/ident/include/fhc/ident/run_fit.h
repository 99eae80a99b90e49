// fhc-fit's command line (apps/fhc-fit.cpp only dispatches here):
//   fhc-fit SESSION [--validate SESSION2] [--robot 1|2|both] [--method oe|ee]
//           [--fix PARAM=VALUE]... [--free PARAM]... --out plant.yaml
//   fhc-fit excitation [--rig FILE] [--duration S] --out FILE.csv
#pragma once

#include <string>
#include <vector>

#include "fhc/core/status.h"
#include "fhc/model/rig.h"
#include "fhc/session/session.h"

namespace fhc::ident {

/// The rig a session ran on, from the resolved capture config in its session.yaml (the
/// `sim` and `loop` sections through rig's own bindings): structure and fixed parameters
/// for the fit, and on the sim backend the truth for the table. Sessions without a config
/// get model::DefaultRigParams() (from_config false), and no truth.
struct SessionRig {
  model::RigParams rig;
  bool from_config = false;
  bool simulated = false;  ///< backend sim: rig is the truth the session ran on
};
/// Throws fhc::Error(kDataError) naming session.yaml when its config is malformed.
SessionRig ReadSessionRig(const session::Session& session);

/// `fhc-fit excitation`: write the excitation as a cuff-trajectory CSV for fhc-capture.
ExitCode RunExcitation(const std::vector<std::string>& argv);

/// Parse, fit, print the table on stdout and progress on stderr, write plant.yaml.
ExitCode RunFit(const std::vector<std::string>& argv);
ExitCode RunFit(int argc, char** argv);

/// The --help text (also the README's source for the torque-scale paragraph).
std::string FitHelpText();

}  // namespace fhc::ident
