// The compiled Mamdani engine: what runs every control tick.
//
// Inference (paper §4, Runkler 1997): for rule r with antecedent terms t_r(i),
//   w_r = min_i mu_{i, t_r(i)}(x_i)       (min AND; a don't-care input is skipped),
//   alpha_{o,k} = max_{r: consequent of r on output o is k} w_r      (max aggregation),
// output o is the centre of area of max_k min(alpha_{o,k}, mu_{o,k}) over its range
// (clipping implication), exact for piecewise-linear sets (centroid.h).
//
// Capacities are compile-time (EngineCapacity), so an Engine is a flat value with no heap
// storage in its numeric part and Evaluate is noexcept and allocation-free. The scalar T
// covers the inputs and every membership parameter: Engine<ceres::Jet<double, N>> gives
// derivatives of the outputs with respect to inputs and shapes. Engines are made only by
// Build() (spec.h), which validates; the names are kept for export and diagnostics.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "fhc/fuzzy/centroid.h"
#include "fhc/fuzzy/membership.h"
#include "fhc/fuzzy/scalar.h"

namespace fhc::fuzzy {

/// Compile-time limits of an engine (a structural type, usable as a template argument).
struct EngineCapacity {
  int inputs = 8;
  int outputs = 4;
  int terms = 8;  ///< per variable
  int rules = 64;
};
inline constexpr EngineCapacity kDefaultCapacity{};

enum class Defuzzifier {
  kExactCentroid,    ///< closed-form centre of area (piecewise-linear output terms only)
  kSampledCentroid,  ///< midpoint-rule centroid with a given resolution (fuzzylite's Centroid)
};

template <typename T>
struct EngineSpec;
template <typename T, EngineCapacity C = kDefaultCapacity>
class Engine;
template <EngineCapacity C = kDefaultCapacity, typename T>
Engine<T, C> Build(const EngineSpec<T>& spec);

/// Marks a don't-care antecedent or an output a rule does not set.
inline constexpr std::int8_t kNoTerm = -1;

template <typename T, int kMaxTerms>
struct CompiledVariable {
  T minimum = T(0);
  T maximum = T(1);
  int num_terms = 0;
  std::array<MembershipFunction<T>, kMaxTerms> terms{};
  // Outputs only.
  T default_value = T(0);
  Defuzzifier defuzzifier = Defuzzifier::kExactCentroid;
  int resolution = 1000;
  /// Derived from the terms and range (PlanCentroid) whenever they are set by Build/Cast.
  CentroidPlan<T, kMaxTerms> centroid{};
};

template <EngineCapacity C>
struct CompiledRule {
  std::array<std::int8_t, C.inputs> antecedent{};   ///< term index per input, or kNoTerm
  std::array<std::int8_t, C.outputs> consequent{};  ///< term index per output, or kNoTerm
  // The same, packed for Fire(): indices into the flattened membership table
  // (input * C.terms + term) and (output, term) pairs, without the don't-cares.
  std::int8_t num_antecedents = 0;
  std::int8_t num_consequents = 0;
  std::array<std::uint8_t, C.inputs> membership_index{};
  std::array<std::int8_t, C.outputs> consequent_output{};
  std::array<std::int8_t, C.outputs> consequent_term{};
};

/// Names of an engine, its variables and their terms (same order as the compiled data).
struct EngineLabels {
  std::string engine;
  std::vector<std::string> inputs;
  std::vector<std::string> outputs;
  std::vector<std::vector<std::string>> input_terms;
  std::vector<std::vector<std::string>> output_terms;
};

template <typename T, EngineCapacity C>
class Engine {
 public:
  static_assert(C.inputs > 0 && C.outputs > 0 && C.terms > 0 && C.rules > 0);
  static_assert(C.terms <= 127 && C.inputs <= 127 && C.outputs <= 127,
                "indices are stored as int8");
  static_assert(C.inputs * C.terms <= 255, "membership table indices are stored as uint8");
  static constexpr EngineCapacity kCapacity = C;
  using Variable = CompiledVariable<T, C.terms>;
  using Rule = CompiledRule<C>;
  using Inputs = std::array<T, C.inputs>;
  using Outputs = std::array<T, C.outputs>;
  using TermLevels = std::array<T, C.terms>;
  using ClipLevels = std::array<TermLevels, C.outputs>;

  /// Clip level alpha_{o,k} of every output term (entries past num_terms are 0).
  ClipLevels Fire(const Inputs& x) const noexcept {
    std::array<T, C.inputs * C.terms> mu;
    for (int i = 0; i < num_inputs_; ++i) {
      const Variable& v = inputs_[i];
      for (int t = 0; t < v.num_terms; ++t) mu[i * C.terms + t] = v.terms[t](x[i]);
    }
    ClipLevels clip;
    for (int o = 0; o < num_outputs_; ++o) clip[o].fill(T(0));
    for (int r = 0; r < num_rules_; ++r) {
      const Rule& rule = rules_[r];
      T w = mu[rule.membership_index[0]];
      if (!(T(0) < w)) continue;  // most rules die on their first antecedent
      for (int j = 1; j < rule.num_antecedents; ++j) w = Min(w, mu[rule.membership_index[j]]);
      if (!(T(0) < w)) continue;
      for (int j = 0; j < rule.num_consequents; ++j) {
        T& level = clip[rule.consequent_output[j]][rule.consequent_term[j]];
        level = Max(level, w);
      }
    }
    return clip;
  }

  /// Crisp value of output o for the given clip levels of its terms.
  T Defuzzify(int o, const TermLevels& clip) const noexcept {
    const Variable& v = outputs_[o];
    if (v.defuzzifier == Defuzzifier::kSampledCentroid) {
      return SampledCentroid(v.terms, v.num_terms, clip, v.minimum, v.maximum, v.default_value,
                             v.resolution);
    }
    if (v.centroid.closed_form) {
      return ClosedFormCentroid(v.centroid, v.num_terms, clip, v.default_value);
    }
    return ExactCentroid(v.terms, v.num_terms, clip, v.minimum, v.maximum, v.default_value);
  }

  /// Mamdani inference: inputs x[0..num_inputs) -> outputs [0..num_outputs). Entries past
  /// the counts are ignored / left 0.
  Outputs Evaluate(const Inputs& x) const noexcept {
    const ClipLevels clip = Fire(x);
    Outputs y;
    y.fill(T(0));
    for (int o = 0; o < num_outputs_; ++o) y[o] = Defuzzify(o, clip[o]);
    return y;
  }

  int num_inputs() const noexcept { return num_inputs_; }
  int num_outputs() const noexcept { return num_outputs_; }
  int num_rules() const noexcept { return num_rules_; }
  const Variable& input(int i) const { return inputs_[i]; }
  const Variable& output(int o) const { return outputs_[o]; }
  const Rule& rule(int r) const { return rules_[r]; }
  const EngineLabels& labels() const { return labels_; }

  /// The same engine with every parameter converted to scalar U (e.g. double -> Jet).
  template <typename U>
  Engine<U, C> Cast() const {
    Engine<U, C> out;
    auto cast_variable = [](const Variable& v) {
      CompiledVariable<U, C.terms> w;
      w.minimum = U(v.minimum);
      w.maximum = U(v.maximum);
      w.num_terms = v.num_terms;
      for (int t = 0; t < v.num_terms; ++t) w.terms[t] = v.terms[t].template Cast<U>();
      w.default_value = U(v.default_value);
      w.defuzzifier = v.defuzzifier;
      w.resolution = v.resolution;
      w.centroid = PlanCentroid(w.terms, w.num_terms, w.minimum, w.maximum);
      return w;
    };
    out.num_inputs_ = num_inputs_;
    out.num_outputs_ = num_outputs_;
    out.num_rules_ = num_rules_;
    for (int i = 0; i < num_inputs_; ++i) out.inputs_[i] = cast_variable(inputs_[i]);
    for (int o = 0; o < num_outputs_; ++o) out.outputs_[o] = cast_variable(outputs_[o]);
    out.rules_ = rules_;
    out.labels_ = labels_;
    return out;
  }

 private:
  template <typename U, EngineCapacity D>
  friend class Engine;
  template <EngineCapacity D, typename U>
  friend Engine<U, D> Build(const EngineSpec<U>& spec);

  int num_inputs_ = 0;
  int num_outputs_ = 0;
  int num_rules_ = 0;
  std::array<Variable, C.inputs> inputs_{};
  std::array<Variable, C.outputs> outputs_{};
  std::array<Rule, C.rules> rules_{};
  EngineLabels labels_;
};

}  // namespace fhc::fuzzy
