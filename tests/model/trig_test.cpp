// The plant's own sincos kernel against libm, and its Jet forwarding.
#include "fhc/model/trig.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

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

TEST(SinCos, ForwardsJetsToTheirOwnSinCos) {
  using Jet = ceres::Jet<double, 1>;
  Jet s, c;
  SinCos(Jet(0.7, 0), s, c);
  EXPECT_NEAR(s.v(0), std::cos(0.7), 1e-16);
  EXPECT_NEAR(c.v(0), -std::sin(0.7), 1e-16);
}

}  // namespace
}  // namespace fhc::model
