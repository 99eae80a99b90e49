#include "fhc/tune/run_tune.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "fhc/config/binder.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/dir_lock.h"
#include "fhc/core/number_format.h"
#include "fhc/core/paths.h"
#include "fhc/experiment/resolve.h"
#include "fhc/ident/plant_file.h"
#include "fhc/replay/fitted_plant.h"
#include "fhc/rig/sim_run.h"
#include "fhc/tune/coordinator_files.h"
#include "fhc/tune/session_case.h"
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

namespace {

// What the tuning runs on: the rollout cases, the held-out ones, the starting shape and a
// statement of where they came from.
struct TuningData {
  std::vector<TuneCase> cases;
  std::vector<TuneCase> held_out;
  coord::CoordinatorParams<double> start;
  ReportProvenance report;
  std::vector<std::string> header;  ///< coordinator.yaml's provenance lines
  std::string subject;
  TunedCoordinator coordinator = TunedCoordinator::kFuzzy;
  FreeMask free = kAllFree;
};

// The free set: --free/--fix against the coordinator the config selects.
FreeMask FreeSetFor(const TuneRequest& request, TunedCoordinator which) {
  if (which == TunedCoordinator::kFuzzy && request.free_lists.empty() &&
      request.fix_lists.empty()) {
    return request.free;
  }
  return ParseFreeMask(request.free_lists, request.fix_lists, which);
}

std::string Mm(double metres) { return FormatShortest(metres * 1e3) + " mm"; }

std::string Joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// Shipped exercises (or exercise files) on the rig config's simulated truth or a plant.yaml.
TuningData ExerciseData(const TuneRequest& request, const std::vector<std::string>& rig_sets,
                        const TuneSettings& settings, const TuneHooks& hooks) {
  experiment::ConfigSources sources;
  sources.rig_file = request.rig_file;
  sources.control_file = request.control_file;
  sources.overrides = rig_sets;
  const experiment::ResolvedConfig resolved = experiment::ResolveConfig(sources);
  const experiment::CaptureConfig& config = resolved.config;
  TuningData data;
  const bool predictive = config.control.coordinator == coord::CoordinatorType::kPredictive;
  data.coordinator = predictive ? TunedCoordinator::kPredictive : TunedCoordinator::kFuzzy;
  data.free = FreeSetFor(request, data.coordinator);
  data.start = config.control.coordinator_params;
  if (predictive) {
    ValidatePredictiveBounds(settings.bounds, data.start, settings.solver.fd_step,
                             1.0 / config.control.rate_hz);
  } else {
    ValidateBounds(settings.bounds, data.start, settings.solver.fd_step);
  }
  model::RigParams plant_rig = config.sim.rig;
  const std::string& plant = request.plant;
  if (plant != "sim") {
    // kNoInput when missing, kDataError when fitted on another rig (gear ratios, winding
    // resistance or voltage limit differ from the rig config's); a plant fhc-fit rejected
    // only with --force.
    ident::RequireAcceptedPlant(ident::ReadPlantFile(plant), plant, request.force);
    const std::array<model::RobotModel, 2> models = ident::LoadPlantModels(plant, plant_rig);
    for (std::size_t r = 0; r < 2; ++r) plant_rig.model_override[r] = models[r];
    model::ValidateRig(plant_rig);
  }
  const experiment::TrajectoryLimits limits{config.safety.joint_margin,
                                            config.safety.max_joint_speed};
  for (const std::string& name : request.exercises) {
    if (hooks.note) hooks.note("warm-up repetition of " + name);
    data.cases.emplace_back(experiment::LoadExercise(name), plant_rig, config.control,
                            settings.window, limits);
  }
  if (const auto& name = request.validate) {
    data.held_out.emplace_back(experiment::LoadExercise(*name), plant_rig, config.control,
                               settings.window, limits);
  }
  const std::string rig =
      request.rig_file.empty() ? "configs/rig/sim.yaml" : request.rig_file.string();
  const std::string control =
      request.control_file.empty() ? "configs/control.yaml" : request.control_file.string();
  const std::string plant_text = plant == "sim" ? "the simulated truth of " + rig
                                                : "fitted plant " + plant + " (on " + rig + ")";
  const std::string eps = Mm(data.start.epsilon);
  data.report.markdown =
      "Data: exercises " + Joined(request.exercises) +
      (request.validate ? "; held out: " + *request.validate : "") + ".  \nPlant: " + plant_text +
      ".  \nCoordinator: " + (predictive ? "predictive" : "fuzzy") + ", ε = " + eps + ", start " +
      (predictive ? "parameters" : "shape") + " from " + control + ".\n";
  data.header = {
      "tuned on exercises " + Joined(request.exercises) +
          (request.validate ? " (held out: " + *request.validate + ")" : ""),
      "plant: " + plant_text,
      std::string("coordinator: ") + (predictive ? "predictive" : "fuzzy") + ", epsilon " + eps};
  return data;
}

// The report's data paragraph and session table and the tuned files' header lines of a tune
// on recorded sessions.
void DescribeSessionData(const std::vector<SessionCaseSource>& training,
                         const std::vector<SessionCaseSource>& held, const TuneSettings& settings,
                         TuningData& data) {
  const std::string subject = data.subject.empty() ? "none recorded" : data.subject;
  const std::string eps = Mm(data.start.epsilon);
  const bool predictive = data.coordinator == TunedCoordinator::kPredictive;
  const char* coordinator = predictive ? "predictive" : "fuzzy";
  std::ostringstream md;
  md << "Subject: " << subject << ".  \nCoordinator: " << coordinator << ", ε = " << eps
     << ", start " << (predictive ? "parameters" : "shape")
     << ": the coordinator the sessions were recorded with.  \nScored: "
     << (settings.window.start > 0 || settings.window.end > 0
             ? "t = " + FormatShortest(settings.window.start) + "–" +
                   (settings.window.end > 0 ? FormatShortest(settings.window.end) + " s"
                                            : std::string("end"))
             : std::string("the whole run"))
     << " of each session's re-run.\n\n"
     << "| role | session | exercise | status | re-run | plant |\n|---|---|---|---|---|---|\n";
  auto rows = [&](const std::vector<SessionCaseSource>& list, const char* role) {
    for (const SessionCaseSource& s : list) {
      md << "| " << role << " | " << s.name << " | " << s.setup.config.exercise.name << " | "
         << s.status << " | "
         << (s.span > 0 ? "0–" + FormatShortest(s.span) + " s (recorded span)" : "whole exercise")
         << " | " << s.plant << " |\n";
    }
  };
  rows(training, "training");
  rows(held, "held out");
  data.report.sessions = true;
  data.report.markdown = md.str();
  std::vector<std::string> names, held_names;
  for (const SessionCaseSource& s : training) names.push_back(s.name + " [" + s.plant + "]");
  for (const SessionCaseSource& s : held) held_names.push_back(s.name + " [" + s.plant + "]");
  data.header = {"tuned on sessions of subject " + subject + ": " + Joined(names)};
  if (!held_names.empty()) data.header.push_back("held out: " + Joined(held_names));
  data.header.push_back(std::string("coordinator: ") + coordinator + ", epsilon " + eps);
}

// Recorded sessions, each on its fitted plant or its own simulated truth with the load closed
// replay gives it, under its own recorded config.
TuningData SessionData(const TuneRequest& request, const std::vector<std::string>& rig_sets,
                       const TuneSettings& settings, const TuneHooks& hooks) {
  const auto load = config::ParseEnum<replay::LoadSource>(request.load);
  if (!load) {
    throw Error(ExitCode::kUsage,
                "--load: '" + request.load + "' is not one of auto, arm, estimated");
  }
  const replay::SessionTruthPlant truth;
  std::map<fs::path, std::unique_ptr<replay::FittedPlant>> fitted;
  auto plant_for = [&](const TuneSession& s) -> const replay::PlantSource* {
    const fs::path file = !s.plant.empty()         ? s.plant
                          : request.plant != "sim" ? fs::path(request.plant)
                                                   : fs::path();
    if (file.empty()) return &truth;
    std::unique_ptr<replay::FittedPlant>& p = fitted[file];
    if (!p) p = std::make_unique<replay::FittedPlant>(file, *load, request.force);
    return p.get();
  };
  auto read = [&](const std::vector<TuneSession>& list) {
    std::vector<SessionCaseSource> out;
    for (const TuneSession& s : list) {
      out.push_back(ReadSessionCase({s.dir, s.subject, plant_for(s)}, rig_sets));
    }
    return out;
  };
  const std::vector<SessionCaseSource> training = read(request.sessions);
  const std::vector<SessionCaseSource> held = read(request.validate_sessions);
  for (const SessionCaseSource& h : held) {
    for (const SessionCaseSource& t : training) {
      if (fs::equivalent(h.dir, t.dir)) {
        throw Error(ExitCode::kUsage, h.name + " is both a training and a held-out session");
      }
    }
  }
  TuningData data;
  std::vector<SessionCaseSource> all = training;
  all.insert(all.end(), held.begin(), held.end());
  // One coordinator for all (kConfig naming two sessions of different types); the predictive
  // one re-runs on each session's recorded loop period and IMC λ (TuneCase, as signal replay).
  data.coordinator = CommonCoordinator(all);
  data.free = FreeSetFor(request, data.coordinator);
  data.subject = CommonSubject(training, held);
  data.start = CommonStartShape(all);
  if (data.coordinator == TunedCoordinator::kPredictive) {
    // Every stencil point must be a valid coordinator at every session's loop period: the
    // longest period is the one the time bounds must clear.
    double period = 0;
    for (const SessionCaseSource& s : all) {
      period = std::max(period, 1.0 / s.setup.config.control.rate_hz);
    }
    ValidatePredictiveBounds(settings.bounds, data.start, settings.solver.fd_step, period);
  } else {
    ValidateBounds(settings.bounds, data.start, settings.solver.fd_step);
  }

  auto build = [&](const SessionCaseSource& s, std::vector<TuneCase>& into) {
    if (hooks.note) hooks.note("warm-up repetition of " + s.name);
    const experiment::CaptureConfig& c = s.setup.config;
    into.emplace_back(s.name, "session " + s.name + " (exercise '" + c.exercise.name + "')",
                      c.exercise, s.rig, c.control, settings.window,
                      experiment::TrajectoryLimits{c.safety.joint_margin, c.safety.max_joint_speed},
                      s.span);
  };
  for (const SessionCaseSource& s : training) build(s, data.cases);
  for (const SessionCaseSource& s : held) build(s, data.held_out);

  DescribeSessionData(training, held, settings, data);
  return data;
}

}  // namespace

TuneOutcome RunTuning(const TuneRequest& request, const TuneHooks& hooks) {
  const bool on_sessions = !request.sessions.empty();
  if (on_sessions && (!request.exercises.empty() || request.validate)) {
    throw Error(ExitCode::kUsage, "tune on exercises or on recorded sessions, not both");
  }
  if (!on_sessions && !request.validate_sessions.empty()) {
    throw Error(ExitCode::kUsage, "held-out sessions need training sessions (--session)");
  }
  if (on_sessions && (!request.rig_file.empty() || !request.control_file.empty())) {
    throw Error(ExitCode::kUsage,
                "--rig and --control do not apply to recorded sessions: each runs under the "
                "config its session.yaml records (change a value with --set)");
  }

  // Tune config and capture config, each with its own --set overrides.
  std::vector<std::string> tune_sets, rig_sets;
  for (const std::string& s : request.overrides) (IsTuneKey(s) ? tune_sets : rig_sets).push_back(s);
  config::ConfigDocument tune_doc;
  tune_doc.AddFile(request.config_file ? ResolveShipped(*request.config_file, "configs", ".yaml")
                                       : DataRoot() / "configs/tune.yaml");
  tune_doc.ApplyOverrides(tune_sets);
  TuneSettings settings;
  config::ReadConfig(tune_doc, settings);

  const fs::path dir = request.out;
  std::error_code ec;
  if (fs::exists(dir) && !fs::is_empty(dir, ec) && !request.force) {
    throw Error(ExitCode::kCantCreate,
                dir.string() + " exists and is not empty (use --force to write into it)");
  }
  TuningData data = on_sessions ? SessionData(request, rig_sets, settings, hooks)
                                : ExerciseData(request, rig_sets, settings, hooks);
  fs::create_directories(dir, ec);
  if (ec) throw Error(ExitCode::kCantCreate, "cannot create " + dir.string() + ": " + ec.message());
  // Held for the whole tune: a second fhc-tune (or any fhc run) into this directory refuses
  // (73) instead of replacing this one's coordinator and report with its own.
  const DirectoryLock lock(dir);

  const TuneResult result =
      Tune(data.cases, data.start, data.free, settings, [&](const IterationReport& it) {
        if (hooks.iteration) hooks.iteration(it);
      });
  std::optional<ValidationResult> validation;
  if (!data.held_out.empty()) {
    validation =
        Validate(data.held_out, result.initial, result.tuned, {0.5, 0.75, 1.0, 1.5, 2.0}, settings);
  }
  const std::string report =
      FormatReport(result, validation ? &*validation : nullptr, settings, data.report);
  WriteText(dir / "coordinator.yaml", CoordinatorYaml(result.tuned, data.header, data.coordinator));
  if (data.coordinator == TunedCoordinator::kFuzzy) {  // the predictive one is no fuzzy engine
    CoordinatorExportOptions files;
    files.fis = true;
    WriteCoordinatorFiles(result.tuned, files, dir / "tuned");
  }
  WriteText(dir / "report.md", report);
  TuneOutcome outcome;
  outcome.report = report;
  outcome.termination = result.termination;
  outcome.verdict = result.verdict;
  outcome.converged = result.converged;
  for (const ParameterDiagnosis& p : result.diagnosis.params) {
    if (!p.why.empty()) {
      outcome.binds.push_back(std::string(ParamName(p.index)) + ": " + p.why);
    }
  }
  outcome.at_bound = result.at_bound;
  outcome.subject = data.subject;
  if (validation) outcome.held_out_improved = HeldOutImproved(*validation, settings.weights);
  return outcome;
}

}  // namespace fhc::tune
