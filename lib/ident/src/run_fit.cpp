#include "fhc/ident/run_fit.h"

#include <optional>

#include "fhc/experiment/resolve.h"
#include "fhc/experiment/session_config.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/session/session.h"

namespace fhc::ident {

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
  return out;
}

void WriteExcitation(const ExcitationRequest& request) {
  experiment::ConfigSources sources;
  if (request.rig_file) sources.rig_file = *request.rig_file;
  const model::RigParams rig = experiment::SimRigFor(experiment::ResolveConfig(sources).config);
  WriteExcitationCsv(request.out, rig, request.options);
}

void FitPlant(const FitRequest& request, const FitHooks& hooks) {
  const FitOptions& o = request.options;
  auto warn = [&](const std::string& text) {
    if (hooks.warning) hooks.warning(text);
  };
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

  PlantFile plant;
  plant.source_session = train_session.dir.string();
  plant.validation_session =
      validate_session ? validate_session->dir.string() : plant.source_session + " (last 25 %)";
  plant.method = request.method;
  for (int robot : request.robots) {
    RobotSeries all = ExtractRobotSeries(train_session.records, robot, false);
    RobotSeries train, held_out;
    if (validate_session) {
      train = std::move(all);
      held_out = ExtractRobotSeries(validate_session->records, robot, false);
    } else {
      const auto split =
          static_cast<std::size_t>(static_cast<double>(all.size()) * (1.0 - o.validation_fraction));
      train = Slice(all, 0, split);
      held_out = Slice(all, split, all.size());
    }
    std::optional<ParamVector> truth;
    if (session_rig.simulated && session_rig.from_config) {
      truth = ParamsOf(model::MakeRobotModel(rig.robot[robot]));
    }
    RobotFit fit = FitRobot(train, held_out, rig, robot, o, truth);
    if (hooks.robot_done) hooks.robot_done(fit);
    plant.robots.push_back(std::move(fit));
  }
  WritePlantFile(request.out, plant);
}

}  // namespace fhc::ident
