// Axis limits and "nice" tick positions.
//
// Tick steps are m·10^k with m ∈ {1, 2, 2.5, 5}; every label on one axis has the same
// number of decimals and negative values use the true minus sign U+2212. Very large or very
// small values are labelled as mantissas with a common engineering multiplier 10^E (E a
// multiple of 3) that the axis label shows as "×10^E".
#pragma once

#include <span>
#include <string>
#include <vector>

namespace fhc::plot {

struct TickSet {
  double lo = 0.0;  ///< axis limits (data units)
  double hi = 1.0;
  double step = 0.0;           ///< spacing of `values`
  std::vector<double> values;  ///< lo ≤ value ≤ hi, multiples of step
  std::vector<std::string> labels;
  int decimals = 0;  ///< digits after the point in every label
  int exponent = 0;  ///< labels show value / 10^exponent; 0 = no multiplier
};

/// The smallest nice step (m·10^k, m ∈ {1, 2, 2.5, 5}) not below `raw` (> 0, finite).
double NiceStepAtLeast(double raw);

/// Ticks for the range [lo, hi] with at most `max_ticks` (≥ 2) ticks. With `expand` the
/// limits grow outwards to the enclosing ticks. Degenerate input is repaired, never
/// rejected: non-finite limits give [0, 1], lo > hi is swapped, a zero span is widened to
/// ±10 % of |lo| (±1 at zero), and a span below 1e-9 of the magnitude is widened to that
/// so that labels stay within double precision.
TickSet ComputeTicks(double lo, double hi, int max_ticks, bool expand);

/// "1.25", "−0.50" (U+2212), "0" for values that round to zero (never "−0").
std::string FormatTickValue(double value, int decimals);

/// "×10⁶", "×10⁻⁹" (Unicode superscripts) for the axis label; empty for exponent 0.
std::string ExponentLabel(int exponent);

/// Finite min and max of `values` (NaN/inf skipped). Returns false when none is finite.
bool FiniteRange(std::span<const double> values, double* lo, double* hi);

}  // namespace fhc::plot
