#include "fhc/core/math.h"

#include <gtest/gtest.h>

#include "fhc/core/units.h"

namespace fhc {
namespace {

TEST(Saturate, ClampsToBothEndsAndPassesInterior) {
  EXPECT_EQ(Saturate(5.0, -1.0, 2.0), 2.0);
  EXPECT_EQ(Saturate(-5.0, -1.0, 2.0), -1.0);
  EXPECT_EQ(Saturate(0.5, -1.0, 2.0), 0.5);
  EXPECT_EQ(Saturate(-24.0, 12.0), -12.0);
  EXPECT_EQ(Saturate(3.0, 12.0), 3.0);
}

TEST(SignWithDeadband, ClassifiesAsTable1ZeroBand) {
  // Table 1's "zero" for e_i: |e_i| <= δ; the band edge itself counts as zero.
  const double delta = 0.5e-3;
  EXPECT_EQ(SignWithDeadband(1e-3, delta), 1);
  EXPECT_EQ(SignWithDeadband(-1e-3, delta), -1);
  EXPECT_EQ(SignWithDeadband(0.5e-3, delta), 0);
  EXPECT_EQ(SignWithDeadband(-0.5e-3, delta), 0);
  EXPECT_EQ(SignWithDeadband(0.0, delta), 0);
  EXPECT_EQ(Sign(-2.0), -1);
  EXPECT_EQ(Sign(0.0), 0);
}

TEST(Units, ConversionsRoundTrip) {
  EXPECT_DOUBLE_EQ(MmToM(3.0), 0.003);
  EXPECT_DOUBLE_EQ(MToMm(MmToM(7.25)), 7.25);
  EXPECT_DOUBLE_EQ(RadToDeg(DegToRad(33.0)), 33.0);
  EXPECT_NEAR(RpmToRadPerS(60.0), 2.0 * kPi, 1e-12);
}

}  // namespace
}  // namespace fhc
