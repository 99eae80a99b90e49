#include "fhc/ident/run_fit.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "fhc/experiment/resolve.h"
#include "fhc/experiment/session_config.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/session/session.h"

namespace fhc::ident {
namespace {
SessionLoad LoadOf(const session::Session& s);
}  // namespace

SessionRig ReadSessionRig(const session::Session& s) {
  SessionRig out;
  out.rig = model::DefaultRigParams();
  experiment::SessionConfig setup;
  try {
    setup = experiment::ReadSessionConfig(s);
  } catch (const Error& e) {
    // The session's own config is at fault (fit takes no overrides): bad data.
    throw Error(ExitCode::kDataError, e.what());
  }
  if (!setup.has_config) return out;
  out.rig = setup.config.sim.rig;  // control period 1 / loop.rate_hz, as captured
  out.from_config = true;
  out.simulated = setup.config.backend == "sim";
  out.load = LoadOf(s);
  return out;
}

void WriteExcitation(const ExcitationRequest& request) {
  experiment::ConfigSources sources;
  if (request.rig_file) sources.rig_file = *request.rig_file;
  const model::RigParams rig = experiment::SimRigFor(experiment::ResolveConfig(sources).config);
  WriteExcitationCsv(request.out, rig, request.options);
}

namespace {

namespace fs = std::filesystem;

// `inner` is `dir` or lies below it (both made absolute; neither need exist).
bool IsWithin(const fs::path& inner, const fs::path& dir) {
  const fs::path rel = fs::weakly_canonical(inner).lexically_relative(fs::weakly_canonical(dir));
  return !rel.empty() && *rel.begin() != "..";
}

// The session's load from its config: the arm as the sim ran it (sim.rig and the exercise
// must both attach it) and every load event before the last record.
SessionLoad LoadOf(const session::Session& s) {
  SessionLoad load;
  experiment::SessionConfig setup;
  try {
    setup = experiment::ReadSessionConfig(s);
  } catch (const Error& e) {
    throw Error(ExitCode::kDataError, e.what());
  }
  if (!setup.has_config || s.records.empty()) return load;
  const model::RigParams run = experiment::SimRigFor(setup.config);
  load.known = true;
  load.arm_attached = run.arm_attached;
  for (const model::LoadEvent& e : run.load_events) {
    if (e.time <= s.records.back().t) load.load_event_times.push_back(e.time);
  }
  return load;
}

struct RobotData {
  RobotSeries train, held_out;
};

// The training and held-out series of `robot`: the whole session and the validation session,
// or the session split at 1 − validation_fraction.
RobotData SplitRobot(const session::Session& train_session,
                     const std::optional<session::Session>& validate_session, int robot,
                     const FitOptions& o) {
  RobotSeries all = ExtractRobotSeries(train_session.records, robot, false);
  RobotData d;
  if (validate_session) {
    d.train = std::move(all);
    d.held_out = ExtractRobotSeries(validate_session->records, robot, false);
  } else {
    const auto split =
        static_cast<std::size_t>(static_cast<double>(all.size()) * (1.0 - o.validation_fraction));
    d.train = Slice(all, 0, split);
    d.held_out = Slice(all, split, all.size());
  }
  return d;
}

std::string Joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : "; ") + s;
  return out;
}

}  // namespace

void CheckFitOutput(const FitRequest& request) {
  const fs::path& out = request.out;
  std::vector<fs::path> inputs = {request.session};
  if (request.validate) inputs.push_back(*request.validate);
  for (const fs::path& in : inputs) {
    if (IsWithin(out, in)) {
      throw Error(ExitCode::kUsage, "--out " + out.string() + " is inside the input session " +
                                        in.string() + "; write the plant outside it");
    }
  }
  if (fs::exists(out) && !request.force) {
    throw Error(ExitCode::kCantCreate, out.string() + " exists (use --force to overwrite it)");
  }
  if (fs::is_directory(out)) {
    throw Error(ExitCode::kCantCreate, out.string() + " is a directory, not a plant file");
  }
}

FitOutcome FitPlant(const FitRequest& request, const FitHooks& hooks) {
  FitOptions o = request.options;
  // The regressor's condition number is the gate's excitation measure.
  o.ee.max_condition = std::min(o.ee.max_condition, request.gate.max_condition);
  auto warn = [&](const std::string& text) {
    if (hooks.warning) hooks.warning(text);
  };
  CheckFitOutput(request);
  const session::Session train_session = session::ReadSession(request.session);
  std::optional<session::Session> validate_session;
  if (request.validate) validate_session = session::ReadSession(*request.validate);
  for (const auto& w : train_session.warnings) warn(w);
  const SessionRig session_rig = ReadSessionRig(train_session);
  const model::RigParams& rig = session_rig.rig;
  if (!session_rig.from_config) {
    warn(train_session.dir.string() +
         " has no resolved config: using the default lab rig's "
         "structure and fixed parameters");
  }

  // The gate before the fit, on every robot at once, so one refusal names every reason.
  std::vector<RobotData> data;
  FitOutcome outcome;
  for (int robot : request.robots) {
    data.push_back(SplitRobot(train_session, validate_session, robot, o));
    for (std::string& p : PreFitProblems(data.back().train, rig, session_rig.load, request.gate))
      outcome.reasons.push_back(std::move(p));
    if (validate_session) {
      for (std::string& p :
           PreFitProblems(data.back().held_out, rig, LoadOf(*validate_session), request.gate))
        outcome.reasons.push_back("validation session: " + p);
    }
  }
  if (!outcome.reasons.empty() && !request.force) {
    throw Error(ExitCode::kDataError, train_session.dir.string() +
                                          " cannot identify the model: " + Joined(outcome.reasons) +
                                          ". Remedy: " + kExcitationRemedy +
                                          " (--force fits anyway and marks the plant rejected)");
  }

  PlantFile plant;
  plant.source_session = train_session.dir.string();
  plant.validation_session =
      validate_session ? validate_session->dir.string() : plant.source_session + " (last 25 %)";
  plant.method = request.method;
  for (std::size_t i = 0; i < request.robots.size(); ++i) {
    const int robot = request.robots[i];
    std::optional<ParamVector> truth;
    if (session_rig.simulated && session_rig.from_config) {
      truth = ParamsOf(model::MakeRobotModel(rig.robot[robot]));
    }
    RobotFit fit = FitRobot(data[i].train, data[i].held_out, rig, robot, o, truth);
    fit.problems = PostFitProblems(fit, rig.robot[robot].geometry, request.gate);
    for (const std::string& p : fit.problems) outcome.reasons.push_back(p);
    if (hooks.robot_done) hooks.robot_done(fit);
    plant.robots.push_back(std::move(fit));
  }
  outcome.accepted = outcome.reasons.empty();
  plant.verdict = outcome.accepted ? "accepted" : "rejected";
  plant.reasons = outcome.reasons;
  if (outcome.accepted || request.force) {
    WritePlantFile(request.out, plant);
    outcome.written = true;
  }
  return outcome;
}

}  // namespace fhc::ident
