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
#include <span>
#include <string>
#include <vector>

#include "fhc/coord/coordinator.h"
#include "fhc/model/rig.h"
#include "fhc/rig/config.h"
#include "fhc/session/session.h"

namespace fhc::replay {

/// What a session's session.yaml says about how it was run.
struct SessionSetup {
  /// The capture config (with the --set overrides applied), or the defaults of the
  /// simulated rig when the session carries no config (then has_config is false).
  rig::CaptureConfig config;
  bool has_config = false;
  /// capture's "mode" key: "exercise" or "teach" (empty when absent).
  std::string capture_mode;
};

/// Read the session's resolved config through rig's bindings, apply `overrides`
/// (key.path=value, as fhc-capture's --set) and validate it as capture does. Errors:
/// kConfig (naming "DIR/session.yaml" or the --set at fault), kUsage (malformed --set).
SessionSetup ReadSessionSetup(const session::Session& session,
                              std::span<const std::string> overrides);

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
  virtual model::RigParams Rig(const SessionSetup& setup,
                               const session::Session& session) const = 0;
};

/// The simulated truth a sim session ran on: rig::SimRigFor of its own config. Refuses
/// sessions recorded on hardware (no truth to re-run) and teach-in sessions (no loop).
class SessionTruthPlant final : public PlantSource {
 public:
  std::string Name() const override { return "session sim truth"; }
  model::RigParams Rig(const SessionSetup& setup, const session::Session& session) const override;
};

/// One counterfactual run: the session's config with `type` and ε substituted.
rig::CaptureConfig RunConfig(const SessionSetup& setup, coord::CoordinatorType type,
                             double epsilon);

/// A closed-loop run as recorded.
struct ClosedRun {
  std::vector<session::TickRecord> records;  ///< every tick, collected in memory as the loop ran
  session::SessionStatus status = session::SessionStatus::kComplete;
  std::string note;  ///< e.g. the safety trip that ended the run, else empty
};

/// Re-run the capture of `session` (its config read into `setup`) with `type` and ε [m] on `plant`,
/// recording the session into `out` (kCantCreate if it exists, unless `force`). `provenance` is
/// stored under the config's "replay" key. `progress` (optional) receives ticks done, ticks total.
/// Errors: kDataError (no config, teach-in session, plant refuses), kConfig, kNoInput.
ClosedRun ReplayClosed(const session::Session& session, const SessionSetup& setup,
                       coord::CoordinatorType type, double epsilon, const PlantSource& plant,
                       const std::filesystem::path& out, bool force, const YAML::Node& provenance,
                       const std::function<void(long, long)>& progress = {});

/// Key of the replay provenance inside a replayed session's config (ignored when such a
/// session is replayed again).
inline constexpr const char* kReplayConfigKey = "replay";

}  // namespace fhc::replay
