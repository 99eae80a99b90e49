// Text form of numbers in every file fhc writes (samples.csv, session.yaml, configs).
//
// Doubles are written in the shortest form that reads back to the same bits
// (std::to_chars without precision), so a session read back equals the run that wrote it.
// Non-finite values: "inf", "-inf", "nan", "-nan" in CSV (std::from_chars reads them back);
// ".inf", "-.inf", ".nan" in YAML (the YAML 1.2 core schema spellings). Quiet NaNs keep their
// sign; NaN payloads are not preserved (no fhc record carries one).
#pragma once

#include <charconv>
#include <cstdint>
#include <string>

namespace fhc {

/// Longest text AppendShortest can produce ("-2.2250738585072014e-308" is 24 chars).
inline constexpr int kMaxNumberChars = 32;

/// Write `value` at `first` in shortest round-trip form; returns one past the last char.
/// Requires last - first >= kMaxNumberChars. Real-time safe: no allocation.
inline char* AppendShortest(char* first, char* last, double value) noexcept {
  return std::to_chars(first, last, value).ptr;
}
inline char* AppendInteger(char* first, char* last, std::int64_t value) noexcept {
  return std::to_chars(first, last, value).ptr;
}

/// Shortest round-trip text of `value` (CSV spelling of non-finite values: "inf", "nan").
inline std::string FormatShortest(double value) {
  char buf[kMaxNumberChars];
  return std::string(buf, AppendShortest(buf, buf + sizeof buf, value));
}

/// Shortest round-trip text of `value` as a YAML scalar (".inf", "-.inf", ".nan" for
/// non-finite values).
std::string FormatYamlNumber(double value);

}  // namespace fhc
