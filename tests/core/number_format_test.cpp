// The one shortest-number formatter (number_format.h): every text reads back to the same
// bits, and it is never longer than the shortest round-tripping printf form.
#include "fhc/core/number_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

namespace fhc {
namespace {

TEST(FormatShortest, ReadsBackBitIdenticalAndNoShorterPrecisionDoes) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-300, 300);
  for (int i = 0; i < 20000; ++i) {
    const double v = std::pow(10.0, exponent(rng)) * (i % 2 ? -1 : 1);
    const std::string s = FormatShortest(v);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
    // No longer than the shortest %.{p}g that round-trips.
    char buf[40];
    for (int p = 1; p <= 17; ++p) {
      std::snprintf(buf, sizeof buf, "%.*g", p, v);
      if (std::strtod(buf, nullptr) == v) break;
    }
    EXPECT_LE(s.size(), std::string(buf).size()) << s << " vs " << buf;
  }
  EXPECT_EQ(FormatShortest(0.1), "0.1");
  EXPECT_EQ(FormatShortest(2.5), "2.5");
  EXPECT_EQ(FormatShortest(20000.0), "20000");
  EXPECT_EQ(FormatShortest(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatShortest(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(FormatShortest(std::nan("")), "nan");
}

}  // namespace
}  // namespace fhc
