// FLL and .fis export, checked by loading the text into fuzzylite 6 (the external oracle):
// the same shapes, the same rules, the same defaults, the same numbers to the last bit.
#include "fhc/fuzzy/export.h"

#include <fl/Headers.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>

#include "fhc/fuzzy/engine.h"
#include "fhc/fuzzy/spec.h"
#include "random_engine.h"

namespace fhc::fuzzy {
namespace {

using MF = MembershipFunction<double>;
using ::testing::HasSubstr;

std::unique_ptr<fl::Engine> LoadFll(const std::string& text) {
  return std::unique_ptr<fl::Engine>(fl::FllImporter().fromString(text));
}
std::unique_ptr<fl::Engine> LoadFis(const std::string& text, int resolution) {
  std::unique_ptr<fl::Engine> e(fl::FisImporter().fromString(text));
  // .fis carries no resolution; give fuzzylite the one fhc samples with.
  for (std::size_t o = 0; o < e->numberOfOutputVariables(); ++o) {
    e->getOutputVariable(o)->setDefuzzifier(new fl::Centroid(resolution));
  }
  return e;
}

std::vector<double> Process(fl::Engine& e, const std::vector<double>& x) {
  for (std::size_t i = 0; i < x.size(); ++i) e.getInputVariable(i)->setValue(x[i]);
  e.process();
  std::vector<double> y;
  for (std::size_t o = 0; o < e.numberOfOutputVariables(); ++o) {
    y.push_back(e.getOutputVariable(o)->getValue());
  }
  return y;
}

class FuzzyliteTolerance : public ::testing::Test {
 protected:
  // fuzzylite compares with a 1e-6 tolerance by default; on these O(1) signals that would
  // shift memberships near vertices by up to 1e-6/width. 1e-12 makes its comparisons
  // effectively exact, so the two implementations must agree to rounding.
  void SetUp() override {
    saved_ = fl::fuzzylite::macheps();
    fl::fuzzylite::setMachEps(1e-12);
  }
  void TearDown() override { fl::fuzzylite::setMachEps(saved_); }
  double saved_ = 1e-6;
};

using ExportToFuzzylite = FuzzyliteTolerance;

TEST_F(ExportToFuzzylite, MembershipShapesMatchFuzzyliteTermByTerm) {
  // Every kind, shoulders and falling ramps included: the imported term's membership equals
  // fhc's to rounding (1e-14: the formulas differ only in operation order, e.g. Gaussian
  // exp(-z²/2) vs exp(-(x-m)²/(2σ²))).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  for (int n = 0; n < 200; ++n) {
    const MF mf = testing::RandomTerm(rng, 1.0, true);
    EngineBuilder<double> b("shape");
    b.AddInput("x", 0.0, 1.0).AddTerm("T", mf);
    b.AddOutput("y", 0.0, 1.0).AddTerm("O", MF::Triangle(0.0, 0.5, 1.0));
    b.AddRule("if x is T then y is O");
    const std::string fll = ExportFll(b.spec());
    for (const auto& loaded : {LoadFll(fll), LoadFis(ExportFis(b.spec()), 100)}) {
      const fl::Term* term = loaded->getInputVariable(0)->getTerm(0);
      for (int k = 0; k < 50; ++k) {
        const double x = u(rng);
        ASSERT_NEAR(term->membership(x), mf(x), 1e-14) << fll << " at x = " << x;
      }
    }
  }
}

TEST_F(ExportToFuzzylite, RandomEnginesEvaluateIdenticallyWithTheSameSampledCentroid) {
  // fhc's sampled centroid implements fuzzylite's Centroid (midpoint rule over the output
  // range, max of clipped sets), so with the same resolution both must agree to rounding
  // (1e-12 on O(1) outputs: sums of 500 terms of O(1)). This checks inference, rule
  // semantics (don't-cares, min, max) and the exported text all at once.
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  int compared = 0;
  for (int e = 0; e < 100; ++e) {
    auto spec = testing::RandomEngineSpec(rng);
    for (auto& v : spec.outputs) {
      v.defuzzifier = Defuzzifier::kSampledCentroid;
      v.resolution = 500;
    }
    const auto engine = Build<kDefaultCapacity>(spec);
    auto fll = LoadFll(ExportFll(spec));
    auto fis = LoadFis(ExportFis(spec), 500);
    for (int s = 0; s < 20; ++s) {
      Engine<double>::Inputs x{};
      std::vector<double> xv;
      for (int i = 0; i < engine.num_inputs(); ++i) xv.push_back(x[i] = u(rng));
      const auto y = engine.Evaluate(x);
      const auto clip = engine.Fire(x);
      const auto y_fll = Process(*fll, xv);
      const auto y_fis = Process(*fis, xv);
      for (int o = 0; o < engine.num_outputs(); ++o) {
        const double level = *std::max_element(clip[o].begin(), clip[o].end());
        if (level == 0) {
          // No rule fired: fhc and fuzzylite's FLL engine give the exported default; the .fis
          // engine has no default and gives NaN.
          ASSERT_EQ(y[o], spec.outputs[o].default_value);
          ASSERT_EQ(y_fll[o], spec.outputs[o].default_value);
          ASSERT_TRUE(std::isnan(y_fis[o]));
        } else if (level > 1e-9) {
          // fuzzylite skips rules whose activation degree is within macheps (1e-12) of 0;
          // degrees that small are left out rather than compared.
          ASSERT_NEAR(y_fll[o], y[o], 1e-12) << ExportFll(spec);
          ASSERT_NEAR(y_fis[o], y[o], 1e-12) << ExportFis(spec);
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 2000);
}

TEST(Export, WritesEveryDigitOfMetreScaleValuesAndScalesUnits) {
  EngineBuilder<double> b("metres");
  b.AddInput("eA", -0.012, 0.012).AddTerm("Z", MF::Trapezoid(-0.0045, -0.0015, 0.0015, 0.0045));
  b.AddTerm("P", MF::Ramp(0.0015, 0.0045));
  b.AddOutput("R", -0.006, 0.006, 0.0).AddTerm("N", MF::Triangle(-0.006, -0.003, 1.0 / 3e3));
  b.AddTerm("L", MF::LeftShoulder(-0.004, -0.001));
  b.AddRule("if eA is P then R is N").AddRule("if eA is Z then R is L");
  const std::string fll = ExportFll(b.spec());
  EXPECT_THAT(fll, HasSubstr("term: Z Trapezoid -0.0045 -0.0015 0.0015 0.0045"));
  EXPECT_THAT(fll, HasSubstr("term: P Ramp 0.0015 0.0045"));
  EXPECT_THAT(fll, HasSubstr("term: L Trapezoid -inf -inf -0.004 -0.001"));
  EXPECT_THAT(fll, HasSubstr("rule: if eA is P then R is N"));
  // 1/3000 needs 17 significant digits to read back exactly.
  auto loaded = LoadFll(fll);
  const auto* n = dynamic_cast<const fl::Triangle*>(loaded->getOutputVariable(0)->getTerm(0));
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->getVertexC(), 1.0 / 3e3);

  const std::string fis = ExportFis(b.spec(), {.unit_scale = 1000.0});
  EXPECT_THAT(fis, HasSubstr("Version=2.0"));
  EXPECT_THAT(fis, HasSubstr("MF1='Z':'trapmf',[-4.5 -1.5 1.5 4.5]"));
  EXPECT_THAT(fis, HasSubstr("MF2='P':'trapmf',[1.5 4.5 inf inf]"));
  EXPECT_THAT(fis, HasSubstr("Range=[-12 12]"));
  EXPECT_THAT(fis, HasSubstr("[Rules]\n2, 1 (1) : 1\n1, 2 (1) : 1\n"));
  // The millimetre engine computes the metre engine's output times 1000.
  const auto engine = b.Build();
  auto mm = LoadFis(fis, 20000);
  for (double e : {-0.003, 0.001, 0.002, 0.004}) {
    EXPECT_NEAR(Process(*mm, {e * 1000})[0] / 1000, engine.Evaluate({e})[0], 1e-8) << e;
  }
}

TEST(Export, RejectsBadOptions) {
  EngineBuilder<double> b("x");
  b.AddInput("x", 0.0, 1.0).AddTerm("T", MF::Ramp(0.0, 1.0));
  b.AddOutput("y", 0.0, 1.0).AddTerm("O", MF::Triangle(0.0, 0.5, 1.0));
  b.AddRule("if x is T then y is O");
  EXPECT_THROW(ExportFll(b.spec(), {.unit_scale = 0.0}), fhc::Error);
  EXPECT_THROW(ExportFis(b.spec(), {.unit_scale = 1.0, .centroid_resolution = 0}), fhc::Error);
}

}  // namespace
}  // namespace fhc::fuzzy
