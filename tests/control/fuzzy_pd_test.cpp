#include "fhc/control/fuzzy_pd.h"

#include <gtest/gtest.h>

#include <random>

#include "fhc/core/status.h"

namespace fhc::control {
namespace {

TEST(FuzzyPd, IsTheLinearPdNearTheOrigin) {
  // Inside |e_n + d_n| <= 1 the Macvicar-Whelan table is linear in the term indices, and
  // bilinear interpolation reproduces a linear table exactly: u = e_n + d_n.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 1000; ++i) {
    const double e = u(rng), d = u(rng);
    EXPECT_NEAR(FuzzyPd::Surface(e, d), e + d, 1e-12);
  }
}

TEST(FuzzyPd, SaturatesIsOddAndMonotone) {
  EXPECT_DOUBLE_EQ(FuzzyPd::Surface(5.0, 5.0), 1.0);
  EXPECT_DOUBLE_EQ(FuzzyPd::Surface(-5.0, -0.2), -1.0);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 2000; ++i) {
    const double e = u(rng), d = u(rng);
    EXPECT_NEAR(FuzzyPd::Surface(-e, -d), -FuzzyPd::Surface(e, d), 1e-12);
    EXPECT_GE(FuzzyPd::Surface(e + 0.01, d), FuzzyPd::Surface(e, d) - 1e-12);
    EXPECT_GE(FuzzyPd::Surface(e, d + 0.01), FuzzyPd::Surface(e, d) - 1e-12);
    EXPECT_LE(std::abs(FuzzyPd::Surface(e, d)), 1.0);
  }
}

TEST(FuzzyPd, ScalesGiveTheStatedGains) {
  FuzzyPd pd(FuzzyPdParams{.e_scale = 0.01, .de_scale = 0.5, .u_scale = 10.0});
  // Kp = u_scale / e_scale = 1000 V/rad, Kd = u_scale / de_scale = 20 V·s/rad.
  EXPECT_NEAR(pd.Step(1e-3, 0.0, 1e-3), 1.0, 1e-12);
  EXPECT_NEAR(pd.Step(0.0, 0.05, 1e-3), 1.0, 1e-12);
}

TEST(FuzzyPd, IntegralRemovesOffsetAndIsBounded) {
  FuzzyPd pid(FuzzyPdParams{
      .e_scale = 0.01, .de_scale = 0.5, .u_scale = 10.0, .k_i = 1000.0, .i_limit = 0.5});
  double u = 0.0;
  for (int k = 0; k < 10000; ++k) u = pid.Step(1e-4, 0.0, 1e-3);
  // P part is 0.1 V; the integral (1e-4 V per tick) has run into its 0.5 V bound.
  EXPECT_NEAR(u, 0.1 + 0.5, 1e-9);
  pid.Reset();
  EXPECT_NEAR(pid.Step(1e-4, 0.0, 0.0), 0.1, 1e-12);
}

TEST(FuzzyPd, RejectsBadParameters) {
  EXPECT_THROW(FuzzyPd(FuzzyPdParams{.e_scale = 0.0}), Error);
  EXPECT_THROW(FuzzyPd(FuzzyPdParams{.de_scale = -1.0}), Error);
  EXPECT_THROW(FuzzyPd(FuzzyPdParams{.k_i = -1.0}), Error);
}

}  // namespace
}  // namespace fhc::control
