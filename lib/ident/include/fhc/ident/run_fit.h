// What fhc-fit runs (lib/commands/src/fit.cpp parses its command line):
//   fhc-fit SESSION [SESSION...] [--validate SESSION2] [--robot 1|2|both] [--method oe|ee]
//           [--fix PARAM=VALUE]... [--free PARAM]... --out plant.yaml   → FitPlant
//   fhc-fit excitation [--rig FILE] [--duration S] [--design hand|optimal] [--criterion C]
//           [--prior plant.yaml] [--budget S] --out FILE.csv            → WriteExcitation
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/core/status.h"
#include "fhc/ident/excitation_design.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/gate.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/model/rig.h"
#include "fhc/session/session.h"

namespace fhc::ident {

/// The rig a session ran on, from the resolved capture config in its session.yaml (the
/// `sim` and `loop` sections through rig's own bindings): structure and fixed parameters
/// for the fit, and on the sim backend the truth for the table. Sessions without a config
/// get model::DefaultRigParams() (from_config false), and no truth.
struct SessionRig {
  model::RigParams rig;
  bool from_config = false;
  bool simulated = false;  ///< backend sim: rig is the truth the session ran on
  SessionLoad load;        ///< the arm and load events during the recording (gate.h)
};
/// Throws fhc::Error(kDataError) naming session.yaml when its config is malformed.
SessionRig ReadSessionRig(const session::Session& session);

/// `fhc-fit excitation`: the excitation of the rig config's robots as a cuff-trajectory CSV,
/// the hand design (every harmonic weight 1) or the designed one (excitation_design.h), within
/// the limits of the rig config's safety section (LimitsFromConfig). The CSV's "#" header
/// names the design, the criterion and its value per robot, the predicted worst σ, the prior,
/// the limits, the duration, the search's effort and the harmonic weights; it is written
/// atomically.
struct ExcitationRequest {
  std::optional<std::filesystem::path> rig_file;  ///< nullopt: the shipped configs/rig/sim.yaml
  ExcitationOptions options = CaptureExcitationOptions();  ///< duration and harmonics
  std::filesystem::path out;
  bool optimal = false;  ///< --design optimal
  /// --prior plant.yaml: the fitted plant the design assumes (nullopt: the config's defaults).
  std::optional<std::filesystem::path> prior;
  bool force_prior = false;  ///< accept a plant marked rejected as the prior
  DesignCriterion criterion = DesignCriterion::kMinimaxSigma;
  double time_budget = 300.0;  ///< [s]
  std::function<void(const DesignProgress&)> progress;
};
struct ExcitationOutcome {
  ExcitationDesign design;  ///< for the hand design: its weights (all 1) and information
  std::string prior;        ///< what the prior was
  ExcitationLimits limits;
};
/// Throws fhc::Error: kConfig (bad config, limits the hand design breaks), kNoInput /
/// kDataError (prior plant), kCantCreate / kIoError (the CSV).
ExcitationOutcome WriteExcitation(const ExcitationRequest& request);

/// Multi-experiment: the training series of several recordings of one robot (of one rig, each
/// starting where the previous one ended) one after the other, as `fhc-fit S1 S2 ...` fits
/// them: every part but the last loses its first (size mod `segment_samples`) samples, so no
/// output-error shooting segment of `segment_samples` samples joins two recordings. The truth
/// angles are kept only if every part has them. Throws fhc::Error(kSoftware) for no parts.
RobotSeries StackExperiments(const std::vector<RobotSeries>& parts, std::size_t segment_samples);

/// `fhc-fit SESSION`: fit each robot of `robots` on the session (validated on `validate`,
/// or on the last validation_fraction of it) and write plant.yaml.
struct FitRequest {
  std::filesystem::path session;
  /// Further sessions of the same rig fitted together with `session` (multi-experiment: one
  /// parameter vector, every session's shooting segments stacked). Without `validate`, the
  /// held-out part is the last validation_fraction of the last session given.
  std::vector<std::filesystem::path> more_sessions;
  std::optional<std::filesystem::path> validate;
  std::vector<int> robots = {0, 1};  ///< 0-based
  std::string method = "oe";         ///< stored in plant.yaml; options.method does the work
  FitOptions options;
  /// --target-sigma: relative σ (0.0025 = 0.25 %) to project each robot's fit to (how many
  /// such sessions every free parameter would need; fit.h SigmaProjection); 0: no projection.
  double target_sigma = 0.0;
  GateOptions gate;
  std::filesystem::path out;
  /// Overwrite `out`, fit past a pre-fit refusal, and write a rejected fit (marked so).
  bool force = false;
};
struct FitOutcome {
  bool accepted = false;
  std::vector<std::string> reasons;  ///< pre-fit refusals (with force) and post-fit problems
  bool written = false;              ///< plant.yaml was written
};
struct FitHooks {
  std::function<void(const std::string&)> warning;  ///< session warnings, missing config
  std::function<void(const RobotFit&)> robot_done;  ///< after each robot's fit
};
/// Runs the quality gate (gate.h): a session that cannot identify the model is refused
/// before fitting (kDataError naming every reason and the remedy) unless `force`; a
/// rejected fit is written (marked rejected) only with `force`. Throws fhc::Error:
/// kNoInput / kDataError (sessions), kUsage (bad --fix/--free names, `out` inside an input
/// session), kCantCreate (`out` exists without `force`, or cannot be written), kIoError.
FitOutcome FitPlant(const FitRequest& request, const FitHooks& hooks = {});

/// The --out checks FitPlant makes before reading anything: `out` must not lie inside (or
/// be) an input session, and may exist only with `force`.
void CheckFitOutput(const FitRequest& request);

}  // namespace fhc::ident
