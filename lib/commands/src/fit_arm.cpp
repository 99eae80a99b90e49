// fhc-fit arm: the option table of `fhc-fit arm SESSION`, its parsing and printing;
// lib/ident (arm_fit.h) fits and writes.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <ostream>

#include "common.h"
#include "fhc/commands/commands.h"
#include "fhc/ident/arm_fit.h"
#include "fhc/ident/output_error.h"

namespace fhc::commands {
namespace {

constexpr const char* kTool = "fhc-fit arm";

const cli::OptionSpec kArmOptions[] = {
    {"plant", 'p', cli::Arg::kRequired, "plant.yaml",
     "the robots' fitted dynamics (fhc-fit on an arm-detached excitation session); must be "
     "accepted and of the session's rig"},
    {"sim-truth", 0, cli::Arg::kNone, "",
     "instead of --plant: the robots as the sim session simulated them (sim sessions only; the "
     "provenance says so)"},
    {"segment", 0, cli::Arg::kRequired, "S", "shooting segment length in seconds", "1"},
    {"estimate-load-time", 0, cli::Arg::kNone, "",
     "estimate each load event's time (the config's time is the centre of the search): the "
     "fit's cost profiled over candidate times, the arm fitted again at the best; reported "
     "with its resolution, or 'not estimated' when the data show no change of load"},
    {"load-time-window", 0, cli::Arg::kRequired, "S",
     "with --estimate-load-time: search +-S seconds around each configured time", "0.5"},
    {"threads", 0, cli::Arg::kRequired, "N", "threads for the Ceres Jacobians", "2"},
    {"out", 'o', cli::Arg::kRequired, "DIR",
     "directory to write arm.yaml, arm_report.md and arm_fit.csv into"},
    {"force", 'f', cli::Arg::kNone, "", "overwrite an existing DIR/arm.yaml"},
};

}  // namespace

const cli::OptionTable& FitArmOptions() {
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-fit arm",
      "SESSION (--plant plant.yaml | --sim-truth) --out DIR [--estimate-load-time "
      "[--load-time-window S]] [--force]",
      "Identify the patient's arm model from an arm-attached exercise session (elbow_flexion, "
      "shoulder_sweep, combined_reach, or a taught trajectory), with the robots' dynamics "
      "known: the cuff forces F_i = J_i^-T * tau_load from each robot's load torque, then the "
      "2-DOF arm driven by the measured cuff motions, fitted by output error (multiple "
      "shooting, Ceres) to those forces: segment base inertias p1, p2, p3 (fitted as p1/p2, p2 "
      "and rho = p3/sqrt(p1*p2) < 1, so every value is a physical arm); torsion stiffness "
      "kappa_s, kappa_e and rest angles; joint damping beta_s, beta_e; cuff tissue stiffness "
      "k1, k2 and damping d1, d2; the value of each load event the session's config schedules. "
      "The geometry (shoulder, segment lengths, cuff positions) comes from the session's rig "
      "config. A parameter the session does not determine (sigma above 2 % of its value) is "
      "fixed at its prior, the config's arm, and marked 'fixed at prior'. Writes DIR/arm.yaml "
      "(value, sigma, unit, identified, at_bound, prior, truth on the sim; verdict; provenance: "
      "session, exercise, plant, config), DIR/arm_report.md (the table and the fit's quality) "
      "and DIR/arm_fit.csv (the free run of the fitted arm against the estimated forces).",
      kArmOptions,
      "Quality gate: a session with the arm detached, without a config, or a --plant that is "
      "rejected or of another rig is refused before the fit (nothing written). After the fit, "
      "a covariance that failed, a solver that did not converge, an identified parameter on "
      "its bound, a held-out free run (the last 25 % of the session) above 5 % RMS of the "
      "held-out estimated forces or above 3x the fit's residual, two parameters correlated beyond "
      "|r| = 0.995, no identifiable parameter, or a prior the data contradict (a parameter fixed "
      "at its prior that, released alone, comes out more than 4 sigma from it) "
      "reject it: arm.yaml is written marked verdict: rejected with its reasons, and the exit "
      "status is 65.\n\n"
      "Exit status: 0 ok (accepted), 64 usage, 65 bad data (session refused, fit rejected, "
      "malformed session or plant), 66 missing input, 73 DIR/arm.yaml exists without --force "
      "or cannot be written, 74 I/O error."));
  return table;
}

ExitCode RunFitArm(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = FitArmOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  if (args.positionals().size() != 1) {
    throw cli::UsageError("expected one SESSION, got " + std::to_string(args.positionals().size()));
  }
  const auto dir = args.Get("out");
  if (!dir) throw cli::UsageError("--out DIR is required");
  ident::ArmFitRequest request;
  request.session = args.positionals()[0];
  request.out = *dir;
  request.force = args.Has("force");
  if (auto p = args.Get("plant")) request.plant = *p;
  if (request.plant.has_value() == args.Has("sim-truth")) {
    throw cli::UsageError("give the robots' dynamics: --plant plant.yaml or --sim-truth (one)");
  }
  constexpr QuantitySpec kSegment{"the shooting segment", "s", "s", 0.1, 100.0};
  if (auto s = args.GetQuantity("segment", kSegment)) request.options.segment_seconds = *s;
  request.options.estimate_load_time = args.Has("estimate-load-time");
  constexpr QuantitySpec kWindow{"the load-time search window", "s", "s", 0.05, 60.0};
  if (auto w = args.GetQuantity("load-time-window", kWindow)) {
    if (!request.options.estimate_load_time) {
      throw cli::UsageError("--load-time-window needs --estimate-load-time");
    }
    request.options.load_time_window = *w;
  }
  if (auto j = args.GetInt("threads")) request.options.threads = static_cast<int>(*j);
  if (request.options.threads < 1) throw cli::UsageError("--threads must be >= 1");
  ident::SetSolverLogging(args.verbose());
  detail::Verbose verbose(table, args, err);
  const ident::ArmFitOutcome o = verbose.Step("fit", [&] { return ident::FitArmSession(request); });
  if (!args.quiet()) {
    out << "arm of " << request.session.string() << " (exercise " << o.exercise << "; plant "
        << o.plant << ")\n"
        << ident::FormatArmTable(o.fit);
    char line[200];
    std::snprintf(line, sizeof line,
                  "held-out free run %.3g N RMS = %.3g x the fit's residual %.3g N (NRMSE %.2f "
                  "%%)\n",
                  o.fit.free_run_rms, o.fit.validation_ratio, o.fit.residual_rms,
                  o.fit.nrmse_percent);
    out << line;
  }
  out << "verdict: " << (o.accepted ? "accepted" : "rejected") << '\n';
  for (const std::string& r : o.fit.problems) out << "reason: " << r << '\n';
  out << std::flush;
  if (!o.accepted) {
    err << kTool << ": error: arm fit rejected; wrote " << (request.out / "arm.yaml").string()
        << " marked verdict: rejected (the reasons are on stdout)\n";
    return ExitCode::kDataError;
  }
  if (!args.quiet()) err << kTool << ": wrote " << (request.out / "arm.yaml").string() << '\n';
  return ExitCode::kOk;
}

}  // namespace fhc::commands
