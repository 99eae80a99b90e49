// The fuzzy hysteresis coordinator: Table 2 rule by rule, the band, hysteresis, continuity
// within a switch state, fuzzylite 6 as external oracle (FLL and .fis, both switch states),
// Jet derivatives w.r.t. inputs and shape parameters, and no allocation.
#include "fhc/coord/fuzzy_coordinator.h"

#include <ceres/jet.h>
#include <fl/Headers.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <string>

#include "alloc_counter.h"
#include "fhc/coord/crisp_coordinator.h"
#include "fhc/core/units.h"
#include "fhc/fuzzy/export.h"
#include "table_fixtures.h"

namespace fhc::coord {
namespace {

using Params = CoordinatorParams<double>;

// Core points of the input sets with the default parameters (engaged band h·ε = 1.5 mm,
// w = 3 mm -> e_A fully P beyond 4.5 mm; δ = 0.5 mm, s = 1 mm -> e_i fully P beyond 1.5 mm).
double EaCore(const std::string& term) {
  return term == "P" ? MmToM(6) : term == "N" ? MmToM(-6) : 0.0;
}
double ErrorCore(const std::string& term) {
  return term == "P" ? MmToM(3) : term == "N" ? MmToM(-3) : MmToM(0.3);
}
double Peak(const std::string& term, const Params& p) {
  return term == "P" ? p.r_max : term == "N" ? -p.r_max : 0.0;
}

TEST(FuzzyCoordinator, EveryRuleOfTable2GivesThePapersTerm) {
  // Where a rule's antecedent is fully true and no other rule fires, each output is its
  // consequent set alone; a symmetric triangle inside the range defuzzifies exactly to its
  // peak (-R_max, 0, +R_max), so the check is to rounding (1e-18 m).
  const Params p;
  for (const auto& row : testing::kPaperTable2) {
    const bool dont_care = std::string(row.e1) == "-";
    for (const char* e1 :
         dont_care ? std::vector<const char*>{"P", "Z", "N"} : std::vector<const char*>{row.e1}) {
      for (const char* e2 :
           dont_care ? std::vector<const char*>{"P", "Z", "N"} : std::vector<const char*>{row.e2}) {
        FuzzyCoordinator<double> c(p);
        const double e_a = EaCore(row.e_a);
        // Engage first (Z rows are then evaluated on the engaged engine, band h·ε).
        c.Step(MmToM(10), 0, 0);
        const auto out = c.Step(e_a, ErrorCore(e1), ErrorCore(e2));
        const std::string where = std::string(row.e_a) + e1 + e2;
        EXPECT_NEAR(out.r1, Peak(row.r1, p), 1e-18) << where;
        EXPECT_NEAR(out.r2, Peak(row.r2, p), 1e-18) << where;
        // The rule's consequents fire at 1.
        const auto clip = c.engine(true).Fire({e_a, ErrorCore(e1), ErrorCore(e2)});
        const int k1 = row.r1[0] == 'N' ? 0 : row.r1[0] == 'Z' ? 1 : 2;
        const int k2 = row.r2[0] == 'N' ? 0 : row.r2[0] == 'Z' ? 1 : 2;
        EXPECT_EQ(clip[0][k1], 1.0) << where;
        EXPECT_EQ(clip[1][k2], 1.0) << where;
      }
    }
  }
}

TEST(FuzzyCoordinator, AgreesInSignWithTable1OnAllCombinations) {
  // The completion maps the 8 combinations Table 1 leaves out to zero, like the crisp
  // coordinator; on the 10 listed ones the fuzzy output has the crisp output's sign.
  const Params p;
  for (const char* sa : {"P", "N"}) {
    for (const char* s1 : {"P", "Z", "N"}) {
      for (const char* s2 : {"P", "Z", "N"}) {
        FuzzyCoordinator<double> f(p);
        CrispCoordinator<double> c(p);
        const double e_a = EaCore(sa), e1 = ErrorCore(s1), e2 = ErrorCore(s2);
        const auto yf = f.Step(e_a, e1, e2);
        const auto yc = c.Step(e_a, e1, e2);
        auto sign = [](double v) { return (v > 1e-15) - (v < -1e-15); };
        EXPECT_EQ(sign(yf.r1), sign(yc.r1)) << sa << s1 << s2;
        EXPECT_EQ(sign(yf.r2), sign(yc.r2)) << sa << s1 << s2;
      }
    }
  }
}

TEST(FuzzyCoordinator, InsideTheBandNothingIsOutput) {
  // While disengaged the coordinator outputs exactly 0; the disengaged engine itself (band ε)
  // gives 0 there too up to rounding of the symmetric Z set's moment (1e-18 m).
  const Params p;
  FuzzyCoordinator<double> c(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ea(-0.999 * p.epsilon, 0.999 * p.epsilon),
      e(MmToM(-10), MmToM(10));
  for (int k = 0; k < 2000; ++k) {
    const double a = ea(rng), e1 = e(rng), e2 = e(rng);
    const auto out = c.Step(a, e1, e2);
    ASSERT_FALSE(out.engaged);
    ASSERT_EQ(out.r1, 0.0);
    ASSERT_EQ(out.r2, 0.0);
    const auto y = c.engine(false).Evaluate({a, e1, e2});
    ASSERT_NEAR(y[0], 0.0, 1e-18);
    ASSERT_NEAR(y[1], 0.0, 1e-18);
  }
}

TEST(FuzzyCoordinator, ScriptedSequenceEngagesAndReleasesAtTheRightSamples) {
  // Robot 1 carries the error (e1 = e_A, e2 = 0): rules 2/7 push R1 against e_A while
  // engaged; while disengaged nothing is output.
  FuzzyCoordinator<double> c(Params{});
  for (std::size_t k = 0; k < testing::kScriptMm.size(); ++k) {
    const double e_a = MmToM(testing::kScriptMm[k]);
    const auto out = c.Step(e_a, e_a, 0.0);
    EXPECT_EQ(out.engaged, testing::kScriptEngaged[k]) << "sample " << k;
    if (out.engaged) {
      EXPECT_LT(out.r1 * e_a, 0.0) << "sample " << k;
    } else {
      EXPECT_EQ(out.r1, 0.0) << "sample " << k;
    }
    EXPECT_NEAR(out.r2, 0.0, 1e-18);
  }
}

// Largest output change allowed for an input step with Δ = max(|ΔeA|/w, |Δe1|/s, |Δe2|/s)
// while the switch state holds. Each clip level alpha_k is a max of mins of memberships
// with slopes <= 1/w or 1/s, so |Δalpha_k| <= Δ. With y = M/A,
//   ∂y/∂alpha_k = ∫ (x - y) ∂mu/∂alpha_k dx / A,
// where ∂mu/∂alpha_k is 0 or 1 on at most the set's support 2W, |x - y| <= the range
// 2(R_max + W), and A >= 3W/4 because some set is always fired at >= 1/2 (complete rule
// base, partitions of unity). Hence |∂y/∂alpha_k| <= (16/3)(R_max + W), and over the 3 sets
//   |Δy| <= 16 (R_max + W) Δ.
double LipschitzBound(const Params& p, double dea, double de1, double de2) {
  const double delta = std::max(
      {std::abs(dea) / p.band_slope, std::abs(de1) / p.error_slope, std::abs(de2) / p.error_slope});
  return 16 * (p.r_max + p.output_width) * delta;
}

// Random walk with steps of up to 50 µm per coordinate, reflected at ±12 mm so it keeps
// crossing all the sets. Consistent: e_A = e1 - e2 (what the rig produces); otherwise e_A
// walks on its own (what an engine may be fed, e.g. by the fuzzylite comparison).
template <typename Evaluate>
int CountLipschitzViolations(const Params& p, Evaluate&& evaluate, std::uint32_t seed, int steps,
                             bool consistent) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> step(-50e-6, 50e-6);
  std::array<double, 3> e{0, 0, 0};  // e_A (free walk only), e1, e2
  auto ea = [&] { return consistent ? e[1] - e[2] : e[0]; };
  int violations = 0;
  auto [prev, prev_engaged] = evaluate(ea(), e[1], e[2]);
  for (int k = 0; k < steps; ++k) {
    const double before = ea();
    std::array<double, 3> d{};
    for (int i = 0; i < 3; ++i) {
      d[i] = step(rng);
      if (std::abs(e[i] + d[i]) > 0.012) d[i] = -d[i];
      e[i] += d[i];
    }
    auto [y, engaged] = evaluate(ea(), e[1], e[2]);
    if (engaged == prev_engaged) {
      const double bound = LipschitzBound(p, ea() - before, d[1], d[2]);
      for (int o = 0; o < 2; ++o) violations += std::abs(y[o] - prev[o]) > bound;
    }
    prev = y;
    prev_engaged = engaged;
  }
  return violations;
}

TEST(FuzzyCoordinator, OutputIsLipschitzWithinEachSwitchState) {
  const Params p;
  FuzzyCoordinator<double> c(p);
  int engagements = 0;
  auto step = [&](double a, double e1, double e2) {
    const bool was = c.hysteresis().engaged();
    const auto out = c.Step(a, e1, e2);
    engagements += !was && out.engaged;
    return std::make_pair(std::array<double, 2>{out.r1, out.r2}, out.engaged);
  };
  EXPECT_EQ(CountLipschitzViolations(p, step, 1, 200000, true), 0);
  EXPECT_GT(engagements, 5);  // the walk did cross the band repeatedly
  // Both engines on their own, everywhere (not only where the switch would use them).
  for (bool engaged : {false, true}) {
    const auto& engine = c.engine(engaged);
    auto eval = [&](double a, double e1, double e2) {
      const auto y = engine.Evaluate({a, e1, e2});
      return std::make_pair(std::array<double, 2>{y[0], y[1]}, true);
    };
    EXPECT_EQ(CountLipschitzViolations(p, eval, 2, 100000, true), 0);
    EXPECT_EQ(CountLipschitzViolations(p, eval, 3, 100000, false), 0);
  }
}

TEST(FuzzyCoordinator, OutputsUseTheClosedFormCentroidAndMatchTheSweep) {
  // The N, Z, P output triangles overlap only neighbour to neighbour and edge to edge (for
  // W <= R_max; N and P touch at 0), so both engines take the closed-form centre of area —
  // the path the benchmark measures and the Jet test differentiates. Against the breakpoint
  // sweep on random clip levels from random inputs: both exact, rounding ~1e-16 of the
  // 12 mm range over an aggregate area >= 3W/4 -> agreement to 1e-17 m; 1e-16 m allowed.
  const Params p;
  const FuzzyCoordinator<double> c(p);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> ea(MmToM(-12), MmToM(12)), e(MmToM(-4), MmToM(4));
  for (bool engaged : {false, true}) {
    const auto& engine = c.engine(engaged);
    for (int o = 0; o < 2; ++o) ASSERT_TRUE(engine.output(o).centroid.closed_form);
    for (int s = 0; s < 20000; ++s) {
      const auto clip = engine.Fire({ea(rng), e(rng), e(rng)});
      for (int o = 0; o < 2; ++o) {
        const auto& v = engine.output(o);
        const double sweep = fuzzy::ExactCentroid(v.terms, v.num_terms, clip[o], v.minimum,
                                                  v.maximum, v.default_value);
        ASSERT_NEAR(engine.Defuzzify(o, clip[o]), sweep, 1e-16) << "sample " << s;
      }
    }
  }
  // Wider outputs (W > R_max) make N and P overlap around 0 together with Z: three sets at
  // one point, so the engine falls back to the sweep.
  Params wide;
  wide.output_width = 1.5 * wide.r_max;
  EXPECT_FALSE(FuzzyCoordinator<double>(wide).engine(true).output(0).centroid.closed_form);
}

TEST(FuzzyCoordinator, WithoutTheCompletionTheOutputJumps) {
  // Table 2 alone (rules 1–11) on the path e_A = 6 mm, e1 = 0, e2 from 0 to -3 mm: while e2
  // is Z only the uncovered combination (P, Z, Z) is active, no rule fires and R2 is the
  // default 0; as soon as e2 enters N, rule 4 (P Z N -> R2 P) fires, however weakly, and R2
  // jumps to +R_max. The completed rule base stays within the Lipschitz bound on the same
  // path — so the continuity test above can fail.
  const Params p;
  auto spec = FuzzyCoordinatorSpec(p, true);
  spec.rules.resize(kTable2RuleCount);
  const auto table2_only = fuzzy::Build<kCoordinatorCapacity>(spec);
  const FuzzyCoordinator<double> complete(p);
  auto violations = [&](const CoordinatorEngine<double>& engine) {
    int count = 0;
    const double step = 1e-6;
    auto prev = engine.Evaluate({MmToM(6), 0.0, 0.0});
    for (double e2 = -step; e2 > MmToM(-3); e2 -= step) {
      const auto y = engine.Evaluate({MmToM(6), 0.0, e2});
      for (int o = 0; o < 2; ++o) count += std::abs(y[o] - prev[o]) > LipschitzBound(p, 0, 0, step);
      prev = y;
    }
    return count;
  };
  EXPECT_GT(violations(table2_only), 0);
  EXPECT_EQ(violations(complete.engine(true)), 0);
}

class FuzzyliteOracle : public ::testing::TestWithParam<bool> {};

TEST_P(FuzzyliteOracle, FllAndFisAgreeWithTheExactCentreOfArea) {
  // Exported in millimetres (unit_scale 1000), so fuzzylite's default 1e-6 comparison
  // tolerance is 1e-9 m — negligible — and a stock fuzzylite is the oracle. Centroid
  // resolution 1000 over the 12 mm output range: cells of 0.012 mm, midpoint-rule error
  // <= N·Δs·h²/(8A) with N <= 12 kinks, Δs <= 2/W = 0.67 /mm, A >= 3W/4 = 2.25 mm², and
  // |x - y| <= 12 mm: about 1e-4 mm = 1e-7 m, ten times inside the 1e-6 m asked for (the
  // measured worst is printed). 10,000 random inputs per engine and format.
  const bool engaged = GetParam();
  const Params p;
  const FuzzyCoordinator<double> c(p);
  const auto& engine = c.engine(engaged);
  const fuzzy::ExportOptions mm{.unit_scale = 1000.0, .centroid_resolution = 1000};
  std::unique_ptr<fl::Engine> fll(fl::FllImporter().fromString(fuzzy::ExportFll(engine, mm)));
  std::unique_ptr<fl::Engine> fis(fl::FisImporter().fromString(fuzzy::ExportFis(engine, mm)));
  for (int o = 0; o < 2; ++o) fis->getOutputVariable(o)->setDefuzzifier(new fl::Centroid(1000));
  std::mt19937 rng(engaged ? 31 : 32);
  std::uniform_real_distribution<double> ea(MmToM(-12), MmToM(12)), e(MmToM(-6), MmToM(6));
  double worst = 0;
  for (fl::Engine* oracle : {fll.get(), fis.get()}) {
    for (int k = 0; k < 10000; ++k) {
      const double a = ea(rng), e1 = e(rng), e2 = e(rng);
      const auto y = engine.Evaluate({a, e1, e2});
      oracle->getInputVariable(0)->setValue(a * 1000);
      oracle->getInputVariable(1)->setValue(e1 * 1000);
      oracle->getInputVariable(2)->setValue(e2 * 1000);
      oracle->process();
      for (int o = 0; o < 2; ++o) {
        const double theirs = oracle->getOutputVariable(o)->getValue() / 1000;
        worst = std::max(worst, std::abs(theirs - y[o]));
        ASSERT_NEAR(theirs, y[o], 1e-6) << "e_A " << a << " e1 " << e1 << " e2 " << e2;
      }
    }
  }
  std::printf("fuzzylite (res 1000, mm) vs exact COA, %s: worst |diff| = %.3g m\n",
              engaged ? "engaged" : "disengaged", worst);
}

INSTANTIATE_TEST_SUITE_P(BothSwitchStates, FuzzyliteOracle, ::testing::Bool());

constexpr int kParams = 6;  // zero_band, error_slope, band_slope, r_max, output_width, h
constexpr int kJet = kParams + 3;
using Jet = ceres::Jet<double, kJet>;

template <typename T>
CoordinatorParams<T> ParamsWith(const std::array<T, kParams>& v) {
  CoordinatorParams<T> p;
  p.zero_band = v[0];
  p.error_slope = v[1];
  p.band_slope = v[2];
  p.r_max = v[3];
  p.output_width = v[4];
  p.release_ratio = v[5];
  return p;
}

TEST(FuzzyCoordinator, JetDerivativesMatchCentralDifferences) {
  // d(R1, R2)/d(e_A, e1, e2, shape parameters) through spec -> build -> evaluate on Jets,
  // against central differences with steps of 1e-6 of each quantity's scale (mm: 1e-9 m;
  // h: 1e-6). Truncation ~h²·y''' and rounding ~1e-19/1e-9 both stay below 1e-7 relative to
  // the O(1) derivatives (R is in m, parameters in m): tolerance 1e-6.
  const std::array<double, kParams> base = {0.5e-3, 1e-3, 3e-3, 3e-3, 3e-3, 0.5};
  std::array<Jet, kParams> jp;
  for (int k = 0; k < kParams; ++k) jp[k] = Jet(base[k], k);
  const auto jet_engine =
      fuzzy::Build<kCoordinatorCapacity>(FuzzyCoordinatorSpec(ParamsWith(jp), true));
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> ea(MmToM(1.5), MmToM(6)), e(MmToM(-3), MmToM(3));
  int checked = 0;
  for (int n = 0; n < 40; ++n) {
    const double sign = n % 2 ? 1.0 : -1.0;
    const std::array<double, 3> x = {sign * ea(rng), e(rng), e(rng)};
    const auto yj =
        jet_engine.Evaluate({Jet(x[0], kParams), Jet(x[1], kParams + 1), Jet(x[2], kParams + 2)});
    auto eval = [&](const std::array<double, kParams>& q, const std::array<double, 3>& in) {
      const auto engine =
          fuzzy::Build<kCoordinatorCapacity>(FuzzyCoordinatorSpec(ParamsWith(q), true));
      return engine.Evaluate({in[0], in[1], in[2]});
    };
    for (int k = 0; k < kJet; ++k) {
      const double h = k == 5 ? 1e-6 : 1e-9;
      auto qp = base, qm = base;
      auto xp = x, xm = x;
      if (k < kParams) {
        qp[k] += h;
        qm[k] -= h;
      } else {
        xp[k - kParams] += h;
        xm[k - kParams] -= h;
      }
      const auto yp = eval(qp, xp), ym = eval(qm, xm);
      for (int o = 0; o < 2; ++o) {
        const double fd = (yp[o] - ym[o]) / (2 * h);
        ASSERT_NEAR(yj[o].v[k], fd, 1e-6 * std::max(1.0, std::abs(fd)))
            << "sample " << n << " derivative " << k << " output " << o;
        checked += std::abs(fd) > 1e-3;
      }
    }
  }
  EXPECT_GT(checked, 100);  // most derivatives are non-trivial, not 0 == 0
}

TEST(FuzzyCoordinator, StepDoesNotAllocateForDoubleOrJet) {
  FuzzyCoordinator<double> c(Params{});
  std::array<Jet, kParams> jp;
  const std::array<double, kParams> base = {0.5e-3, 1e-3, 3e-3, 3e-3, 3e-3, 0.5};
  for (int k = 0; k < kParams; ++k) jp[k] = Jet(base[k], k);
  FuzzyCoordinator<Jet> cj(ParamsWith(jp));
  double sink = 0;
  const std::size_t before = fhc::testing::AllocationCount();
  for (int k = 0; k < 2000; ++k) {
    const double a = MmToM(8) * std::sin(0.01 * k), e1 = 0.7 * a, e2 = -0.3 * a;
    sink += c.Step(a, e1, e2).r1 + cj.Step(Jet(a), Jet(e1), Jet(e2)).r2.a;
  }
  EXPECT_EQ(fhc::testing::AllocationCount(), before);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(FuzzyCoordinator, RejectsBadParametersByName) {
  Params p;
  p.band_slope = 0;
  EXPECT_THAT([&] { FuzzyCoordinator<double> c(p); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("band_slope must be positive")));
  p = Params{};
  p.release_ratio = 1.2;
  EXPECT_THAT([&] { FuzzyCoordinator<double> c(p); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("release_ratio")));
}

}  // namespace
}  // namespace fhc::coord
