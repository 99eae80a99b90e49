#include "fhc/plot/ticks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace fhc::plot {
namespace {

// Relative slack when deciding whether a value sits on a tick: limits computed in data
// units carry rounding of a few ulps, far below 1e-9 of a step.
constexpr double kOnTick = 1e-9;

struct Step {
  double value;
  int decade;  // k in m·10^k
  double mantissa;
};

Step MakeStep(double raw) {
  static constexpr std::array<double, 4> kMantissas = {1.0, 2.0, 2.5, 5.0};
  int k = static_cast<int>(std::floor(std::log10(raw)));
  for (int attempt = 0; attempt < 3; ++attempt, ++k) {
    for (double m : kMantissas) {
      const double s = m * std::pow(10.0, k);
      if (s >= raw * (1.0 - kOnTick)) return {s, k, m};
    }
  }
  return {std::pow(10.0, k), k, 1.0};
}

// Digits after the point needed to show every multiple of m·10^k exactly: 10^-k for
// m ∈ {1, 2, 5}, one more for 2.5 (0.25, 2.5).
int DecimalsFor(int decade, double mantissa) {
  return std::max(0, -decade + (mantissa == 2.5 ? 1 : 0));
}

}  // namespace

double NiceStepAtLeast(double raw) { return MakeStep(raw).value; }

std::string FormatTickValue(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 17), value);
  std::string s = buf;
  if (!s.empty() && s[0] == '-') {
    // "-0.00" is zero: print it unsigned.
    if (s.find_first_not_of("-0.") == std::string::npos) return s.substr(1);
    return "\u2212" + s.substr(1);
  }
  return s;
}

std::string ExponentLabel(int exponent) {
  if (exponent == 0) return {};
  static constexpr std::array<const char*, 10> kSuperscript = {
      "\u2070", "\u00b9", "\u00b2", "\u00b3", "\u2074",
      "\u2075", "\u2076", "\u2077", "\u2078", "\u2079"};
  std::string out = "\u00d710";
  if (exponent < 0) out += "\u207b";
  const std::string digits = std::to_string(std::abs(exponent));
  for (char c : digits) out += kSuperscript[static_cast<std::size_t>(c - '0')];
  return out;
}

bool FiniteRange(std::span<const double> values, double* lo, double* hi) {
  bool any = false;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    if (!any) {
      *lo = *hi = v;
      any = true;
    } else {
      *lo = std::min(*lo, v);
      *hi = std::max(*hi, v);
    }
  }
  return any;
}

TickSet ComputeTicks(double lo, double hi, int max_ticks, bool expand) {
  max_ticks = std::max(max_ticks, 2);
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
  }
  if (lo > hi) std::swap(lo, hi);
  // Keep the span representable (±1e300 data would overflow hi − lo).
  lo = std::max(lo, -1e300);
  hi = std::min(hi, 1e300);
  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  if (hi == lo) {
    const double half = magnitude > 0.0 ? 0.1 * magnitude : 1.0;
    lo -= half;
    hi += half;
  }
  // Labels carry ~15 significant digits; a span below 1e-9 of the magnitude would need more
  // to tell ticks apart.
  const double min_span = 1e-9 * magnitude;
  if (hi - lo < min_span) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5 * min_span;
    hi = mid + 0.5 * min_span;
  }

  // Walk up the nice steps from well below span/(max_ticks − 1) and keep the first that
  // gives at most max_ticks ticks; when that one leaves fewer than two ticks inside tight
  // limits, the step before it (more ticks than asked, but a readable axis) is used.
  const double span = hi - lo;
  auto count = [&](const Step& s, double* first, double* last) {
    *first = expand ? std::floor(lo / s.value + kOnTick) : std::ceil(lo / s.value - kOnTick);
    *last = expand ? std::ceil(hi / s.value - kOnTick) : std::floor(hi / s.value + kOnTick);
    return *last - *first + 1.0;
  };
  Step step = MakeStep(0.1 * span / (max_ticks - 1));
  Step previous = step;
  double first = 0.0;
  double last = 0.0;
  for (int guard = 0; guard < 64; ++guard) {
    if (count(step, &first, &last) <= max_ticks) break;
    previous = step;
    step = MakeStep(step.value * (1.0 + 1e-6));
  }
  if (count(step, &first, &last) < 2.0) {
    step = previous;
    count(step, &first, &last);
  }

  TickSet t;
  t.step = step.value;
  t.lo = expand ? first * step.value : lo;
  t.hi = expand ? last * step.value : hi;
  for (double i = first; i <= last; i += 1.0) {
    double v = i * step.value;
    if (i == 0.0) v = 0.0;
    t.values.push_back(v);
  }

  double tick_magnitude = 0.0;
  for (double v : t.values) tick_magnitude = std::max(tick_magnitude, std::abs(v));
  if (tick_magnitude >= 1e5 || (tick_magnitude > 0.0 && tick_magnitude < 1e-3)) {
    t.exponent = 3 * static_cast<int>(std::floor(std::log10(tick_magnitude) / 3.0));
  }
  t.decimals = DecimalsFor(step.decade - t.exponent, step.mantissa);
  const double scale = std::pow(10.0, -t.exponent);
  for (double v : t.values) t.labels.push_back(FormatTickValue(v * scale, t.decimals));
  return t;
}

}  // namespace fhc::plot
