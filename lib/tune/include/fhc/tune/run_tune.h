// What fhc-tune runs (lib/commands/src/tune.cpp parses its command line): `fhc-tune`
// tunes (RunTuning); `fhc-tune export` / `eval` are in coordinator_files.h.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fhc/core/status.h"
#include "fhc/tune/shape.h"
#include "fhc/tune/tuner.h"

namespace fhc::tune {

/// A recorded session to tune on or hold out (session_case.h).
struct TuneSession {
  std::filesystem::path dir;
  std::string subject;          ///< a manifest row's subject ("" = the session's own)
  std::filesystem::path plant;  ///< a manifest row's plant.yaml; empty: TuneRequest::plant
};

struct TuneRequest {
  std::vector<std::string> exercises;   ///< NAME|FILE; or sessions, not both
  std::optional<std::string> validate;  ///< held-out exercise
  /// Recorded sessions to tune on instead of exercises, and held-out sessions of the same
  /// subject. Each runs under its own recorded config (rig_file / control_file must be
  /// empty); the non-tune overrides apply to every session's config, as fhc-replay --set.
  std::vector<TuneSession> sessions;
  std::vector<TuneSession> validate_sessions;
  /// sim | plant.yaml. With sessions, sim = each session's own simulated truth.
  std::string plant = "sim";
  /// With a fitted plant and sessions: the load (replay::LoadSource name: auto, arm, estimated).
  std::string load = "auto";
  std::filesystem::path rig_file;          ///< empty: the shipped rig config
  std::filesystem::path control_file;      ///< empty: the shipped control config
  std::optional<std::string> config_file;  ///< tune config; nullopt: configs/tune.yaml
  /// --set: weights.*, bounds.*, window.*, solver.* go to the tune config, the rest to
  /// the rig/control config.
  std::vector<std::string> overrides;
  /// The fuzzy shape's free set, used when free_lists and fix_lists are empty.
  FreeMask free = kAllFree;
  /// --free / --fix as given: parsed against the coordinator the control config selects
  /// (ParseFreeMask; the predictive coordinator's default is its five tunable parameters).
  std::vector<std::string> free_lists;
  std::vector<std::string> fix_lists;
  std::filesystem::path out;
  bool force = false;
};

struct TuneHooks {
  std::function<void(const std::string&)> note;           ///< e.g. the warm-up repetitions
  std::function<void(const IterationReport&)> iteration;  ///< each Ceres iteration
};

/// What RunTuning reports besides the files.
struct TuneOutcome {
  std::string report;       ///< report.md
  std::string termination;  ///< Ceres' termination type ("COMPASS" for compass)
  std::string verdict;      ///< TuneResult::verdict
  bool converged = false;   ///< TuneResult::converged
  /// Per bound that binds: "NAME: why" (TuneResult::diagnosis).
  std::vector<std::string> binds;
  std::vector<std::string> at_bound;  ///< tuned shape parameters on a bound
  /// The subject of the sessions tuned on ("" for exercises or sessions without one).
  std::string subject;
  /// With held-out exercises or sessions: whether the tuned shapes lowered their J (else nullopt).
  std::optional<bool> held_out_improved;
};

/// Resolve the configs and the plant, tune, validate, and write coordinator.yaml,
/// the coordinator files (coordinator_files.h, prefix "tuned", FLL and .fis, mm) and report.md into
/// request.out. Throws fhc::Error: kConfig (bad config, infeasible bounds), kNoInput, kDataError
/// (also a plant fhc-fit marked rejected, unless request.force), kCantCreate (output).
TuneOutcome RunTuning(const TuneRequest& request, const TuneHooks& hooks = {});

/// Write `text` to `path` whole or not at all (WriteFileAtomically): kCantCreate when the
/// file cannot be created, kIoError when a write fails.
void WriteText(const std::filesystem::path& path, const std::string& text);

}  // namespace fhc::tune
