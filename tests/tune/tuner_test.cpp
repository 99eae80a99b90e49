// Tuning on the simulated rig: the objective falls on tuning and held-out exercises, tuned
// sets stay valid with ε unchanged, and fixed parameters keep their start values.
#include "fhc/tune/tuner.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "fhc/config/binder.h"
#include "fhc/experiment/capture_config.h"
#include "fhc/fuzzy/engine.h"
#include "fhc/model/rig.h"
#include "fhc/rig/control_loop.h"
#include "fhc/rig/sim_run.h"

namespace fhc::tune {
namespace {

// The whole exercise, four iterations (≈ 3 s of CPU). A short window around the 10 s load
// change (9.5–12 s) was used before: there the objective is 80 % tracking error the shape
// hardly moves and ±1 % roughness from the switch, and after the rig's current integration
// changed (ETDRK4) its first four LM steps were all rejected; the whole run keeps the
// coordinator's effect well above that roughness.
struct Tuned {
  TuneSettings settings;
  TuneResult result;
  ValidationResult validation;
};

const Tuned& TunedOnElbowFlexion() {
  static const Tuned t = [] {
    Tuned out;
    out.settings.window = {0.0, 0.0};
    out.settings.solver.max_iterations = 4;
    // The polish to a KKT point is tested in tune_compare_test.cpp; here a few polls keep
    // this test short (its verdict may then say NOT converged).
    out.settings.solver.max_polls = 4;
    const model::RigParams rig = model::DefaultRigParams();
    const experiment::ControlSetup setup = experiment::DefaultControlSetup(rig);
    std::vector<TuneCase> cases;
    cases.emplace_back(experiment::BuiltinExercise("elbow_flexion"), rig, setup,
                       out.settings.window);
    const TuneCase held_out(experiment::BuiltinExercise("combined_reach"), rig, setup,
                            out.settings.window);
    out.result = Tune(cases, setup.coordinator_params, kAllFree, out.settings);
    out.validation =
        Validate(held_out, out.result.initial, out.result.tuned, {0.5, 1.0, 2.0}, out.settings);
    std::printf("%s", FormatReport(out.result, &out.validation, out.settings).c_str());
    return out;
  }();
  return t;
}

TEST(Tune, LowersTheObjectiveOnTuningAndHeldOutExercises) {
  const Tuned& t = TunedOnElbowFlexion();
  const TuneWeights& w = t.settings.weights;
  // A real improvement, not rounding: at least 5 % on the tuning exercise.
  EXPECT_LT(t.result.cost_after, 0.95 * t.result.cost_before);
  EXPECT_LT(WeightedCost(t.validation.after, w), WeightedCost(t.validation.before, w));
  // The safety claim: the tuned shape never lets e_A stray further on the held-out run.
  EXPECT_LE(t.validation.after.max_e_a, t.validation.before.max_e_a);
  EXPECT_GT(t.result.rollouts, 10);
}

TEST(Tune, TunedSetsStayValidAndEpsilonIsUnchanged) {
  const Tuned& t = TunedOnElbowFlexion();
  const coord::CoordinatorParams<double>& p = t.result.tuned;
  EXPECT_EQ(p.epsilon, t.result.initial.epsilon);  // bit for bit
  for (int k = 0; k < kNumShapeParams; ++k) {
    EXPECT_GE(GetShape(p, k), LowerBound(t.settings.bounds, k, p.epsilon)) << k;
    EXPECT_LE(GetShape(p, k), UpperBound(t.settings.bounds, k, p.epsilon)) << k;
  }
  EXPECT_LT(p.zero_band, 0.5 * p.epsilon);
  // Both engines build (the fuzzy builder validates every set) and their sets are ordered:
  // e_A's N/Z/P edges at ±b, ±(b + w); outputs −R_max < 0 < R_max.
  for (bool engaged : {false, true}) {
    const auto spec = coord::FuzzyCoordinatorSpec(p, engaged);
    EXPECT_NO_THROW(fuzzy::Build<coord::kCoordinatorCapacity>(spec));
  }
  EXPECT_GT(p.r_max, 0);
  EXPECT_GT(p.output_width, 0);
  EXPECT_LT(p.release_ratio, 1);
  // The written coordinator section reads back through the capture schema exactly.
  config::ConfigDocument doc;
  doc.AddText(CoordinatorYaml(p), "coordinator.yaml");
  experiment::ControlSetup setup = experiment::DefaultControlSetup(model::DefaultRigParams());
  config::ReadConfig(doc, setup);
  EXPECT_EQ(setup.coordinator, coord::CoordinatorType::kFuzzy);
  for (int k = 0; k < kNumShapeParams; ++k) {
    EXPECT_EQ(GetShape(setup.coordinator_params, k), GetShape(p, k)) << k;
  }
  EXPECT_EQ(setup.coordinator_params.epsilon, t.result.initial.epsilon);
}

TEST(Tune, FixedParametersStayAtTheirStartValues) {
  TuneSettings settings;
  settings.window = {9.5, 11.0};
  settings.solver.max_iterations = 2;
  const model::RigParams rig = model::DefaultRigParams();
  const experiment::ControlSetup setup = experiment::DefaultControlSetup(rig);
  std::vector<TuneCase> cases;
  cases.emplace_back(experiment::BuiltinExercise("shoulder_sweep"), rig, setup, settings.window);
  const FreeMask free = ParseFreeMask({"r_max"}, {});
  const TuneResult r = Tune(cases, setup.coordinator_params, free, settings);
  for (int k = 0; k < kNumShapeParams; ++k) {
    if (k == ShapeParamIndex("r_max")) continue;
    EXPECT_EQ(GetShape(r.tuned, k), GetShape(r.initial, k))
        << kShapeParamNames[static_cast<std::size_t>(k)];
  }
  EXPECT_LE(r.cost_after, r.cost_before);
}

}  // namespace
}  // namespace fhc::tune
