// The one reader of a recorded session's resolved config (DESIGN §8): session.yaml stores
// the CaptureConfig the run used (resolve.h), plus keys the tools add beside it — "mode"
// (fhc-capture: exercise | teach) and "replay" (fhc-replay's provenance of a replayed run).
// Replay, fit, tune and plot all read a session's config through ReadSessionConfig, so a
// session is decoded one way, with the same defaults, derivations and validation as the
// capture that wrote it.
#pragma once

#include <yaml-cpp/yaml.h>

#include <span>
#include <string>
#include <vector>

#include "fhc/experiment/capture_config.h"
#include "fhc/session/session.h"

namespace fhc::experiment {

/// Key of the replay provenance inside a replayed session's config (ignored when such a
/// session is read again).
inline constexpr const char* kReplayConfigKey = "replay";

/// What a session's session.yaml says about how it was run.
struct SessionConfig {
  /// The capture config (with the overrides applied), or the defaults of the simulated rig
  /// when the session carries no config, or only the keys the tools add beside it (then
  /// has_config is false).
  CaptureConfig config;
  bool has_config = false;
  /// capture's "mode" key: "exercise" or "teach" (empty when absent).
  std::string capture_mode;
  /// The replay provenance ("replay" key) of a session fhc-replay wrote, else a null node.
  YAML::Node replay;
};

/// Read the session's resolved config through the schema's own bindings, apply `overrides`
/// (key.path=value, as fhc-capture's --set), derive what capture derives (the channel map
/// and controller defaults from the simulated rig, the control period and the controllers'
/// rate and geometry from the loop and the rig) and validate it as capture does. Errors:
/// kConfig (naming "DIR/session.yaml" or the --set at fault), kDataError (config is not a
/// mapping), kUsage (malformed --set).
SessionConfig ReadSessionConfig(const session::Session& session,
                                std::span<const std::string> overrides = {});

/// The load-change instants (s) of a session: its logged events of kind "load_change" and
/// the load events its config schedules (the exercise's and the simulated rig's; none when
/// the session carries no config), sorted, instants within half a control period of each
/// other merged — an event logged at the tick it took effect and its configured instant
/// are one change.
std::vector<double> LoadChangeTimes(const session::Session& session, const SessionConfig& config);

}  // namespace fhc::experiment
