// Tuning on recorded sessions (fhc-tune --session / --manifest): each session contributes a
// rollout of the exercise it followed, on the plant it is replayed on in closed mode — its
// own simulated truth, or a plant.yaml from fhc-fit with the arm model or the external load
// estimated from its log (replay::FittedPlant, the very rig closed replay builds) — under the
// controllers and loop rate its session.yaml records.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "fhc/coord/params.h"
#include "fhc/experiment/session_config.h"
#include "fhc/model/rig.h"
#include "fhc/replay/closed_replay.h"
#include "fhc/tune/shape.h"

namespace fhc::tune {

/// A session to tune on and what it is replayed on.
struct SessionInput {
  std::filesystem::path dir;
  std::string subject;  ///< a manifest row's subject ("" = none listed)
  const replay::PlantSource* plant = nullptr;
};

/// A session read and checked: what its rollout case is built from. The log itself is not
/// kept (a fitted plant's load estimate is inside `rig`).
struct SessionCaseSource {
  std::string name;  ///< the directory as given, for the report
  std::filesystem::path dir;
  experiment::SessionConfig setup;  ///< its config, --set applied, manifest subject applied
  std::string plant;                ///< the plant's name (PlantSource::Name and the load used)
  model::RigParams rig;             ///< the rig as the rollout runs it
  double span = 0;                  ///< replay::RerunSpan: > 0 for a session not run to its end
  std::string status;               ///< the session's status (complete, interrupted, ...)
};

/// Read `input.dir` and build its rig. Throws fhc::Error: kNoInput (no session), kDataError
/// (no resolved config, teach-in, no exercise, nothing recorded, a plant that cannot stand
/// in for it — e.g. a hardware session without a fitted plant —, a manifest subject the
/// session contradicts), kConfig (a --set at fault).
SessionCaseSource ReadSessionCase(const SessionInput& input,
                                  std::span<const std::string> overrides);

/// The subject the sessions share: every training and held-out session must be of one
/// subject (tuning is per subject). "" when none of them records one. kDataError naming the
/// first session of another subject, or one without a subject among sessions with one.
std::string CommonSubject(std::span<const SessionCaseSource> training,
                          std::span<const SessionCaseSource> held_out);

/// Whose parameters a tune on these sessions tunes: the predictive coordinator's when the
/// sessions were recorded with it (after --set), the fuzzy shape otherwise (crisp, fuzzy and
/// none sessions re-run with the fuzzy coordinator, as before). kConfig when some sessions
/// were recorded with the predictive coordinator and others not, naming both sessions and
/// their types (and the --set that makes them agree).
TunedCoordinator CommonCoordinator(std::span<const SessionCaseSource> sessions);

/// The coordinator the sessions were recorded with: its ε (the therapist's) and shape are the
/// tuning's start. kDataError when two sessions differ in ε or a shape parameter (naming it,
/// both values and the --set that makes them agree). Sessions of the predictive coordinator
/// (CommonCoordinator) are compared on what that coordinator uses instead: ε, the zero band δ
/// and all twelve control.coordinator.predictive.* values (the five tuned ones start the tune,
/// the seven kept ones stay as recorded).
coord::CoordinatorParams<double> CommonStartShape(std::span<const SessionCaseSource> sessions);

}  // namespace fhc::tune
