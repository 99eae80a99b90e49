// The plant's own sincos kernel against libm, and its Jet forwarding.
#include "fhc/model/trig.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace fhc::model {
namespace {

TEST(SinCos, MatchesLibmToAboutAnUlp) {
  // fdlibm's kernels are accurate to < 1 ulp; with our two-part π/2 reduction the error
  // stays below 2.5e-16 absolute for |x| ≤ 100 rad (ulp(1) = 2.2e-16), which is the bound.
  // The scan steps by an irrational-ish increment to hit all quadrants and boundaries.
  double worst = 0.0;
  for (double x = -100.0; x <= 100.0; x += 0.000731) {
    double s, c;
    SinCos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, 2.5e-16);
  // Exact values and the quadrant boundaries.
  double s, c;
  SinCos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  SinCos(M_PI / 2, s, c);
  EXPECT_NEAR(s, 1.0, 1e-16);
  EXPECT_NEAR(c, std::cos(M_PI / 2), 1e-22);
  // Out of the fast range and non-finite inputs fall back to libm.
  SinCos(1e7, s, c);
  EXPECT_EQ(s, std::sin(1e7));
  EXPECT_EQ(c, std::cos(1e7));
  SinCos(std::nan(""), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

TEST(SinCos2, GivesExactlyTheBitsOfTwoSinCosCalls) {
  // The paired (SSE2) kernel must not change a single simulated bit: compare bit patterns
  // over all quadrants, signed zeros, exact multiples of π/2 and the libm fallback lanes.
  const auto bits = [](double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  std::vector<double> xs = {0.0,       -0.0, M_PI / 4,     -M_PI / 4, M_PI / 2,
                            -M_PI / 2, M_PI, 3 * M_PI / 2, 1e5,       -1e5,
                            1e5 + 1,   1e7,  std::nan(""), INFINITY,  -INFINITY};
  for (double x = -50.0; x <= 50.0; x += 0.0173) xs.push_back(x);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double a = xs[i], b = xs[(i * 7 + 3) % xs.size()];
    double sa, ca, sb, cb, s0, c0, s1, c1;
    SinCos(a, sa, ca);
    SinCos(b, sb, cb);
    SinCos2(a, b, s0, c0, s1, c1);
    for (const auto& [got, want] : {std::pair{s0, sa}, {c0, ca}, {s1, sb}, {c1, cb}}) {
      if (std::isnan(want) ? !std::isnan(got) : bits(got) != bits(want)) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0u) << "of " << 4 * xs.size() << " values";
}

TEST(SinCos, ForwardsJetsToTheirOwnSinCos) {
  using Jet = ceres::Jet<double, 1>;
  Jet s, c;
  SinCos(Jet(0.7, 0), s, c);
  EXPECT_NEAR(s.v(0), std::cos(0.7), 1e-16);
  EXPECT_NEAR(c.v(0), -std::sin(0.7), 1e-16);
}

}  // namespace
}  // namespace fhc::model
