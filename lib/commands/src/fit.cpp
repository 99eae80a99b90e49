// fhc-fit: the option tables of `fhc-fit SESSION` and `fhc-fit excitation`, their parsing
// and printing; lib/ident (run_fit.h) fits and writes.
#include "fhc/ident/fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <ostream>
#include <string>

#include "common.h"
#include "fhc/commands/commands.h"
#include "fhc/core/quantity.h"
#include "fhc/experiment/manifest.h"
#include "fhc/ident/run_fit.h"

namespace fhc::commands {
namespace {

constexpr const char* kTool = "fhc-fit";

const cli::OptionSpec kOptions[] = {
    {"validate", 0, cli::Arg::kRequired, "SESSION2",
     "validate on this second excitation session instead of the last 25 % of SESSION's motion"},
    {"robot", 'r', cli::Arg::kRequired, "1|2|both", "which robot(s) to fit", "both"},
    {"method", 0, cli::Arg::kRequired, "oe|ee",
     "oe: output error by multiple shooting, initialised by equation error; ee: the "
     "equation-error least squares alone",
     "oe"},
    {"fix", 0, cli::Arg::kRequired, "PARAM=VALUE",
     "hold a parameter at VALUE (SI units); fixing a torque parameter other than k1 frees k1", "",
     true},
    {"free", 0, cli::Arg::kRequired, "PARAM",
     "estimate a parameter that is fixed by default (b1, b2, k1)", "", true},
    {"segment", 0, cli::Arg::kRequired, "S", "shooting segment length in seconds", "0.3"},
    {"robust", 0, cli::Arg::kRequired, "K",
     "Huber loss beyond K noise sigmas (0: plain least squares)", "0"},
    {"threads", 0, cli::Arg::kRequired, "N", "threads for the Ceres Jacobians", "2"},
    {"max-segments", 0, cli::Arg::kRequired, "N",
     "at most N shooting segments enter the fit, the best of N even stretches (0: no cap; "
     "200 x 0.3 s = 60 s, so fitting more than three 20 s sessions together needs a higher cap)",
     "200"},
    {"target-sigma", 0, cli::Arg::kRequired, "P%",
     "project each robot's fit to a relative sigma of P % for every free parameter: the "
     "recorded seconds and the number of such sessions fitted together it would take, from the "
     "fit's own sigma (sigma ~ 1/sqrt(seconds)); a projection, printed and written to "
     "plant.yaml (fit.projection)"},
    {"out", 'o', cli::Arg::kRequired, "FILE", "plant.yaml to write (never inside SESSION)"},
    {"manifest", 0, cli::Arg::kRequired, "FILE",
     "fit every rig of a manifest instead of SESSION --out (CSV: session, plant, tags; paths "
     "relative to the file): each row's session is fitted into the plant.yaml its plant column "
     "names; a row tagged 'validate' is the held-out session of the plant it names"},
    {"force", 'f', cli::Arg::kNone, "",
     "overwrite an existing FILE; fit a session the gate refuses and write a rejected fit, "
     "marked verdict: rejected (the exit status stays 65)"},
};

const char* kDescription =
    "Identify each robot's link and drive dynamics from an excitation session (arm "
    "detached): base inertias P1 = p1 + Jr1, p2, p3, Jr2; Coulomb friction tc1, tc2; drive "
    "gain k2 = N*Kt*G/R; back-EMF e1, e2 = Kt*N/G; gear efficiencies eta1, eta2. Several "
    "sessions of one rig are fitted at once (multi-experiment: one parameter vector, every "
    "session's shooting segments stacked; held out: --validate or the last 25 % of the last "
    "session).";

const char* kEpilog =
    "Torque scale: from voltage and angle alone one overall torque scale is not identifiable "
    "(multiplying every inertia, friction and drive gain by the same factor leaves the "
    "volts-to-angles map unchanged). fhc fixes k1, joint 1's drive gain N*Kt*G/R, from the rig "
    "config (motor data sheet, gear ratio, amplifier gain): it is the one torque scale a lab "
    "knows without dismantling the robot, and an error in it rescales all torque parameters "
    "alike, so replay and tuning are unaffected. Viscous friction b1, b2 is also fixed from the "
    "config: it adds to the back-EMF damping k*e (about 0.5 % of it on the lab rig) and is "
    "separable only through the gear's driving/braking asymmetry; --free b1 estimates it "
    "anyway. Rig constants (gear ratios, winding resistance and inductance, sensors, fixed "
    "parameters) come from the "
    "session's resolved config (session.yaml), or the lab defaults for a session without one; "
    "on the sim backend that config is also the truth column of the table. The output-error "
    "fit and the validation integrate the motor currents with that inductance and resistance. "
    "'fhc-fit excitation --out FILE.csv' writes the excitation exercise's cuff trajectory; "
    "'fhc-fit arm SESSION --plant plant.yaml --out DIR' identifies the patient's arm from an "
    "arm-attached exercise session (fhc-fit arm --help). "
    "Progress per Ceres iteration goes to stderr, the table and the verdict to stdout; "
    "Ceres' own log only with -v.\n\n"
    "Quality gate: a session that cannot identify the model (arm attached or load events, a "
    "robot that is still, a joint swept less than 0.2 rad, more than 2 % of a joint's "
    "commands at the voltage limit, regressor condition number above 1000) is refused before "
    "the fit; a fit whose covariance failed, with a parameter on its bound, a held-out free "
    "run above 3x the noise floor, two parameters correlated beyond |r| = 0.995 or a mass "
    "matrix that is not positive definite is rejected: nothing is written (with --force it "
    "is written marked rejected, which fhc-replay and fhc-tune refuse without their own "
    "--force). Remedy: the shipped excitation exercise (fhc-fit excitation).\n\n"
    "Exit status: 0 ok (fit accepted), 64 usage, 65 bad data (session refused, fit rejected, "
    "malformed session), 66 missing input, 73 cannot create the output (exists without "
    "--force), 74 I/O error, 78 bad config.";

const cli::OptionSpec kExcitationOptions[] = {
    {"rig", 0, cli::Arg::kRequired, "FILE",
     "rig config (default: the shipped configs/rig/sim.yaml)"},
    {"duration", 'd', cli::Arg::kRequired, "S", "length of the excitation in seconds", "20"},
    {"design", 0, cli::Arg::kRequired, "hand|optimal",
     "hand: every harmonic at the same speed amplitude (the shipped excitation); optimal: the "
     "harmonic weights that optimise --criterion of the output-error fit's Fisher information "
     "on the prior plant",
     "hand"},
    {"criterion", 0, cli::Arg::kRequired, "minimax|d|e",
     "minimax: the largest predicted relative sigma of any free parameter; d: D-optimal, log "
     "det of the relative information; e: E-optimal, its smallest eigenvalue",
     "minimax"},
    {"prior", 0, cli::Arg::kRequired, "plant.yaml",
     "the plant the design assumes (default: the rig config's own parameters)"},
    {"budget", 0, cli::Arg::kRequired, "S",
     "wall-time budget of the optimal design's search (the CSV header says if it stopped it)",
     "300"},
    {"out", 'o', cli::Arg::kRequired, "FILE.csv", "trajectory CSV to write"},
    {"force", 'f', cli::Arg::kNone, "",
     "overwrite an existing FILE.csv; accept a --prior marked verdict: rejected"},
};

}  // namespace

const cli::OptionTable& FitOptions() {
  static const cli::OptionTable table = detail::Checked(
      cli::OptionTable(kTool, "(SESSION [SESSION...] --out plant.yaml | --manifest FILE) [options]",
                       kDescription, kOptions, kEpilog));
  return table;
}

const cli::OptionTable& FitExcitationOptions() {
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-fit excitation",
      "--out FILE.csv [--rig FILE] [--duration S] [--design hand|optimal] "
      "[--criterion minimax|d|e] [--prior plant.yaml] [--budget S] [--force]",
      "Write the identification excitation as a taught cuff trajectory (t, x1d, y1d, x2d, y2d; "
      "s, m) for fhc-capture: per robot the forward kinematics of a per-joint multi-sine "
      "(joint 1 odd, joint 2 even harmonics of 0.1 Hz up to 2 Hz, Schroeder phases, 1 s "
      "fades) around the robot's posture at the arm's rest cuffs, twice the safety "
      "supervisor's joint_margin from the stops and below 0.4 / 0.8 x its max_joint_speed "
      "(0.2 rad, 1.2 / 2.4 rad/s on the shipped rig), the simulated identification loop "
      "below half the drive voltage, sampled every 10 ms. --design optimal chooses each "
      "harmonic's weight by a compass search on the largest predicted relative sigma (or the "
      "D-/E-optimal criterion) of the output-error fit's information about the free parameters, "
      "simulated on the prior; "
      "progress on stderr. The CSV's # header names the design, criterion values, predicted "
      "worst sigma, prior, limits and duration. Run it with the arm detached "
      "(configs/exercises/excitation.yaml, or fhc-capture --exercise FILE.csv).",
      kExcitationOptions,
      "Exit status: 0 ok, 64 usage, 65 bad --prior (malformed or rejected), 66 missing "
      "--prior, 73 FILE.csv exists without --force, 74 I/O error, 78 bad config (or limits "
      "the hand design already breaks)."));
  return table;
}

ExitCode RunFitExcitation(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = FitExcitationOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  detail::RejectPositionals(args);
  const auto file = args.Get("out");
  if (!file) throw cli::UsageError("--out FILE.csv is required");
  ident::ExcitationRequest request;
  if (auto r = args.Get("rig")) request.rig_file = *r;
  request.out = *file;
  if (std::filesystem::exists(request.out) && !args.Has("force")) {
    throw Error(ExitCode::kCantCreate, *file + " exists (use --force to overwrite it)");
  }
  constexpr QuantitySpec kExcitationDuration{"the excitation's duration", "s", "s", 4.0, 3600.0};
  if (auto d = args.GetQuantity("duration", kExcitationDuration)) {
    request.options.duration = *d;
  }
  const std::string design = args.GetOr("design", "hand");
  if (design != "hand" && design != "optimal")
    throw cli::UsageError("--design: expected hand or optimal, got '" + design + "'");
  request.optimal = design == "optimal";
  const std::string criterion = args.GetOr("criterion", "minimax");
  if (criterion == "minimax") {
    request.criterion = ident::DesignCriterion::kMinimaxSigma;
  } else if (criterion == "d") {
    request.criterion = ident::DesignCriterion::kDOptimal;
  } else if (criterion == "e") {
    request.criterion = ident::DesignCriterion::kEOptimal;
  } else {
    throw cli::UsageError("--criterion: expected minimax, d or e, got '" + criterion + "'");
  }
  if (auto p = args.Get("prior")) request.prior = *p;
  request.force_prior = args.Has("force");
  constexpr QuantitySpec kBudget{"the design's time budget", "s", "s", 1.0, 86400.0};
  if (auto b = args.GetQuantity("budget", kBudget)) request.time_budget = *b;
  if (!args.quiet()) {
    request.progress = [&err](const ident::DesignProgress& p) {
      char line[160];
      std::snprintf(line, sizeof line,
                    "fhc-fit: excitation robot %d evaluation %d criterion %.4f worst sigma "
                    "%.3f %% step %.3g\n",
                    p.robot + 1, p.evaluation, p.criterion, p.worst_sigma_percent, p.step);
      err << line << std::flush;
    };
  }
  detail::Verbose verbose(table, args, err);
  const ident::ExcitationOutcome outcome =
      verbose.Step("excitation", [&] { return ident::WriteExcitation(request); });
  if (!args.quiet()) {
    for (int r = 0; r < 2; ++r) {
      const ident::RobotExcitationDesign& d = outcome.design.robots[r];
      char line[200];
      std::snprintf(line, sizeof line,
                    "%s: robot %d %s: predicted worst sigma %.3f %% (hand %.3f %%), criterion "
                    "%.3f (hand %.3f)%s\n",
                    kTool, r + 1, design.c_str(), 100.0 * d.designed.WorstSigma(),
                    100.0 * d.hand.WorstSigma(), d.designed.Criterion(outcome.design.criterion),
                    d.hand.Criterion(outcome.design.criterion),
                    d.budget_exhausted ? "; STOPPED BY THE TIME BUDGET" : "");
      err << line;
    }
    err << kTool << ": wrote " << *file << '\n';
  }
  return ExitCode::kOk;
}

namespace {

ident::Method ParseMethod(const std::string& method) {
  if (method == "ee") return ident::Method::kEquationError;
  if (method != "oe") throw cli::UsageError("--method: expected oe or ee, got '" + method + "'");
  return ident::Method::kOutputError;
}

std::vector<int> ParseRobots(const std::string& which) {
  if (which == "1") return {0};
  if (which == "2") return {1};
  if (which == "both") return {0, 1};
  throw cli::UsageError("--robot: expected 1, 2 or both, got '" + which + "'");
}

std::map<std::string, double> ParseFixes(const std::vector<std::string>& fixes) {
  std::map<std::string, double> out;
  for (const std::string& fix : fixes) {
    const auto eq = fix.find('=');
    if (eq == std::string::npos)
      throw cli::UsageError("--fix: expected PARAM=VALUE, got '" + fix + "'");
    const std::string value = fix.substr(eq + 1);
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size()) {
      throw cli::UsageError("--fix " + fix + ": '" + value + "' is not a number");
    }
    out[fix.substr(0, eq)] = v;
  }
  return out;
}

// --target-sigma P% (or a bare P, in %): the relative σ as a fraction, in (0, 100 %).
double ParseTargetSigma(std::string text) {
  const std::string given = text;
  if (!text.empty() && text.back() == '%') text.pop_back();
  double v = 0.0;
  const std::size_t used = ParseNumberPrefix(text, v);
  if (used == 0 || used != text.size() || !std::isfinite(v)) {
    throw cli::UsageError("--target-sigma: '" + given + "' is not a percentage (e.g. 0.25%)");
  }
  if (!(v > 0.0 && v < 100.0)) {
    throw cli::UsageError("--target-sigma: " + given + " is outside (0, 100) %");
  }
  return v / 100.0;
}

// The fit's options, shared by one SESSION and every row of a --manifest.
ident::FitRequest ParseFitOptions(const cli::ParsedArgs& args) {
  ident::FitRequest request;
  ident::FitOptions& o = request.options;
  request.method = args.GetOr("method", "oe");
  o.method = ParseMethod(request.method);
  request.robots = ParseRobots(args.GetOr("robot", "both"));
  o.fix = ParseFixes(args.GetAll("fix"));
  o.free = args.GetAll("free");
  constexpr QuantitySpec kSegment{"the shooting segment", "s", "s", 0.01, 1e3};
  if (auto s = args.GetQuantity("segment", kSegment)) o.oe.segment_seconds = *s;
  if (auto k = args.GetDouble("robust")) o.oe.huber = *k;
  if (auto j = args.GetInt("threads")) o.oe.threads = static_cast<int>(*j);
  if (!(o.oe.segment_seconds >= 0.01)) throw cli::UsageError("--segment must be >= 0.01 s");
  if (auto n = args.GetInt("max-segments")) {
    if (*n < 0)
      throw cli::UsageError("--max-segments must be >= 0 (0: no cap), got " + std::to_string(*n));
    o.oe.max_segments = static_cast<std::size_t>(*n);
  }
  if (auto t = args.Get("target-sigma")) request.target_sigma = ParseTargetSigma(*t);
  request.force = args.Has("force");
  return request;
}

ident::FitRequest ParseFitRequest(const cli::ParsedArgs& args) {
  if (args.positionals().empty()) {
    throw cli::UsageError("expected SESSION (or several sessions of one rig), got none");
  }
  const auto file = args.Get("out");
  if (!file) throw cli::UsageError("--out plant.yaml is required");
  ident::FitRequest request = ParseFitOptions(args);
  request.session = args.positionals()[0];
  request.more_sessions.assign(args.positionals().begin() + 1, args.positionals().end());
  if (auto v = args.Get("validate")) request.validate = *v;
  request.out = *file;
  return request;
}

// The verdict on stdout ("verdict: accepted" or "verdict: rejected" and one "reason:" line
// each); the exit status and the closing stderr line.
ExitCode ReportOutcome(const ident::FitOutcome& outcome, const ident::FitRequest& request,
                       bool quiet, std::ostream& out, std::ostream& err) {
  out << "verdict: " << (outcome.accepted ? "accepted" : "rejected") << '\n';
  for (const std::string& r : outcome.reasons) out << "reason: " << r << '\n';
  out << std::flush;
  if (outcome.accepted) {
    if (!quiet) err << kTool << ": wrote " << request.out.string() << '\n';
    return ExitCode::kOk;
  }
  if (outcome.written) {
    err << kTool << ": error: fit rejected; wrote " << request.out.string()
        << " marked verdict: rejected (--force)\n";
  } else {
    err << kTool << ": error: fit rejected, nothing written (the reasons are on stdout; "
        << "--force writes it marked rejected). Remedy: " << ident::kExcitationRemedy << '\n';
  }
  return ExitCode::kDataError;
}

// One fit of a manifest: the plant it writes, its session and held-out session (rows).
struct ManifestFit {
  std::filesystem::path plant;
  const experiment::ManifestEntry* session = nullptr;
  const experiment::ManifestEntry* validate = nullptr;
};

// The manifest's fits, one per plant in the order the plants first appear; refuses (65)
// rows without a plant, a plant named by two sessions (or two held-out ones) and a held-out
// row without a session to fit, and (73) plants that exist without --force — all before any
// fit runs.
std::vector<ManifestFit> ManifestFits(const std::string& file,
                                      const std::vector<experiment::ManifestEntry>& rows,
                                      bool force) {
  std::vector<ManifestFit> fits;
  auto where = [&](const experiment::ManifestEntry& row) {
    return file + ":" + std::to_string(row.line) + ": ";
  };
  for (const experiment::ManifestEntry& row : rows) {
    if (row.plant.empty()) {
      throw Error(ExitCode::kDataError, where(row) +
                                            "no plant: fhc-fit --manifest writes each "
                                            "row's fit to the file its plant column names");
    }
    auto it = std::find_if(fits.begin(), fits.end(),
                           [&](const ManifestFit& f) { return f.plant == row.plant; });
    if (it == fits.end()) it = fits.insert(fits.end(), ManifestFit{row.plant});
    const bool held_out = std::find(row.tags.begin(), row.tags.end(), "validate") != row.tags.end();
    const experiment::ManifestEntry*& slot = held_out ? it->validate : it->session;
    if (slot != nullptr) {
      throw Error(ExitCode::kDataError, where(row) + "plant " + row.plant.string() +
                                            " already has a" + (held_out ? " held-out" : "") +
                                            " session (line " + std::to_string(slot->line) +
                                            "): fhc-fit fits one session per plant" +
                                            (held_out ? "" : ", tag the held-out one 'validate'"));
    }
    slot = &row;
  }
  for (const ManifestFit& f : fits) {
    if (f.session == nullptr) {
      throw Error(ExitCode::kDataError, where(*f.validate) + "plant " + f.plant.string() +
                                            " has a held-out session but none to fit");
    }
    if (std::filesystem::exists(f.plant) && !force) {
      throw Error(ExitCode::kCantCreate,
                  where(*f.session) + f.plant.string() + " exists (use --force to overwrite it)");
    }
  }
  // A rig's directory may not exist yet (rigs/rig3/plant.yaml): made before any fit runs.
  for (const ManifestFit& f : fits) {
    std::error_code ec;
    std::filesystem::create_directories(f.plant.parent_path(), ec);
    if (ec) {
      throw Error(ExitCode::kCantCreate, where(*f.session) + "cannot create " +
                                             f.plant.parent_path().string() + ": " + ec.message());
    }
  }
  return fits;
}

// fhc-fit --manifest FILE: every plant of the manifest fitted in turn. A fit that fails
// (refused session, rejected fit) writes nothing and the others still run; the exit status is
// the first failure's.
ExitCode RunFitManifest(const cli::ParsedArgs& args, const std::string& file, std::ostream& out,
                        std::ostream& err) {
  if (!args.positionals().empty())
    throw cli::UsageError("give SESSION or --manifest FILE, not both");
  for (const char* other : {"out", "validate"}) {
    if (args.Has(other)) {
      throw cli::UsageError("--" + std::string(other) +
                            " does not apply to --manifest (each row's plant column is its "
                            "output; tag a held-out session 'validate')");
    }
  }
  const std::vector<experiment::ManifestEntry> rows =
      experiment::ReadManifest(file, experiment::ManifestPlants::kOutputs);
  const std::vector<ManifestFit> fits = ManifestFits(file, rows, args.Has("force"));
  const bool quiet = args.quiet();
  ident::SetSolverLogging(args.verbose());
  ExitCode status = ExitCode::kOk;
  std::size_t accepted = 0;
  for (const ManifestFit& f : fits) {
    ident::FitRequest request = ParseFitOptions(args);
    request.session = f.session->session;
    if (f.validate != nullptr) request.validate = f.validate->session;
    request.out = f.plant;
    out << "plant: " << f.plant.string() << " (session " << request.session.string()
        << (f.validate ? ", held out " + f.validate->session.string() : std::string()) << ")\n";
    ident::FitHooks hooks;
    hooks.warning = [&err](const std::string& w) { err << kTool << ": warning: " << w << '\n'; };
    hooks.robot_done = [&](const ident::RobotFit& fit) {
      if (!quiet) out << ident::FormatFitTable(fit) << std::flush;
    };
    ExitCode code = ExitCode::kOk;
    try {
      code = ReportOutcome(ident::FitPlant(request, hooks), request, quiet, out, err);
    } catch (const Error& e) {
      err << kTool << ": error: " << f.plant.string() << ": " << e.what() << '\n';
      code = e.code();
    }
    if (code == ExitCode::kOk) ++accepted;
    if (status == ExitCode::kOk) status = code;
  }
  if (!quiet || status != ExitCode::kOk) {
    err << kTool << ": " << accepted << " of " << fits.size() << " plants fitted and written\n";
  }
  return status;
}
}  // namespace

ExitCode RunFit(int argc, char** argv, std::ostream& out, std::ostream& err) {
  if (argc >= 2 &&
      (std::string_view(argv[1]) == "excitation" || std::string_view(argv[1]) == "arm")) {
    const bool arm = std::string_view(argv[1]) == "arm";
    std::vector<std::string> rest(argv + 1, argv + argc);
    rest[0] = arm ? "fhc-fit arm" : "fhc-fit excitation";
    std::vector<char*> pointers;
    for (std::string& s : rest) pointers.push_back(s.data());
    pointers.push_back(nullptr);
    return (arm ? RunFitArm : RunFitExcitation)(static_cast<int>(rest.size()), pointers.data(), out,
                                                err);
  }
  const cli::OptionTable& table = FitOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  if (const auto manifest = args.Get("manifest")) {
    detail::Verbose verbose(table, args, err);
    return verbose.Step("fit", [&] { return RunFitManifest(args, *manifest, out, err); });
  }
  ident::FitRequest request = ParseFitRequest(args);
  if (!args.quiet()) {
    request.options.oe.progress = [&err](const ident::IterationReport& it) {
      char line[128];
      std::snprintf(line, sizeof line, "fhc-fit: robot %d iteration %d cost %.6g |gradient| %.3g\n",
                    it.robot + 1, it.iteration, it.cost, it.gradient_norm);
      err << line << std::flush;
    };
  }
  ident::SetSolverLogging(args.verbose());
  detail::Verbose verbose(table, args, err);
  ident::FitHooks hooks;
  hooks.warning = [&err](const std::string& w) { err << kTool << ": warning: " << w << '\n'; };
  hooks.robot_done = [&](const ident::RobotFit& fit) {
    verbose.Input("fitted robot", std::to_string(fit.robot + 1));
    if (!args.quiet()) out << ident::FormatFitTable(fit) << std::flush;
  };
  const ident::FitOutcome outcome =
      verbose.Step("fit", [&] { return ident::FitPlant(request, hooks); });
  return ReportOutcome(outcome, request, args.quiet(), out, err);
}

}  // namespace fhc::commands
