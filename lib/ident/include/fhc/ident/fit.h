// The whole identification of one robot (DESIGN §9): equation error for the
// initial guess, output error by multiple shooting (default), held-out validation, and the
// readable table fhc-fit prints.
//
// Fixed by default, from the rig config:
//   k1      the torque scale (parameters.h: volts and angles cannot tell an overall torque
//           scale; the joint-1 drive gain N·Kt·G/R is the one a lab knows from data sheets).
//           Fixing any other torque-scaled parameter with --fix frees k1.
//   b1, b2  joint-side viscous friction: it adds to the back-EMF damping k·e (b1 = 0.05 vs
//           η·k1·e1 ≈ 9 N·m·s/rad on the lab rig) and is separable from it only through the
//           driving/braking asymmetry 2(1 − η) of the gear loss; on a 15 s sim excitation its
//           σ is ≈ 5 % while every other parameter's is below 1 %. Fixing it moves its
//           config error into e_j by Δb/(η·k), i.e. 0.2 % for a 40 % error in b.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fhc/ident/data.h"
#include "fhc/ident/equation_error.h"
#include "fhc/ident/output_error.h"
#include "fhc/ident/validation.h"
#include "fhc/model/rig.h"

namespace fhc::ident {

enum class Method { kOutputError, kEquationError };

struct FitOptions {
  Method method = Method::kOutputError;
  /// --fix NAME=VALUE: hold these parameters at these values (SI units).
  std::map<std::string, double> fix;
  /// --free NAME: estimate a parameter that is fixed by default (b1, b2, k1).
  std::vector<std::string> free;
  double validation_fraction = 0.25;  ///< held out at the end when no second session is given
  double validation_window = 1.0;     ///< [s]
  EquationErrorOptions ee;
  OutputErrorOptions oe;
};

/// How much recorded data a fit would need for every free parameter's relative σ to reach a
/// target: a PROJECTION from the fit's own σ, assuming σ ∝ 1/√(recorded seconds) (information
/// adds over sessions of the same excitation: measured in Designed.DISABLED_Sessions…), not a
/// measurement. From the fit's worst relative σ_w = max_p σ_p/|θ_p| over `seconds_used`:
///   seconds_needed = seconds_used · (σ_w / target)²,
///   sessions_needed = ⌈sessions · (σ_w / target)²⌉  (sessions like the ones fitted, together).
struct SigmaProjection {
  double target = 0.0;           ///< relative σ wanted for every free parameter (0.0025 = 0.25 %)
  double worst = 0.0;            ///< the fit's worst relative σ
  int worst_param = -1;          ///< whose
  double seconds_used = 0.0;     ///< [s] recorded seconds the output-error fit used
  int sessions = 1;              ///< sessions fitted together
  double seconds_needed = 0.0;   ///< [s]
  int sessions_needed = 0;       ///< in all, including the ones fitted (≥ 1)
  std::size_t max_segments = 0;  ///< the fit's segment cap (0: none)
  std::size_t segments_needed = 0;  ///< segments of the fit's length in seconds_needed
};

struct Correlation {
  int a = 0, b = 0;
  double r = 0.0;
};

struct RobotFit {
  int robot = 0;
  Method method = Method::kOutputError;
  ParamVector estimate{};
  ParamVector sigma{};  ///< 1σ (output error only; 0 for fixed parameters)
  ParamMask fixed{};
  ParamMask at_bound{};
  std::optional<ParamVector> truth;       ///< when the session is a simulation with known truth
  std::vector<Correlation> correlations;  ///< |r| > 0.9
  RobotStructure structure;
  double noise_sigma = 0.0;  ///< σ_q [rad]
  EquationErrorResult ee;
  std::optional<OutputErrorResult> oe;
  ValidationReport validation;
  std::vector<std::string> problems;  ///< why the gate rejects this fit (gate.h); empty: accepted
  /// With a target σ (fhc-fit --target-sigma): the projection to it; nullopt without a target
  /// or without σ (equation error, a failed covariance).
  std::optional<SigmaProjection> projection;
};

/// The projection of `fit` (output error with finite σ) to relative σ `target` (> 0), the fit
/// having been made from `sessions` sessions; nullopt when the fit has no usable σ.
std::optional<SigmaProjection> ProjectSigma(const RobotFit& fit, double target, int sessions);

/// One line: the projection, labelled a projection.
std::string FormatSigmaProjection(const SigmaProjection& p);

/// Sensor noise floor σ_q [rad] of robot `robot`: ½ LSB uniform quantisation and the
/// Gaussian count noise, RMS over the two joints.
double NoiseSigma(const model::RigParams& rig, int robot);

/// Which parameters are fixed and at what value, from the config and the options. Throws
/// fhc::Error(kUsage) for an unknown parameter name (with the valid names) or a value
/// outside the parameter's physical bounds.
ParamMask ResolveFixed(const FitOptions& options, const ParamVector& nominal, ParamVector& values);

/// Fit robot `robot` of a rig described (structure, fixed values, sensors, geometry) by
/// `rig` on `train`, validate on `held_out`.
RobotFit FitRobot(const RobotSeries& train, const RobotSeries& held_out,
                  const model::RigParams& rig, int robot, const FitOptions& options,
                  std::optional<ParamVector> truth = std::nullopt);

/// One line: how many shooting segments (and seconds) the output-error fit used, how many
/// it skipped as uninformative or by the cap.
std::string FormatSegmentUse(const SegmentUse& use);

/// The readable table: parameter, estimate, σ, truth, error %, flags; then correlations
/// and the validation figures.
std::string FormatFitTable(const RobotFit& fit);

}  // namespace fhc::ident
