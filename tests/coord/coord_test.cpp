// Hysteresis switch, crisp Table-1 coordinator and the two-axis wrapper.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "alloc_counter.h"
#include "fhc/coord/coordinator.h"
#include "fhc/coord/crisp_coordinator.h"
#include "fhc/coord/hysteresis_switch.h"
#include "fhc/core/status.h"
#include "fhc/core/units.h"
#include "table_fixtures.h"

namespace fhc::coord {
namespace {

using ::testing::HasSubstr;

// A value of each Table-1 class for e_i with δ = 0.5 mm: +2 mm, 0.2 mm (inside the zero
// band, deliberately not 0) and -2 mm.
double ErrorOfSign(const std::string& s) {
  if (s == "+") return MmToM(2.0);
  if (s == "-") return MmToM(-2.0);
  return MmToM(0.2);
}

// Table 1's R entries as multiples of |e_A| (lib/coord/crisp_coordinator.h explains why the
// e_A < -ε rows cannot be read literally: the paper's text and Table 2 give them the
// opposite sign).
double Expected(const std::string& r, double e_a) {
  if (r == "-eA") return -std::abs(e_a);
  if (r == "eA") return std::abs(e_a);
  return 0.0;
}

TEST(HysteresisSwitch, EngagesAtEpsilonAndReleasesAtHEpsilon) {
  HysteresisSwitch<double> sw(MmToM(3.0), 0.5);
  for (std::size_t k = 0; k < testing::kScriptMm.size(); ++k) {
    EXPECT_EQ(sw.Update(MmToM(testing::kScriptMm[k])), testing::kScriptEngaged[k])
        << "sample " << k << " e_A = " << testing::kScriptMm[k] << " mm";
  }
  sw.Update(MmToM(5.0));
  ASSERT_TRUE(sw.engaged());
  sw.Reset();
  EXPECT_FALSE(sw.engaged());
}

TEST(HysteresisSwitch, RejectsBadThresholds) {
  EXPECT_THROW(HysteresisSwitch<double>(0.0, 0.5), Error);
  EXPECT_THROW(HysteresisSwitch<double>(MmToM(3), 1.5), Error);
  try {
    HysteresisSwitch<double>(MmToM(3), -0.1);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("release_ratio must be in [0, 1], got -0.1"));
  }
}

TEST(CrispCoordinator, EveryRowOfTable1GivesThePapersOutput) {
  for (const auto& row : testing::kPaperTable1) {
    for (double magnitude_mm : {3.0, 4.0, 25.0}) {
      CrispCoordinator<double> c(CoordinatorParams<double>{});
      const double e_a = (std::string(row.e_a) == "+" ? 1 : -1) * MmToM(magnitude_mm);
      const AxisOutput<double> out = c.Step(e_a, ErrorOfSign(row.e1), ErrorOfSign(row.e2));
      const std::string where =
          std::string(row.e_a) + row.e1 + row.e2 + " at " + std::to_string(magnitude_mm) + " mm";
      EXPECT_TRUE(out.engaged) << where;
      EXPECT_EQ(out.r1, Expected(row.r1, e_a)) << where;
      EXPECT_EQ(out.r2, Expected(row.r2, e_a)) << where;
    }
  }
}

TEST(CrispCoordinator, CombinationsTable1DoesNotListGiveZero) {
  int unlisted = 0;
  for (const char* sa : {"+", "-"}) {
    for (const char* s1 : {"+", "0", "-"}) {
      for (const char* s2 : {"+", "0", "-"}) {
        bool listed = false;
        for (const auto& row : testing::kPaperTable1) {
          listed |=
              std::string(row.e_a) == sa && std::string(row.e1) == s1 && std::string(row.e2) == s2;
        }
        if (listed) continue;
        ++unlisted;
        CrispCoordinator<double> c(CoordinatorParams<double>{});
        const double e_a = (std::string(sa) == "+" ? 1 : -1) * MmToM(5.0);
        const auto out = c.Step(e_a, ErrorOfSign(s1), ErrorOfSign(s2));
        EXPECT_TRUE(out.engaged);
        EXPECT_EQ(out.r1, 0.0) << sa << s1 << s2;
        EXPECT_EQ(out.r2, 0.0) << sa << s1 << s2;
      }
    }
  }
  EXPECT_EQ(unlisted, 8);
}

TEST(CrispCoordinator, EveryCorrectionReducesTheConnectionError) {
  // Physical check of the reading: a reference shift R_i moves x_i by R_i, changing
  // e_A = e1 - e2 by R1 - R2. Every listed row must reduce |e_A| and none may overshoot by
  // more than e_A itself (row 9/10 move both robots: |R1 - R2| = 2|e_A|).
  for (const auto& row : testing::kPaperTable1) {
    CrispCoordinator<double> c(CoordinatorParams<double>{});
    const double e_a = (std::string(row.e_a) == "+" ? 1 : -1) * MmToM(4.0);
    const auto out = c.Step(e_a, ErrorOfSign(row.e1), ErrorOfSign(row.e2));
    const double change = out.r1 - out.r2;
    EXPECT_LT(change * e_a, 0.0) << row.e_a << row.e1 << row.e2;
    EXPECT_LE(std::abs(change), 2 * std::abs(e_a) + 1e-18);
  }
}

TEST(CrispCoordinator, ZeroBandBoundaryIsInclusive) {
  // |e_i| <= δ is "zero": at e1 = δ row 4 (e1 zero, e2 -ve) applies, just above δ row 9.
  const CoordinatorParams<double> p;
  CrispCoordinator<double> c(p);
  const double e_a = MmToM(4.0);
  EXPECT_EQ(c.Step(e_a, p.zero_band, MmToM(-2)).r1, 0.0);
  EXPECT_EQ(c.Step(e_a, std::nextafter(p.zero_band, 1.0), MmToM(-2)).r1, -e_a);
}

TEST(CrispCoordinator, InsideTheBandNothingIsOutput) {
  CrispCoordinator<double> c(CoordinatorParams<double>{});
  for (double e_a_mm = -2.99; e_a_mm < 3.0; e_a_mm += 0.13) {
    for (const char* s1 : {"+", "0", "-"}) {
      for (const char* s2 : {"+", "0", "-"}) {
        const auto out = c.Step(MmToM(e_a_mm), ErrorOfSign(s1), ErrorOfSign(s2));
        EXPECT_FALSE(out.engaged);
        EXPECT_EQ(out.r1, 0.0);
        EXPECT_EQ(out.r2, 0.0);
      }
    }
  }
}

TEST(CrispCoordinator, ScriptedSequenceEngagesAndReleasesAtTheRightSamples) {
  // Robot 1 carries all the error (e1 = e_A, e2 = 0): Table 1 rows 2 and 7, R1 = -e_A.
  CrispCoordinator<double> c(CoordinatorParams<double>{});
  for (std::size_t k = 0; k < testing::kScriptMm.size(); ++k) {
    const double e_a = MmToM(testing::kScriptMm[k]);
    const auto out = c.Step(e_a, e_a, 0.0);
    EXPECT_EQ(out.engaged, testing::kScriptEngaged[k]) << "sample " << k;
    EXPECT_EQ(out.r1, out.engaged ? -e_a : 0.0) << "sample " << k;
    EXPECT_EQ(out.r2, 0.0);
  }
}

TEST(Coordinator, SignConventionsFollowEquations1To6) {
  // Taught positions with a non-trivial connection vector A_o = x1d - x2d.
  const Eigen::Vector2d x1d(0.30, 0.10), x2d(0.05, 0.12);
  // Robot 1 overshoots by +4 mm in x, robot 2 is on track: e1 = (4, 0) mm, e2 = 0,
  // e_A = A - A_o = e1 - e2 = (4, 0) mm. Table 1 row 2: R1 = -e_A on x, nothing on y.
  const Eigen::Vector2d x1 = x1d + Eigen::Vector2d(MmToM(4), 0), x2 = x2d;
  Coordinator c(CoordinatorType::kCrisp, CoordinatorParams<double>{});
  const CoordinatorOutput out = c.Step(x1, x2, x1d, x2d);
  EXPECT_NEAR(out.e_a.x(), MmToM(4), 1e-15);
  EXPECT_NEAR(out.e_a.y(), 0.0, 1e-15);
  EXPECT_TRUE(out.engaged[0]);
  EXPECT_FALSE(out.engaged[1]);
  EXPECT_NEAR(out.r1.x(), -MmToM(4), 1e-15);
  EXPECT_EQ(out.r2, Eigen::Vector2d::Zero());
  EXPECT_EQ(out.r1.y(), 0.0);
  // R1 is added to robot 1's reference: x1_ref = x1d + R1 moves robot 1 by -4 mm, which
  // reduces A = x1 - x2 and so e_A (Table 1's "R1 = -e_A").
  EXPECT_LT((x1d + out.r1).x(), x1.x());
  // Robot 2 lagging by -5 mm in y: e_A.y = +5 mm, row 4 (e1 zero, e2 -ve): R2 = +e_A.
  const Eigen::Vector2d x2b = x2d + Eigen::Vector2d(0, MmToM(-5));
  const auto out2 = c.Step(x1d, x2b, x1d, x2d);
  EXPECT_NEAR(out2.r2.y(), MmToM(5), 1e-15);
  EXPECT_EQ(out2.r1.y(), 0.0);
}

TEST(Coordinator, NoneReportsTheErrorButNeverCorrects) {
  Coordinator c(CoordinatorType::kNone, CoordinatorParams<double>{});
  const Eigen::Vector2d z = Eigen::Vector2d::Zero();
  const auto out = c.Step(Eigen::Vector2d(0.01, -0.02), z, z, z);
  EXPECT_EQ(out.e_a, Eigen::Vector2d(0.01, -0.02));
  EXPECT_EQ(out.r1, z);
  EXPECT_EQ(out.r2, z);
  EXPECT_FALSE(out.engaged[0] || out.engaged[1]);
}

TEST(Coordinator, ResetDisengagesBothAxes) {
  for (auto type : {CoordinatorType::kCrisp, CoordinatorType::kFuzzy}) {
    Coordinator c(type, CoordinatorParams<double>{});
    const Eigen::Vector2d z = Eigen::Vector2d::Zero();
    const Eigen::Vector2d big(MmToM(5), MmToM(-5));
    ASSERT_TRUE(c.Step(big, z, z, z).engaged[1]);
    // 2 mm is inside the hysteresis: still engaged until Reset.
    const Eigen::Vector2d mid(MmToM(2), MmToM(2));
    ASSERT_TRUE(c.Step(mid, z, z, z).engaged[0]);
    c.Reset();
    const auto out = c.Step(mid, z, z, z);
    EXPECT_FALSE(out.engaged[0] || out.engaged[1]);
    EXPECT_EQ(out.r1, z);
  }
}

TEST(Coordinator, TypeNamesParseAndBadOnesAreReported) {
  for (auto type : {CoordinatorType::kNone, CoordinatorType::kCrisp, CoordinatorType::kFuzzy}) {
    EXPECT_EQ(ParseCoordinatorType(CoordinatorTypeName(type)), type);
  }
  try {
    ParseCoordinatorType("fuzy");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("'fuzy' is not one of none, crisp, fuzzy, predictive"));
  }
  CoordinatorParams<double> bad;
  bad.r_max = -1e-3;
  EXPECT_THAT([&] { Coordinator(CoordinatorType::kFuzzy, bad); },
              ::testing::ThrowsMessage<Error>(HasSubstr("r_max must be positive")));
}

TEST(Coordinator, StepDoesNotAllocate) {
  for (auto type : {CoordinatorType::kNone, CoordinatorType::kCrisp, CoordinatorType::kFuzzy}) {
    Coordinator c(type, CoordinatorParams<double>{});
    const Eigen::Vector2d z = Eigen::Vector2d::Zero();
    double sink = 0;
    const std::size_t before = fhc::testing::AllocationCount();
    for (int k = 0; k < 2000; ++k) {
      const double s = MmToM(8) * std::sin(0.01 * k);
      const auto out = c.Step(Eigen::Vector2d(s, -s), z, Eigen::Vector2d(0, 0.5 * s), z);
      sink += out.r1.sum() + out.r2.sum();
    }
    EXPECT_EQ(fhc::testing::AllocationCount(), before) << CoordinatorTypeName(type);
    EXPECT_TRUE(std::isfinite(sink));
  }
}

}  // namespace
}  // namespace fhc::coord
