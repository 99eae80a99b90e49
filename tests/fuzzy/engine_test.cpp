// Mamdani engine: exact centre of area against closed forms and a fine numeric centroid,
// don't-care and no-rule-fired semantics, Jet derivatives against central differences,
// validation messages, and no allocation in Evaluate.
#include "fhc/fuzzy/engine.h"

#include <ceres/jet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.h"
#include "fhc/core/status.h"
#include "fhc/fuzzy/spec.h"
#include "random_engine.h"

namespace fhc::fuzzy {
namespace {

using MF = MembershipFunction<double>;
using ::testing::HasSubstr;

// One input x in [0, 1] with a single full-range term, one output whose terms are given:
// the output's clip levels are then the rule strengths we choose through x.
Engine<double> SingleRuleEngine(const MF& output_term, double lo, double hi) {
  return EngineBuilder<double>("single")
      .AddInput("x", 0.0, 1.0)
      .AddTerm("ramp", MF::Ramp(0.0, 1.0))
      .AddOutput("y", lo, hi, -7.0)
      .AddTerm("T", output_term)
      .AddRule("if x is ramp then y is T")
      .Build();
}

TEST(ExactCentroid, MatchesClosedFormsOfTriangleAndClippedTriangle) {
  // Unclipped triangle (0, 1, 3): centroid (a + b + c)/3 = 4/3.
  const auto full = SingleRuleEngine(MF::Triangle(0.0, 1.0, 3.0), -1.0, 4.0);
  EXPECT_NEAR(full.Evaluate({1.0})[0], 4.0 / 3.0, 1e-15);
  // Clipped at alpha = 1/2 -> trapezoid (0, 0.5, 2, 3) of height 1/2. Centroid of a
  // trapezoid with parallel sides [0.5, 2] (top) and [0, 3] (base), by decomposition:
  // area = (1.5 + 3)/2 * 0.5 = 1.125; moment = ∫ x mu = 1.4375 (rise: ∫0^.5 x·x dx = 1/24,
  // top: 0.5 (2^2 - 0.5^2)/2 = 0.9375, fall: ∫2^3 x (3 - x)/2 dx = 7/12).
  const double moment = 1.0 / 24.0 + 0.9375 + 7.0 / 12.0;
  EXPECT_NEAR(full.Evaluate({0.5})[0], moment / 1.125, 1e-15);
  // Range cuts the set: triangle (0, 1, 3) on [0.5, 2] -> centroid of the restricted part
  // (rise ∫.5^1 x·x = 7/24, fall ∫1^2 x (3 - x)/2 = 13/12; areas 3/8, 3/4).
  const auto cut = SingleRuleEngine(MF::Triangle(0.0, 1.0, 3.0), 0.5, 2.0);
  EXPECT_NEAR(cut.Evaluate({1.0})[0], (7.0 / 24.0 + 13.0 / 12.0) / (3.0 / 8.0 + 3.0 / 4.0), 1e-15);
}

TEST(ExactCentroid, OverlappingSetsUseTheirMaximumNotTheirSum) {
  // A = triangle (0, 2, 4) and B = triangle (2, 3, 4), both fully fired. Their maximum is A on
  // [0, 8/3] and B on [8/3, 4] (B rises above A's falling edge at x = 8/3): area 7/3,
  // moment 411/81, centroid 1233/567 ≈ 2.1746 — whereas summing the sets would give
  // (4·2 + 1·3)/5 = 2.2. The crossing at 8/3 is a pairwise intersection breakpoint.
  auto engine = EngineBuilder<double>("two")
                    .AddInput("x", 0.0, 1.0)
                    .AddTerm("hi", MF::Ramp(0.0, 1.0))
                    .AddOutput("y", 0.0, 4.0)
                    .AddTerm("A", MF::Triangle(0.0, 2.0, 4.0))
                    .AddTerm("B", MF::Triangle(2.0, 3.0, 4.0))
                    .AddRule("if x is hi then y is A")
                    .AddRule("if x is hi then y is B")
                    .Build();
  EXPECT_NEAR(engine.Evaluate({1.0})[0], 1233.0 / 567.0, 1e-15);
}

TEST(Engine, NoRuleFiredGivesTheConfiguredDefault) {
  // Documented behaviour: when every clip level is 0 the centroid is undefined and the
  // output's default value is returned (fuzzylite's `default:`), here -7.
  const auto engine = SingleRuleEngine(MF::Triangle(0.0, 1.0, 3.0), -1.0, 4.0);
  EXPECT_EQ(engine.Evaluate({0.0})[0], -7.0);
  EXPECT_EQ(engine.Evaluate({-3.0})[0], -7.0);
  // A fired set entirely outside the output range has no area there: also the default.
  const auto outside = SingleRuleEngine(MF::Triangle(5.0, 6.0, 7.0), -1.0, 4.0);
  EXPECT_EQ(outside.Evaluate({1.0})[0], -7.0);
}

TEST(Engine, DontCareInputsDoNotInfluenceTheOutput) {
  auto engine = EngineBuilder<double>("dc")
                    .AddInput("a", 0.0, 1.0)
                    .AddTerm("lo", MF::Ramp(1.0, 0.0))
                    .AddTerm("hi", MF::Ramp(0.0, 1.0))
                    .AddInput("b", 0.0, 1.0)
                    .AddTerm("lo", MF::Ramp(1.0, 0.0))
                    .AddTerm("hi", MF::Ramp(0.0, 1.0))
                    .AddOutput("y", 0.0, 1.0)
                    .AddTerm("L", MF::Triangle(-0.5, 0.0, 0.5))
                    .AddTerm("H", MF::Triangle(0.5, 1.0, 1.5))
                    .AddRule("if a is lo then y is L")
                    .AddRule("if a is hi then y is H")
                    .Build();
  for (double a : {0.1, 0.4, 0.9}) {
    const double y0 = engine.Evaluate({a, 0.0})[0];
    for (double b : {0.2, 0.5, 1.0, 7.0}) EXPECT_EQ(engine.Evaluate({a, b})[0], y0);
  }
  // And 'a' does matter: the output moves from L's side to H's side.
  EXPECT_LT(engine.Evaluate({0.1, 0.0})[0], 0.5);
  EXPECT_GT(engine.Evaluate({0.9, 0.0})[0], 0.5);
}

// Midpoint-rule centroid of the aggregate computed here from the membership functions and
// the clip levels alone — an oracle independent of the breakpoint bookkeeping of the exact
// method.
double NumericCentroid(const Engine<double>& engine, int o, const Engine<double>::TermLevels& clip,
                       int samples, double* area_out) {
  const auto& v = engine.output(o);
  const double dx = (v.maximum - v.minimum) / samples;
  double area = 0, moment = 0;
  for (int i = 0; i < samples; ++i) {
    const double x = v.minimum + (i + 0.5) * dx;
    double mu = 0;
    for (int k = 0; k < v.num_terms; ++k) mu = std::max(mu, std::min(clip[k], v.terms[k](x)));
    area += mu;
    moment += x * mu;
  }
  *area_out = area * dx;
  return area > 0 ? moment / area : v.default_value;
}

TEST(ExactCentroid, AgreesWithA100000SampleCentroidOnRandomEngines) {
  // The oracle's own error bounds the tolerance. The midpoint rule with h = 1e-5 errs by at
  // most Δs·h²/8 per kink of the aggregate in area and (times |x - y| <= 1) in moment, so the
  // centroid error is <= N·Δs·h²/(8A). Here Δs <= 2/0.08 = 25 (edges >= 0.08 wide) and a
  // clipped, max-aggregated set of n <= 4 terms has N <= 4n + 4·n(n-1)/2 = 40 kinks:
  //   bound = 1.25e-8 / A.
  // For aggregates of area A >= 0.05 (a set fired at a usable level) the kinks' errors of
  // both convexities largely cancel and the oracle is good to well under 1e-9 (measured
  // worst 5e-10), which is the tolerance asked for; thinner aggregates are held to the bound.
  std::mt19937 rng(20080706);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  double worst = 0;
  int compared = 0, thin = 0;
  for (int e = 0; e < 300; ++e) {
    const auto engine = Build<kDefaultCapacity>(testing::RandomEngineSpec(rng));
    for (int s = 0; s < 4; ++s) {
      Engine<double>::Inputs x{};
      for (int i = 0; i < engine.num_inputs(); ++i) x[i] = u(rng);
      const auto clip = engine.Fire(x);
      const auto y = engine.Evaluate(x);
      for (int o = 0; o < engine.num_outputs(); ++o) {
        double area = 0;
        const double numeric = NumericCentroid(engine, o, clip[o], 100000, &area);
        if (area >= 0.05) {
          worst = std::max(worst, std::abs(numeric - y[o]));
          ++compared;
          ASSERT_NEAR(y[o], numeric, 1e-9) << "engine " << e << " sample " << s << " output " << o;
        } else if (area > 0) {
          ++thin;
          ASSERT_NEAR(y[o], numeric, 1.25e-8 / area) << "engine " << e << " sample " << s;
        } else {
          ASSERT_EQ(y[o], engine.output(o).default_value);
        }
      }
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(thin, 100);
  std::printf("exact vs 1e5-sample centroid: worst |diff| = %.3g over %d outputs (A >= 0.05)\n",
              worst, compared);
}

TEST(SampledCentroid, ConvergesToTheExactOneQuadratically) {
  // Midpoint rule: the error falls ~4x per doubling of the resolution (O(h^2)); at 400
  // samples it is already far below 1e-4 for this engine.
  // Clip level 0.37 and range [-1, 4.1] put the kinks off the cell boundaries (on them the
  // midpoint rule would be exact for these linear pieces and show no convergence at all).
  const auto engine2 = SingleRuleEngine(MF::Triangle(0.0, 1.0, 3.0), -1.0, 4.1);
  const double exact = engine2.Evaluate({0.37})[0];
  const auto clip = engine2.Fire({0.37});
  const auto& v = engine2.output(0);
  const double e1 =
      std::abs(SampledCentroid(v.terms, 1, clip[0], v.minimum, v.maximum, 0.0, 100) - exact);
  const double e2 =
      std::abs(SampledCentroid(v.terms, 1, clip[0], v.minimum, v.maximum, 0.0, 400) - exact);
  EXPECT_LT(e2, 1e-4);
  EXPECT_LT(e2, e1 / 8);  // 16x expected for 4x resolution; 8x leaves room for kink phase
}

using Jet8 = ceres::Jet<double, 8>;

TEST(Engine, JetDerivativesMatchCentralDifferences) {
  // d(outputs)/d(inputs) and d(outputs)/d(membership parameters) on random engines. Central
  // differences with step h = 1e-5 on O(1) values: truncation h²·y'''/6 with |y'''| up to
  // ~(1/0.08)³ gives <= 3e-8, and rounding noise of y — up to ~1e-12 when a rule fires at a
  // level ~1e-6 and the aggregate's area is tiny — gives 1e-12/2h = 5e-8; tolerance 1e-6.
  // (A point within h of a kink, where the one-sided slopes differ, has probability ~1e-4
  // per derivative; the fixed seeds avoid it.)
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double h = 1e-5;
  int checked = 0;
  for (int e = 0; e < 60; ++e) {
    const auto spec = testing::RandomEngineSpec(rng);
    const auto engine = Build<kDefaultCapacity>(spec);
    Engine<double>::Inputs x{};
    for (int i = 0; i < engine.num_inputs(); ++i) x[i] = u(rng);
    // Inputs: seed derivative slot i on input i.
    {
      auto jet_engine = engine.Cast<Jet8>();
      Engine<Jet8>::Inputs xj{};
      for (int i = 0; i < engine.num_inputs(); ++i) xj[i] = Jet8(x[i], i);
      const auto yj = jet_engine.Evaluate(xj);
      for (int i = 0; i < engine.num_inputs(); ++i) {
        auto xp = x, xm = x;
        xp[i] += h;
        xm[i] -= h;
        const auto yp = engine.Evaluate(xp), ym = engine.Evaluate(xm);
        for (int o = 0; o < engine.num_outputs(); ++o) {
          ASSERT_NEAR(yj[o].v[i], (yp[o] - ym[o]) / (2 * h), 1e-6) << "engine " << e;
          ++checked;
        }
      }
    }
    // Parameters: every finite vertex of output 0's first term and input 0's first term.
    for (bool of_output : {false, true}) {
      for (int k = 0; k < 4; ++k) {
        auto& term = of_output ? spec.outputs[0].terms[0].mf : spec.inputs[0].terms[0].mf;
        if (!std::isfinite(term.p[k])) continue;
        if (term.kind == MembershipKind::kGaussian && k > 1) continue;
        // A triangle stores its peak twice (b, b); move both together.
        const bool peak = term.kind == MembershipKind::kTriangle && (k == 1 || k == 2);
        if (peak && k == 2) continue;
        auto with = [&](auto delta) {
          using S = decltype(delta);
          EngineSpec<S> s;
          s.name = spec.name;
          s.rules = spec.rules;
          auto convert = [&](const VariableSpec<double>& v) {
            VariableSpec<S> w{v.name,        S(v.minimum), S(v.maximum), {}, S(v.default_value),
                              v.defuzzifier, v.resolution};
            for (const auto& t : v.terms) w.terms.push_back({t.name, t.mf.Cast<S>()});
            return w;
          };
          for (const auto& v : spec.inputs) s.inputs.push_back(convert(v));
          for (const auto& v : spec.outputs) s.outputs.push_back(convert(v));
          auto& p = (of_output ? s.outputs[0].terms[0].mf : s.inputs[0].terms[0].mf).p;
          p[k] = p[k] + delta;
          if (peak) p[2] = p[2] + delta;
          return Build<kDefaultCapacity>(s);
        };
        const auto jet_engine = with(Jet8(0.0, 0));
        Engine<Jet8>::Inputs xj{};
        for (int i = 0; i < engine.num_inputs(); ++i) xj[i] = Jet8(x[i]);
        const auto yj = jet_engine.Evaluate(xj);
        const auto yp = with(h).Evaluate(x), ym = with(-h).Evaluate(x);
        for (int o = 0; o < engine.num_outputs(); ++o) {
          ASSERT_NEAR(yj[o].v[0], (yp[o] - ym[o]) / (2 * h), 1e-6)
              << "engine " << e << " parameter " << k << (of_output ? " of output" : " of input");
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 300);
}

// --- closed-form centre of area ---------------------------------------------------------

// Random output partitions on [0, 1] with the structure PlanCentroid accepts: terms in
// order, each overlapping only its neighbours and edge to edge (the right one starts where
// the left one is past its rise, the left one ends before the right one falls), a shoulder
// or finite edge at either end. Every edge is >= kMinEdge wide. Vertices per term, shoulder
// edges as infinities.
constexpr double kMinEdge = 0.03;
std::vector<std::array<double, 4>> RandomPartition(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = std::uniform_int_distribution<int>(2, 4)(rng);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  while (true) {
    std::vector<double> core(2 * n);
    for (double& c : core) c = u(rng);
    std::sort(core.begin(), core.end());
    std::vector<std::array<double, 4>> t(n);
    bool ok = true;
    // Finite core [b, c] of each term (shoulders overwrite t's vertices with infinities).
    std::vector<double> core_end(n);
    for (int k = 0; k < n; ++k) {
      t[k][1] = core[2 * k];
      // A triangle or a trapezoid.
      t[k][2] = core_end[k] = (u(rng) < 0.5) ? core[2 * k] : core[2 * k + 1];
    }
    for (int k = 0; k < n && ok; ++k) {
      const double b = t[k][1], c = t[k][2];
      if (k == 0 && u(rng) < 0.5) {
        t[k][0] = t[k][1] = -kInfinity;
      } else {
        const double lo = k == 0 ? 0.0 : core[2 * k - 2];  // b of term k - 1
        ok = b - kMinEdge > lo;
        if (ok) t[k][0] = in(lo, b - kMinEdge);
      }
      if (k == n - 1 && u(rng) < 0.5) {
        t[k][2] = t[k][3] = kInfinity;
      } else {
        const double hi = k == n - 1 ? 1.0 : core_end[k + 1];
        ok = ok && hi > c + kMinEdge;
        if (ok) t[k][3] = in(c + kMinEdge, hi);
      }
    }
    // No three sets at one point: term k must end before term k + 2 starts.
    for (int k = 0; ok && k + 2 < n; ++k) ok = t[k][3] <= t[k + 2][0];
    if (ok) return t;
  }
}

template <typename S>
Engine<S> PartitionEngine(const std::vector<std::array<S, 4>>& terms) {
  using MFS = MembershipFunction<S>;
  EngineBuilder<S> b("partition");
  b.AddInput("x", S(0), S(1)).AddTerm("all", MFS::Ramp(S(0), S(1)));
  b.AddOutput("y", S(0), S(1), S(0.5));
  for (std::size_t k = 0; k < terms.size(); ++k) {
    b.AddTerm("B" + std::to_string(k),
              MFS::Trapezoid(terms[k][0], terms[k][1], terms[k][2], terms[k][3]));
    b.AddRule("if x is all then y is B" + std::to_string(k));
  }
  return b.Build();
}

Engine<double>::TermLevels RandomClips(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Engine<double>::TermLevels clip{};
  for (int k = 0; k < n; ++k) clip[k] = u(rng) < 0.25 ? 0.0 : u(rng) < 0.2 ? 1.0 : u(rng);
  return clip;
}

TEST(ClosedFormCentroid, AgreesWithTheBreakpointSweepAndA100000SampleCentroid) {
  // Two oracles. The breakpoint sweep (ExactCentroid) is exact too, by another route
  // (sorted breakpoints, envelope crossings): both round at ~1e-16 of the range per piece,
  // divided by the aggregate's area A (>= 1e-3 here) -> 1e-12 leaves a wide margin. The
  // 1e5-sample midpoint centroid errs by <= N·Δs·h²/(8A) (see the random-engine test):
  // slopes <= 1/kMinEdge ≈ 33, so Δs <= 67, N <= 4n + n = 20 kinks, h = 1e-5:
  //   bound = 1.7e-8 / A.
  std::mt19937 rng(1995);
  int compared = 0;
  double worst_sweep = 0, worst_sampled = 0;
  for (int e = 0; e < 200; ++e) {
    const auto terms = RandomPartition(rng);
    const auto engine = PartitionEngine(terms);
    const auto& v = engine.output(0);
    ASSERT_TRUE(v.centroid.closed_form) << "partition " << e;
    for (int s = 0; s < 20; ++s) {
      const auto clip = RandomClips(rng, v.num_terms);
      const double y = engine.Defuzzify(0, clip);
      const double sweep =
          ExactCentroid(v.terms, v.num_terms, clip, v.minimum, v.maximum, v.default_value);
      double area = 0;
      const double sampled = NumericCentroid(engine, 0, clip, 100000, &area);
      if (area == 0) {
        ASSERT_EQ(y, v.default_value);
        continue;
      }
      if (area < 1e-3) continue;
      ASSERT_NEAR(y, sweep, 1e-12) << "partition " << e << " sample " << s;
      ASSERT_NEAR(y, sampled, 1.7e-8 / area) << "partition " << e << " sample " << s;
      worst_sweep = std::max(worst_sweep, std::abs(y - sweep));
      worst_sampled = std::max(worst_sampled, std::abs(y - sampled) * area);
      ++compared;
    }
  }
  EXPECT_GT(compared, 2500);
  std::printf("closed form: worst |diff| vs sweep %.3g, worst A·|diff| vs 1e5 samples %.3g\n",
              worst_sweep, worst_sampled);
}

TEST(ClosedFormCentroid, PlanFallsBackToTheSweepWhereTheIdentityDoesNotHold) {
  // Each of these breaks one premise of the two-set inclusion–exclusion; the engine must
  // then use the sweep, checked against the 1e5-sample centroid: edges >= 0.1 wide give
  // Δs <= 20, N <= 4·3 + 3 = 15 kinks, so the oracle's error is <= N·Δs·h²/(8A) = 4e-9/A.
  const std::vector<std::vector<std::array<double, 4>>> cases = {
      {{0.0, 0.3, 0.3, 0.7}, {0.2, 0.5, 0.5, 0.8}, {0.4, 0.7, 0.7, 1.0}},  // three at 0.45
      {{0.0, 0.5, 0.5, 1.0}, {0.3, 0.5, 0.5, 0.7}},                        // nested
      {{0.0, 0.6, 0.6, 0.8}, {0.1, 0.3, 0.9, 1.0}},                 // 2nd starts on the 1st's rise
      {{0.0, 0.1, 0.7, 0.9}, {0.2, 0.4, 0.4, 1.0}},                 // 1st ends on the 2nd's fall
      {{-0.2, 0.3, 0.3, 0.6}, {0.4, 0.7, 0.7, 1.0}},                // leaves the range
      {{-kInfinity, -kInfinity, -0.1, 0.5}, {0.4, 0.7, 0.7, 1.0}},  // shoulder cut by range
  };
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const auto engine = PartitionEngine(cases[c]);
    EXPECT_FALSE(engine.output(0).centroid.closed_form) << "case " << c;
    Engine<double>::TermLevels clip{};
    for (std::size_t k = 0; k < cases[c].size(); ++k) clip[k] = 0.9 - 0.2 * k;
    double area = 0;
    const double sampled = NumericCentroid(engine, 0, clip, 100000, &area);
    ASSERT_GE(area, 0.05);
    EXPECT_NEAR(engine.Defuzzify(0, clip), sampled, 4e-9 / area) << "case " << c;
  }
  // The premises are about the supports: touching sets (the coordinator's N and P at 0)
  // and a shoulder whose flat part reaches into the range still qualify.
  EXPECT_TRUE(PartitionEngine<double>({{-kInfinity, -kInfinity, 0.2, 0.5},
                                       {0.2, 0.5, 0.5, 0.8},
                                       {0.5, 0.8, kInfinity, kInfinity}})
                  .output(0)
                  .centroid.closed_form);
}

TEST(ClosedFormCentroid, JetDerivativesMatchCentralDifferences) {
  // d y / d(clip levels) and d y / d(every finite vertex) through the closed form, on random
  // partitions at random clip levels. Central differences with h = 1e-6: truncation
  // h²·y'''/6 with |y'''| <~ (1/kMinEdge)³/A ~ 4e4/A stays < 1e-8/A, rounding 1e-16/h =
  // 1e-10; A >= 0.05 here, tolerance 1e-6. Points within h of a kink (a clip level equal to
  // another, an overlap's height at its apex) have probability ~1e-5 and the seed avoids
  // them.
  using Jet = ceres::Jet<double, 20>;
  std::mt19937 rng(1997);
  const double h = 1e-6;
  int checked = 0;
  for (int e = 0; e < 60; ++e) {
    const auto terms = RandomPartition(rng);
    const int n = static_cast<int>(terms.size());
    const auto clip = RandomClips(rng, n);
    double area = 0;
    NumericCentroid(PartitionEngine(terms), 0, clip, 1000, &area);
    if (area < 0.05) continue;
    // Slots: 4 per term (vertex k of term t at 4t + k) and 4 clip levels at 16 + t.
    std::vector<std::array<Jet, 4>> jet_terms(n);
    Engine<Jet>::TermLevels jet_clip{};
    for (int t = 0; t < n; ++t) {
      // A triangle's peak is stored twice (b = c) and moves as one vertex, slot 4t + 1.
      for (int k = 0; k < 4; ++k) {
        const int slot = k == 2 && terms[t][1] == terms[t][2] ? 4 * t + 1 : 4 * t + k;
        jet_terms[t][k] = std::isfinite(terms[t][k]) ? Jet(terms[t][k], slot) : Jet(terms[t][k]);
      }
      jet_clip[t] = Jet(clip[t], 16 + t);
    }
    const auto jet_engine = PartitionEngine(jet_terms);
    ASSERT_TRUE(jet_engine.output(0).centroid.closed_form);
    const Jet y = jet_engine.Defuzzify(0, jet_clip);
    for (int t = 0; t < n; ++t) {
      if (clip[t] > 0 && clip[t] < 1) {
        auto cp = clip, cm = clip;
        cp[t] += h;
        cm[t] -= h;
        const auto engine = PartitionEngine(terms);
        const double fd = (engine.Defuzzify(0, cp) - engine.Defuzzify(0, cm)) / (2 * h);
        ASSERT_NEAR(y.v[16 + t], fd, 1e-6) << "partition " << e << " clip " << t;
        ++checked;
      }
      const bool triangle = terms[t][1] == terms[t][2];
      for (int k = 0; k < 4; ++k) {
        if (!std::isfinite(terms[t][k]) || (triangle && k == 2)) continue;
        auto tp = terms, tm = terms;
        tp[t][k] += h;
        tm[t][k] -= h;
        if (triangle && k == 1) {
          tp[t][2] += h;
          tm[t][2] -= h;
        }
        const double fd =
            (PartitionEngine(tp).Defuzzify(0, clip) - PartitionEngine(tm).Defuzzify(0, clip)) /
            (2 * h);
        ASSERT_NEAR(y.v[4 * t + k], fd, 1e-6) << "partition " << e << " vertex " << t << "," << k;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(Engine, EvaluateDoesNotAllocate) {
  std::mt19937 rng(11);
  const auto engine = Build<kDefaultCapacity>(testing::RandomEngineSpec(rng));
  const auto jet_engine = engine.Cast<Jet8>();
  Engine<double>::Inputs x{};
  Engine<Jet8>::Inputs xj{};
  double sink = 0;
  const std::size_t before = testing::AllocationCount();
  for (int n = 0; n < 1000; ++n) {
    for (int i = 0; i < engine.num_inputs(); ++i) {
      x[i] = 0.001 * n;
      xj[i] = Jet8(x[i], i);
    }
    sink += engine.Evaluate(x)[0] + jet_engine.Evaluate(xj)[0].a;
  }
  EXPECT_EQ(testing::AllocationCount(), before);
  EXPECT_TRUE(std::isfinite(sink));
}

// --- validation -------------------------------------------------------------------------

std::string BuildError(const EngineBuilder<double>& b) {
  try {
    b.Build();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    return e.what();
  }
  ADD_FAILURE() << "Build did not throw";
  return "";
}

EngineBuilder<double> WithTerm(const MF& input_term) {
  EngineBuilder<double> b("check");
  b.AddInput("x", 0.0, 1.0)
      .AddTerm("T", input_term)
      .AddOutput("y", 0.0, 1.0)
      .AddTerm("O", MF::Triangle(0.0, 0.5, 1.0));
  b.AddRule("if x is T then y is O");
  return b;
}

TEST(Build, RejectsBadMembershipFunctionsNamingTheTermAndValues) {
  EXPECT_THAT(BuildError(WithTerm(MF::Triangle(0.5, 0.2, 0.9))),
              HasSubstr("input 'x' term 'T': Triangle vertices are not ordered"));
  EXPECT_THAT(BuildError(WithTerm(MF::Triangle(0.5, 0.2, 0.9))), HasSubstr("(0.5, 0.2, 0.2, 0.9)"));
  EXPECT_THAT(BuildError(WithTerm(MF::Triangle(0.2, 0.2, 0.9))), HasSubstr("zero width"));
  EXPECT_THAT(BuildError(WithTerm(MF::Trapezoid(0.1, 0.2, 0.3, 0.3))), HasSubstr("zero width"));
  EXPECT_THAT(BuildError(WithTerm(MF::Ramp(0.4, 0.4))), HasSubstr("zero width"));
  EXPECT_THAT(BuildError(WithTerm(MF::Gaussian(0.5, 0.0))), HasSubstr("sigma"));
  EXPECT_THAT(BuildError(WithTerm(MF::Trapezoid(-kInfinity, 0.2, 0.3, 0.4))),
              HasSubstr("open shoulder"));
}

TEST(Build, RejectsUnknownNamesAndCapacityOverflow) {
  auto unknown_term = WithTerm(MF::Triangle(0.0, 0.5, 1.0));
  unknown_term.AddRule("if x is Q then y is O");
  EXPECT_THAT(BuildError(unknown_term),
              HasSubstr("rule 2 (if x is Q then y is O): unknown term 'Q' of input 'x'"));
  auto unknown_variable = WithTerm(MF::Triangle(0.0, 0.5, 1.0));
  unknown_variable.AddRule("if z is T then y is O");
  EXPECT_THAT(BuildError(unknown_variable), HasSubstr("unknown input variable 'z'"));
  auto output_as_input = WithTerm(MF::Triangle(0.0, 0.5, 1.0));
  output_as_input.AddRule("if y is O then y is O");
  EXPECT_THAT(BuildError(output_as_input), HasSubstr("unknown input variable 'y'"));
  auto gaussian_output = WithTerm(MF::Triangle(0.0, 0.5, 1.0));
  gaussian_output.AddTerm("G", MF::Gaussian(0.5, 0.1));
  EXPECT_THAT(BuildError(gaussian_output), HasSubstr("exact centroid needs piecewise-linear"));
  auto bad_range = EngineBuilder<double>("r");
  bad_range.AddInput("x", 1.0, 1.0).AddTerm("T", MF::Triangle(0.0, 0.5, 1.0));
  bad_range.AddOutput("y", 0.0, 1.0).AddTerm("O", MF::Triangle(0.0, 0.5, 1.0));
  bad_range.AddRule("if x is T then y is O");
  EXPECT_THAT(BuildError(bad_range),
              HasSubstr("input 'x': range must be finite with minimum < maximum, got [1, 1]"));
  auto b = WithTerm(MF::Triangle(0.0, 0.5, 1.0));
  try {
    b.Build<EngineCapacity{1, 1, 1, 1}>();
    b.AddRule("if x is T then y is O");
    b.Build<EngineCapacity{1, 1, 1, 1}>();
    ADD_FAILURE() << "capacity overflow not detected";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("2 rules, more than the capacity 1"));
  }
}

TEST(ParseRule, ReadsFllRulesAndRejectsMalformedOnes) {
  const RuleSpec r = ParseRule("if a is X and b is Y then c is Z and d is W");
  EXPECT_EQ(r.antecedent, (std::vector<Clause>{{"a", "X"}, {"b", "Y"}}));
  EXPECT_EQ(r.consequent, (std::vector<Clause>{{"c", "Z"}, {"d", "W"}}));
  EXPECT_EQ(FormatRule(r), "if a is X and b is Y then c is Z and d is W");
  for (const char* bad :
       {"a is X then c is Z", "if a is X", "if a X then c is Z", "if a is X or b is Y then c is Z",
        "if a is not X then c is Z", "if a is X then c is", "if a is X then c is Z extra"}) {
    try {
      ParseRule(bad);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kConfig);
      EXPECT_THAT(e.what(), HasSubstr(bad));
    }
  }
}

}  // namespace
}  // namespace fhc::fuzzy
