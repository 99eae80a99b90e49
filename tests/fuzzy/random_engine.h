// Random, valid fuzzy engines for property tests: 1–3 inputs, 1–2 outputs, 2–4 terms per
// variable of every piecewise-linear kind (and Gaussians on inputs), 3–12 rules with
// don't-cares. Ranges are [0, 1] scaled by `scale` so tests can also run at metre scale.
// Every edge is at least 0.08 of the range wide, which bounds the aggregate's slopes (the
// sampled-centroid error estimates in the tests rely on it).
#pragma once

#include <random>
#include <string>

#include "fhc/fuzzy/membership.h"
#include "fhc/fuzzy/spec.h"

namespace fhc::testing {

inline fuzzy::MembershipFunction<double> RandomTerm(std::mt19937& rng, double scale,
                                                    bool allow_gaussian) {
  using MF = fuzzy::MembershipFunction<double>;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int kind = std::uniform_int_distribution<int>(0, allow_gaussian ? 5 : 4)(rng);
  // Vertices: start anywhere in [-0.1, 0.8], edges 0.08..0.5 wide, tops 0..0.3 wide.
  const double a = -0.1 + 0.9 * u(rng);
  const double rise = 0.08 + 0.42 * u(rng);
  const double top = 0.3 * u(rng);
  const double fall = 0.08 + 0.42 * u(rng);
  const double s = scale;
  switch (kind) {
    case 0:
      return MF::Triangle(a * s, (a + rise) * s, (a + rise + fall) * s);
    case 1:
      return MF::Trapezoid(a * s, (a + rise) * s, (a + rise + top) * s,
                           (a + rise + top + fall) * s);
    case 2:
      return u(rng) < 0.5 ? MF::LeftShoulder(a * s, (a + fall) * s)
                          : MF::RightShoulder(a * s, (a + rise) * s);
    case 3:
      return u(rng) < 0.5 ? MF::Ramp(a * s, (a + rise) * s) : MF::Ramp((a + rise) * s, a * s);
    case 4:
      return MF::Triangle(a * s, (a + rise) * s, (a + 2 * rise) * s);  // symmetric
    default:
      return MF::Gaussian((0.1 + 0.8 * u(rng)) * s, (0.05 + 0.3 * u(rng)) * s);
  }
}

inline fuzzy::EngineSpec<double> RandomEngineSpec(std::mt19937& rng, double scale = 1.0) {
  std::uniform_int_distribution<int> n_inputs(1, 3), n_outputs(1, 2), n_terms(2, 4), n_rules(3, 12);
  fuzzy::EngineBuilder<double> b("random");
  const int ni = n_inputs(rng);
  const int no = n_outputs(rng);
  std::vector<int> input_terms, output_terms;
  for (int i = 0; i < ni; ++i) {
    b.AddInput("x" + std::to_string(i), 0.0, scale);
    input_terms.push_back(n_terms(rng));
    for (int t = 0; t < input_terms.back(); ++t) {
      b.AddTerm("A" + std::to_string(t), RandomTerm(rng, scale, true));
    }
  }
  for (int o = 0; o < no; ++o) {
    b.AddOutput("y" + std::to_string(o), 0.0, scale, 0.5 * scale);
    output_terms.push_back(n_terms(rng));
    for (int t = 0; t < output_terms.back(); ++t) {
      b.AddTerm("B" + std::to_string(t), RandomTerm(rng, scale, false));
    }
  }
  const int nr = n_rules(rng);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int r = 0; r < nr; ++r) {
    fuzzy::RuleSpec rule;
    for (int i = 0; i < ni; ++i) {
      // Input 0 is always used so no rule is empty; others are don't-care one time in three.
      if (i > 0 && u(rng) < 1.0 / 3.0) continue;
      const int t = std::uniform_int_distribution<int>(0, input_terms[i] - 1)(rng);
      rule.antecedent.push_back({"x" + std::to_string(i), "A" + std::to_string(t)});
    }
    for (int o = 0; o < no; ++o) {
      const int t = std::uniform_int_distribution<int>(0, output_terms[o] - 1)(rng);
      rule.consequent.push_back({"y" + std::to_string(o), "B" + std::to_string(t)});
    }
    b.AddRule(rule);
  }
  return b.spec();
}

}  // namespace fhc::testing
