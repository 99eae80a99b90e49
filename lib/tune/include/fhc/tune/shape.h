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

/// The predictive coordinator's tunable parameters (coord::PredictiveParams /
/// control.coordinator.predictive.*): the look-ahead T, the engage ratio κ, the release ratio
/// h_p, the gain K and the response time τ_c — the ones that shape when it acts and how hard.
/// The others (rate_filter_tau, dwell, lead, fade, r_limit, share_floor) stay at their config
/// values. They share the fuzzy shape's index space: parameter k >= kNumShapeParams is
/// kPredictiveParamNames[k − kNumShapeParams]. Scaled units: ratios and K as themselves, times
/// in multiples of kPredictiveTimeScale (10 ms), so fd_step 0.08 is 0.8 ms or 0.08 of a ratio.
inline constexpr int kNumPredictiveParams = 5;
inline constexpr int kNumTunableParams = kNumShapeParams + kNumPredictiveParams;
inline constexpr std::array<std::string_view, kNumPredictiveParams> kPredictiveParamNames = {
    "lookahead", "engage_ratio", "release_ratio", "gain", "response_time"};
inline constexpr std::array<std::string_view, 7> kPredictiveFixedNames = {
    "rate_filter_tau", "dwell", "lead", "fade", "r_limit", "share_floor", "disturbance_gain"};
inline constexpr double kPredictiveTimeScale = 0.01;  ///< s per scaled unit of T and τ_c

/// Which coordinator's parameters a tune works on.
enum class TunedCoordinator { kFuzzy, kPredictive };

constexpr bool IsPredictive(int k) { return k >= kNumShapeParams; }
/// T and τ_c (seconds, scale kPredictiveTimeScale).
constexpr bool IsPredictiveTime(int k) {
  return k == kNumShapeParams + 0 || k == kNumShapeParams + 4;
}
/// The config key of tunable parameter k (fuzzy shape or predictive).
std::string_view ParamName(int k);

/// Config keys of the shape parameters (coord::CoordinatorParams / control.coordinator.*).
inline constexpr std::array<std::string_view, kNumShapeParams> kShapeParamNames = {
    "release_ratio", "zero_band", "error_slope", "band_slope", "r_max", "output_width"};

/// Index of a shape parameter by name; throws fhc::Error(kUsage) listing the names (and
/// saying that ε is fixed when asked for "epsilon").
int ShapeParamIndex(std::string_view name);

/// true for h (a ratio, scale 1), false for the lengths (scale ε). (Fuzzy shape only.)
constexpr bool IsRatio(int k) { return k == 0; }

double GetShape(const coord::CoordinatorParams<double>& p, int k);
void SetShape(coord::CoordinatorParams<double>& p, int k, double value);

/// The predictive parameters' boxes, scaled units (times × 10 ms). Every point of the box,
/// widened by fd_step, must be a valid coordinator (ValidatePredictiveBounds): release_ratio's
/// upper side stays below engage_ratio's lower side.
struct PredictiveBounds {
  std::array<std::array<double, 2>, kNumPredictiveParams> range = {{
      {0.5, 10.0},   // T in [5, 100] ms: >= the loop period; longer predicts past the load swing
      {0.5, 0.92},   // κ <= 1 (engage by the time ê reaches ε); 0.92 + fd_step = 1
      {0.09, 0.33},  // 0 < h_p < κ: 0.33 + fd_step < 0.5 − fd_step
      {0.5, 8.0},    // K > 0
      {0.2, 5.0},    // τ_c in [2, 50] ms: >= the loop period
  }};
};

/// Box bounds per shape parameter: h as itself, lengths in multiples of ε. Where a side has a
/// limit of definition or safety (ShapeLimitOf) the default bound sits at it, less the room the
/// central-difference stencil needs (fd_step 0.08: ValidateBounds); the other sides are chosen.
struct ShapeBounds {
  std::array<std::array<double, 2>, kNumShapeParams> range = {{
      {0.1, 0.92},   // h < 1 (definition: release below ε); 0.92 + fd_step = 1
      {0.08, 0.41},  // δ < ε/2 (Table 1); 0.41 + fd_step < 0.5
      {0.09, 2.0},   // s > 0 (a transition needs a width); 0.09 − fd_step > 0
      {0.09, 3.0},   // w > 0
      {0.1, 3.0},    // R_max <= 3ε (safety limit of the reference shift)
      {0.09, 3.0},   // W > 0 (an output set needs a width; W → 0 is a crisp ±R_max)
  }};
  /// The predictive parameters' boxes (bounds.predictive.*).
  PredictiveBounds predictive;
};

/// The limit a side of parameter k's box stands for, if any: a definition (h < 1, δ < ε/2,
/// widths > 0) or the safety limit R_max <= 3ε, in scaled units, with the reason. A side
/// without one (`exists` false) is a chosen box the data may want widened.
struct ShapeLimit {
  bool exists = false;
  double value = 0;  ///< scaled units
  std::string_view why;
};
/// side −1: lower, +1: upper.
ShapeLimit ShapeLimitOf(int k, int side);

/// Which parameters are tuned (the rest stay at their start values), over the fuzzy shape
/// and the predictive parameters; a tune's free set is of one coordinator only.
using FreeMask = std::array<bool, kNumTunableParams>;
/// Every fuzzy shape parameter free.
inline constexpr FreeMask kAllFree = {true, true, true, true, true, true};
/// Every tunable predictive parameter free.
inline constexpr FreeMask kPredictiveFree = {false, false, false, false, false, false,
                                             true,  true,  true,  true,  true};
/// The coordinator whose parameters `free` holds; throws fhc::Error(kUsage) when it mixes both.
TunedCoordinator CoordinatorOf(const FreeMask& free);

/// --free LIST (only these) and --fix LIST (all but these): comma-separated names. Throws
/// fhc::Error(kUsage) for an unknown name or when nothing is left free.
FreeMask ParseFreeMask(const std::vector<std::string>& free_lists,
                       const std::vector<std::string>& fix_lists);
/// The same over `which` coordinator's names (predictive: kPredictiveParamNames, default all
/// five free; a fixed predictive parameter is named as such in the error).
FreeMask ParseFreeMask(const std::vector<std::string>& free_lists,
                       const std::vector<std::string>& fix_lists, TunedCoordinator which);

/// [lower, upper] of parameter k in scaled units.
const std::array<double, 2>& BoxOf(const ShapeBounds& b, int k);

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

/// The same for the predictive parameters (fhc::Error(kConfig), naming parameter and values):
/// lower < upper; lower − fd_step > 0 for all, and >= the loop `period` [s] for T and τ_c;
/// κ's upper + fd_step <= 1; h_p's upper + fd_step below κ's lower − fd_step (h_p < κ at every
/// stencil point); the start values (coord::Validate) inside their boxes.
void ValidatePredictiveBounds(const ShapeBounds& bounds,
                              const coord::CoordinatorParams<double>& start, double fd_step,
                              double period);

}  // namespace fhc::tune
