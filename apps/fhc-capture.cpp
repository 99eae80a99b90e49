// fhc-capture: run an exercise on the rig (simulated by default) and record a session.
// Everything but parsing and printing lives in lib/rig (capture.h).
#include <iostream>
#include <memory>

#include "fhc/cli/options.h"
#include "fhc/cli/progress.h"
#include "fhc/cli/run.h"
#include "fhc/rig/capture.h"

namespace {

constexpr const char* kTool = "fhc-capture";

const fhc::cli::OptionSpec kOptions[] = {
    {"exercise", 'e', fhc::cli::Arg::kRequired, "NAME|FILE",
     "exercise: a shipped name (elbow_flexion, shoulder_sweep, combined_reach), an exercise "
     ".yaml, or a taught trajectory .csv"},
    {"rig", 0, fhc::cli::Arg::kRequired, "FILE", "rig config", "configs/rig/sim.yaml"},
    {"control", 0, fhc::cli::Arg::kRequired, "FILE", "controller config", "configs/control.yaml"},
    {"coordinator", 'c', fhc::cli::Arg::kRequired, "TYPE",
     "none | crisp (Table 1) | fuzzy (Table 2): sets control.coordinator.type"},
    {"epsilon", 0, fhc::cli::Arg::kRequired, "MM",
     "coordination tolerance ε in mm: sets control.coordinator.epsilon"},
    {"duration", 'd', fhc::cli::Arg::kRequired, "S",
     "run this many seconds: sets exercise.duration"},
    {"pace", 0, fhc::cli::Arg::kRequired, "MODE",
     "realtime (absolute deadlines) | free (as fast as possible, sim only): sets loop.pace"},
    {"set", 's', fhc::cli::Arg::kRequired, "KEY=VALUE",
     "override any config value, e.g. --set safety.twist_limit=20mm (repeatable)", "", true},
    {"teach", 0, fhc::cli::Arg::kNone, "",
     "teach-in: record the cuffs with the drives at 0 V and write DIR/trajectory.csv"},
    {"out", 'o', fhc::cli::Arg::kRequired, "DIR", "session directory to create"},
    {"force", 'f', fhc::cli::Arg::kNone, "", "replace an existing session in DIR"},
    {"print-config", 0, fhc::cli::Arg::kNone, "",
     "print the resolved config (files + overrides) with units and ranges, and exit"},
};

constexpr const char* kEpilog =
    "Exit status: 0 complete, 3 safety stop, 130 interrupted (SIGINT/SIGTERM), 64 usage, "
    "65 bad data, 66 missing input, 69 device or library missing, 73 cannot create the "
    "session, 74 I/O error, 78 bad config.";

fhc::ExitCode Main(int argc, char** argv) {
  const fhc::cli::OptionTable table(
      kTool, "--exercise NAME|FILE --out DIR [options]",
      "Run a rehabilitation exercise on the two-robot rig (the simulated rig unless the rig "
      "config names a DAQ backend) and record a session: session.yaml and samples.csv.",
      kOptions, kEpilog);
  const fhc::cli::ParsedArgs args = table.Parse(argc, argv);
  if (args.help()) {
    std::cout << table.HelpText();
    return fhc::ExitCode::kOk;
  }
  if (args.version()) {
    std::cout << fhc::cli::VersionText(kTool) << "\n";
    return fhc::ExitCode::kOk;
  }
  if (!args.positionals().empty()) {
    throw fhc::cli::UsageError("unexpected argument '" + args.positionals().front() + "'");
  }
  fhc::rig::CaptureRequest request;
  request.sources.exercise = args.GetOr("exercise", "");
  request.sources.rig_file = args.GetOr("rig", "");
  request.sources.control_file = args.GetOr("control", "");
  request.sources.overrides = args.GetAll("set");
  request.coordinator = args.Get("coordinator");
  request.epsilon_mm = args.GetDouble("epsilon");
  request.duration = args.GetDouble("duration");
  request.pace = args.Get("pace");
  request.teach = args.Has("teach");
  request.out = args.GetOr("out", "");
  request.force = args.Has("force");
  if (args.Has("print-config")) {
    std::cout << fhc::rig::ResolvedConfigText(request);
    return fhc::ExitCode::kOk;
  }

  std::unique_ptr<fhc::cli::ProgressBar> bar;
  fhc::rig::CaptureHooks hooks;
  hooks.note = [](std::string_view note) { fhc::cli::PrintWarning(kTool, note); };
  if (!args.quiet()) {
    hooks.progress = [&bar](long done, long total) {
      if (!bar)
        bar = std::make_unique<fhc::cli::ProgressBar>("capture", static_cast<std::uint64_t>(total));
      bar->Update(static_cast<std::uint64_t>(done));
    };
  }
  const fhc::rig::CaptureResult result = fhc::rig::RunCapture(request, hooks);
  if (bar) bar->Finish();
  if (!args.quiet()) std::cout << fhc::rig::FormatCaptureSummary(result);
  return result.exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  return fhc::cli::RunTool(kTool, [&] { return Main(argc, argv); });
}
