// Closed-loop replay: the whole capture re-run — same exercise, load events,
// noise seed, controllers, safety supervisor and injected sim faults, all read back from
// the resolved config in session.yaml with rig's own Visit bindings — with the swept ε and
// coordinator substituted, on a plant model. The run goes through rig::CaptureWith (the
// capture loop itself, free-running), so replaying a sim session with its own ε and
// coordinator reproduces every logged sample bit for bit except the loop timing columns
// (latency_us, busy_us, overruns: wall-clock measurements of the original machine).
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/coord/coordinator.h"
#include "fhc/experiment/capture_config.h"
#include "fhc/experiment/session_config.h"
#include "fhc/model/rig.h"
#include "fhc/rig/capture.h"
#include "fhc/session/metrics.h"
#include "fhc/session/session.h"

namespace fhc::replay {

/// The plant a closed-loop replay runs on. The session's own simulated truth is one; a
/// plant identified by fhc-fit (plant.yaml) is another: both are rig models the sim
/// backend runs.
class PlantSource {
 public:
  virtual ~PlantSource() = default;
  /// For summaries and provenance, e.g. "session sim truth" or "plant.yaml".
  virtual std::string Name() const = 0;
  /// The rig to simulate for a run of `setup` (its exercise's load events merged in);
  /// `session` is the log itself, for plants that take something from it (the external
  /// load of a hardware session). Throws fhc::Error(kDataError) when this plant cannot
  /// stand in for the session.
  virtual model::RigParams Rig(const experiment::SessionConfig& setup,
                               const session::Session& session) const = 0;
};

/// The simulated truth a sim session ran on: experiment::SimRigFor of its own config. Refuses
/// sessions recorded on hardware (no truth to re-run) and teach-in sessions (no loop).
class SessionTruthPlant final : public PlantSource {
 public:
  std::string Name() const override { return "session sim truth"; }
  model::RigParams Rig(const experiment::SessionConfig& setup,
                       const session::Session& session) const override;
};

/// Refuses (kDataError) a session the capture loop cannot re-run: no resolved config, a
/// teach-in session, no exercise in its config. `purpose` names who re-runs it ("closed
/// mode", "tuning") and `aside` follows the reason (e.g. what signal mode needs instead).
/// Closed replay and fhc-tune's session rollouts share these checks.
void RequireRerunnable(const experiment::SessionConfig& setup, std::string_view purpose,
                       std::string_view aside = "");

/// The time span a re-run of `session` covers: 0 for a complete session (its whole exercise),
/// else the last recorded tick's t [s] (an unfinished, interrupted or safety-stopped session
/// is re-run over what it recorded). kDataError when such a session recorded no span.
double RerunSpan(const session::Session& session);

/// One counterfactual run: the session's config with `type` and ε substituted.
experiment::CaptureConfig RunConfig(const experiment::SessionConfig& setup,
                                    coord::CoordinatorType type, double epsilon);

/// A closed-loop run as recorded.
struct ClosedRun {
  /// Every tick, collected in memory as the loop ran; empty when write_samples is false.
  std::vector<session::TickRecord> records;
  session::RunMetrics metrics;  ///< of every tick the loop ran, against the run's ε
  session::SessionStatus status = session::SessionStatus::kComplete;
  std::string note;   ///< e.g. the safety trip that ended the run, else empty
  std::string cause;  ///< what ended a run that is not complete (the trip), else empty
};

/// What the closed runs of one session share whatever their coordinator and ε, built once:
/// the session's checks (RequireRerunnable, RerunSpan), its config as every run re-runs it
/// (pace free, the recorded span of a session that did not run to its end), the plant's rig
/// for it (PlantSource::Rig, which for a fitted plant with an estimated load is itself an
/// estimation over the whole log) and the capture plan of that config (rig::CapturePlan:
/// the trajectory, its checks, the desired joint motion). Immutable once built: the runs of
/// a sweep's workers share one (the sweep builds it once per session). Throws what
/// ReplayClosed would before any output exists: kDataError (no config, teach-in session,
/// plant refuses), kConfig, kUsage, kNoInput.
class ClosedSession {
 public:
  ClosedSession(const session::Session& session, const experiment::SessionConfig& setup,
                const PlantSource& plant);

  const rig::CapturePlan& plan() const noexcept { return plan_; }
  const model::RigParams& rig() const noexcept { return rig_; }
  /// "recorded span only (0-T s of a session 'STATUS')" when only the span is re-run, else "".
  const std::string& span_note() const noexcept { return span_note_; }

 private:
  static model::RigParams CheckedRig(const session::Session& session,
                                     const experiment::SessionConfig& setup,
                                     const PlantSource& plant);
  static experiment::CaptureConfig BaseConfig(const session::Session& session,
                                              const experiment::SessionConfig& setup,
                                              std::string& span_note);
  std::string span_note_;
  model::RigParams rig_;
  rig::CapturePlan plan_;
};

/// One run of a prepared session with `type` and ε [m] (the session's other coordinator
/// parameters kept), recording it into `out` (kCantCreate if it exists, unless `force`).
/// `provenance` is stored under the config's "replay" key. `progress` (optional) receives
/// ticks done, ticks total. `write_samples` false writes the run's session.yaml only, once,
/// at its end (no "recording" one first), and keeps no records (the metrics are still
/// returned). Errors: kConfig (bad ε or parameters), kCantCreate, kIoError.
ClosedRun ReplayClosed(const ClosedSession& prepared, coord::CoordinatorType type, double epsilon,
                       const std::filesystem::path& out, bool force, const YAML::Node& provenance,
                       const std::function<void(long, long)>& progress = {},
                       bool write_samples = true);

/// Re-run the capture of `session` (its config read into `setup`) with `type` and ε [m] on `plant`:
/// ClosedSession(session, setup, plant) and the run above, for a single run.
/// Errors: kDataError (no config, teach-in session, plant refuses), kConfig, kNoInput.
ClosedRun ReplayClosed(const session::Session& session, const experiment::SessionConfig& setup,
                       coord::CoordinatorType type, double epsilon, const PlantSource& plant,
                       const std::filesystem::path& out, bool force, const YAML::Node& provenance,
                       const std::function<void(long, long)>& progress = {},
                       bool write_samples = true);

}  // namespace fhc::replay
