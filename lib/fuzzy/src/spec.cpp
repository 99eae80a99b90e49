#include "fhc/fuzzy/spec.h"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "fhc/core/number_format.h"
#include "fhc/core/status.h"
#include "fhc/fuzzy/membership.h"

namespace fhc::fuzzy {

std::string_view MembershipKindName(MembershipKind kind) {
  switch (kind) {
    case MembershipKind::kTriangle:
      return "Triangle";
    case MembershipKind::kTrapezoid:
      return "Trapezoid";
    case MembershipKind::kRamp:
      return "Ramp";
    case MembershipKind::kGaussian:
      return "Gaussian";
  }
  return "Unknown";
}

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";  // whatever its sign
  if (value == 0) return "0";           // also folds -0
  return FormatShortest(value);
}

namespace internal {

void ThrowSpecError(const std::string& where, const std::string& what) {
  throw Error(ExitCode::kConfig, where + ": " + what);
}

bool IsIdentifier(std::string_view name) {
  if (name.empty()) return false;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    const bool digit = c >= '0' && c <= '9';
    if (!(alpha || (i > 0 && digit))) return false;
  }
  return true;
}

}  // namespace internal

RuleSpec ParseRule(std::string_view text) {
  std::vector<std::string> tokens;
  {
    std::istringstream in{std::string(text)};
    std::string token;
    while (in >> token) tokens.push_back(token);
  }
  const std::string quoted = "rule '" + std::string(text) + "'";
  auto fail = [&](const std::string& what) -> void {
    throw Error(ExitCode::kConfig, quoted + ": " + what);
  };
  // Grammar: if C (and C)* then C (and C)*, with C = variable is term.
  RuleSpec rule;
  std::size_t i = 0;
  if (tokens.empty() || tokens[0] != "if") fail("must start with 'if'");
  ++i;
  bool in_consequent = false;
  while (true) {
    if (i + 3 > tokens.size()) {
      fail(std::string("expected 'variable is term' after '") + tokens[i - 1] + "'");
    }
    const std::string& variable = tokens[i];
    if (tokens[i + 1] != "is")
      fail("expected 'is' after '" + variable + "', got '" + tokens[i + 1] + "'");
    if (tokens[i + 2] == "not" || tokens[i + 2] == "very" || tokens[i + 2] == "somewhat") {
      fail("hedges ('" + tokens[i + 2] + "') are not supported");
    }
    const Clause clause{variable, tokens[i + 2]};
    if (!internal::IsIdentifier(clause.variable) || !internal::IsIdentifier(clause.term)) {
      fail("'" + clause.variable + " is " + clause.term + "' is not 'identifier is identifier'");
    }
    (in_consequent ? rule.consequent : rule.antecedent).push_back(clause);
    i += 3;
    if (i == tokens.size()) break;
    if (tokens[i] == "and") {
      ++i;
      continue;
    }
    if (tokens[i] == "or") fail("'or' is not supported (only min AND)");
    if (tokens[i] == "then" && !in_consequent) {
      in_consequent = true;
      ++i;
      continue;
    }
    fail("unexpected '" + tokens[i] + "'");
  }
  if (!in_consequent) fail("has no 'then'");
  return rule;
}

std::string FormatRule(const RuleSpec& rule) {
  std::string out = "if";
  auto append = [&](const std::vector<Clause>& clauses) {
    for (std::size_t c = 0; c < clauses.size(); ++c) {
      out += (c == 0 ? " " : " and ") + clauses[c].variable + " is " + clauses[c].term;
    }
  };
  append(rule.antecedent);
  out += " then";
  append(rule.consequent);
  return out;
}

}  // namespace fhc::fuzzy
