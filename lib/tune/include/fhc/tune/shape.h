// The tunable shape of the fuzzy hysteresis coordinator (paper §4, Figs. 5–6; DESIGN §9).
//
// ε (eq. 5) is the therapist's safety tolerance and is never a tuning parameter. The shape
// parameters are the rest of coord::CoordinatorParams: the release ratio h, the zero band δ,
// the e_i slope s, the decaying e_A slope w, R_max and the output half-width W. Each has a
// box [lower, upper]; lengths are given as multiples of ε so one tune config serves any ε.
// The optimiser works on x_k = value_k / scale_k with scale = ε for lengths and 1 for h, so
// every coordinate is O(1) and one finite-difference step fits all.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/coord/params.h"

namespace fhc::tune {

inline constexpr int kNumShapeParams = 6;

/// Config keys of the shape parameters (coord::CoordinatorParams / control.coordinator.*).
inline constexpr std::array<std::string_view, kNumShapeParams> kShapeParamNames = {
    "release_ratio", "zero_band", "error_slope", "band_slope", "r_max", "output_width"};

/// Index of a shape parameter by name; throws fhc::Error(kUsage) listing the names (and
/// saying that ε is fixed when asked for "epsilon").
int ShapeParamIndex(std::string_view name);

/// true for h (a ratio, scale 1), false for the lengths (scale ε).
constexpr bool IsRatio(int k) { return k == 0; }

double GetShape(const coord::CoordinatorParams<double>& p, int k);
void SetShape(coord::CoordinatorParams<double>& p, int k, double value);

/// Box bounds per shape parameter: h as itself, lengths in multiples of ε.
struct ShapeBounds {
  std::array<std::array<double, 2>, kNumShapeParams> range = {{
      {0.1, 0.9},   // h: below 0.1 the switch hardly releases, above 0.9 it chatters on noise
      {0.08, 0.4},  // δ < ε/2: |e_A| = |e1 − e2| > ε must not have both errors "zero" (Table 1)
      {0.1, 2.0},   // s
      {0.1, 3.0},   // w
      {0.1, 3.0},   // R_max
      {0.1, 3.0},   // W
  }};
};

/// Which parameters are tuned (the rest stay at their start values).
using FreeMask = std::array<bool, kNumShapeParams>;
inline constexpr FreeMask kAllFree = {true, true, true, true, true, true};

/// --free LIST (only these) and --fix LIST (all but these): comma-separated names. Throws
/// fhc::Error(kUsage) for an unknown name or when nothing is left free.
FreeMask ParseFreeMask(const std::vector<std::string>& free_lists,
                       const std::vector<std::string>& fix_lists);

/// Lower/upper bound of parameter k in SI (h: 1; lengths: m) at tolerance ε.
double LowerBound(const ShapeBounds& b, int k, double epsilon);
double UpperBound(const ShapeBounds& b, int k, double epsilon);
double Scale(int k, double epsilon);

/// Loud checks before any rollout (fhc::Error(kConfig), naming parameter and values):
/// lower < upper; the box keeps the sets valid with room for a finite-difference step
/// `fd_step` (scaled units) on either side — h within [0, 1], δ >= 0, widths > 0 — and keeps
/// δ < ε/2; the start value of every parameter lies inside its box.
void ValidateBounds(const ShapeBounds& bounds, const coord::CoordinatorParams<double>& start,
                    double fd_step);

}  // namespace fhc::tune
