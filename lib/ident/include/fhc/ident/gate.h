// The fit quality gate of fhc-fit: before fitting, the refusals of data that cannot
// identify the model; after fitting, the verdict (accepted or rejected, with reasons) that
// plant.yaml carries and fhc-replay / fhc-tune check.
//
// Before the fit (PreFitProblems), per robot:
//   - external torque the model does not have: the arm attached, or load events inside the
//     recorded span (from the session's resolved config);
//   - a robot that is still: every joint sweeps less than min_still_sweep;
//   - insufficient excitation: a joint sweeps less than kMinAmplitude (what the shipped
//     excitation never goes below), or the equation-error regressor's condition number
//     exceeds max_condition;
//   - saturation: more than max_saturation_share of a joint's commands at the amplifier's
//     limit (the model's input is then not the logged command).
// After the fit (PostFitProblems), per robot:
//   - the covariance failed (σ unavailable) or was never estimated;
//   - a free parameter ended on its bound;
//   - the held-out free run above max_validation_ratio times the noise floor;
//   - two parameters correlated beyond max_correlation;
//   - the mass matrix not positive definite somewhere in the joint-2 range (non-physical).
// The thresholds and the measurements behind them are in README.md ("Fit quality gate").
#pragma once

#include <string>
#include <vector>

#include "fhc/ident/data.h"
#include "fhc/ident/fit.h"
#include "fhc/model/rig.h"

namespace fhc::ident {

struct GateOptions {
  /// Regressor condition number above which the data cannot separate the parameters.
  double max_condition = 1000.0;
  /// [rad] every joint of a robot sweeping less than this: the robot did not move.
  double min_still_sweep = 0.02;
  /// Largest share of a joint's samples with the command at the voltage limit.
  double max_saturation_share = 0.02;
  /// Held-out free-run RMS over the sensor noise floor (k of the README).
  double max_validation_ratio = 3.0;
  /// |r| of two parameters' estimates beyond which they are not separately identified.
  double max_correlation = 0.995;
};

/// What the session's config says about the load on the robots during the recording.
struct SessionLoad {
  bool known = false;                    ///< the session carries a resolved config
  bool arm_attached = false;             ///< the arm (or its model) was attached
  std::vector<double> load_event_times;  ///< [s] load events inside the recorded span
};

/// Problems of one robot's logged data (u in motor volts, as extracted) that make it unfit
/// for identification, each naming the measured value and the limit; empty when none.
std::vector<std::string> PreFitProblems(const RobotSeries& logged, const model::RigParams& rig,
                                        const SessionLoad& load, const GateOptions& options = {});

/// Problems of a finished fit; empty when it is accepted.
std::vector<std::string> PostFitProblems(const RobotFit& fit, const model::ScaraGeometry& geometry,
                                         const GateOptions& options = {});

/// The remedy every pre-fit refusal names.
inline constexpr const char* kExcitationRemedy =
    "record the shipped excitation exercise with the arm detached (fhc-capture --exercise "
    "excitation --coordinator none), or write one for your rig with fhc-fit excitation";

/// Smallest eigenvalue [kg·m²] of the mass matrix of `fit`'s estimate over q2 in
/// [q_min, q_max] of `geometry`.
double MinMassEigenvalue(const RobotFit& fit, const model::ScaraGeometry& geometry);

}  // namespace fhc::ident
