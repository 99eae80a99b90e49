// fhc-tune: the option table, its parsing and printing; lib/tune (run_tune.h) resolves the
// configs, tunes and writes. `fhc-tune export CONFIG` shares the table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <ostream>
#include <set>

#include "common.h"
#include "fhc/commands/commands.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/dir_lock.h"
#include "fhc/experiment/manifest.h"
#include "fhc/tune/coordinator_files.h"
#include "fhc/tune/oracle.h"
#include "fhc/tune/run_tune.h"
#include "fhc/tune/shape.h"

namespace fhc::commands {
namespace {

constexpr const char* kTuneTool = "fhc-tune";

const cli::OptionSpec kOptions[] = {
    {"exercise", 'e', cli::Arg::kRequired, "NAME|FILE",
     "tuning exercise: a shipped name (elbow_flexion, shoulder_sweep, combined_reach) or an "
     "exercise .yaml / taught .csv; bound: exactly one shipped name",
     "", true},
    {"validate", 0, cli::Arg::kRequired, "NAME|FILE",
     "held-out exercise: default vs tuned, and an ε sweep of both"},
    {"session", 0, cli::Arg::kRequired, "DIR",
     "tune on a recorded session instead of exercises: a rollout of the exercise "
     "it followed under its recorded config, on --plant with the load closed replay gives it",
     "", true},
    {"validate-session", 0, cli::Arg::kRequired, "DIR",
     "held-out recorded session of the same subject", "", true},
    {"manifest", 0, cli::Arg::kRequired, "FILE",
     "the sessions from a cohort manifest (CSV: session, subject, plant, tags; paths relative "
     "to the file) instead of --session: rows tagged 'validate' are held out, the others tuned "
     "on; each row runs on its plant (rows without one on their simulated truth)"},
    {"subject", 0, cli::Arg::kRequired, "ID",
     "with --manifest: only the rows of this subject (a cohort manifest lists many)"},
    {"plant", 'p', cli::Arg::kRequired, "sim|FILE",
     "the plant the rollouts run on: sim = the rig config's simulated truth (with sessions: each "
     "session's own), or a plant.yaml from fhc-fit (both robots' identified dynamics on the rig "
     "config's geometry and sensors)",
     "sim"},
    {"load", 0, cli::Arg::kRequired, "auto|arm|estimated",
     "sessions on a fitted plant: what loads the robots, as fhc-replay --load (auto: the arm "
     "model for sim sessions, the load estimated from the log for hardware ones)",
     "auto"},
    {"rig", 0, cli::Arg::kRequired, "FILE", "rig config", "configs/rig/sim.yaml"},
    {"control", 0, cli::Arg::kRequired, "FILE",
     "controller config; its coordinator is the starting shape", "configs/control.yaml"},
    {"config", 0, cli::Arg::kRequired, "FILE", "tune config (weights, bounds, window, solver)",
     "configs/tune.yaml"},
    {"set", 's', cli::Arg::kRequired, "KEY=VALUE",
     "override a value: weights.*, bounds.*, window.*, solver.* go to the tune config, "
     "everything else to the rig/control config (e.g. control.coordinator.r_max=4mm)",
     "", true},
    {"free", 0, cli::Arg::kRequired, "LIST",
     "tune only these parameters (comma separated; fuzzy: release_ratio, zero_band, "
     "error_slope, band_slope, r_max, output_width; predictive: lookahead, engage_ratio, "
     "release_ratio, gain, response_time; checked against the coordinator being tuned)",
     "all", true},
    {"fix", 0, cli::Arg::kRequired, "LIST", "keep these parameters at their start value", "", true},
    {"method", 0, cli::Arg::kRequired, "lm|compass",
     "the search (solver.method): Levenberg–Marquardt then a compass polish at the fd step, or "
     "a derivative-free compass search in the same box on the same rollouts (the baseline)",
     "lm"},
    {"out", 'o', cli::Arg::kRequired, "DIR",
     "output directory: coordinator.yaml, tuned_engaged/_disengaged .fll and .fis (fuzzy), "
     "tuned.yaml, report.md; bound: the directory for bound.yaml and bound_r.csv; export: the "
     "file prefix; import: the coordinator.yaml to write; eval: the CSV (default stdout)"},
    {"force", 'f', cli::Arg::kNone, "",
     "write into an existing non-empty DIR (tune, bound); use a --plant that fhc-fit marked "
     "rejected"},
    {"format", 0, cli::Arg::kRequired, "fll|fis|fll,fis", "export: the engine format(s)", "fll"},
    {"unit", 0, cli::Arg::kRequired, "mm|m", "export, eval: the length unit of the files", "mm"},
    {"resolution", 0, cli::Arg::kRequired, "N", "export: the centroid resolution", "1000"},
    {"in", 0, cli::Arg::kRequired, "FILE", "eval: CSV with columns e_A, e_1, e_2, engaged"},
    {"epsilon", 'E', cli::Arg::kRequired, "MM", "bound: the coordinator's tolerance ε", "3"},
    {"load-torque", 0, cli::Arg::kRequired, "NM",
     "bound: the load change's torque [N·m] instead of the exercise's own (2 on the shipped "
     "exercises)",
     "2"},
    {"seed", 0, cli::Arg::kRequired, "N", "bound: the sim's sensor-noise seed", "1"},
    {"grid", 0, cli::Arg::kRequired, "fine|coarse",
     "bound: the coarse grid, then continued on knots every 10 ms for 0.4 s after the load "
     "change and 50 ms after (fine, p = 8, 16, 32, 6 iterations each); or only knots every 20 "
     "/ 100 ms, p = 8, 32, 4 iterations each (coarse: the claim-table test's); both from the "
     "best start",
     "fine"},
    {"time-limit", 0, cli::Arg::kRequired, "S",
     "bound: stop optimising after S seconds (the result says cut_short, not converged)"},
    {"hold-until-detection", 0, cli::Arg::kNone, "",
     "bound, a causal restriction: R stays its start coordinator's until an ideal detector sees "
     "the load change (the measured e_A 3σ out of its pre-load noise), not from the first tick "
     "after it; the result is then the causal bound, marked restricted"},
    {"robot-peak-margin", 0, cli::Arg::kRequired, "MM",
     "bound, a causal restriction: only R keeping each robot's own peak error per axis within "
     "the fuzzy coordinator's + MM count (issue #20's per-robot target: 0.2); marked restricted"},
};

constexpr const char* kEpilog =
    "fhc-tune export CONFIG --out PREFIX [--format fll|fis|fll,fis] [--unit mm|m] "
    "[--resolution N] [--set KEY=VALUE]... writes the whole fuzzy coordinator of a control or "
    "coordinator.yaml file for fuzzylite / MATLAB / Octave: PREFIX_engaged.EXT and "
    "PREFIX_disengaged.EXT (one engine per switch state) and PREFIX.yaml (the switch "
    "thresholds ε, h·ε and the parameters).\n\n"
    "fhc-tune eval CONFIG --in POINTS.csv [--out FILE] [--unit mm|m] [--set KEY=VALUE]... "
    "adds R1, R2 (the engine of each row's switch state) and in_range to a CSV of e_A, e_1, "
    "e_2, engaged, for a point-by-point comparison with evalfis. Options that do not apply "
    "to export or eval are refused.\n\n"
    "fhc-tune import PREFIX.yaml --out coordinator.yaml [--format fll|fis] reads an exported "
    "(perhaps edited) pair back into a control file's coordinator section for fhc-capture / "
    "fhc-replay --control; an edit that breaks the coordinator's structure is refused.\n\n"
    "fhc-tune bound --exercise NAME [--epsilon MM] [--load-torque NM] [--seed N] [--grid "
    "fine|coarse] [--time-limit S] [--hold-until-detection] [--robot-peak-margin MM] --out DIR "
    "computes the bound: the smallest max |e_A| and "
    "time outside ε any coordinator acting through the references could reach at the "
    "exercise's load change (an optimal-control oracle on the simulated rig; README \"The "
    "bound\"), beside none / crisp / fuzzy / predictive (its starts; R within the largest "
    "output any of them can produce, predictive's r_limit), and writes DIR/bound.yaml "
    "(numbers, provenance, solver stages, converged) and DIR/bound_r.csv (the optimal R1, R2 "
    "per tick). A bound above any of the four coordinators' own results is an internal error "
    "(exit 70), never written. With --hold-until-detection and/or --robot-peak-margin it is "
    "the causal bound (README \"How much of the gap is information\"): the oracle restricted to "
    "what a causal coordinator keeping the robots near the fuzzy one's errors could do, said so "
    "in bound.yaml (restricted:), bound_r.csv's header and on stdout.\n\n"
    "The report and stdout (convergence:, ceres:, at bound:, binds: lines) state the verdict "
    "— converged inside the bounds, converged at the bounds (KKT) with each bound that binds "
    "(J lower one fd step past it) and which limit it is, or NOT converged (also warned on "
    "stderr) — from J one fd step either side of every tuned parameter. A --plant that fhc-fit "
    "marked rejected is refused unless --force.\n\n"
    "With --session the rollouts are the sessions' exercises under their recorded configs "
    "(controllers, loop rate, noise seed), on each session's simulated truth or --plant with "
    "the load closed replay gives it (--load), scored over the tune config's window; the "
    "coordinator tuned (fuzzy or predictive), ε and the start shape are the ones the sessions "
    "were recorded with (they must agree: different types exit 78, a different ε or shape "
    "parameter 65), and "
    "every training and held-out session must be of one subject (config subject.id). A session "
    "that did not run to its end is scored over the span it recorded.\n\n"
    "Exit status: 0 ok, 64 usage, 65 bad data (e.g. an exercise leaving the workspace, a "
    "rejected plant, or a --validate exercise whose J the tuned shapes did not lower: the "
    "files are still written), "
    "66 missing input, 70 internal error (e.g. a bound above a coordinator), 73 cannot create "
    "the output, 78 bad config (e.g. infeasible bounds, sessions of different coordinator "
    "types).";

const std::string& OneConfig(const cli::ParsedArgs& args, const char* mode) {
  if (args.positionals().size() != 2) {
    throw cli::UsageError(std::string(mode) + " needs exactly one CONFIG file");
  }
  return args.positionals()[1];
}

ExitCode RunExport(const cli::ParsedArgs& args, const cli::OptionTable& table, std::ostream& out) {
  detail::RefuseOptions(args, table, {"set", "format", "unit", "resolution", "out"}, "export");
  const std::string& config = OneConfig(args, "export");
  const auto prefix = args.Get("out");
  if (!prefix) {
    throw cli::UsageError("export needs --out PREFIX (it writes two engines and a sidecar)");
  }
  tune::CoordinatorExportOptions options;
  tune::ParseExportFormats(args.GetOr("format", "fll"), options);
  options.unit = tune::ParseLengthUnit(args.GetOr("unit", "mm"), "--unit");
  if (const auto n = args.GetInt("resolution")) {
    if (*n < 1 || *n > 10000000) throw cli::UsageError("--resolution must be in [1, 1e7]");
    options.resolution = static_cast<int>(*n);
  }
  const auto params = tune::ReadCoordinatorConfig(config, args.GetAll("set"));
  for (const auto& path : tune::WriteCoordinatorFiles(params, options, *prefix)) {
    if (!args.quiet()) out << path.string() << '\n';
  }
  return ExitCode::kOk;
}

ExitCode RunEval(const cli::ParsedArgs& args, const cli::OptionTable& table, std::ostream& out,
                 std::ostream& err) {
  detail::RefuseOptions(args, table, {"set", "unit", "in", "out"}, "eval");
  const std::string& config = OneConfig(args, "eval");
  const auto input = args.Get("in");
  if (!input) throw cli::UsageError("eval needs --in POINTS.csv");
  const tune::LengthUnit unit = tune::ParseLengthUnit(args.GetOr("unit", "mm"), "--unit");
  const auto params = tune::ReadCoordinatorConfig(config, args.GetAll("set"));
  std::ifstream in(*input);
  if (!in) throw Error(ExitCode::kNoInput, "cannot read " + *input);
  const tune::CoordinatorEvaluation result = tune::EvaluateCoordinatorCsv(params, unit, in, *input);
  if (const auto file = args.Get("out")) {
    tune::WriteText(*file, result.csv);
  } else {
    out << result.csv;
  }
  if (result.out_of_range > 0) {
    err << kTuneTool << ": warning: " << result.out_of_range << " of " << result.rows
        << " rows have an input outside the exported ranges (in_range = 0): there the files' "
           "closed shoulders give 0 unless the input is clamped to its range (fuzzylite's FLL "
           "clamps; with evalfis clamp first)\n";
  }
  return ExitCode::kOk;
}

ExitCode RunImport(const cli::ParsedArgs& args, const cli::OptionTable& table) {
  detail::RefuseOptions(args, table, {"format", "out"}, "import");
  const std::string& sidecar = OneConfig(args, "import");
  const auto file = args.Get("out");
  if (!file) throw cli::UsageError("import needs --out FILE (the coordinator.yaml to write)");
  std::string format = args.GetOr("format", "");
  if (format.empty()) {
    format = tune::ReadCoordinatorSidecar(sidecar).engaged.count("fll") ? "fll" : "fis";
  } else if (format != "fll" && format != "fis") {
    throw cli::UsageError("--format must be fll or fis for import, got '" + format + "'");
  }
  tune::WriteText(*file, tune::CoordinatorYaml(tune::ImportCoordinator(sidecar, format)));
  return ExitCode::kOk;
}

// bound's --exercise, --epsilon, --load-torque, --seed: the claim run.
tune::ClaimScenario BoundScenario(const cli::ParsedArgs& args) {
  const std::vector<std::string> exercises = args.GetAll("exercise");
  if (exercises.size() != 1) {
    throw cli::UsageError("bound needs exactly one --exercise NAME (a shipped exercise)");
  }
  tune::ClaimScenario scenario;
  scenario.exercise = exercises.front();
  scenario.name = scenario.exercise;
  if (const auto eps = args.GetQuantity("epsilon", coord::kEpsilonQuantity)) {
    scenario.epsilon = *eps;
  }
  if (const auto torque = args.GetDouble("load-torque")) {
    if (!(std::abs(*torque) <= 20.0)) {
      throw cli::UsageError("--load-torque must be within ±20 N·m (the arm's plausible range)");
    }
    scenario.load_torque = *torque;
  }
  if (const auto seed = args.GetInt("seed")) {
    if (*seed < 0) throw cli::UsageError("--seed must be >= 0");
    scenario.seed = static_cast<std::uint64_t>(*seed);
  }
  return scenario;
}

// bound's --grid, --time-limit and the causal restrictions: the oracle's settings.
tune::OracleSettings BoundSettings(const cli::ParsedArgs& args) {
  tune::OracleSettings settings = tune::FineOracleSettings();
  const std::string grid = args.GetOr("grid", "fine");
  if (grid == "coarse") {
    settings = tune::CoarseOracleSettings();
  } else if (grid != "fine") {
    throw cli::UsageError("--grid must be fine or coarse, got '" + grid + "'");
  }
  if (const auto limit = args.GetDouble("time-limit")) {
    if (!(*limit > 0)) throw cli::UsageError("--time-limit must be > 0 s");
    settings.max_seconds = *limit;
  }
  settings.hold_until_detection = args.Has("hold-until-detection");
  if (const auto margin = args.GetDouble("robot-peak-margin")) {
    if (!(*margin >= 0)) {
      throw cli::UsageError(
          "--robot-peak-margin must be >= 0 mm (each robot's own peak error "
          "may exceed the fuzzy coordinator's by this), got " +
          *args.Get("robot-peak-margin"));
    }
    settings.robot_peak_margin = *margin * 1e-3;
  }
  return settings;
}

// bound's stdout: what was bounded (and how restricted), each start and both bounds.
void PrintBound(std::ostream& out, const tune::ClaimRig& claim,
                const tune::OracleSettings& settings, const std::vector<tune::CoordinatorRun>& runs,
                const tune::OracleResult& result, const std::filesystem::path& dir) {
  char line[256];
  const std::string restricted = tune::DescribeRestrictions(claim, settings, result);
  const std::string what = restricted.empty() ? "bound" : "causal bound";
  out << what << " on " << tune::DescribeScenario(claim.scenario()) << "\n";
  if (!restricted.empty()) out << restricted << "\n";
  out << "| coordinator | max abs(e_A) true mm | time outside ε true ms |\n|---|---|---|\n";
  auto row = [&](const std::string& who, const tune::WindowMetrics& m) {
    std::snprintf(line, sizeof line, "| %s | %.2f | %.0f |\n", who.c_str(), m.max_abs_ea * 1e3,
                  m.time_outside * 1e3);
    out << line;
  };
  for (const tune::CoordinatorRun& r : runs) {
    const bool within = tune::WithinRobotPeakLimit(r.metrics, result.robot_peak_limit);
    row(r.name + (within ? "" : " (a robot outside the per-robot limit: not in the set)"),
        r.metrics);
  }
  row(what + " (max, from " + result.by_max.start + ")", result.by_max.metrics);
  row(what + " (time, from " + result.by_time.start + ")", result.by_time.metrics);
  out << "converged: " << (result.converged ? "yes" : "no")
      << (result.cut_short ? " (cut short by --time-limit)" : "") << "\n";
  out << (dir / "bound.yaml").string() << "\n" << (dir / "bound_r.csv").string() << "\n";
}

// fhc-tune bound: the oracle on one shipped exercise (tune/oracle.h).
ExitCode RunBound(const cli::ParsedArgs& args, const cli::OptionTable& table, std::ostream& out,
                  std::ostream& err) {
  detail::RefuseOptions(args, table,
                        {"exercise", "epsilon", "load-torque", "seed", "grid", "time-limit",
                         "hold-until-detection", "robot-peak-margin", "out", "force"},
                        "bound");
  if (args.positionals().size() != 1) throw cli::UsageError("bound takes no positional argument");
  const tune::ClaimScenario scenario = BoundScenario(args);
  const auto dir_arg = args.Get("out");
  if (!dir_arg) throw cli::UsageError("bound needs --out DIR");
  const tune::OracleSettings settings = BoundSettings(args);
  const std::filesystem::path dir = *dir_arg;
  std::error_code ec;
  if (std::filesystem::exists(dir) && !std::filesystem::is_empty(dir, ec) && !args.Has("force")) {
    throw Error(ExitCode::kCantCreate,
                dir.string() + " exists and is not empty (use --force to write into it)");
  }
  const tune::ClaimRig claim(scenario);
  const std::vector<tune::CoordinatorRun> runs = tune::RunShippedCoordinators(claim);
  const bool quiet = args.quiet();
  const tune::OracleResult result =
      tune::ComputeBound(claim, runs, settings, [&](const std::string& n) {
        if (!quiet) err << kTuneTool << ": " << n << "\n";
      });
  tune::CheckBoundNotAboveStarts(result, runs);  // exit 70: a bound above a coordinator
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(ExitCode::kCantCreate, "cannot create " + dir.string() + ": " + ec.message());
  const DirectoryLock lock(dir);
  WriteFileAtomically(dir / "bound_r.csv", tune::BoundCsv(claim, settings, result),
                      ExitCode::kIoError);
  WriteFileAtomically(dir / "bound.yaml", tune::BoundYaml(claim, settings, result),
                      ExitCode::kIoError);
  if (!quiet) PrintBound(out, claim, settings, runs, result, dir);
  return ExitCode::kOk;
}

// --manifest FILE [--subject ID]: the subject's rows, those tagged `validate` held out.
void ReadTuneManifest(const cli::ParsedArgs& args, const std::string& file,
                      tune::TuneRequest& request) {
  for (const char* other : {"session", "validate-session", "exercise", "validate"}) {
    if (args.Has(other)) {
      throw cli::UsageError("give --manifest FILE or --" + std::string(other) +
                            ", not both (the manifest lists the sessions; tag held-out rows "
                            "'validate')");
    }
  }
  const std::vector<experiment::ManifestEntry> rows = experiment::ReadManifest(file);
  std::set<std::string> subjects;
  for (const auto& row : rows) subjects.insert(row.subject);
  std::string listed;
  for (const std::string& s : subjects)
    listed += (listed.empty() ? "" : ", ") + (s.empty() ? "(none)" : s);
  const auto subject = args.Get("subject");
  if (!subject && subjects.size() > 1) {
    throw Error(ExitCode::kDataError, file + " lists the subjects " + listed +
                                          ": fhc-tune tunes one subject's coordinator; choose "
                                          "one with --subject ID");
  }
  bool any_plant = false;
  for (const auto& row : rows) {
    if (subject && row.subject != *subject) continue;
    const bool held_out = std::find(row.tags.begin(), row.tags.end(), "validate") != row.tags.end();
    (held_out ? request.validate_sessions : request.sessions)
        .push_back({row.session, row.subject, row.plant});
    any_plant = any_plant || !row.plant.empty();
  }
  if (request.sessions.empty() && request.validate_sessions.empty()) {
    throw Error(ExitCode::kDataError, file + ": no rows of subject '" + *subject +
                                          "' (the subjects listed: " + listed + ")");
  }
  if (request.sessions.empty()) {
    throw Error(ExitCode::kDataError, file + ": every row" +
                                          (subject ? " of subject '" + *subject + "'" : "") +
                                          " is tagged 'validate': nothing to tune on");
  }
  if (any_plant && args.GetOr("plant", "sim") != "sim") {
    throw cli::UsageError("give --plant or a manifest's plant column, not both");
  }
}

// Exercises or recorded sessions, never both; the options that belong to the other kind are
// refused rather than ignored.
void RefuseMixedSources(const cli::ParsedArgs& args, const tune::TuneRequest& request) {
  const bool sessions = !request.sessions.empty();
  if (sessions && !request.exercises.empty()) {
    throw cli::UsageError(
        "give --exercise or --session, not both (tune on exercises on a plant, "
        "or on one subject's recorded sessions)");
  }
  for (const std::string& e : request.exercises) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(std::filesystem::path(e) / "session.yaml", ec)) {
      throw cli::UsageError("--exercise " + e +
                            " is a recorded session: tune on it with "
                            "--session " +
                            e);
    }
  }
  if (!sessions && request.exercises.empty()) {
    throw cli::UsageError("give at least one --exercise or --session");
  }
  if (sessions && args.Has("validate")) {
    throw cli::UsageError(
        "--validate holds out an exercise; with --session hold out sessions of "
        "the same subject with --validate-session");
  }
  if (!sessions && !request.validate_sessions.empty()) {
    throw cli::UsageError(
        "--validate-session needs --session (hold out an exercise with "
        "--validate)");
  }
  if (sessions && (args.Has("rig") || args.Has("control"))) {
    throw cli::UsageError(
        "--rig and --control do not apply to --session: each session runs "
        "under the config its session.yaml records (change a value with --set)");
  }
  bool fitted = args.GetOr("plant", "sim") != "sim";
  for (const tune::TuneSession& s : request.sessions) fitted = fitted || !s.plant.empty();
  if (args.Has("load") && !(sessions && fitted)) {
    throw cli::UsageError(
        "--load needs --session and --plant FILE (it chooses the fitted "
        "plant's load)");
  }
}

}  // namespace

const cli::OptionTable& TuneOptions() {
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      kTuneTool,
      "(--exercise A [--exercise B]... [--validate C] | --session DIR... "
      "[--validate-session DIR]... | --manifest FILE [--subject ID]) --out DIR [options]; "
      "or fhc-tune export|eval|import|bound ... (below)",
      "Shape the fuzzy coordinator's membership functions (w, δ, h, R_max, output widths; ε "
      "stays fixed) — or, for the predictive coordinator, its look-ahead, engage/release "
      "ratios, gain and response time — by Ceres on closed-loop simulations of the exercises "
      "or recorded sessions, and write the tuned coordinator, its FLL/.fis engine (fuzzy only) "
      "and a before/after report. Which coordinator is tuned: with --exercise the one the "
      "control config selects (control.coordinator.type); with --session / --manifest the one "
      "the sessions were recorded with (after any --set; sessions of different types are "
      "refused, exit 78).",
      kOptions, kEpilog));
  return table;
}

ExitCode RunTune(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = TuneOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  if (!args.positionals().empty() && args.positionals().front() == "export") {
    detail::Verbose verbose(table, args, err);
    return verbose.Step("export", [&] { return RunExport(args, table, out); });
  }
  if (!args.positionals().empty() && args.positionals().front() == "import") {
    detail::Verbose verbose(table, args, err);
    return verbose.Step("import", [&] { return RunImport(args, table); });
  }
  if (!args.positionals().empty() && args.positionals().front() == "eval") {
    detail::Verbose verbose(table, args, err);
    return verbose.Step("eval", [&] { return RunEval(args, table, out, err); });
  }
  if (!args.positionals().empty() && args.positionals().front() == "bound") {
    detail::Verbose verbose(table, args, err);
    return verbose.Step("bound", [&] { return RunBound(args, table, out, err); });
  }
  detail::RejectPositionals(args);
  for (const char* name : {"format", "unit", "resolution", "in"}) {
    if (args.Has(name)) {
      throw cli::UsageError("--" + std::string(name) + " applies only to export / eval");
    }
  }
  for (const char* name : {"epsilon", "load-torque", "seed", "grid", "time-limit",
                           "hold-until-detection", "robot-peak-margin"}) {
    if (args.Has(name)) throw cli::UsageError("--" + std::string(name) + " applies only to bound");
  }
  tune::TuneRequest request;
  request.exercises = args.GetAll("exercise");
  for (const std::string& dir : args.GetAll("session")) request.sessions.push_back({dir, "", ""});
  for (const std::string& dir : args.GetAll("validate-session")) {
    request.validate_sessions.push_back({dir, "", ""});
  }
  if (const auto manifest = args.Get("manifest")) {
    ReadTuneManifest(args, *manifest, request);
  } else if (args.Has("subject")) {
    throw cli::UsageError("--subject chooses a subject's rows of a --manifest");
  }
  RefuseMixedSources(args, request);
  if (!args.Has("out")) throw cli::UsageError("--out DIR is required");
  request.plant = args.GetOr("plant", "sim");
  request.load = args.GetOr("load", "auto");
  // Parsed against the coordinator the control config selects (fuzzy shape or predictive).
  request.free_lists = args.GetAll("free");
  request.fix_lists = args.GetAll("fix");
  request.validate = args.Get("validate");
  request.rig_file = args.GetOr("rig", "");
  request.control_file = args.GetOr("control", "");
  request.config_file = args.Get("config");
  request.overrides = args.GetAll("set");
  if (const auto method = args.Get("method")) {
    if (*method != "lm" && *method != "compass") {
      throw cli::UsageError("--method must be lm or compass, got '" + *method + "'");
    }
    request.overrides.push_back("solver.method=" + *method);
  }
  request.out = *args.Get("out");
  request.force = args.Has("force");

  const bool quiet = args.quiet();
  detail::Verbose verbose(table, args, err);
  tune::TuneHooks hooks;
  hooks.note = [&](const std::string& text) {
    if (!quiet) err << kTuneTool << ": " << text << "\n";
  };
  hooks.iteration = [&](const tune::IterationReport& it) {
    if (quiet) return;
    if (it.stage == "lm") {
      err << kTuneTool << ": iteration " << it.iteration << "  J = " << it.cost * 1e6
          << " mm²·s  |g|max = " << it.gradient_norm
          << (it.step_accepted || it.iteration == 0 ? "" : "  (step rejected)") << "\n";
    } else {
      err << kTuneTool << ": " << it.stage << " poll " << it.iteration << "  step " << it.step
          << "  J = " << it.cost * 1e6 << " mm²·s" << (it.step_accepted ? "  (moved)" : "") << "\n";
    }
  };
  const tune::TuneOutcome outcome =
      verbose.Step("tune", [&] { return tune::RunTuning(request, hooks); });
  if (!quiet) {
    out << outcome.report;
    out << "convergence: " << outcome.verdict << '\n';
    out << "ceres: " << outcome.termination << '\n';
    std::string bound;
    for (const std::string& b : outcome.at_bound) bound += (bound.empty() ? "" : ", ") + b;
    out << "at bound: " << (bound.empty() ? "none" : bound) << '\n';
    for (const std::string& b : outcome.binds) out << "binds: " << b << '\n';
  }
  if (!outcome.converged) {
    err << kTuneTool << ": warning: " << outcome.verdict
        << " (files written; report.md's Convergence section says where J still falls)\n";
  }
  if (outcome.held_out_improved && !*outcome.held_out_improved) {
    std::string held = request.validate.value_or("");
    for (const tune::TuneSession& s : request.validate_sessions) {
      held += (held.empty() ? "" : ", ") + s.dir.string();
    }
    err << kTuneTool << ": error: the tuned shapes did not improve the held-out objective J on "
        << held << " (files written; report.md says so)\n";
    return ExitCode::kDataError;
  }
  return ExitCode::kOk;
}

}  // namespace fhc::commands
