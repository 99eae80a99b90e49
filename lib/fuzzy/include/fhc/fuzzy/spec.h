// The description of a fuzzy engine (names, ranges, terms, rules) and the validating build
// step that compiles it into an Engine. This is the non-real-time side: it allocates,
// parses and throws fhc::Error(kConfig) naming the engine, variable, term or rule at fault
// and the offending value. Evaluation (engine.h) never validates again.
//
// Rules use fuzzylite's FLL grammar: "if eA is P and e1 is Z then R1 is N and R2 is Z".
// An input that a rule does not mention is a don't-care. Only AND (min) is supported — the
// paper's tables need nothing else — and every rule has weight 1.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fhc/core/status.h"
#include "fhc/fuzzy/engine.h"
#include "fhc/fuzzy/membership.h"
#include "fhc/fuzzy/scalar.h"

namespace fhc::fuzzy {

struct Clause {
  std::string variable;
  std::string term;
  bool operator==(const Clause&) const = default;
};

struct RuleSpec {
  std::vector<Clause> antecedent;  ///< AND-ed; inputs not listed are don't-care
  std::vector<Clause> consequent;
  bool operator==(const RuleSpec&) const = default;
};

/// Parse "if V is T [and V is T]... then V is T [and V is T]...". Throws fhc::Error
/// (kConfig) quoting the rule and the token at fault.
RuleSpec ParseRule(std::string_view text);
/// The FLL text of a rule (inverse of ParseRule).
std::string FormatRule(const RuleSpec& rule);
/// Shortest text that reads back to exactly the same double ("inf", "-inf", "nan" for the
/// non-finite values).
std::string FormatNumber(double value);

template <typename T>
struct TermSpec {
  std::string name;
  MembershipFunction<T> mf;
};

template <typename T>
struct VariableSpec {
  std::string name;
  T minimum = T(0);
  T maximum = T(1);
  std::vector<TermSpec<T>> terms;
  // Outputs only.
  T default_value = T(0);  ///< returned when no rule fires (fuzzylite's `default:`)
  Defuzzifier defuzzifier = Defuzzifier::kExactCentroid;
  int resolution = 1000;  ///< cells of the sampled centroid
};

template <typename T>
struct EngineSpec {
  std::string name;
  std::vector<VariableSpec<T>> inputs;
  std::vector<VariableSpec<T>> outputs;
  std::vector<RuleSpec> rules;
};

namespace internal {

// Throws the build error for `where` (e.g. "engine 'coord': input 'eA' term 'Z'").
[[noreturn]] void ThrowSpecError(const std::string& where, const std::string& what);
bool IsIdentifier(std::string_view name);

inline std::string Quote(std::string_view s) { return "'" + std::string(s) + "'"; }

template <typename T>
void ValidateMembership(const MembershipFunction<T>& mf, const std::string& where) {
  const double a = ScalarValue(mf.p[0]);
  const double b = ScalarValue(mf.p[1]);
  const double c = ScalarValue(mf.p[2]);
  const double d = ScalarValue(mf.p[3]);
  const std::string kind(MembershipKindName(mf.kind));
  if (std::isnan(a) || std::isnan(b) || std::isnan(c) || std::isnan(d)) {
    ThrowSpecError(where, kind + " has a NaN parameter");
  }
  if (mf.kind == MembershipKind::kGaussian) {
    if (!std::isfinite(a))
      ThrowSpecError(where, "Gaussian mean must be finite, got " + FormatNumber(a));
    if (!(b > 0) || !std::isfinite(b)) {
      ThrowSpecError(
          where, "Gaussian sigma must be positive and finite (zero width), got " + FormatNumber(b));
    }
    return;
  }
  const std::string vertices = "(" + FormatNumber(a) + ", " + FormatNumber(b) + ", " +
                               FormatNumber(c) + ", " + FormatNumber(d) + ")";
  if (!(a <= b && b <= c && c <= d)) {
    ThrowSpecError(where, kind + " vertices are not ordered a <= b <= c <= d: " + vertices);
  }
  // Shoulders are a = b = -inf or c = d = +inf; a half-open edge has no meaning.
  if (std::isinf(a) != std::isinf(b) || (std::isinf(a) && a > 0)) {
    ThrowSpecError(
        where, kind + " left edge must be finite or an open shoulder a = b = -inf: " + vertices);
  }
  if (std::isinf(c) != std::isinf(d) || (std::isinf(d) && d < 0)) {
    ThrowSpecError(
        where, kind + " right edge must be finite or an open shoulder c = d = +inf: " + vertices);
  }
  // A vertical edge would make the aggregate discontinuous (and the exact centroid's
  // piecewise-linear pieces ill-defined), so every finite edge needs a positive width.
  if (std::isfinite(a) && !(a < b)) {
    ThrowSpecError(where, kind + " rising edge has zero width (a == b): " + vertices);
  }
  if (std::isfinite(d) && !(c < d)) {
    ThrowSpecError(where, kind + " falling edge has zero width (c == d): " + vertices);
  }
}

template <typename T>
void ValidateVariable(const VariableSpec<T>& v, const std::string& where, int max_terms,
                      bool is_output) {
  const double lo = ScalarValue(v.minimum);
  const double hi = ScalarValue(v.maximum);
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    ThrowSpecError(where, "range must be finite with minimum < maximum, got [" + FormatNumber(lo) +
                              ", " + FormatNumber(hi) + "]");
  }
  if (v.terms.empty()) ThrowSpecError(where, "has no terms");
  if (static_cast<int>(v.terms.size()) > max_terms) {
    ThrowSpecError(where, "has " + std::to_string(v.terms.size()) +
                              " terms, more than the engine capacity " + std::to_string(max_terms));
  }
  for (std::size_t t = 0; t < v.terms.size(); ++t) {
    const std::string term_where = where + " term " + Quote(v.terms[t].name);
    if (!IsIdentifier(v.terms[t].name)) ThrowSpecError(term_where, "name is not an identifier");
    for (std::size_t u = 0; u < t; ++u) {
      if (v.terms[u].name == v.terms[t].name) ThrowSpecError(term_where, "is defined twice");
    }
    ValidateMembership(v.terms[t].mf, term_where);
    if (is_output && v.defuzzifier == Defuzzifier::kExactCentroid &&
        !v.terms[t].mf.IsPiecewiseLinear()) {
      ThrowSpecError(term_where,
                     "is Gaussian: the exact centroid needs piecewise-linear output terms "
                     "(use the sampled centroid)");
    }
  }
  if (is_output) {
    if (!std::isfinite(ScalarValue(v.default_value))) {
      ThrowSpecError(
          where, "default value must be finite, got " + FormatNumber(ScalarValue(v.default_value)));
    }
    if (v.defuzzifier == Defuzzifier::kSampledCentroid && v.resolution < 1) {
      ThrowSpecError(
          where, "sampled centroid resolution must be >= 1, got " + std::to_string(v.resolution));
    }
  }
}

template <typename T, int kMaxTerms>
CompiledVariable<T, kMaxTerms> CompileVariable(const VariableSpec<T>& v) {
  CompiledVariable<T, kMaxTerms> out;
  out.minimum = v.minimum;
  out.maximum = v.maximum;
  out.num_terms = static_cast<int>(v.terms.size());
  for (std::size_t t = 0; t < v.terms.size(); ++t) {
    out.terms[t] = MembershipFunction<T>::Make(v.terms[t].mf.kind, v.terms[t].mf.p);
  }
  out.default_value = v.default_value;
  out.defuzzifier = v.defuzzifier;
  out.resolution = v.resolution;
  out.centroid = PlanCentroid(out.terms, out.num_terms, out.minimum, out.maximum);
  return out;
}

inline void CheckCount(const std::string& engine_where, std::size_t n, int capacity,
                       const char* what) {
  if (n == 0) ThrowSpecError(engine_where, std::string("has no ") + what);
  if (static_cast<int>(n) > capacity) {
    ThrowSpecError(engine_where, "has " + std::to_string(n) + " " + what +
                                     ", more than the capacity " + std::to_string(capacity));
  }
}

// The engine's name, its counts against the capacity, and every variable (unique names
// across inputs and outputs).
template <EngineCapacity C, typename T>
void ValidateEngineSpec(const EngineSpec<T>& spec, const std::string& engine_where) {
  if (!IsIdentifier(spec.name)) ThrowSpecError(engine_where, "name is not an identifier");
  CheckCount(engine_where, spec.inputs.size(), C.inputs, "inputs");
  CheckCount(engine_where, spec.outputs.size(), C.outputs, "outputs");
  CheckCount(engine_where, spec.rules.size(), C.rules, "rules");

  std::vector<std::string> seen;
  auto check_variable = [&](const VariableSpec<T>& v, bool is_output) {
    const std::string where = engine_where + (is_output ? " output " : " input ") + Quote(v.name);
    if (!IsIdentifier(v.name)) ThrowSpecError(where, "name is not an identifier");
    if (std::find(seen.begin(), seen.end(), v.name) != seen.end()) {
      ThrowSpecError(where, "is defined twice");
    }
    seen.push_back(v.name);
    ValidateVariable(v, where, C.terms, is_output);
  };
  for (const auto& v : spec.inputs) check_variable(v, false);
  for (const auto& v : spec.outputs) check_variable(v, true);
}

template <typename T>
EngineLabels MakeLabels(const EngineSpec<T>& spec) {
  EngineLabels labels;
  labels.engine = spec.name;
  for (const auto& v : spec.inputs) {
    labels.inputs.push_back(v.name);
    labels.input_terms.emplace_back();
    for (const auto& t : v.terms) labels.input_terms.back().push_back(t.name);
  }
  for (const auto& v : spec.outputs) {
    labels.outputs.push_back(v.name);
    labels.output_terms.emplace_back();
    for (const auto& t : v.terms) labels.output_terms.back().push_back(t.name);
  }
  return labels;
}

// Resolve a clause to (variable index, term index) on its side: slots[variable] = term.
template <typename T, std::size_t N>
void ResolveClause(const std::vector<VariableSpec<T>>& side, const Clause& clause,
                   const std::string& where, const char* side_name,
                   std::array<std::int8_t, N>* slots) {
  for (std::size_t v = 0; v < side.size(); ++v) {
    if (side[v].name != clause.variable) continue;
    for (std::size_t t = 0; t < side[v].terms.size(); ++t) {
      if (side[v].terms[t].name != clause.term) continue;
      if ((*slots)[v] != kNoTerm) {
        ThrowSpecError(where, "mentions " + Quote(clause.variable) + " twice");
      }
      (*slots)[v] = static_cast<std::int8_t>(t);
      return;
    }
    ThrowSpecError(where, "unknown term " + Quote(clause.term) + " of " + side_name + " " +
                              Quote(clause.variable));
  }
  ThrowSpecError(where,
                 std::string("unknown ") + side_name + " variable " + Quote(clause.variable));
}

// Rule r resolved against the variables, then packed for Fire() without the don't-cares.
template <EngineCapacity C, typename T>
CompiledRule<C> CompileRule(const EngineSpec<T>& spec, std::size_t r,
                            const std::string& engine_where) {
  const RuleSpec& rule = spec.rules[r];
  const std::string where =
      engine_where + " rule " + std::to_string(r + 1) + " (" + FormatRule(rule) + ")";
  if (rule.antecedent.empty()) ThrowSpecError(where, "has no antecedent");
  if (rule.consequent.empty()) ThrowSpecError(where, "has no consequent");
  CompiledRule<C> compiled{};
  compiled.antecedent.fill(kNoTerm);
  compiled.consequent.fill(kNoTerm);
  for (const Clause& c : rule.antecedent) {
    ResolveClause(spec.inputs, c, where, "input", &compiled.antecedent);
  }
  for (const Clause& c : rule.consequent) {
    ResolveClause(spec.outputs, c, where, "output", &compiled.consequent);
  }
  const int num_inputs = static_cast<int>(spec.inputs.size());
  const int num_outputs = static_cast<int>(spec.outputs.size());
  for (int i = 0; i < num_inputs; ++i) {
    if (compiled.antecedent[i] == kNoTerm) continue;
    compiled.membership_index[compiled.num_antecedents++] =
        static_cast<std::uint8_t>(i * C.terms + compiled.antecedent[i]);
  }
  for (int o = 0; o < num_outputs; ++o) {
    if (compiled.consequent[o] == kNoTerm) continue;
    compiled.consequent_output[compiled.num_consequents] = static_cast<std::int8_t>(o);
    compiled.consequent_term[compiled.num_consequents++] = compiled.consequent[o];
  }
  return compiled;
}

}  // namespace internal

/// Validate `spec` and compile it. Throws fhc::Error(kConfig) on the first problem found.
template <EngineCapacity C, typename T>
Engine<T, C> Build(const EngineSpec<T>& spec) {
  const std::string engine_where = "fuzzy engine " + internal::Quote(spec.name);
  internal::ValidateEngineSpec<C>(spec, engine_where);

  Engine<T, C> engine;
  engine.num_inputs_ = static_cast<int>(spec.inputs.size());
  engine.num_outputs_ = static_cast<int>(spec.outputs.size());
  engine.num_rules_ = static_cast<int>(spec.rules.size());
  for (std::size_t i = 0; i < spec.inputs.size(); ++i) {
    engine.inputs_[i] = internal::CompileVariable<T, C.terms>(spec.inputs[i]);
  }
  for (std::size_t o = 0; o < spec.outputs.size(); ++o) {
    engine.outputs_[o] = internal::CompileVariable<T, C.terms>(spec.outputs[o]);
  }
  engine.labels_ = internal::MakeLabels(spec);
  for (std::size_t r = 0; r < spec.rules.size(); ++r) {
    engine.rules_[r] = internal::CompileRule<C>(spec, r, engine_where);
  }
  return engine;
}

/// Fluent construction of an EngineSpec; terms attach to the variable added last.
template <typename T = double>
class EngineBuilder {
 public:
  explicit EngineBuilder(std::string name) { spec_.name = std::move(name); }

  EngineBuilder& AddInput(std::string name, const T& minimum, const T& maximum) {
    spec_.inputs.push_back(
        {std::move(name), minimum, maximum, {}, T(0), Defuzzifier::kExactCentroid, 1000});
    last_is_output_ = false;
    return *this;
  }
  EngineBuilder& AddOutput(std::string name, const T& minimum, const T& maximum,
                           const T& default_value = T(0),
                           Defuzzifier defuzzifier = Defuzzifier::kExactCentroid,
                           int resolution = 1000) {
    spec_.outputs.push_back(
        {std::move(name), minimum, maximum, {}, default_value, defuzzifier, resolution});
    last_is_output_ = true;
    return *this;
  }
  EngineBuilder& AddTerm(std::string name, const MembershipFunction<T>& mf) {
    auto& side = last_is_output_ ? spec_.outputs : spec_.inputs;
    if (side.empty()) {
      internal::ThrowSpecError("fuzzy engine " + internal::Quote(spec_.name),
                               "term " + internal::Quote(name) + " added before any variable");
    }
    side.back().terms.push_back({std::move(name), mf});
    return *this;
  }
  EngineBuilder& AddRule(std::string_view text) { return AddRule(ParseRule(text)); }
  EngineBuilder& AddRule(RuleSpec rule) {
    spec_.rules.push_back(std::move(rule));
    return *this;
  }

  const EngineSpec<T>& spec() const { return spec_; }
  EngineSpec<T>& mutable_spec() { return spec_; }

  template <EngineCapacity C = kDefaultCapacity>
  Engine<T, C> Build() const {
    return fuzzy::Build<C>(spec_);
  }

 private:
  EngineSpec<T> spec_;
  bool last_is_output_ = false;
};

/// The description of a compiled engine, with values converted to double (for export).
template <typename T, EngineCapacity C>
EngineSpec<double> Describe(const Engine<T, C>& engine) {
  const EngineLabels& labels = engine.labels();
  EngineSpec<double> spec;
  spec.name = labels.engine;
  auto describe_variable = [](const auto& v, const std::string& name,
                              const std::vector<std::string>& term_names) {
    VariableSpec<double> out;
    out.name = name;
    out.minimum = ScalarValue(v.minimum);
    out.maximum = ScalarValue(v.maximum);
    for (int t = 0; t < v.num_terms; ++t) {
      std::array<double, 4> p{};
      for (int k = 0; k < 4; ++k) p[k] = ScalarValue(v.terms[t].p[k]);
      out.terms.push_back({term_names[t], MembershipFunction<double>::Make(v.terms[t].kind, p)});
    }
    out.default_value = ScalarValue(v.default_value);
    out.defuzzifier = v.defuzzifier;
    out.resolution = v.resolution;
    return out;
  };
  for (int i = 0; i < engine.num_inputs(); ++i) {
    spec.inputs.push_back(
        describe_variable(engine.input(i), labels.inputs[i], labels.input_terms[i]));
  }
  for (int o = 0; o < engine.num_outputs(); ++o) {
    spec.outputs.push_back(
        describe_variable(engine.output(o), labels.outputs[o], labels.output_terms[o]));
  }
  for (int r = 0; r < engine.num_rules(); ++r) {
    const auto& rule = engine.rule(r);
    RuleSpec out;
    for (int i = 0; i < engine.num_inputs(); ++i) {
      if (rule.antecedent[i] != kNoTerm) {
        out.antecedent.push_back({labels.inputs[i], labels.input_terms[i][rule.antecedent[i]]});
      }
    }
    for (int o = 0; o < engine.num_outputs(); ++o) {
      if (rule.consequent[o] != kNoTerm) {
        out.consequent.push_back({labels.outputs[o], labels.output_terms[o][rule.consequent[o]]});
      }
    }
    spec.rules.push_back(std::move(out));
  }
  return spec;
}

}  // namespace fhc::fuzzy
