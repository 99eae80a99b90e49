#include "fhc/fuzzy/export.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "fhc/core/status.h"
#include "fhc/fuzzy/membership.h"
#include "fhc/fuzzy/spec.h"

namespace fhc::fuzzy {
namespace {

void CheckOptions(const ExportOptions& options) {
  if (!(options.unit_scale > 0) || !std::isfinite(options.unit_scale)) {
    throw Error(ExitCode::kConfig, "fuzzy export: unit_scale must be positive and finite, got " +
                                       FormatNumber(options.unit_scale));
  }
  if (options.centroid_resolution < 1) {
    throw Error(ExitCode::kConfig, "fuzzy export: centroid_resolution must be >= 1, got " +
                                       std::to_string(options.centroid_resolution));
  }
  if (options.description.find_first_of("\r\n") != std::string::npos) {
    throw Error(ExitCode::kConfig, "fuzzy export: the description must be one line");
  }
}

// The four vertices of a shoulder or ramp closed at the range of `v` (ExportOptions).
std::array<double, 4> ClosedVertices(const MembershipFunction<double>& mf,
                                     const VariableSpec<double>& v) {
  std::array<double, 4> p = {mf.p[0], mf.p[1], mf.p[2], mf.p[3]};
  const double foot = kShoulderFoot * (v.maximum - v.minimum);
  if (std::isinf(p[0])) {
    p[1] = std::isinf(p[1]) ? v.minimum : std::min(p[1], v.minimum);
    p[0] = p[1] - foot;
  }
  if (std::isinf(p[3])) {
    p[2] = std::isinf(p[2]) ? v.maximum : std::max(p[2], v.maximum);
    p[3] = p[2] + foot;
  }
  if (!(p[0] < p[1] && p[1] <= p[2] && p[2] < p[3]) || !std::isfinite(p[0]) ||
      !std::isfinite(p[3])) {
    throw Error(ExitCode::kConfig, "fuzzy export: variable '" + v.name +
                                       "': a shoulder's inner vertex lies outside the range [" +
                                       FormatNumber(v.minimum) + ", " + FormatNumber(v.maximum) +
                                       "]; it cannot be closed there");
  }
  return p;
}

bool IsOpen(const MembershipFunction<double>& mf) {
  return (mf.kind == MembershipKind::kTrapezoid || mf.kind == MembershipKind::kRamp) &&
         (std::isinf(mf.p[0]) || std::isinf(mf.p[3]));
}

std::string Vertices(const std::array<double, 4>& p, double scale) {
  return FormatNumber(p[0] * scale) + " " + FormatNumber(p[1] * scale) + " " +
         FormatNumber(p[2] * scale) + " " + FormatNumber(p[3] * scale);
}

// The user-facing parameters of a term (fuzzylite order), scaled.
std::string FllParameters(const MembershipFunction<double>& mf, double scale) {
  const auto n = [scale](double v) { return FormatNumber(v * scale); };
  const auto& p = mf.p;
  switch (mf.kind) {
    case MembershipKind::kTriangle:
      return n(p[0]) + " " + n(p[1]) + " " + n(p[3]);
    case MembershipKind::kTrapezoid:
      return n(p[0]) + " " + n(p[1]) + " " + n(p[2]) + " " + n(p[3]);
    case MembershipKind::kRamp:
      // Rising ramps are stored (start, end, inf, inf), falling ones (-inf, -inf, end, start).
      return mf.HasLeftEdge() ? n(p[0]) + " " + n(p[1]) : n(p[3]) + " " + n(p[2]);
    case MembershipKind::kGaussian:
      return n(p[0]) + " " + n(p[1]);
  }
  return "";
}

std::string FisTerm(const MembershipFunction<double>& mf, double scale) {
  const auto n = [scale](double v) { return FormatNumber(v * scale); };
  const auto& p = mf.p;
  switch (mf.kind) {
    case MembershipKind::kTriangle:
      return "'trimf',[" + n(p[0]) + " " + n(p[1]) + " " + n(p[3]) + "]";
    case MembershipKind::kTrapezoid:
    case MembershipKind::kRamp:
      return "'trapmf',[" + n(p[0]) + " " + n(p[1]) + " " + n(p[2]) + " " + n(p[3]) + "]";
    case MembershipKind::kGaussian:
      return "'gaussmf',[" + n(p[1]) + " " + n(p[0]) + "]";  // MATLAB order: [sigma mean]
  }
  return "";
}

int OutputResolution(const VariableSpec<double>& v, const ExportOptions& options) {
  return v.defuzzifier == Defuzzifier::kSampledCentroid ? v.resolution
                                                        : options.centroid_resolution;
}

}  // namespace

std::string ExportFll(const EngineSpec<double>& spec, const ExportOptions& options) {
  CheckOptions(options);
  const double s = options.unit_scale;
  std::string out = "Engine: " + spec.name + "\n";
  auto range = [s](const VariableSpec<double>& v) {
    return "  range: " + FormatNumber(v.minimum * s) + " " + FormatNumber(v.maximum * s) + "\n";
  };
  auto terms = [&](const VariableSpec<double>& v) {
    std::string t;
    for (const auto& term : v.terms) {
      if (options.closed_shoulders && IsOpen(term.mf)) {
        t +=
            "  term: " + term.name + " Trapezoid " + Vertices(ClosedVertices(term.mf, v), s) + "\n";
        continue;
      }
      t += "  term: " + term.name + " " + std::string(MembershipKindName(term.mf.kind)) + " " +
           FllParameters(term.mf, s) + "\n";
    }
    return t;
  };
  if (!options.description.empty()) out += "description: " + options.description + "\n";
  const std::string lock = options.lock_input_range ? "true" : "false";
  for (const auto& v : spec.inputs) {
    out += "InputVariable: " + v.name + "\n  enabled: true\n" + range(v) + "  lock-range: " + lock +
           "\n" + terms(v);
  }
  for (const auto& v : spec.outputs) {
    out += "OutputVariable: " + v.name + "\n  enabled: true\n" + range(v) +
           "  lock-range: false\n  aggregation: Maximum\n  defuzzifier: Centroid " +
           std::to_string(OutputResolution(v, options)) +
           "\n  default: " + FormatNumber(v.default_value * s) + "\n  lock-previous: false\n" +
           terms(v);
  }
  out +=
      "RuleBlock: rules\n  enabled: true\n  conjunction: Minimum\n  disjunction: Maximum\n"
      "  implication: Minimum\n  activation: General\n";
  for (const auto& rule : spec.rules) out += "  rule: " + FormatRule(rule) + "\n";
  return out;
}

std::string ExportFis(const EngineSpec<double>& spec, const ExportOptions& options) {
  CheckOptions(options);
  const double s = options.unit_scale;
  std::string out = options.description.empty() ? "" : "% " + options.description + "\n";
  out += "[System]\nName='" + spec.name +
         "'\nType='mamdani'\nVersion=2.0\nNumInputs=" + std::to_string(spec.inputs.size()) +
         "\nNumOutputs=" + std::to_string(spec.outputs.size()) +
         "\nNumRules=" + std::to_string(spec.rules.size()) +
         "\nAndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\n"
         "DefuzzMethod='centroid'\n";
  auto variable = [&](const char* section, std::size_t index, const VariableSpec<double>& v) {
    std::string t = "\n[" + std::string(section) + std::to_string(index + 1) + "]\nName='" +
                    v.name + "'\nRange=[" + FormatNumber(v.minimum * s) + " " +
                    FormatNumber(v.maximum * s) + "]\nNumMFs=" + std::to_string(v.terms.size()) +
                    "\n";
    for (std::size_t k = 0; k < v.terms.size(); ++k) {
      const auto& mf = v.terms[k].mf;
      t += "MF" + std::to_string(k + 1) + "='" + v.terms[k].name + "':" +
           (options.closed_shoulders && IsOpen(mf)
                ? "'trapmf',[" + Vertices(ClosedVertices(mf, v), s) + "]"
                : FisTerm(mf, s)) +
           "\n";
    }
    return t;
  };
  for (std::size_t i = 0; i < spec.inputs.size(); ++i) out += variable("Input", i, spec.inputs[i]);
  for (std::size_t o = 0; o < spec.outputs.size(); ++o) {
    out += variable("Output", o, spec.outputs[o]);
  }
  // [Rules]: one 1-based term index per input (0 = don't care), a comma, one per output
  // (0 = not set), the weight in parentheses, ": 1" for AND.
  out += "\n[Rules]\n";
  auto index_of = [](const std::vector<VariableSpec<double>>& side, const Clause& clause,
                     std::size_t& variable_index) -> int {
    for (std::size_t v = 0; v < side.size(); ++v) {
      if (side[v].name != clause.variable) continue;
      variable_index = v;
      for (std::size_t t = 0; t < side[v].terms.size(); ++t) {
        if (side[v].terms[t].name == clause.term) return static_cast<int>(t) + 1;
      }
    }
    throw Error(ExitCode::kConfig, "fuzzy export: rule clause '" + clause.variable + " is " +
                                       clause.term + "' does not name a known term");
  };
  for (const auto& rule : spec.rules) {
    std::vector<int> in(spec.inputs.size(), 0);
    std::vector<int> outs(spec.outputs.size(), 0);
    for (const Clause& c : rule.antecedent) {
      std::size_t v = 0;
      const int t = index_of(spec.inputs, c, v);
      in[v] = t;
    }
    for (const Clause& c : rule.consequent) {
      std::size_t v = 0;
      const int t = index_of(spec.outputs, c, v);
      outs[v] = t;
    }
    std::string line;
    for (std::size_t i = 0; i < in.size(); ++i) line += (i ? " " : "") + std::to_string(in[i]);
    line += ",";
    for (int t : outs) line += " " + std::to_string(t);
    out += line + " (1) : 1\n";
  }
  return out;
}

}  // namespace fhc::fuzzy
