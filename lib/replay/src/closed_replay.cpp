#include "fhc/replay/closed_replay.h"

#include <utility>

#include "fhc/core/status.h"
#include "fhc/rig/capture.h"
#include "fhc/rig/sim_daq.h"
#include "fhc/session/config.h"
#include "fhc/session/number_format.h"

namespace fhc::replay {
namespace {

bool HasKey(const YAML::Node& root, const char* key) {
  return root.IsMap() && root[key].IsDefined() && !root[key].IsNull();
}

std::string SessionYaml(const session::Session& s) {
  return (s.dir / std::string(session::kSessionYaml)).string();
}

}  // namespace

SessionSetup ReadSessionSetup(const session::Session& s, std::span<const std::string> overrides) {
  SessionSetup setup;
  YAML::Node node = YAML::Clone(s.metadata.config);
  session::ConfigDocument doc;
  if (node.IsMap() && node.size() > 0) {
    // Keys fhc-capture and fhc-replay add beside the capture config proper.
    if (HasKey(node, "mode")) {
      if (!node["mode"].IsScalar()) {
        throw Error(ExitCode::kDataError, SessionYaml(s) + ": config.mode is not a scalar");
      }
      setup.capture_mode = node["mode"].Scalar();
      node.remove("mode");
    }
    node.remove(kReplayConfigKey);
    doc.AddNode(node, SessionYaml(s) + " (config)");
    setup.has_config = true;
  } else if (node.IsDefined() && !node.IsNull() && !node.IsMap()) {
    throw Error(ExitCode::kDataError, SessionYaml(s) + ": config is not a mapping");
  }
  doc.ApplyOverrides(overrides);

  // The defaults of the channel map and the controllers derive from the simulated rig and
  // the loop rate, and the controllers' rate and geometry are the loop's and the rig's:
  // the same derivation rig::ResolveConfig applies to the files of a capture.
  rig::SimSection sim;
  rig::LoopSettings loop;
  if (HasKey(doc.root(), "sim")) session::ReadConfig(doc, sim, "sim");
  if (HasKey(doc.root(), "loop")) session::ReadConfig(doc, loop, "loop");
  rig::CaptureConfig config = rig::DefaultCaptureConfig(sim.rig, loop.rate_hz);
  session::ReadConfig(doc, config);
  config.sim.rig.control_period = 1.0 / config.loop.rate_hz;
  config.control.rate_hz = config.loop.rate_hz;
  for (std::size_t r = 0; r < 2; ++r) {
    config.control.geometry[r] = config.sim.rig.robot[r].geometry;
  }
  rig::ValidateCaptureConfig(config);
  setup.config = std::move(config);
  return setup;
}

model::RigParams SessionTruthPlant::Rig(const SessionSetup& setup,
                                        const session::Session& /*session*/) const {
  if (setup.config.backend != "sim") {
    throw Error(ExitCode::kDataError,
                "the session was recorded on the " + setup.config.backend +
                    " backend: it has no simulated truth to re-run (closed mode on hardware "
                    "sessions needs a plant identified by fhc-fit)");
  }
  return rig::SimRigFor(setup.config);
}

rig::CaptureConfig RunConfig(const SessionSetup& setup, coord::CoordinatorType type,
                             double epsilon) {
  rig::CaptureConfig c = setup.config;
  c.control.coordinator = type;
  c.control.coordinator_params.epsilon = epsilon;
  // A replay computes as fast as it can; the simulated rig's time advances per tick
  // whatever the pace, so only the loop timing columns depend on it.
  c.loop.pace = rig::Pace::kFree;
  return c;
}

ClosedRun ReplayClosed(const session::Session& session, const SessionSetup& setup,
                       coord::CoordinatorType type, double epsilon, const PlantSource& plant,
                       const std::filesystem::path& out, bool force, const YAML::Node& provenance,
                       const std::function<void(long, long)>& progress) {
  if (!setup.has_config) {
    throw Error(ExitCode::kDataError,
                "the session has no resolved config in session.yaml: closed mode needs the "
                "exercise, controllers and rig it ran with (signal mode does not)");
  }
  if (setup.capture_mode == "teach") {
    throw Error(ExitCode::kDataError,
                "a teach-in session (drives off, no controllers) cannot be replayed in closed "
                "mode");
  }
  rig::ResolvedConfig resolved;
  resolved.config = RunConfig(setup, type, epsilon);
  resolved.resolved = session::WriteConfig(resolved.config);
  resolved.resolved[kReplayConfigKey] = provenance;
  rig::SimDaq device(plant.Rig(setup, session));
  ClosedRun run;
  rig::CaptureHooks hooks;
  hooks.progress = [&](long done, long total) {
    if (done == 0) run.records.reserve(static_cast<std::size_t>(total));
    if (progress) progress(done, total);
  };
  hooks.record = [&run](const session::TickRecord& r) { run.records.push_back(r); };
  // A sweep runs one job per core: each job formats its own rows.
  hooks.write_on_loop_thread = true;
  const rig::CaptureResult result =
      rig::CaptureWith(resolved, device, &device, out, force, /*teach=*/false, hooks);
  run.status = result.status;
  if (result.trip) {
    run.note = "safety stop at t = " + session::FormatYamlNumber(result.trip->t) + " s (" +
               std::string(rig::TripCauseName(result.trip->cause)) + ")";
  }
  return run;
}

}  // namespace fhc::replay
