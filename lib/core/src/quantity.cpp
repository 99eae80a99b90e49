#include "fhc/core/quantity.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "fhc/core/number_format.h"
#include "fhc/core/status.h"
#include "fhc/core/text.h"

namespace fhc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr UnitConversion kUnits[] = {
    {"m", "m", 1.0},
    {"cm", "m", 1.0, 1e2},
    {"mm", "m", 1.0, 1e3},
    {"um", "m", 1.0, 1e6},
    {"rad", "rad", 1.0},
    {"mrad", "rad", 1.0, 1e3},
    {"deg", "rad", kDeg},
    {"s", "s", 1.0},
    {"ms", "s", 1.0, 1e3},
    {"us", "s", 1.0, 1e6},
    {"min", "s", 60.0},
    {"V", "V", 1.0},
    {"mV", "V", 1.0, 1e3},
    {"Hz", "Hz", 1.0},
    {"kHz", "Hz", 1e3},
    {"N·m", "N·m", 1.0},
    {"Nm", "N·m", 1.0},
    {"N*m", "N·m", 1.0},
    {"rad/s", "rad/s", 1.0},
    {"deg/s", "rad/s", kDeg},
    {"rpm", "rad/s", 2.0 * std::numbers::pi / 60.0},
    {"m/s", "m/s", 1.0},
    {"mm/s", "m/s", 1.0, 1e3},
    {"A", "A", 1.0},
    {"mA", "A", 1.0, 1e3},
};
static_assert(kUnits[2].symbol == "mm" && kUnits[2].multiply == 1.0 && kUnits[2].divide == 1e3,
              "mm converts by dividing by 1000, as fhc::MmToM does");

}  // namespace

std::span<const UnitConversion> KnownUnits() { return kUnits; }

const UnitConversion* FindUnit(std::string_view symbol) {
  for (const UnitConversion& u : kUnits) {
    if (u.symbol == symbol) return &u;
  }
  return nullptr;
}

bool Dimensionless(std::string_view unit) { return unit.empty() || unit == "1"; }

std::size_t ParseNumberPrefix(std::string_view text, double& out) {
  std::size_t token_end = 0;
  while (token_end < text.size() && !std::isspace(static_cast<unsigned char>(text[token_end]))) {
    ++token_end;
  }
  const std::string token = ToLowerAscii(text.substr(0, token_end));
  if (token == ".inf" || token == "+.inf" || token == "inf" || token == "+inf") {
    out = std::numeric_limits<double>::infinity();
    return token_end;
  }
  if (token == "-.inf" || token == "-inf") {
    out = -std::numeric_limits<double>::infinity();
    return token_end;
  }
  if (token == ".nan" || token == "nan") {
    out = std::numeric_limits<double>::quiet_NaN();
    return token_end;
  }
  std::size_t start = (!text.empty() && text.front() == '+') ? 1 : 0;
  const char* first = text.data() + start;
  const auto [ptr, ec] = std::from_chars(first, text.data() + text.size(), out);
  if (ec != std::errc() || ptr == first) return 0;
  return static_cast<std::size_t>(ptr - text.data());
}

bool IsBareNumber(std::string_view raw) {
  const std::string_view text = TrimSpace(raw);
  double value = 0;
  const std::size_t used = ParseNumberPrefix(text, value);
  return used != 0 && used == text.size();
}

std::string ParseQuantity(std::string_view raw, std::string_view unit, double& out,
                          std::string_view bare_unit) {
  const std::string_view text = TrimSpace(raw);
  const std::string_view shown = bare_unit.empty() ? unit : bare_unit;
  const std::string unit_note = Dimensionless(unit) ? "" : " [" + std::string(shown) + "]";
  double value = 0;
  const std::size_t used = ParseNumberPrefix(text, value);
  if (used == 0) return "expected a number" + unit_note + ", got '" + std::string(raw) + "'";
  std::string_view suffix = TrimSpace(text.substr(used));
  if (suffix.empty()) {
    if (bare_unit.empty() || bare_unit == unit) {
      out = value;
      return {};
    }
    suffix = bare_unit;
  }
  if (Dimensionless(unit)) {
    return "'" + std::string(raw) + "' has a unit, but this value is a plain number";
  }
  if (suffix == unit) {
    out = value;
    return {};
  }
  if (const UnitConversion* u = FindUnit(suffix)) {
    if (u->si != unit) {
      return "'" + std::string(raw) + "': unit '" + std::string(suffix) + "' does not convert to " +
             std::string(unit);
    }
    out = ToSi(value, *u);
    return {};
  }
  return "'" + std::string(raw) + "': unknown unit '" + std::string(suffix) +
         "' (this value is in " + std::string(shown) + ")";
}

std::optional<std::string> PlausibleSpelling(double bare, std::string_view bare_unit,
                                             std::string_view si_unit, double lo, double hi) {
  if (!std::isfinite(bare)) return std::nullopt;
  for (const UnitConversion& u : kUnits) {
    if (u.si != si_unit || u.symbol == bare_unit) continue;
    const double si = ToSi(bare, u);
    if (si >= lo && si <= hi) return FormatYamlNumber(bare) + " " + std::string(u.symbol);
  }
  return std::nullopt;
}

double ParseQuantityOption(std::string_view text, std::string_view option,
                           const QuantitySpec& spec) {
  const std::string prefix = std::string(option) + ": ";
  const std::string_view shown = spec.bare.empty() ? spec.si : spec.bare;
  double value = 0;
  if (ParseNumberPrefix(TrimSpace(text), value) == 0) {
    throw Error(ExitCode::kUsage, prefix + "'" + std::string(text) + "' is not a number (" +
                                      std::string(shown) + ", or with a unit: 3" +
                                      std::string(shown) + ", 3 " + std::string(shown) + ")");
  }
  const std::string error = ParseQuantity(text, spec.si, value, spec.bare);
  if (!error.empty()) throw Error(ExitCode::kUsage, prefix + error);
  if (!std::isfinite(value)) {
    throw Error(ExitCode::kUsage, prefix + "'" + std::string(text) + "' is not a finite number");
  }
  if (value >= spec.lo && value <= spec.hi) return value;
  const UnitConversion* unit = FindUnit(shown);
  auto in_shown = [&](double si) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.6g", unit ? FromSi(si, *unit) : si);
    return std::string(buf);
  };
  std::string message = prefix + std::string(spec.what) + " = " + in_shown(value) + " " +
                        std::string(shown) + " is outside the plausible range [" +
                        in_shown(spec.lo) + ", " + in_shown(spec.hi) + "] " + std::string(shown);
  if (IsBareNumber(text)) {
    double bare = 0;
    ParseNumberPrefix(TrimSpace(text), bare);
    if (const auto spelled = PlausibleSpelling(bare, shown, spec.si, spec.lo, spec.hi)) {
      message +=
          "; did you mean '" + *spelled + "'? (a bare number is in " + std::string(shown) + ")";
    }
  }
  throw Error(ExitCode::kUsage, message);
}

}  // namespace fhc
