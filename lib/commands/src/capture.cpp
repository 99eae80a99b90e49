// fhc-capture: run an exercise on the rig (simulated by default) and record a session.
// Everything but parsing and printing lives in lib/rig (capture.h).
#include "fhc/rig/capture.h"

#include <memory>
#include <ostream>

#include "common.h"
#include "fhc/cli/progress.h"
#include "fhc/commands/commands.h"
#include "fhc/coord/params.h"
#include "fhc/experiment/exercise.h"
#include "fhc/session/compressed_samples.h"

namespace fhc::commands {
namespace {

constexpr const char* kTool = "fhc-capture";

const cli::OptionSpec kOptions[] = {
    {"exercise", 'e', cli::Arg::kRequired, "NAME|FILE",
     "exercise: a shipped name (elbow_flexion, shoulder_sweep, combined_reach), an exercise "
     ".yaml, or a taught trajectory .csv"},
    {"rig", 0, cli::Arg::kRequired, "FILE", "rig config", "configs/rig/sim.yaml"},
    {"control", 0, cli::Arg::kRequired, "FILE", "controller config", "configs/control.yaml"},
    {"coordinator", 'c', cli::Arg::kRequired, "TYPE",
     "none | crisp (Table 1) | fuzzy (Table 2) | predictive (fhc's, README): sets\n"
     "control.coordinator.type"},
    {"epsilon", 'E', cli::Arg::kRequired, "MM",
     "coordination tolerance ε, a bare number in mm (or 3mm, 0.003m): sets "
     "control.coordinator.epsilon"},
    {"duration", 'd', cli::Arg::kRequired, "S",
     "run this long, a bare number in s (or 500ms, 2min): sets exercise.duration"},
    {"pace", 0, cli::Arg::kRequired, "MODE",
     "realtime (absolute deadlines) | free (as fast as possible, sim only): sets loop.pace"},
    {"set", 's', cli::Arg::kRequired, "KEY=VALUE",
     "override any config value, e.g. --set safety.twist_limit=20mm (repeatable)", "", true},
    {"teach", 0, cli::Arg::kNone, "",
     "teach-in: record the cuffs with the drives at 0 V and write DIR/trajectory.csv"},
    {"out", 'o', cli::Arg::kRequired, "DIR", "session directory to create"},
    {"force", 'f', cli::Arg::kNone, "", "replace an existing session in DIR"},
    {"compress", 0, cli::Arg::kNone, "",
     "store the samples gzip-compressed (samples.csv.gz, compressed once the session is "
     "closed; every fhc tool reads it)"},
    {"print-config", 0, cli::Arg::kNone, "",
     "print the resolved config (files + overrides) with units and ranges, and exit"},
};

constexpr const char* kEpilog =
    "Exit status: 0 complete, 3 safety stop, 130 interrupted (by any stop signal: SIGINT, "
    "SIGTERM, SIGHUP, SIGQUIT, SIGXFSZ, SIGUSR1, ...; session.yaml names it), 64 usage, "
    "65 bad data, 66 missing input, 69 device or library missing, 73 cannot create the "
    "session (or another run holds DIR), 74 I/O error (the session is closed with status "
    "io_error), 78 bad config.";

}  // namespace

const cli::OptionTable& CaptureOptions() {
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      kTool, "--exercise NAME|FILE --out DIR [options]",
      "Run a rehabilitation exercise on the two-robot rig (the simulated rig unless the rig "
      "config names a DAQ backend) and record a session: session.yaml and samples.csv.",
      kOptions, kEpilog));
  return table;
}

ExitCode RunCapture(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = CaptureOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  detail::RejectPositionals(args);
  rig::CaptureRequest request;
  request.sources.exercise = args.GetOr("exercise", "");
  request.sources.rig_file = args.GetOr("rig", "");
  request.sources.control_file = args.GetOr("control", "");
  request.sources.overrides = args.GetAll("set");
  request.coordinator = args.Get("coordinator");
  request.epsilon = args.GetQuantity("epsilon", coord::kEpsilonQuantity);
  request.duration = args.GetQuantity("duration", experiment::kDurationQuantity);
  request.pace = args.Get("pace");
  request.teach = args.Has("teach");
  request.out = args.GetOr("out", "");
  request.force = args.Has("force");
  detail::Verbose verbose(table, args, err);
  if (args.Has("print-config")) {
    out << rig::ResolvedConfigText(request);
    return ExitCode::kOk;
  }

  std::unique_ptr<cli::ProgressBar> bar;
  rig::CaptureHooks hooks;
  hooks.note = [&err](std::string_view note) { err << kTool << ": warning: " << note << '\n'; };
  if (!args.quiet()) {
    hooks.progress = [&bar](long done, long total) {
      if (!bar)
        bar = std::make_unique<cli::ProgressBar>("capture", static_cast<std::uint64_t>(total));
      bar->Update(static_cast<std::uint64_t>(done));
    };
    // From the capture's monitor thread, about once per second; err is not written by the
    // capture thread meanwhile (notes come before the loop starts).
    hooks.realtime_progress = [&err](const rig::RealtimeProgress& p) {
      err << kTool << ": " << rig::FormatRealtimeProgress(p) << std::endl;
    };
  }
  const rig::CaptureResult result =
      verbose.Step("capture", [&] { return rig::RunCapture(request, hooks); });
  if (bar) bar->Finish();
  if (args.Has("compress") && !result.dir.empty()) {
    verbose.Step("compress", [&] { session::CompressSamples(result.dir); });
  }
  verbose.Input("session", result.dir.string());
  // A safety stop is never silent, not even with -q.
  const std::string stop = rig::FormatStopReason(result);
  if (!stop.empty()) err << kTool << ": " << stop << '\n';
  if (!args.quiet()) out << rig::FormatCaptureSummary(result);
  return result.exit_code;
}

}  // namespace fhc::commands
