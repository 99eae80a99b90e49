// Resolving the config of one capture: the rig file, the control file and the exercise
// merged into one document (capture_config.h lists its sections), with the command line's
// --set overrides applied, bound to a CaptureConfig and validated. Reading configs needs
// the YAML binder (fhc::config); the structs themselves (capture_config.h) do not.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "fhc/config/binder.h"
#include "fhc/experiment/capture_config.h"
#include "fhc/experiment/exercise.h"

namespace fhc::experiment {

/// Where the files of a capture come from, and the command line's overrides.
struct ConfigSources {
  std::filesystem::path rig_file;      ///< empty: the shipped configs/rig/sim.yaml
  std::filesystem::path control_file;  ///< empty: the shipped configs/control.yaml
  /// NAME (configs/exercises/NAME.yaml, else a built-in), FILE.yaml, or FILE.csv (a taught
  /// trajectory run as it is). Empty: no exercise (teach on hardware).
  std::string exercise;
  std::vector<std::string> overrides;  ///< --set and the shortcut options, in order
};

/// The merged document (files + overrides) and what it resolves to.
struct ResolvedConfig {
  config::ConfigDocument document;
  CaptureConfig config;
  YAML::Node resolved;  ///< WriteConfig(config): stored in session.yaml
};

/// Read, merge, override and validate. Throws fhc::Error: kNoInput (missing file or
/// exercise), kConfig (malformed or invalid; messages name file:line: key), kUsage
/// (malformed --set).
ResolvedConfig ResolveConfig(const ConfigSources& sources);

/// The exercise a reference names (see ConfigSources::exercise), with csv paths resolved.
/// Throws kNoInput / kConfig.
Exercise LoadExercise(const std::string& reference);

}  // namespace fhc::experiment
