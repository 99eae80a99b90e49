#include "fhc/replay/closed_replay.h"

#include <utility>

#include "fhc/config/binder.h"
#include "fhc/core/number_format.h"
#include "fhc/core/status.h"
#include "fhc/experiment/resolve.h"
#include "fhc/rig/capture.h"
#include "fhc/rig/sim_daq.h"
#include "fhc/session/metrics.h"

namespace fhc::replay {
namespace fs = std::filesystem;

model::RigParams SessionTruthPlant::Rig(const experiment::SessionConfig& setup,
                                        const session::Session& /*session*/) const {
  if (setup.config.backend != "sim") {
    throw Error(ExitCode::kDataError,
                "the session was recorded on the " + setup.config.backend +
                    " backend: it has no simulated truth to re-run (closed mode on hardware "
                    "sessions needs a plant identified by fhc-fit)");
  }
  return experiment::SimRigFor(setup.config);
}

void RequireRerunnable(const experiment::SessionConfig& setup, std::string_view purpose,
                       std::string_view aside) {
  const std::string p(purpose), a(aside);
  if (!setup.has_config) {
    throw Error(ExitCode::kDataError, "the session has no resolved config in session.yaml: " + p +
                                          " needs the exercise, controllers and rig it ran with" +
                                          a);
  }
  if (setup.capture_mode == "teach") {
    throw Error(ExitCode::kDataError,
                "a teach-in session (drives off, no controllers) cannot be re-run: " + p +
                    " needs the controllers it ran with");
  }
  if (setup.config.exercise.waypoints.empty() && setup.config.exercise.csv.empty()) {
    throw Error(ExitCode::kDataError,
                "the session's config has no exercise (no waypoints, no trajectory CSV): " + p +
                    " re-runs the exercise the session followed" + a);
  }
}

double RerunSpan(const session::Session& session) {
  if (session.metadata.status == session::SessionStatus::kComplete) return 0.0;
  const double span = session.records.empty() ? 0.0 : session.records.back().t;
  if (!(span > 0.0)) {
    throw Error(ExitCode::kDataError, "the session recorded no time span to re-run (status '" +
                                          std::string(config::EnumName(session.metadata.status)) +
                                          "')");
  }
  return span;
}

experiment::CaptureConfig RunConfig(const experiment::SessionConfig& setup,
                                    coord::CoordinatorType type, double epsilon) {
  experiment::CaptureConfig c = setup.config;
  c.control.coordinator = type;
  c.control.coordinator_params.epsilon = epsilon;
  // A replay computes as fast as it can; the simulated rig's time advances per tick
  // whatever the pace, so only the loop timing columns depend on it.
  c.loop.pace = experiment::Pace::kFree;
  return c;
}

model::RigParams ClosedSession::CheckedRig(const session::Session& session,
                                           const experiment::SessionConfig& setup,
                                           const PlantSource& plant) {
  RequireRerunnable(setup, "closed mode", " (signal mode does not)");
  RerunSpan(session);  // refuses a session with no span to re-run
  return plant.Rig(setup, session);
}

experiment::CaptureConfig ClosedSession::BaseConfig(const session::Session& session,
                                                    const experiment::SessionConfig& setup,
                                                    std::string& span_note) {
  experiment::CaptureConfig config = RunConfig(setup, setup.config.control.coordinator,
                                               setup.config.control.coordinator_params.epsilon);
  // A session that did not run to its end (unfinished, interrupted, safety-stopped) is
  // re-run over the span it recorded, not the whole exercise, so its runs compare like
  // with like; the run's note says so.
  if (const double span = RerunSpan(session); span > 0.0) {
    config.exercise.duration = span;
    span_note = "recorded span only (0-" + FormatYamlNumber(span) + " s of a session '" +
                std::string(config::EnumName(session.metadata.status)) + "')";
  }
  return config;
}

// The refusals in the order a run made them when it built everything itself: the session's,
// the plant's, then the exercise's (CapturePlan).
ClosedSession::ClosedSession(const session::Session& session,
                             const experiment::SessionConfig& setup, const PlantSource& plant)
    : rig_(CheckedRig(session, setup, plant)),
      plan_(BaseConfig(session, setup, span_note_), /*teach=*/false, /*sim=*/true) {}

ClosedRun ReplayClosed(const ClosedSession& prepared, coord::CoordinatorType type, double epsilon,
                       const fs::path& out, bool force, const YAML::Node& provenance,
                       const std::function<void(long, long)>& progress, bool write_samples) {
  coord::CoordinatorParams<double> params = prepared.plan().config().control.coordinator_params;
  params.epsilon = epsilon;
  YAML::Node stored(YAML::NodeType::Map);
  stored[experiment::kReplayConfigKey] = provenance;
  rig::SimDaq device(prepared.rig());
  ClosedRun run;
  rig::CaptureHooks hooks;
  hooks.progress = [&](long done, long total) {
    if (done == 0 && write_samples) run.records.reserve(static_cast<std::size_t>(total));
    if (progress) progress(done, total);
  };
  // The records are kept only for a caller that writes them (a summary-only run holds none
  // of its ticks); the metrics accumulate in the capture as the loop runs.
  if (write_samples) {
    hooks.record = [&run](const session::TickRecord& r) { run.records.push_back(r); };
  }
  // A sweep runs one job per core: each job formats its own rows.
  hooks.write_on_loop_thread = true;
  hooks.write_samples = write_samples;
  // A summary-only run is computed in a partial directory removed if the sweep dies: its
  // only session.yaml is the final one (as in signal mode).
  hooks.announce = write_samples;
  const rig::CaptureResult result =
      rig::CaptureWith(prepared.plan(), type, params, stored, device, &device, out, force, hooks);
  run.metrics = result.metrics;
  run.status = result.status;
  run.note = prepared.span_note();
  if (result.trip) {
    run.cause = "safety stop at t = " + FormatYamlNumber(result.trip->t) + " s (" +
                std::string(rig::TripCauseName(result.trip->cause)) + ")";
    run.note += std::string(run.note.empty() ? "" : "; ") + run.cause;
  }
  return run;
}

ClosedRun ReplayClosed(const session::Session& session, const experiment::SessionConfig& setup,
                       coord::CoordinatorType type, double epsilon, const PlantSource& plant,
                       const fs::path& out, bool force, const YAML::Node& provenance,
                       const std::function<void(long, long)>& progress, bool write_samples) {
  const ClosedSession prepared(session, setup, plant);
  return ReplayClosed(prepared, type, epsilon, out, force, provenance, progress, write_samples);
}

}  // namespace fhc::replay
