#include "fhc/plot/ticks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

namespace fhc::plot {
namespace {

const std::string kMinus = "\u2212";

// Parses a tick label back into a number (U+2212 → '-').
double ParseLabel(std::string s) {
  if (s.rfind(kMinus, 0) == 0) s = "-" + s.substr(kMinus.size());
  return std::stod(s);
}

int DecimalsOf(const std::string& s) {
  const auto dot = s.find('.');
  return dot == std::string::npos ? 0 : static_cast<int>(s.size() - dot - 1);
}

bool IsNiceStep(double step) {
  const double k = std::floor(std::log10(step));
  const double m = step / std::pow(10.0, k);
  for (double nice : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (std::abs(m - nice) < 1e-9 * nice) return true;
  }
  return false;
}

struct Range {
  double lo, hi;
  int max_ticks;
  bool expand;
};

// Awkward ranges: off-grid, negative, straddling zero, tiny and huge spans, offsets that
// dwarf the span, a zero span, reversed and non-finite limits.
const Range kRanges[] = {
    {0.0, 20.0, 9, false},     {0.0, 19.98, 9, false},
    {-3.71, 2.23, 7, true},    {-0.0123, -0.0021, 6, true},
    {-1e-9, 1e-9, 5, true},    {3e-10, 7e-10, 6, false},
    {0.0, 1e9, 6, true},       {-2.5e9, 7.5e9, 8, false},
    {999.0, 1001.0, 5, true},  {1000.0, 1000.0 + 1e-6, 6, true},
    {5.0, 5.0, 5, true},       {0.0, 0.0, 5, true},
    {3.0, 1.0, 5, true},       {-7.3, -7.2, 11, false},
    {0.1, 0.35, 3, false},     {-4.0, 4.0, 3, true},
    {1e-300, 2e-300, 5, true}, {-1e300, 1e300, 5, true},
};

// Every row: steps are nice, ticks lie on multiples of the step inside the limits (and the
// expanded limits enclose the input), labels are distinct, share their decimals, use
// U+2212, and read back to the tick value to within a millionth of a step.
TEST(ComputeTicks, AwkwardRangesSatisfyTheTickContract) {
  for (const Range& r : kRanges) {
    SCOPED_TRACE("range [" + std::to_string(r.lo) + ", " + std::to_string(r.hi) + "] max " +
                 std::to_string(r.max_ticks));
    const TickSet t = ComputeTicks(r.lo, r.hi, r.max_ticks, r.expand);
    ASSERT_GE(t.values.size(), 2u);
    EXPECT_LE(t.values.size(), static_cast<std::size_t>(std::max(r.max_ticks, 2)));
    EXPECT_TRUE(IsNiceStep(t.step)) << t.step;
    EXPECT_LT(t.lo, t.hi);
    if (r.expand && r.lo != r.hi) {
      EXPECT_LE(t.lo, std::min(r.lo, r.hi));
      EXPECT_GE(t.hi, std::max(r.lo, r.hi));
    }
    std::set<std::string> distinct;
    const double scale = std::pow(10.0, t.exponent);
    for (std::size_t i = 0; i < t.values.size(); ++i) {
      const double v = t.values[i];
      EXPECT_GE(v, t.lo - 1e-9 * t.step);
      EXPECT_LE(v, t.hi + 1e-9 * t.step);
      EXPECT_NEAR(v / t.step, std::round(v / t.step), 1e-6);
      const std::string& l = t.labels[i];
      distinct.insert(l);
      EXPECT_EQ(DecimalsOf(l), t.decimals) << l;
      EXPECT_EQ(l.find('-'), std::string::npos) << l;
      if (v < 0) {
        EXPECT_EQ(l.rfind(kMinus, 0), 0u) << l;
      }
      EXPECT_NEAR(ParseLabel(l) * scale, v, 1e-6 * t.step) << l;
    }
    EXPECT_EQ(distinct.size(), t.values.size());
    EXPECT_EQ(t.exponent % 3, 0);
  }
}

// Tight limits between two coarse ticks: more ticks than asked beats a single tick.
TEST(ComputeTicks, TightLimitsKeepAtLeastTwoTicks) {
  const TickSet t = ComputeTicks(0.1, 0.35, 2, false);
  ASSERT_GE(t.values.size(), 2u);
  EXPECT_DOUBLE_EQ(t.step, 0.1);
}

// Rows worked by hand.
TEST(ComputeTicks, PaperTimeAxisUsesTwoAndAHalfSteps) {
  const TickSet t = ComputeTicks(0.0, 20.0, 9, false);
  EXPECT_DOUBLE_EQ(t.step, 2.5);
  ASSERT_EQ(t.labels.size(), 9u);
  EXPECT_EQ(t.labels.front(), "0.0");
  EXPECT_EQ(t.labels[1], "2.5");
  EXPECT_EQ(t.labels.back(), "20.0");
}

TEST(ComputeTicks, NegativeRangeExpandsToEnclosingTicks) {
  const TickSet t = ComputeTicks(-3.71, 2.23, 8, true);
  EXPECT_DOUBLE_EQ(t.step, 1.0);
  EXPECT_DOUBLE_EQ(t.lo, -4.0);
  EXPECT_DOUBLE_EQ(t.hi, 3.0);
  EXPECT_EQ(t.labels.front(), kMinus + "4");
}

TEST(ComputeTicks, TinyAndHugeSpansUseAnEngineeringMultiplier) {
  const TickSet tiny = ComputeTicks(-1e-9, 1e-9, 5, true);
  EXPECT_EQ(tiny.exponent, -9);
  EXPECT_EQ(tiny.labels.front(), kMinus + "1.0");
  EXPECT_EQ(tiny.labels.back(), "1.0");
  EXPECT_EQ(ExponentLabel(tiny.exponent), "\u00d710\u207b\u2079");

  const TickSet huge = ComputeTicks(0.0, 1e9, 6, true);
  EXPECT_EQ(huge.exponent, 9);
  EXPECT_EQ(huge.labels.front(), "0.0");
  EXPECT_EQ(huge.labels[1], "0.2");
  EXPECT_EQ(huge.labels.back(), "1.0");
}

TEST(ComputeTicks, DegenerateInputIsRepaired) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (auto [lo, hi] : {std::pair{nan, 1.0}, std::pair{0.0, inf}, std::pair{-inf, inf}}) {
    const TickSet t = ComputeTicks(lo, hi, 6, true);
    EXPECT_DOUBLE_EQ(t.lo, 0.0);
    EXPECT_DOUBLE_EQ(t.hi, 1.0);
  }
  const TickSet zero = ComputeTicks(0.0, 0.0, 5, true);
  EXPECT_LE(zero.lo, -1.0);
  EXPECT_GE(zero.hi, 1.0);
  const TickSet flat = ComputeTicks(5.0, 5.0, 5, false);
  EXPECT_DOUBLE_EQ(flat.lo, 4.5);
  EXPECT_DOUBLE_EQ(flat.hi, 5.5);
  const TickSet reversed = ComputeTicks(3.0, 1.0, 5, false);
  EXPECT_DOUBLE_EQ(reversed.lo, 1.0);
  EXPECT_DOUBLE_EQ(reversed.hi, 3.0);
}

TEST(FormatTickValue, TrueMinusAndNoNegativeZero) {
  EXPECT_EQ(FormatTickValue(-1.5, 1), kMinus + "1.5");
  EXPECT_EQ(FormatTickValue(-0.0001, 2), "0.00");
  EXPECT_EQ(FormatTickValue(-0.0, 0), "0");
  EXPECT_EQ(FormatTickValue(2.25, 2), "2.25");
}

TEST(NiceStepAtLeast, PicksTheSmallestNiceStep) {
  EXPECT_DOUBLE_EQ(NiceStepAtLeast(0.9), 1.0);
  EXPECT_DOUBLE_EQ(NiceStepAtLeast(1.01), 2.0);
  EXPECT_DOUBLE_EQ(NiceStepAtLeast(2.2), 2.5);
  EXPECT_DOUBLE_EQ(NiceStepAtLeast(3.0), 5.0);
  EXPECT_DOUBLE_EQ(NiceStepAtLeast(6.0), 10.0);
  EXPECT_NEAR(NiceStepAtLeast(2.4e-7), 2.5e-7, 1e-20);
}

}  // namespace
}  // namespace fhc::plot
