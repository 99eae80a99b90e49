// The predictive coordinator (predictive_coordinator.h): its switch (prediction, dwell, no
// chatter), its output (lead against the IMC filter, distribution between the robots), and
// the two-axis plumbing (type name, timing, no allocation per tick).
#include "fhc/coord/predictive_coordinator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "alloc_counter.h"
#include "fhc/coord/coordinator.h"
#include "fhc/core/status.h"
#include "fhc/core/units.h"

namespace fhc::coord {
namespace {

using ::testing::HasSubstr;

constexpr double kTs = 1e-3;
const LoopTiming kTiming{kTs, {0.03, 0.03}};

CoordinatorParams<double> Params() {
  CoordinatorParams<double> p;  // ε = 3 mm
  return p;
}

// Seconds of a constant e_A (split e1 = e_A, e2 = 0) through one axis; the last output.
AxisOutput<double> Hold(PredictiveCoordinator& c, double e_a, double seconds) {
  AxisOutput<double> out;
  for (long k = 0; k < std::lround(seconds / kTs); ++k) out = c.Step(e_a, e_a, 0.0);
  return out;
}

TEST(PredictiveCoordinator, EngagesOnTheRateBeforeTheErrorReachesEpsilon) {
  // A ramp of 100 mm/s (the load change's slope is ~100 mm/s on the shipped exercises): the
  // paper's switch engages when e_A = ε = 3 mm; the prediction e_A + T·ė_A with T = 40 ms
  // reaches κ·ε = 1.5 mm (κ = 0.5) long before e_A itself does, once the rate filter has
  // settled (a few τ_r = 5 ms). The check: engaged before e_A = 1 mm, not engaged at rest.
  PredictiveCoordinator c(Params(), kTiming);
  double e_at_engage = -1;
  for (int k = 0; k < 100; ++k) {
    const double e = 0.1 * kTs * k;  // 0.1 m/s
    if (c.Step(e, e, 0.0).engaged) {
      e_at_engage = e;
      break;
    }
  }
  ASSERT_GT(e_at_engage, 0.0) << "never engaged on a 100 mm/s ramp";
  EXPECT_LT(e_at_engage, MmToM(1.0));
  // A constant error below κ·ε never engages however long it lasts (no rate, no prediction).
  const CoordinatorParams<double> p = Params();
  PredictiveCoordinator quiet(p, kTiming);
  EXPECT_FALSE(Hold(quiet, 0.95 * p.predictive.engage_ratio * p.epsilon, 1.0).engaged);
  EXPECT_EQ(quiet.rate(), 0.0);
}

TEST(PredictiveCoordinator, ReleasesOnlyAfterTheDwellAndFadesOut) {
  CoordinatorParams<double> p = Params();
  p.predictive.dwell = 0.1;
  PredictiveCoordinator c(p, kTiming);
  ASSERT_TRUE(Hold(c, MmToM(4), 0.2).engaged);
  // Back inside h_p·ε (0.6 mm): still engaged for the dwell, released after it.
  const double inside = MmToM(0.5);
  long released_after = -1;
  for (long k = 0; k < 400; ++k) {
    if (!c.Step(inside, inside, 0.0).engaged) {
      released_after = k;
      break;
    }
  }
  ASSERT_GE(released_after, 0);
  // The step from 4 to 0.5 mm makes the rate filter swing (the prediction is outside h_p·ε
  // for a few τ_r) and then the dwell runs: 100–150 ticks.
  EXPECT_GE(released_after, 100);
  EXPECT_LE(released_after, 150);
  // Released, the shift is not dropped: it decays (τ_f = 50 ms), |R| falls monotonically.
  const std::array<double, 2> z0 = c.shift();
  ASSERT_GT(std::abs(z0[0]) + std::abs(z0[1]), MmToM(0.1));
  double last = std::abs(z0[0]) + std::abs(z0[1]);
  for (int k = 0; k < 200; ++k) {
    const AxisOutput<double> out = c.Step(inside, inside, 0.0);
    ASSERT_FALSE(out.engaged);
    const double now = std::abs(c.shift()[0]) + std::abs(c.shift()[1]);
    ASSERT_LE(now, last);
    last = now;
  }
  EXPECT_LT(last, 0.05 * (std::abs(z0[0]) + std::abs(z0[1])));  // e^(−200/50) = 1.8 %
}

TEST(PredictiveCoordinator, DoesNotChatterOnASignalCrossingEpsilonRepeatedly) {
  // e_A oscillating across ε: 3 mm ± 0.4 mm at 12 Hz (the paper's switch, h = 0.5, engages
  // once and holds as well: it releases at 1.5 mm) plus a slow square wave between 3.4 mm and
  // 0.6 mm with 60 ms half-periods — shorter than the dwell, so the predictive switch holds,
  // while the paper's switch (release at 1.5 mm) flips on every cycle. And sensor-like noise.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, MmToM(0.05));
  PredictiveCoordinator c(Params(), kTiming);
  HysteresisSwitch<double> paper(MmToM(3), 0.5);
  int changes = 0, paper_changes = 0;
  bool was = false, paper_was = false;
  for (long k = 0; k < 2000; ++k) {
    const double t = kTs * static_cast<double>(k);
    const bool high = (k / 60) % 2 == 0;
    const double e =
        (high ? MmToM(3.4) : MmToM(0.6)) + MmToM(0.4) * std::sin(2 * M_PI * 12 * t) + noise(rng);
    const bool now = c.Step(e, e, 0.0).engaged;
    const bool paper_now = paper.Update(e);
    changes += now != was;
    paper_changes += paper_now != paper_was;
    was = now;
    paper_was = paper_now;
  }
  EXPECT_EQ(changes, 1) << "engaged once and held";
  EXPECT_GT(paper_changes, 20) << "the reference switch should ring on this signal";
}

TEST(PredictiveCoordinator, LeadCancelsTheImcFilter) {
  // Through the IMC filter F = 1/(λs + 1) (discretised as the IMC does, exact for a held
  // input), the output R arrives as the internal shift z: F·(z + λż) = z. Checked on a held
  // engagement: the filtered output tracks z within 2 % of its size after the first ticks,
  // while the unfiltered-lead output (ℓ = 0) lags z through F by tens of percent. K = 0.5 keeps
  // the lead's first-tick transient (≈ (1 + λ/τ_c)·K·e_A = 8 mm) inside R_lim = 10 mm.
  for (double lead : {1.0, 0.0}) {
    CoordinatorParams<double> p = Params();
    p.predictive.lead = lead;
    p.predictive.gain = 0.5;
    PredictiveCoordinator c(p, kTiming);
    const double b = -std::expm1(-kTs / 0.03);
    double f = 0, worst = 0, size = 0;
    for (int k = 0; k < 60; ++k) {
      const AxisOutput<double> out = c.Step(MmToM(4), MmToM(4), 0.0);
      f += b * (out.r1 - f);
      size = std::max(size, std::abs(c.shift()[0]));
      if (k >= 5) worst = std::max(worst, std::abs(f - c.shift()[0]));
    }
    if (lead == 1.0) {
      EXPECT_LT(worst, 0.02 * size);
    } else {
      EXPECT_GT(worst, 0.2 * size);
    }
  }
}

TEST(PredictiveCoordinator, TheDisturbanceEstimateRemovesItsShareOfAStepLoad) {
  // A closed loop on the IMC model: each cuff moves by F·R_i (λ = 30 ms, discretised as the
  // IMC does), and a step load adds d = 4 mm to robot 1's error: e1 = d + c1, e2 = c2,
  // e_A = e1 − e2. At rest ê = e_A and z = u, so with d̂ = e_A − (z_1 − z_2) the law
  // u = −K·ê − g·d̂ settles where e_A = d + u: e_A = d·(1 − g)/(1 + K). g = 0 is the
  // proportional law of the earlier design (d/(1 + K)); each g removes its share of the rest.
  // (h_p = 0.05: the settled e_A, 0.32–0.8 mm, stays above the release level h_p·ε.)
  const double d = MmToM(4);
  for (double g : {0.0, 0.3, 0.6}) {
    CoordinatorParams<double> p = Params();
    p.predictive.disturbance_gain = g;
    p.predictive.release_ratio = 0.05;
    PredictiveCoordinator c(p, kTiming);
    const double b = -std::expm1(-kTs / 0.03);
    double c1 = 0, c2 = 0, e_a = 0;
    for (int k = 0; k < 1000; ++k) {
      const double e1 = d + c1, e2 = c2;
      e_a = e1 - e2;
      const AxisOutput<double> out = c.Step(e_a, e1, e2);
      c1 += b * (out.r1 - c1);
      c2 += b * (out.r2 - c2);
    }
    ASSERT_TRUE(c.engaged()) << g;
    const double expected = d * (1 - g) / (1 + p.predictive.gain);
    EXPECT_NEAR(e_a, expected, 0.01 * expected) << "g = " << g;
    // Only robot 1 left its path: robot 1 takes the correction (robot 2 a rounding share).
    EXPECT_LT(std::abs(c2), 1e-9 * d) << g;
    EXPECT_NEAR(c1, e_a - d, 1e-9 * d) << g;
  }
  // The estimate is bounded like the rest of the shift: a load far beyond R_lim saturates.
  CoordinatorParams<double> p = Params();
  p.predictive.disturbance_gain = 0.95;
  PredictiveCoordinator c(p, kTiming);
  AxisOutput<double> out;
  for (int k = 0; k < 1000; ++k) out = c.Step(MmToM(40), MmToM(40), 0.0);
  EXPECT_LE(std::abs(out.r1), p.predictive.r_limit);
  EXPECT_LE(std::abs(c.shift()[0]), p.predictive.r_limit);
}

TEST(PredictiveCoordinator, SplitsTheCorrectionByEachRobotsShareOfTheError) {
  // (a) e_A = e1 − e2 = +4 mm, only robot 1 off its path (e1 = 4, e2 = 0): only robot 1 is
  // moved, against its error. (b) e1 = 1.5, e2 = −0.5 mm: robot 1 takes 3/4, robot 2 1/4, each
  // towards its path, and R1 − R2 is the whole correction (e_A = 2 mm keeps both shares
  // inside R_lim: the errors are held, so the correction grows to (K + g)/(1 − g)·e_A).
  auto run = [](double e1, double e2) {
    PredictiveCoordinator c(Params(), kTiming);
    AxisOutput<double> out;
    for (int k = 0; k < 100; ++k) out = c.Step(e1 - e2, e1, e2);
    return out;
  };
  const AxisOutput<double> a = run(MmToM(4), 0.0);
  ASSERT_TRUE(a.engaged);
  EXPECT_LT(a.r1, 0.0);
  EXPECT_EQ(a.r2, 0.0);
  const AxisOutput<double> b = run(MmToM(1.5), MmToM(-0.5));
  EXPECT_LT(b.r1, 0.0);
  EXPECT_GT(b.r2, 0.0);
  EXPECT_NEAR(b.r1 / (b.r1 - b.r2), 0.75, 1e-9);
  // Mirror: e_A negative gives the mirrored outputs.
  const AxisOutput<double> m = run(MmToM(-1.5), MmToM(0.5));
  EXPECT_NEAR(m.r1, -b.r1, 1e-15);
  EXPECT_NEAR(m.r2, -b.r2, 1e-15);
}

TEST(PredictiveCoordinator, RefusesBadParametersAndAnUnknownTiming) {
  CoordinatorParams<double> p = Params();
  EXPECT_THAT([&] { PredictiveCoordinator(p, LoopTiming{}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("control period is unknown")));
  EXPECT_THAT(
      [&] {
        PredictiveCoordinator(p, LoopTiming{kTs, {0.03, 0.0}});
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("robot 2's IMC λ is unknown")));
  p.predictive.release_ratio = 0.9;
  EXPECT_THAT([&] { PredictiveCoordinator(p, kTiming); },
              ::testing::ThrowsMessage<Error>(HasSubstr("must be below engage_ratio")));
  p = Params();
  p.predictive.rate_filter_tau = 5e-4;
  EXPECT_THAT([&] { PredictiveCoordinator(p, kTiming); },
              ::testing::ThrowsMessage<Error>(HasSubstr("longer than the control period")));
  p = Params();
  p.predictive.disturbance_gain = 1.0;  // the static loop gain (K + g)/(1 − g) is unbounded at 1
  EXPECT_THAT([&] { PredictiveCoordinator(p, kTiming); },
              ::testing::ThrowsMessage<Error>(
                  HasSubstr("predictive.disturbance_gain must be in [0, 0.95]")));
  p = Params();
  p.predictive.gain = -1;
  try {
    Coordinator(CoordinatorType::kFuzzy, p);  // a config stays valid when the type switches
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("predictive.gain must be in [0, 100]"));
  }
  // The two-axis coordinator without a timing refuses the predictive type.
  EXPECT_THAT([&] { Coordinator(CoordinatorType::kPredictive, Params()); },
              ::testing::ThrowsMessage<Error>(HasSubstr("control period is unknown")));
}

TEST(PredictiveCoordinator, TwoAxisStepMatchesStepAxisAndDoesNotAllocate) {
  EXPECT_EQ(ParseCoordinatorType("predictive"), CoordinatorType::kPredictive);
  EXPECT_EQ(CoordinatorTypeName(CoordinatorType::kPredictive), "predictive");
  Coordinator two(CoordinatorType::kPredictive, Params(), kTiming);
  Coordinator axis(CoordinatorType::kPredictive, Params(), kTiming);
  const Eigen::Vector2d z = Eigen::Vector2d::Zero();
  double sink = 0;
  bool engaged = false;
  const std::size_t before = fhc::testing::AllocationCount();
  for (int k = 0; k < 2000; ++k) {
    const double s = MmToM(8) * std::sin(0.01 * k);
    const Eigen::Vector2d x1(s, -s), x2d(0, 0.5 * s);
    const CoordinatorOutput out = two.Step(x1, z, z, x2d);
    const AxisOutput<double> ax = axis.StepAxis(0, out.e_a[0], x1[0], -x2d[0]);
    const AxisOutput<double> ay = axis.StepAxis(1, out.e_a[1], x1[1], -x2d[1]);
    ASSERT_EQ(out.r1[0], ax.r1);
    ASSERT_EQ(out.r2[1], ay.r2);
    engaged |= out.engaged[0];
    sink += out.r1.sum() + out.r2.sum();
  }
  EXPECT_EQ(fhc::testing::AllocationCount(), before);
  EXPECT_TRUE(engaged);
  EXPECT_TRUE(std::isfinite(sink));
  two.Reset();
  EXPECT_FALSE(two.predictive(0).engaged());
}

}  // namespace
}  // namespace fhc::coord
