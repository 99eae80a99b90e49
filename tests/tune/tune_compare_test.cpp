// Tuning that converges: Levenberg–Marquardt (with its compass polish) against the
// derivative-free compass search, on the same rollouts (same cases: seed, warm-up, window), and
// both tuned shapes on held-out exercises and on the shared claim-run variants (ε 2/4 mm, load
// −2 / 3.5 N·m, other noise seeds; tests/rig/claim_runs.h).
//
// Default (≈ 1 min on 2 cores): tuned on elbow_flexion scored 0–12 s (through the 10 s load
// change); held out: shoulder_sweep, combined_reach and the ten variants, all 0–12 s.
// FHC_TUNE_COMPARE_FULL=1 (bench/tune_methods.sh): the shipped tune — elbow_flexion +
// shoulder_sweep, whole exercises — held out combined_reach and the variants, whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../rig/claim_runs.h"
#include "fhc/tune/tuner.h"

namespace fhc::tune {
namespace {

using rig::testing::ClaimCase;
using rig::testing::ExerciseRun;

bool Full() {
  const char* v = std::getenv("FHC_TUNE_COMPARE_FULL");
  return v != nullptr && std::string(v) == "1";
}

struct Compared {
  TuneSettings settings;
  std::vector<TuneCase> training;
  TuneResult lm;
  TuneResult compass;
};

TuneCase CaseOf(const ClaimCase& c, const ScoreWindow& window) {
  const ExerciseRun run(c);
  return TuneCase(c.name, "claim run '" + c.name + "'", run.exercise, run.rig, run.setup, window,
                  {}, 0.0);
}

const Compared& Tuned() {
  static const Compared t = [] {
    Compared out;
    out.settings.window = Full() ? ScoreWindow{0.0, 0.0} : ScoreWindow{0.0, 12.0};
    std::vector<std::string> names = {"elbow_flexion"};
    if (Full()) names.push_back("shoulder_sweep");
    for (const std::string& n : names) out.training.push_back(CaseOf({n, n}, out.settings.window));
    const coord::CoordinatorParams<double> start =
        ExerciseRun(ClaimCase{"elbow_flexion", "elbow_flexion"}).setup.coordinator_params;
    TuneSettings lm = out.settings, compass = out.settings;
    lm.solver.method = TuneMethod::kLm;
    compass.solver.method = TuneMethod::kCompass;
    out.lm = Tune(out.training, start, kAllFree, lm);
    out.compass = Tune(out.training, start, kAllFree, compass);
    for (const TuneResult* r : {&out.lm, &out.compass}) {
      std::printf("%s", FormatReport(*r, nullptr, out.settings).c_str());
    }
    return out;
  }();
  return t;
}

double J(const ObjectiveTerms& t, const TuneWeights& w) { return WeightedCost(t, w) * 1e6; }

// Both methods end at a KKT point of the fd-step stencil and lower J.
void CheckConverged(const Compared& t) {
  for (const TuneResult* r : {&t.lm, &t.compass}) {
    SCOPED_TRACE(MethodName(r->method) + ": " + r->verdict);
    EXPECT_TRUE(r->converged);
    EXPECT_TRUE(r->diagnosis.kkt);
    EXPECT_EQ(r->verdict.rfind("converged", 0), 0u);
    // A real improvement (5 %), not rounding.
    EXPECT_LT(r->cost_after, 0.95 * r->cost_before);
    EXPECT_EQ(r->diagnosis.params.size(), static_cast<std::size_t>(kNumShapeParams));
  }
  std::printf(
      "\n| method | training J start → tuned [mm²·s] | rollouts | wall [s] | verdict |\n"
      "|---|---|---|---|---|\n");
  for (const TuneResult* r : {&t.lm, &t.compass}) {
    std::printf("| %s | %.4f → %.4f | %ld | %.1f | %s |\n", MethodName(r->method).c_str(),
                r->cost_before * 1e6, r->cost_after * 1e6, r->rollouts, r->wall_seconds,
                r->verdict.c_str());
  }
}

// The diagnosis' numbers are what the rollouts give: re-run every diagnosed neighbour through
// TuneCase::Rollout directly (not the cost function's batch) and get the same J bit for bit;
// a parameter said to bind really has a lower J past its bound, one said to rest or be
// stationary has no lower neighbour inside the box.
void CheckDiagnosis(const Compared& t) {
  for (const TuneResult* r : {&t.lm, &t.compass}) {
    SCOPED_TRACE(MethodName(r->method));
    const ConvergenceDiagnosis& d = r->diagnosis;
    const double eps = r->tuned.epsilon;
    for (const ParameterDiagnosis& p : d.params) {
      const std::string name(kShapeParamNames[static_cast<std::size_t>(p.index)]);
      SCOPED_TRACE(name + " " + p.status);
      const double lo = t.settings.bounds.range[static_cast<std::size_t>(p.index)][0];
      const double hi = t.settings.bounds.range[static_cast<std::size_t>(p.index)][1];
      double into = 0, past = 0;
      if (p.side == 0) {
        into = std::max(p.value - d.step, lo);
        past = std::min(p.value + d.step, hi);
      } else {
        into = p.value - p.side * d.step;
        past = p.value + p.side * d.step;
        // "On a bound" is within 1e-6 of the box's width (Ceres' projection may leave the
        // last bit).
        EXPECT_NEAR(p.value, p.side < 0 ? lo : hi, 1e-6 * (hi - lo));
      }
      auto cost_at = [&](double x) {
        coord::CoordinatorParams<double> q = r->tuned;
        SetShape(q, p.index, x * Scale(p.index, eps));
        double j = 0;
        for (const TuneCase& c : t.training) j += WeightedCost(c.Rollout(q), t.settings.weights);
        return j;
      };
      EXPECT_EQ(cost_at(into), p.cost_into);
      EXPECT_EQ(cost_at(past), p.cost_past);
      const double lower_than = d.cost * (1.0 - d.tolerance);
      EXPECT_GE(p.cost_into, lower_than);  // KKT: nothing lower into the box
      if (p.status == "binds") {
        EXPECT_LT(p.cost_past, lower_than);
        EXPECT_FALSE(p.why.empty());
      }
      if (p.status == "rests" || p.status == "stationary") {
        EXPECT_GE(p.cost_past, lower_than);
      }
    }
  }
}

// The comparison table: J and max |e_A| at the start, LM-tuned and compass-tuned, on the
// held-out exercises and every claim-run variant (ε changed keeps the shapes' other values,
// as fhc-tune's ε sweep does).
void PrintHeldOutTable(const Compared& t) {
  const TuneWeights& w = t.settings.weights;
  std::vector<ClaimCase> held;
  if (!Full()) held.push_back({"shoulder_sweep", "shoulder_sweep"});
  held.push_back({"combined_reach", "combined_reach"});
  for (const ClaimCase& c : rig::testing::VariantClaimCases()) held.push_back(c);
  std::printf(
      "\nCoordinator: fuzzy; start = the shipped shape (configs/control.yaml), LM and "
      "compass = tuned on %s, scored %s, ε = 3 mm; each run at its own ε (the shapes' "
      "other values kept). Plant: the simulated truth of the default rig, sensor-noise "
      "seed 1 unless the run says otherwise; load change at 10 s. J in mm²·s.\n",
      Full() ? "elbow_flexion + shoulder_sweep" : "elbow_flexion",
      Full() ? "whole exercises" : "0–12 s");
  std::printf(
      "\n| held out | J start | J LM | J compass | max abs e_A start [mm] | LM | compass |\n"
      "|---|---|---|---|---|---|---|\n");
  int lm_lower = 0, compass_lower = 0;
  bool first = true;
  for (const ClaimCase& c : held) {
    std::vector<TuneCase> one;
    one.push_back(CaseOf(c, t.settings.window));
    std::vector<coord::CoordinatorParams<double>> shapes = {t.lm.initial, t.lm.tuned,
                                                            t.compass.tuned};
    for (auto& s : shapes) s.epsilon = c.epsilon;
    const auto terms = EvaluateParallel(one, shapes, t.settings.solver.threads);
    const ObjectiveTerms &a = terms[0][0], &b = terms[1][0], &d = terms[2][0];
    bool trained = false;
    for (const TuneCase& tc : t.training) trained = trained || c.exercise == tc.name();
    std::printf("| %s%s | %.4f | %.4f | %.4f | %.3f | %.3f | %.3f |\n", c.name.c_str(),
                trained ? " (variant of a training exercise)" : "", J(a, w), J(b, w), J(d, w),
                a.max_e_a * 1e3, b.max_e_a * 1e3, d.max_e_a * 1e3);
    lm_lower += J(b, w) < J(a, w);
    compass_lower += J(d, w) < J(a, w);
    if (first) {
      // The first held-out exercise (of the shipped ones) must improve with either method.
      EXPECT_LT(J(b, w), J(a, w)) << c.name;
      EXPECT_LT(J(d, w), J(a, w)) << c.name;
      first = false;
    }
  }
  std::printf("\nJ lower than the start's on %d (LM) and %d (compass) of %zu held-out runs\n",
              lm_lower, compass_lower, held.size());
}

// One test, one tune per method: ctest runs every TEST in its own process, so a second TEST
// would tune again.
TEST(TuneCompare, LmAndCompassConvergeAndAreComparedOnHeldOutRunsAndVariants) {
  const Compared& t = Tuned();
  CheckConverged(t);
  CheckDiagnosis(t);
  PrintHeldOutTable(t);
}

// A box short of the safety limit binds and the diagnosis says to widen it: R_max in [0.1ε,
// 0.5ε] (the shipped tune puts it at 3ε, where it rests), tuned alone on 0–12 s.
TEST(TuneCompare, ABoxShortOfTheSafetyLimitBindsAndSaysToWidenIt) {
  TuneSettings settings;
  settings.window = {0.0, 12.0};
  const int k = ShapeParamIndex("r_max");
  settings.bounds.range[static_cast<std::size_t>(k)] = {0.1, 0.5};
  std::vector<TuneCase> cases;
  cases.push_back(CaseOf({"elbow_flexion", "elbow_flexion"}, settings.window));
  coord::CoordinatorParams<double> start =
      ExerciseRun(ClaimCase{"elbow_flexion", "elbow_flexion"}).setup.coordinator_params;
  start.r_max = 0.3 * start.epsilon;
  FreeMask free{};
  free[static_cast<std::size_t>(k)] = true;
  const TuneResult r = Tune(cases, start, free, settings);
  std::printf("%s", FormatReport(r, nullptr, settings).c_str());
  ASSERT_EQ(r.diagnosis.params.size(), 1u);
  const ParameterDiagnosis& p = r.diagnosis.params[0];
  EXPECT_EQ(p.side, 1);
  EXPECT_EQ(p.status, "binds");
  EXPECT_LT(p.cost_past, r.cost_after);
  EXPECT_NE(p.why.find("a chosen box short of the limit"), std::string::npos) << p.why;
  EXPECT_NE(p.why.find("widen bounds.r_max"), std::string::npos) << p.why;
  EXPECT_TRUE(r.converged) << r.verdict;
  EXPECT_EQ(r.verdict.rfind("converged at the bounds (KKT): binds r_max", 0), 0u) << r.verdict;
}

}  // namespace
}  // namespace fhc::tune
