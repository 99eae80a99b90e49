// Numbers with units, written the same way in config files and on command lines: "3 mm",
// "3mm", "0.003 m", "250 ms", "30 deg". Inside fhc every value is SI (DESIGN §3); these
// functions convert at the edge. Decimal sub-units divide by an exact power of ten, a
// correctly rounded operation, so "3 mm" is the double nearest 0.003: the same bits as
// "3e-3" and as fhc::MmToM(3) (units.h).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace fhc {

/// One unit a value may be written in: SI value = value · multiply / divide.
struct UnitConversion {
  std::string_view symbol;
  std::string_view si;
  double multiply;
  double divide = 1.0;
};

/// Every unit fhc converts, e.g. {"mm", "m", 1, 1000}.
std::span<const UnitConversion> KnownUnits();
/// The conversion for `symbol` ("mm"), or nullptr.
const UnitConversion* FindUnit(std::string_view symbol);
/// `value` written in `unit` → SI.
constexpr double ToSi(double value, const UnitConversion& unit) {
  return value * unit.multiply / unit.divide;
}
/// SI → `value` written in `unit` (for messages and suggestions).
constexpr double FromSi(double si_amount, const UnitConversion& unit) {
  return si_amount * unit.divide / unit.multiply;
}

/// "" or "1": a plain number.
bool Dimensionless(std::string_view unit);

/// Parse a plain number in YAML or C spelling ("1e-3", "-.inf", ".nan", "inf") at the
/// start of `text`. Returns the number of characters consumed (0: not a number).
std::size_t ParseNumberPrefix(std::string_view text, double& out);

/// "<number>[ ][<unit>]" → the value in `si_unit`, in `out`. A bare number is taken in
/// `bare_unit` (empty: in `si_unit` itself), which must be a unit of `si_unit`. Returns an
/// error message ("" on success) that names the text and the unit expected.
std::string ParseQuantity(std::string_view text, std::string_view si_unit, double& out,
                          std::string_view bare_unit = {});

/// True when `text` (trimmed) is a number without a unit.
bool IsBareNumber(std::string_view text);

/// For a bare number `bare` that is implausible in `bare_unit`: the spelling with another
/// unit of the same SI unit under which it falls in [lo, hi] (SI), e.g. 0.003 with bare
/// unit mm and [5e-5, 0.05] m → "0.003 m". nullopt when no unit makes it plausible.
std::optional<std::string> PlausibleSpelling(double bare, std::string_view bare_unit,
                                             std::string_view si_unit, double lo, double hi);

/// What a command-line quantity is: its SI unit, the unit of a bare number and the
/// plausible range. A value outside it is a unit slip far more often than intent.
struct QuantitySpec {
  std::string_view what;  ///< "the tolerance ε", for messages
  std::string_view si;    ///< "m", "s"
  std::string_view bare;  ///< the unit a bare number is in ("mm"); empty: `si`
  double lo;              ///< plausible range in SI, inclusive
  double hi;
};

/// `text` ("3", "3mm", "0.003 m") → SI value, or Error(kUsage) "OPTION: …": not a number,
/// not finite, a unit of another quantity, or outside [lo, hi] — then naming the range in
/// the bare unit and, for a bare number another unit makes plausible, "did you mean …?".
double ParseQuantityOption(std::string_view text, std::string_view option,
                           const QuantitySpec& spec);

}  // namespace fhc
