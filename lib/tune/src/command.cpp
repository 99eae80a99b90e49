#include "fhc/tune/command.h"

#include <filesystem>
#include <fstream>
#include <iostream>

#include "fhc/cli/options.h"
#include "fhc/config/binder.h"
#include "fhc/core/paths.h"
#include "fhc/experiment/resolve.h"
#include "fhc/ident/plant_file.h"
#include "fhc/rig/sim_run.h"
#include "fhc/tune/tuner.h"

namespace fhc::tune {

namespace {

namespace fs = std::filesystem;

const cli::OptionSpec kOptions[] = {
    {"exercise", 'e', cli::Arg::kRequired, "NAME|FILE",
     "tuning exercise: a shipped name (elbow_flexion, shoulder_sweep, combined_reach) or an "
     "exercise .yaml / taught .csv (repeatable)",
     "", true},
    {"validate", 0, cli::Arg::kRequired, "NAME|FILE",
     "held-out exercise: default vs tuned, and an ε sweep of both"},
    {"plant", 0, cli::Arg::kRequired, "sim|FILE",
     "the plant the rollouts run on: sim = the rig config's simulated truth, or a plant.yaml "
     "from fhc-fit (both robots' identified dynamics on the rig config's geometry and sensors)",
     "sim"},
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
     "tune only these shape parameters (comma separated: release_ratio, zero_band, "
     "error_slope, band_slope, r_max, output_width)",
     "all", true},
    {"fix", 0, cli::Arg::kRequired, "LIST", "keep these shape parameters at their start value", "",
     true},
    {"out", 'o', cli::Arg::kRequired, "DIR",
     "output directory: coordinator.yaml, tuned.fll, tuned.fis, report.md"},
    {"force", 'f', cli::Arg::kNone, "", "write into an existing non-empty DIR"},
    {"format", 0, cli::Arg::kRequired, "fll|fis", "export: the engine format", "fll"},
};

constexpr const char* kEpilog =
    "fhc-tune export CONFIG [--format fll|fis] [--out FILE] writes the coordinator of a "
    "control or coordinator.yaml file as a fuzzylite / MATLAB engine (stdout by default).\n\n"
    "Exit status: 0 ok, 64 usage, 65 bad data (e.g. an exercise leaving the workspace), "
    "66 missing input, 73 cannot create the output, 78 bad config (e.g. infeasible bounds).";

constexpr std::string_view kTuneSections[] = {"weights.", "bounds.", "window.", "solver."};

bool IsTuneKey(const std::string& assignment) {
  for (std::string_view s : kTuneSections) {
    if (assignment.rfind(s, 0) == 0) return true;
  }
  return false;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  f.close();
  if (!f) throw Error(ExitCode::kCantCreate, "cannot write " + path.string());
}

ExitCode RunExport(const cli::ParsedArgs& args, std::ostream& out) {
  if (args.positionals().size() != 2) {
    throw cli::UsageError("export needs exactly one CONFIG file");
  }
  config::ConfigDocument doc;
  doc.AddFile(ResolveShipped(args.positionals()[1], "configs", ".yaml"));
  experiment::ControlSetup setup = experiment::DefaultControlSetup(model::DefaultRigParams());
  config::ReadConfig(doc, setup);
  const std::string text = ExportCoordinator(setup.coordinator_params, args.GetOr("format", "fll"));
  if (const auto file = args.Get("out")) {
    WriteText(*file, text);
  } else {
    out << text;
  }
  return ExitCode::kOk;
}

}  // namespace

ExitCode RunTune(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable table(
      kTuneTool, "--exercise A [--exercise B]... [--validate C] --out DIR [options]",
      "Shape the fuzzy coordinator's membership functions (w, δ, h, R_max, output widths; ε "
      "stays fixed) by Ceres on closed-loop simulations of the exercises, and write the "
      "tuned coordinator, its FLL/.fis engine and a before/after report.",
      kOptions, kEpilog);
  const cli::ParsedArgs args = table.Parse(argc, argv);
  if (args.help()) {
    out << table.HelpText();
    return ExitCode::kOk;
  }
  if (args.version()) {
    out << cli::VersionText(kTuneTool) << "\n";
    return ExitCode::kOk;
  }
  if (!args.positionals().empty() && args.positionals().front() == "export") {
    return RunExport(args, out);
  }
  if (!args.positionals().empty()) {
    throw cli::UsageError("unexpected argument '" + args.positionals().front() + "'");
  }
  const std::vector<std::string> exercises = args.GetAll("exercise");
  if (exercises.empty()) throw cli::UsageError("give at least one --exercise");
  if (!args.Has("out")) throw cli::UsageError("--out DIR is required");
  const std::string plant = args.GetOr("plant", "sim");
  const FreeMask free = ParseFreeMask(args.GetAll("free"), args.GetAll("fix"));

  // Tune config and capture config, each with its own --set overrides.
  std::vector<std::string> tune_sets, rig_sets;
  for (const std::string& s : args.GetAll("set"))
    (IsTuneKey(s) ? tune_sets : rig_sets).push_back(s);
  config::ConfigDocument tune_doc;
  tune_doc.AddFile(args.Has("config") ? ResolveShipped(*args.Get("config"), "configs", ".yaml")
                                      : DataRoot() / "configs/tune.yaml");
  tune_doc.ApplyOverrides(tune_sets);
  TuneSettings settings;
  config::ReadConfig(tune_doc, settings);

  experiment::ConfigSources sources;
  sources.rig_file = args.GetOr("rig", "");
  sources.control_file = args.GetOr("control", "");
  sources.overrides = rig_sets;
  const experiment::ResolvedConfig resolved = experiment::ResolveConfig(sources);
  const experiment::CaptureConfig& config = resolved.config;
  const coord::CoordinatorParams<double> start = config.control.coordinator_params;
  ValidateBounds(settings.bounds, start, settings.solver.fd_step);
  model::RigParams plant_rig = config.sim.rig;
  if (plant != "sim") {
    // kNoInput when missing, kDataError when fitted on another rig (gear ratios, winding
    // resistance or voltage limit differ from the rig config's).
    const std::array<model::RobotModel, 2> models = ident::LoadPlantModels(plant, plant_rig);
    for (std::size_t r = 0; r < 2; ++r) plant_rig.model_override[r] = models[r];
    model::ValidateRig(plant_rig);
  }

  const fs::path dir = *args.Get("out");
  std::error_code ec;
  if (fs::exists(dir) && !fs::is_empty(dir, ec) && !args.Has("force")) {
    throw Error(ExitCode::kCantCreate,
                dir.string() + " exists and is not empty (use --force to write into it)");
  }
  fs::create_directories(dir, ec);
  if (ec) throw Error(ExitCode::kCantCreate, "cannot create " + dir.string() + ": " + ec.message());

  const bool quiet = args.quiet();
  std::vector<TuneCase> cases;
  for (const std::string& name : exercises) {
    if (!quiet) err << kTuneTool << ": warm-up repetition of " << name << "\n";
    cases.emplace_back(experiment::LoadExercise(name), plant_rig, config.control, settings.window);
  }
  std::optional<TuneCase> held_out;
  if (const auto name = args.Get("validate")) {
    held_out.emplace(experiment::LoadExercise(*name), plant_rig, config.control, settings.window);
  }

  const TuneResult result = Tune(cases, start, free, settings, [&](const IterationReport& it) {
    if (quiet) return;
    err << kTuneTool << ": iteration " << it.iteration << "  J = " << it.cost * 1e6
        << " mm²·s  |g|max = " << it.gradient_norm
        << (it.step_accepted || it.iteration == 0 ? "" : "  (step rejected)") << "\n";
  });
  std::optional<ValidationResult> validation;
  if (held_out) {
    validation =
        Validate(*held_out, result.initial, result.tuned, {0.5, 0.75, 1.0, 1.5, 2.0}, settings);
  }
  const std::string report = FormatReport(result, validation ? &*validation : nullptr, settings);
  WriteText(dir / "coordinator.yaml", CoordinatorYaml(result.tuned));
  WriteText(dir / "tuned.fll", ExportCoordinator(result.tuned, "fll"));
  WriteText(dir / "tuned.fis", ExportCoordinator(result.tuned, "fis"));
  WriteText(dir / "report.md", report);
  if (!quiet) out << report;
  return ExitCode::kOk;
}

}  // namespace fhc::tune
