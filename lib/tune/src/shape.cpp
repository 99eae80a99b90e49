#include "fhc/tune/shape.h"

#include <cmath>

#include "fhc/core/split.h"
#include "fhc/core/status.h"
#include "fhc/fuzzy/spec.h"

namespace fhc::tune {

namespace {

std::string NameList() {
  std::string names;
  for (std::string_view n : kShapeParamNames) names += (names.empty() ? "" : ", ") + std::string(n);
  return names;
}

std::string Num(double x) { return fuzzy::FormatNumber(x); }

std::string PredictiveNameList() {
  std::string names;
  for (std::string_view n : kPredictiveParamNames)
    names += (names.empty() ? "" : ", ") + std::string(n);
  return names;
}

int PredictiveParamIndex(std::string_view name) {
  for (int j = 0; j < kNumPredictiveParams; ++j) {
    if (kPredictiveParamNames[static_cast<std::size_t>(j)] == name) return kNumShapeParams + j;
  }
  if (name == "epsilon") {
    throw Error(ExitCode::kUsage,
                "epsilon is the therapist's tolerance and is never tuned; "
                "tunable predictive parameters: " +
                    PredictiveNameList());
  }
  for (std::string_view fixed : kPredictiveFixedNames) {
    if (fixed == name) {
      throw Error(ExitCode::kUsage, "predictive." + std::string(name) +
                                        " is kept at its config value (not tunable); tunable: " +
                                        PredictiveNameList());
    }
  }
  throw Error(ExitCode::kUsage, "unknown predictive parameter '" + std::string(name) +
                                    "'; tunable: " + PredictiveNameList());
}

template <class P>  // coord::PredictiveParams, const or not
auto& PredictiveRef(P& p, int k) {
  switch (k - kNumShapeParams) {
    case 0:
      return p.lookahead;
    case 1:
      return p.engage_ratio;
    case 2:
      return p.release_ratio;
    case 3:
      return p.gain;
    default:
      return p.response_time;
  }
}

}  // namespace

std::string_view ParamName(int k) {
  return IsPredictive(k) ? kPredictiveParamNames[static_cast<std::size_t>(k - kNumShapeParams)]
                         : kShapeParamNames[static_cast<std::size_t>(k)];
}

TunedCoordinator CoordinatorOf(const FreeMask& free) {
  bool fuzzy = false, predictive = false;
  for (int k = 0; k < kNumTunableParams; ++k) {
    if (free[static_cast<std::size_t>(k)]) (IsPredictive(k) ? predictive : fuzzy) = true;
  }
  if (fuzzy && predictive) {
    throw Error(ExitCode::kUsage,
                "a tune's free parameters are the fuzzy shape's or the predictive "
                "coordinator's, not both");
  }
  return predictive ? TunedCoordinator::kPredictive : TunedCoordinator::kFuzzy;
}

const std::array<double, 2>& BoxOf(const ShapeBounds& b, int k) {
  return IsPredictive(k) ? b.predictive.range[static_cast<std::size_t>(k - kNumShapeParams)]
                         : b.range[static_cast<std::size_t>(k)];
}

int ShapeParamIndex(std::string_view name) {
  for (int k = 0; k < kNumShapeParams; ++k) {
    if (kShapeParamNames[static_cast<std::size_t>(k)] == name) return k;
  }
  if (name == "epsilon") {
    throw Error(ExitCode::kUsage,
                "epsilon is the therapist's tolerance and is never tuned; tunable: " + NameList());
  }
  throw Error(ExitCode::kUsage,
              "unknown shape parameter '" + std::string(name) + "'; tunable: " + NameList());
}

double GetShape(const coord::CoordinatorParams<double>& p, int k) {
  if (IsPredictive(k)) return PredictiveRef(p.predictive, k);
  switch (k) {
    case 0:
      return p.release_ratio;
    case 1:
      return p.zero_band;
    case 2:
      return p.error_slope;
    case 3:
      return p.band_slope;
    case 4:
      return p.r_max;
    default:
      return p.output_width;
  }
}

void SetShape(coord::CoordinatorParams<double>& p, int k, double value) {
  if (IsPredictive(k)) {
    PredictiveRef(p.predictive, k) = value;
    return;
  }
  switch (k) {
    case 0:
      p.release_ratio = value;
      break;
    case 1:
      p.zero_band = value;
      break;
    case 2:
      p.error_slope = value;
      break;
    case 3:
      p.band_slope = value;
      break;
    case 4:
      p.r_max = value;
      break;
    default:
      p.output_width = value;
      break;
  }
}

FreeMask ParseFreeMask(const std::vector<std::string>& free_lists,
                       const std::vector<std::string>& fix_lists) {
  FreeMask mask = kAllFree;
  if (!free_lists.empty()) {
    mask.fill(false);
    for (const std::string& list : free_lists) {
      for (const std::string& name : SplitList(list, "--free")) {
        mask[static_cast<std::size_t>(ShapeParamIndex(name))] = true;
      }
    }
  }
  for (const std::string& list : fix_lists) {
    for (const std::string& name : SplitList(list, "--fix")) {
      mask[static_cast<std::size_t>(ShapeParamIndex(name))] = false;
    }
  }
  bool any = false;
  for (bool f : mask) any = any || f;
  if (!any) throw Error(ExitCode::kUsage, "--free/--fix leave no shape parameter to tune");
  return mask;
}

FreeMask ParseFreeMask(const std::vector<std::string>& free_lists,
                       const std::vector<std::string>& fix_lists, TunedCoordinator which) {
  if (which == TunedCoordinator::kFuzzy) return ParseFreeMask(free_lists, fix_lists);
  FreeMask mask = kPredictiveFree;
  if (!free_lists.empty()) {
    mask.fill(false);
    for (const std::string& list : free_lists) {
      for (const std::string& name : SplitList(list, "--free")) {
        mask[static_cast<std::size_t>(PredictiveParamIndex(name))] = true;
      }
    }
  }
  for (const std::string& list : fix_lists) {
    for (const std::string& name : SplitList(list, "--fix")) {
      mask[static_cast<std::size_t>(PredictiveParamIndex(name))] = false;
    }
  }
  bool any = false;
  for (bool f : mask) any = any || f;
  if (!any) throw Error(ExitCode::kUsage, "--free/--fix leave no predictive parameter to tune");
  return mask;
}

ShapeLimit ShapeLimitOf(int k, int side) {
  if (IsPredictive(k)) {
    const int j = k - kNumShapeParams;
    if (side < 0) {
      if (j == 0 || j == 4) {
        return {true, 0.0,
                "a time constant is >= the loop period by definition (it cannot act faster than "
                "one tick)"};
      }
      if (j == 3) return {true, 0.0, "K > 0 by definition (the shift opposes the error)"};
      return {true, 0.0, "a ratio of ε is > 0 by definition"};
    }
    if (j == 1) {
      return {true, 1.0, "κ <= 1 by definition (engage by the time the prediction reaches ε)"};
    }
    if (j == 2) {
      return {};  // h_p < κ is a limit against the other box, checked by the bounds
    }
    return {};
  }
  if (side < 0) {
    switch (k) {
      case 0:
        return {true, 0.0, "h >= 0 by definition (release at |e_A| <= h·ε)"};
      case 1:
        return {true, 0.0, "δ >= 0 by definition (the 'zero' band of Table 1)"};
      case 4:
        return {true, 0.0, "R_max > 0 by definition (the output sets' peak)"};
      case 5:
        return {true, 0.0,
                "W > 0 by definition (an output set needs a width; W → 0 is a crisp ±R_max)"};
      default:
        return {true, 0.0, "a fuzzy transition needs a width > 0 (its slope → 0 is a crisp step)"};
    }
  }
  switch (k) {
    case 0:
      return {true, 1.0,
              "h < 1 by definition of the hysteresis band (release below ε; h = 1 is a crisp "
              "switch that chatters on noise)"};
    case 1:
      return {true, 0.5,
              "δ < ε/2 by definition (Table 1: |e_A| > ε must not have both errors 'zero')"};
    case 4:
      return {true, 3.0, "R_max <= 3ε is the safety limit of one robot's reference shift"};
    default:
      return {};
  }
}

double Scale(int k, double epsilon) {
  if (IsPredictive(k)) return IsPredictiveTime(k) ? kPredictiveTimeScale : 1.0;
  return IsRatio(k) ? 1.0 : epsilon;
}
double LowerBound(const ShapeBounds& b, int k, double epsilon) {
  return BoxOf(b, k)[0] * Scale(k, epsilon);
}
double UpperBound(const ShapeBounds& b, int k, double epsilon) {
  return BoxOf(b, k)[1] * Scale(k, epsilon);
}

void ValidateBounds(const ShapeBounds& bounds, const coord::CoordinatorParams<double>& start,
                    double fd_step) {
  coord::Validate(start);
  for (int k = 0; k < kNumShapeParams; ++k) {
    const std::string name(kShapeParamNames[static_cast<std::size_t>(k)]);
    const double lo = bounds.range[static_cast<std::size_t>(k)][0];
    const double hi = bounds.range[static_cast<std::size_t>(k)][1];
    const std::string box = "[" + Num(lo) + ", " + Num(hi) + "]";
    const std::string unit = IsRatio(k) ? "" : " (multiples of ε)";
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
      throw Error(ExitCode::kConfig, "tune: bounds." + name + " = " + box + unit +
                                         " is empty: lower must be below upper");
    }
    // Every central-difference stencil point (x ± fd_step) must still be a valid
    // coordinator: h in [0, 1], δ >= 0, widths > 0 (coord::Validate).
    const bool may_be_zero = (k == 1);
    if (!(may_be_zero ? lo - fd_step >= 0 : lo - fd_step > 0)) {
      throw Error(ExitCode::kConfig, "tune: bounds." + name + " = " + box + unit +
                                         " must keep lower − fd_step (" + Num(fd_step) + ") " +
                                         (may_be_zero ? ">= 0" : "> 0") +
                                         " so every finite-difference point is a valid set");
    }
    if (IsRatio(k) && !(hi + fd_step <= 1.0)) {
      throw Error(ExitCode::kConfig, "tune: bounds." + name + " = " + box +
                                         " must keep upper + fd_step (" + Num(fd_step) +
                                         ") <= 1 (the switch releases at h·ε <= ε)");
    }
    if (k == 1 && !(hi + fd_step < 0.5)) {
      throw Error(ExitCode::kConfig,
                  "tune: bounds.zero_band = " + box + unit + " must keep upper + fd_step (" +
                      Num(fd_step) +
                      ") below 0.5: with δ >= ε/2 both errors can be 'zero' while |e_A| > ε "
                      "(Table 1)");
    }
    const double v = GetShape(start, k);
    const double lo_si = LowerBound(bounds, k, start.epsilon);
    const double hi_si = UpperBound(bounds, k, start.epsilon);
    if (!(v >= lo_si && v <= hi_si)) {
      throw Error(ExitCode::kConfig, "tune: start value " + name + " = " + Num(v) +
                                         (IsRatio(k) ? "" : " m") + " lies outside bounds." + name +
                                         " = " + box + unit + " = [" + Num(lo_si) + ", " +
                                         Num(hi_si) + "]" + (IsRatio(k) ? "" : " m"));
    }
  }
}

void ValidatePredictiveBounds(const ShapeBounds& bounds,
                              const coord::CoordinatorParams<double>& start, double fd_step,
                              double period) {
  coord::Validate(start);
  coord::Validate(start.predictive);
  const double tick = period / kPredictiveTimeScale;  // the loop period in scaled units
  for (int j = 0; j < kNumPredictiveParams; ++j) {
    const int k = kNumShapeParams + j;
    const std::string name = "bounds.predictive." + std::string(ParamName(k));
    const bool time = IsPredictiveTime(k);
    const double lo = BoxOf(bounds, k)[0];
    const double hi = BoxOf(bounds, k)[1];
    const std::string box = "[" + Num(lo) + ", " + Num(hi) + "]" + (time ? " (× 10 ms)" : "");
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
      throw Error(ExitCode::kConfig,
                  "tune: " + name + " = " + box + " is empty: lower must be below upper");
    }
    if (time && !(lo - fd_step >= tick)) {
      throw Error(ExitCode::kConfig,
                  "tune: " + name + " = " + box + " must keep lower − fd_step (" + Num(fd_step) +
                      ") >= the loop period (" + Num(period * 1e3) + " ms = " + Num(tick) + ")");
    }
    if (!time && !(lo - fd_step > 0)) {
      throw Error(ExitCode::kConfig, "tune: " + name + " = " + box +
                                         " must keep lower − fd_step (" + Num(fd_step) +
                                         ") > 0 so every finite-difference point is valid");
    }
    if (j == 1 && !(hi + fd_step <= 1.0)) {
      throw Error(ExitCode::kConfig, "tune: " + name + " = " + box +
                                         " must keep upper + fd_step (" + Num(fd_step) +
                                         ") <= 1 (engage by |ê| = ε)");
    }
    const double v = GetShape(start, k) / Scale(k, start.epsilon);
    if (!(v >= lo && v <= hi)) {
      throw Error(ExitCode::kConfig, "tune: start value predictive." + std::string(ParamName(k)) +
                                         " = " + Num(GetShape(start, k)) + (time ? " s" : "") +
                                         " lies outside " + name + " = " + box);
    }
  }
  const auto& engage = BoxOf(bounds, kNumShapeParams + 1);
  const auto& release = BoxOf(bounds, kNumShapeParams + 2);
  if (!(release[1] + fd_step < engage[0] - fd_step)) {
    throw Error(ExitCode::kConfig,
                "tune: bounds.predictive.release_ratio = [" + Num(release[0]) + ", " +
                    Num(release[1]) + "] must stay below bounds.predictive.engage_ratio = [" +
                    Num(engage[0]) + ", " + Num(engage[1]) + "] by fd_step (" + Num(fd_step) +
                    ") on each side: release_ratio < engage_ratio at every point (the switch "
                    "needs a hysteresis)");
  }
}

}  // namespace fhc::tune
