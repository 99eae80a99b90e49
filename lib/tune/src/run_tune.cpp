#include "fhc/tune/run_tune.h"

#include <filesystem>
#include <fstream>

#include "fhc/config/binder.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/paths.h"
#include "fhc/experiment/resolve.h"
#include "fhc/ident/plant_file.h"
#include "fhc/rig/sim_run.h"
#include "fhc/tune/coordinator_files.h"
#include "fhc/tune/tuner.h"

namespace fhc::tune {

namespace {

namespace fs = std::filesystem;

constexpr std::string_view kTuneSections[] = {"weights.", "bounds.", "window.", "solver."};

bool IsTuneKey(const std::string& assignment) {
  for (std::string_view s : kTuneSections) {
    if (assignment.rfind(s, 0) == 0) return true;
  }
  return false;
}

}  // namespace

void WriteText(const fs::path& path, const std::string& text) {
  WriteFileAtomically(path, text, ExitCode::kIoError);
}

TuneOutcome RunTuning(const TuneRequest& request, const TuneHooks& hooks) {
  const std::vector<std::string>& exercises = request.exercises;
  const std::string& plant = request.plant;
  const FreeMask& free = request.free;

  // Tune config and capture config, each with its own --set overrides.
  std::vector<std::string> tune_sets, rig_sets;
  for (const std::string& s : request.overrides) (IsTuneKey(s) ? tune_sets : rig_sets).push_back(s);
  config::ConfigDocument tune_doc;
  tune_doc.AddFile(request.config_file ? ResolveShipped(*request.config_file, "configs", ".yaml")
                                       : DataRoot() / "configs/tune.yaml");
  tune_doc.ApplyOverrides(tune_sets);
  TuneSettings settings;
  config::ReadConfig(tune_doc, settings);

  experiment::ConfigSources sources;
  sources.rig_file = request.rig_file;
  sources.control_file = request.control_file;
  sources.overrides = rig_sets;
  const experiment::ResolvedConfig resolved = experiment::ResolveConfig(sources);
  const experiment::CaptureConfig& config = resolved.config;
  const coord::CoordinatorParams<double> start = config.control.coordinator_params;
  ValidateBounds(settings.bounds, start, settings.solver.fd_step);
  model::RigParams plant_rig = config.sim.rig;
  if (plant != "sim") {
    // kNoInput when missing, kDataError when fitted on another rig (gear ratios, winding
    // resistance or voltage limit differ from the rig config's); a plant fhc-fit rejected
    // only with --force.
    ident::RequireAcceptedPlant(ident::ReadPlantFile(plant), plant, request.force);
    const std::array<model::RobotModel, 2> models = ident::LoadPlantModels(plant, plant_rig);
    for (std::size_t r = 0; r < 2; ++r) plant_rig.model_override[r] = models[r];
    model::ValidateRig(plant_rig);
  }

  const fs::path dir = request.out;
  std::error_code ec;
  if (fs::exists(dir) && !fs::is_empty(dir, ec) && !request.force) {
    throw Error(ExitCode::kCantCreate,
                dir.string() + " exists and is not empty (use --force to write into it)");
  }
  fs::create_directories(dir, ec);
  if (ec) throw Error(ExitCode::kCantCreate, "cannot create " + dir.string() + ": " + ec.message());

  const experiment::TrajectoryLimits limits{config.safety.joint_margin,
                                            config.safety.max_joint_speed};
  std::vector<TuneCase> cases;
  for (const std::string& name : exercises) {
    if (hooks.note) hooks.note("warm-up repetition of " + name);
    cases.emplace_back(experiment::LoadExercise(name), plant_rig, config.control, settings.window,
                       limits);
  }
  std::optional<TuneCase> held_out;
  if (const auto& name = request.validate) {
    held_out.emplace(experiment::LoadExercise(*name), plant_rig, config.control, settings.window,
                     limits);
  }

  const TuneResult result = Tune(cases, start, free, settings, [&](const IterationReport& it) {
    if (hooks.iteration) hooks.iteration(it);
  });
  std::optional<ValidationResult> validation;
  if (held_out) {
    validation =
        Validate(*held_out, result.initial, result.tuned, {0.5, 0.75, 1.0, 1.5, 2.0}, settings);
  }
  const std::string report = FormatReport(result, validation ? &*validation : nullptr, settings);
  WriteText(dir / "coordinator.yaml", CoordinatorYaml(result.tuned));
  CoordinatorExportOptions files;
  files.fis = true;
  WriteCoordinatorFiles(result.tuned, files, dir / "tuned");
  WriteText(dir / "report.md", report);
  TuneOutcome outcome;
  outcome.report = report;
  outcome.termination = result.termination;
  outcome.at_bound = result.at_bound;
  if (validation) outcome.held_out_improved = HeldOutImproved(*validation, settings.weights);
  return outcome;
}

}  // namespace fhc::tune
