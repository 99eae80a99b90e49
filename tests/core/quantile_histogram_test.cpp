// QuantileHistogram against the oracle it replaces: the sorted values indexed at rank
// ceil(p·n) − 1 (what the capture summary computed from every tick before).
#include "fhc/core/quantile_histogram.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace fhc {
namespace {

std::uint64_t SortedQuantile(std::vector<std::uint64_t> v, double p) {
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1;
  return v[std::min(rank, v.size() - 1)];
}

constexpr double kPs[] = {0.001, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0};

TEST(QuantileHistogram, IsExactBelowTwoToTheSixteen) {
  std::mt19937_64 rng(7);
  // Busy times of a free-running capture: a few µs, a long tail within 65 µs.
  std::lognormal_distribution<double> dist(std::log(3000.0), 0.8);
  std::vector<std::uint64_t> values;
  QuantileHistogram h;
  for (int i = 0; i < 200000; ++i) {
    const auto v = std::min<std::uint64_t>(65535, static_cast<std::uint64_t>(dist(rng)));
    values.push_back(v);
    h.Add(static_cast<std::int64_t>(v));
  }
  for (double p : kPs) EXPECT_EQ(h.Quantile(p), SortedQuantile(values, p)) << "p = " << p;
  EXPECT_EQ(h.max(), *std::max_element(values.begin(), values.end()));
  EXPECT_EQ(h.count(), values.size());
}

TEST(QuantileHistogram, AboveItIsAtMostATenthOfAPercentLowAndTheMaxIsExact) {
  std::mt19937_64 rng(11);
  // Wake-up latencies of a realtime capture: tens of µs, a tail out to 100 ms.
  std::lognormal_distribution<double> dist(std::log(40000.0), 1.5);
  std::vector<std::uint64_t> values;
  QuantileHistogram h;
  for (int i = 0; i < 200000; ++i) {
    const auto v = static_cast<std::uint64_t>(dist(rng));
    values.push_back(v);
    h.Add(static_cast<std::int64_t>(v));
  }
  for (double p : kPs) {
    const std::uint64_t exact = SortedQuantile(values, p);
    const std::uint64_t got = h.Quantile(p);
    EXPECT_LE(got, exact) << "p = " << p;
    EXPECT_GE(static_cast<double>(got), static_cast<double>(exact) * (1.0 - 1.0 / 1024))
        << "p = " << p;
  }
  EXPECT_EQ(h.Quantile(1.0), *std::max_element(values.begin(), values.end()));
}

TEST(QuantileHistogram, EdgesOfTheBinsAndEmptyAndNegativeValues) {
  QuantileHistogram empty;
  EXPECT_EQ(empty.Quantile(0.5), 0u);
  QuantileHistogram h;
  h.Add(-5);  // counts as 0
  EXPECT_EQ(h.Quantile(0.5), 0u);
  // Every power of two and its neighbours lands in a bin whose lower edge is within 2^-10.
  for (int e = 10; e < 62; ++e) {
    for (std::int64_t d : {-1, 0, 1}) {
      QuantileHistogram one;
      const std::int64_t v = (std::int64_t{1} << e) + d;
      one.Add(v);
      one.Add(v);
      const auto got = static_cast<double>(one.Quantile(0.5));
      EXPECT_LE(got, static_cast<double>(v)) << v;
      EXPECT_GE(got, static_cast<double>(v) * (1.0 - 1.0 / 1024)) << v;
    }
  }
}

}  // namespace
}  // namespace fhc
