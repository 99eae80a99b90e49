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

ClosedRun ReplayClosed(const session::Session& session, const experiment::SessionConfig& setup,
                       coord::CoordinatorType type, double epsilon, const PlantSource& plant,
                       const std::filesystem::path& out, bool force, const YAML::Node& provenance,
                       const std::function<void(long, long)>& progress, bool write_samples) {
  RequireRerunnable(setup, "closed mode", " (signal mode does not)");
  experiment::ResolvedConfig resolved;
  resolved.config = RunConfig(setup, type, epsilon);
  // A session that did not run to its end (unfinished, interrupted, safety-stopped) is
  // re-run over the span it recorded, not the whole exercise, so its runs compare like
  // with like; the run's note says so.
  std::string span_note;
  if (const double span = RerunSpan(session); span > 0.0) {
    resolved.config.exercise.duration = span;
    span_note = "recorded span only (0-" + FormatYamlNumber(span) + " s of a session '" +
                std::string(config::EnumName(session.metadata.status)) + "')";
  }
  resolved.resolved = config::WriteConfig(resolved.config);
  resolved.resolved[experiment::kReplayConfigKey] = provenance;
  rig::SimDaq device(plant.Rig(setup, session));
  ClosedRun run;
  rig::CaptureHooks hooks;
  hooks.progress = [&](long done, long total) {
    if (done == 0 && write_samples) run.records.reserve(static_cast<std::size_t>(total));
    if (progress) progress(done, total);
  };
  // The metrics accumulate as the loop runs; the records are kept only for a caller that
  // writes them (a summary-only run holds none of its ticks).
  session::MetricsAccumulator metrics(epsilon);
  hooks.record = [&run, &metrics, write_samples](const session::TickRecord& r) {
    metrics.Add(r);
    if (write_samples) run.records.push_back(r);
  };
  // A sweep runs one job per core: each job formats its own rows.
  hooks.write_on_loop_thread = true;
  hooks.write_samples = write_samples;
  const rig::CaptureResult result =
      rig::CaptureWith(resolved, device, &device, out, force, /*teach=*/false, hooks);
  run.metrics = metrics.Result();
  run.status = result.status;
  run.note = span_note;
  if (result.trip) {
    run.cause = "safety stop at t = " + FormatYamlNumber(result.trip->t) + " s (" +
                std::string(rig::TripCauseName(result.trip->cause)) + ")";
    run.note += std::string(run.note.empty() ? "" : "; ") + run.cause;
  }
  return run;
}

}  // namespace fhc::replay
