// The deterministic generator: reference values and normal-sample statistics.
#include "fhc/model/rng.h"

#include <gtest/gtest.h>

#include <cmath>

namespace fhc::model {
namespace {

TEST(Rng, SplitMix64MatchesReferenceOutput) {
  // First outputs of the reference splitmix64.c for seed 0 (Vigna's published test vector;
  // also java.util.SplittableRandom(0).nextLong()).
  SplitMix64 g(0);
  EXPECT_EQ(g.Next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(g.Next(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(g.Next(), 0x06c45d188009454fULL);
}

TEST(Rng, NormalSamplesHaveUnitVarianceAndZeroMean) {
  // 2e5 samples: the standard error of the mean is 2.2e-3 and of the variance 3.2e-3, so
  // 5-sigma bounds are 0.011 and 0.016.
  NormalSampler n(42);
  const int count = 200000;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < count; ++k) {
    const double x = n.Next();
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / count;
  EXPECT_NEAR(mean, 0.0, 0.011);
  EXPECT_NEAR(sum2 / count - mean * mean, 1.0, 0.016);
}

TEST(Rng, ReseedingRestartsTheStream) {
  NormalSampler a(7);
  const double first = a.Next();
  a.Next();
  a.Next();
  a.Seed(7);
  EXPECT_EQ(a.Next(), first);
  NormalSampler b(8);
  EXPECT_NE(b.Next(), first);
}

}  // namespace
}  // namespace fhc::model
