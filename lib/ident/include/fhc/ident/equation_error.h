// Equation-error (linear least-squares) fit of one robot: the initial guess of the
// output-error fit, and a method of its own (fhc-fit --method ee).
//
// The joint equations of parameters.h are linear in
//   θ' = [P1, p2, p3, Jr2, D1, D2, τc1, τc2, k1, k2, a1, a2],  D_j = b_j + k_j·e_j,
//   a_j = (1 − η_j)·k_j,
// given the regime ŝ_j = sign(u_j − e_j·q̇_j)·σ(q̇_j) (is the motor driving or braking):
//   joint 1: P1·q̈1 + p2·(q̈1 + q̈2) + p3·(c2·(2q̈1 + q̈2) − s2·(2q̇1q̇2 + q̇2²)) + D1·q̇1
//            + τc1·σ(q̇1) − k1·u1 + a1·ŝ1·(u1 − e1·q̇1) = 0
//   joint 2: p2·(q̈1 + q̈2) + p3·(c2·q̈1 + s2·q̇1²) + Jr2·q̈2 + D2·q̇2 + τc2·σ(q̇2)
//            − k2·u2 + a2·ŝ2·(u2 − e2·q̇2) = 0
// q, q̇, q̈ come from the zero-phase low-passed angles by central differences at the middle
// of each hold interval (where u_k acts); then the SAME zero-phase filter is applied to
// every regressor column and to the voltage column, which keeps the linear relation exact
// for the filtered signals while removing the differentiated quantisation noise. Each
// joint's row is divided by its nominal drive gain, so residuals are in volts. Fixed
// parameters move to the right-hand side (k1 by default: the torque scale). ŝ needs e, so
// the fit iterates: pass 0 without the loss column (η = 1), later passes with ŝ from the
// previous e. D_j is split into b_j and e_j with whichever of them is known (by default
// b_j from the config: b_j ≈ 0.05 N·m·s/rad is 0.5 % of the back-EMF damping k·e, far below
// what the data separate; see fit.h).
#pragma once

#include <array>

#include "fhc/ident/data.h"
#include "fhc/ident/parameters.h"

namespace fhc::ident {

using ParamMask = std::array<bool, kNumParams>;

struct EquationErrorOptions {
  /// [Hz] zero-phase filter cut-off. The excitation is ≤ 2 Hz but the motion it drives is
  /// not: the mechanical poles (≈ 6 Hz on the default rig, faster on lighter robots) and the
  /// drive regimes switching at every reversal put content up to ~20 Hz into q̈ and q̇, and a
  /// 10 Hz filter biased the ±40 % draws by up to 9 % (τc). Above ~25 Hz the differentiated
  /// 14-bit quantisation noise takes over (errors in variables bias τc low: −7 % at 30 Hz).
  double cutoff = 20.0;
  int iterations = 4;  ///< regime passes (1 = no gear-loss term)
  /// Refuse data whose column-scaled regressor has a larger 2-norm condition number: a
  /// robot that never moved (or moved one joint only) gives a rank-deficient regressor.
  double max_condition = 1e4;
};

struct EquationErrorResult {
  ParamVector theta{};
  double condition_number = 0.0;         ///< of the column-scaled regressor
  std::array<double, 2> residual_rms{};  ///< [V] per joint
  std::size_t rows = 0;                  ///< samples used per joint
};

/// Fit θ. `prior` supplies the values of the `fixed` parameters and of b_j for the split
/// of D_j (when e_j is free); no other entry of `prior` is used, so the result does not
/// depend on a starting point. Throws fhc::Error(kDataError) naming the condition number
/// when the data cannot identify the parameters (e.g. the robot never moved).
EquationErrorResult FitEquationError(const RobotSeries& data, const RobotStructure& structure,
                                     const ParamVector& prior, const ParamMask& fixed,
                                     const EquationErrorOptions& options = {});

}  // namespace fhc::ident
