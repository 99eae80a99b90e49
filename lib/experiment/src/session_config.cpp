#include "fhc/experiment/session_config.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "fhc/config/binder.h"
#include "fhc/core/status.h"

namespace fhc::experiment {
namespace {

bool HasKey(const YAML::Node& root, const char* key) {
  return root.IsMap() && root[key].IsDefined() && !root[key].IsNull();
}

std::string SessionYaml(const session::Session& s) {
  return (s.dir / std::string(session::kSessionYaml)).string();
}

}  // namespace

SessionConfig ReadSessionConfig(const session::Session& s, std::span<const std::string> overrides) {
  SessionConfig out;
  YAML::Node node = YAML::Clone(s.metadata.config);
  config::ConfigDocument doc;
  if (node.IsMap() && node.size() > 0) {
    // Keys fhc-capture and fhc-replay add beside the capture config proper.
    if (HasKey(node, "mode")) {
      if (!node["mode"].IsScalar()) {
        throw Error(ExitCode::kDataError, SessionYaml(s) + ": config.mode is not a scalar");
      }
      out.capture_mode = node["mode"].Scalar();
      node.remove("mode");
    }
    if (HasKey(node, kReplayConfigKey)) out.replay = YAML::Clone(node[kReplayConfigKey]);
    node.remove(kReplayConfigKey);
    doc.AddNode(node, SessionYaml(s) + " (config)");
    // Only the tools' own keys (a replay of a session without a config): no capture config.
    out.has_config = node.size() > 0;
  } else if (node.IsDefined() && !node.IsNull() && !node.IsMap()) {
    throw Error(ExitCode::kDataError, SessionYaml(s) + ": config is not a mapping");
  }
  doc.ApplyOverrides(overrides);

  // The defaults of the channel map and the controllers derive from the simulated rig and
  // the loop rate, and the controllers' rate and geometry are the loop's and the rig's:
  // the same derivation ResolveConfig applies to the files of a capture.
  SimSection sim;
  LoopSettings loop;
  if (HasKey(doc.root(), "sim")) config::ReadConfig(doc, sim, "sim");
  if (HasKey(doc.root(), "loop")) config::ReadConfig(doc, loop, "loop");
  CaptureConfig config = DefaultCaptureConfig(sim.rig, loop.rate_hz);
  config::ReadConfig(doc, config);
  config.sim.rig.control_period = 1.0 / config.loop.rate_hz;
  config.control.rate_hz = config.loop.rate_hz;
  for (std::size_t r = 0; r < 2; ++r) {
    config.control.geometry[r] = config.sim.rig.robot[r].geometry;
  }
  ValidateCaptureConfig(config);
  out.config = std::move(config);
  return out;
}

std::vector<double> LoadChangeTimes(const session::Session& s, const SessionConfig& config) {
  std::vector<double> times;
  for (const session::SessionEvent& e : s.metadata.events) {
    if (e.kind == "load_change" && std::isfinite(e.t)) times.push_back(e.t);
  }
  if (config.has_config) {
    for (const auto* events :
         {&config.config.exercise.load_events, &config.config.sim.rig.load_events}) {
      for (const model::LoadEvent& e : *events) times.push_back(e.time);
    }
  }
  std::sort(times.begin(), times.end());
  const double merge = 0.5 / s.metadata.rate_hz;
  std::vector<double> merged;
  for (double t : times) {
    if (merged.empty() || t - merged.back() > merge) merged.push_back(t);
  }
  return merged;
}

}  // namespace fhc::experiment
