// Field attributes of the config binder (binder.h explains the binding). This header has
// no YAML or Eigen dependency: a library declares its schema (the Visit functions next to
// its parameter structs, fhc/<lib>/schema.h) with these attributes only, so linking the
// library never pulls in yaml-cpp; only a program that reads or writes YAML links fhc::config.
#pragma once

#include <concepts>
#include <cstddef>
#include <limits>
#include <optional>
#include <string_view>
#include <type_traits>
#include <vector>

namespace fhc::config {

// ---------------------------------------------------------------------------------------
// Field attributes, given in any order after the value: Unit, Range, Size, kOptional, doc.

/// SI unit symbol of a number ("m", "rad", "s", "V", "N·m", "1" for dimensionless).
struct Unit {
  constexpr explicit Unit(std::string_view s) : symbol(s) {}
  std::string_view symbol;
};
/// Closed interval [lo, hi] a number (or every element of a vector) must lie in. Without a
/// Range a number must be finite; an infinite bound admits that infinity.
struct Range {
  constexpr Range(double lo_, double hi_) : lo(lo_), hi(hi_) {}
  double lo;
  double hi;
};
/// Number of elements a variable-length vector or list must have: [min, max].
struct Size {
  constexpr explicit Size(std::size_t n) : min(n), max(n) {}
  constexpr Size(std::size_t min_, std::size_t max_) : min(min_), max(max_) {}
  std::size_t min;
  std::size_t max;
};
/// The key may be absent; the struct's value (its default) is then kept.
struct OptionalKey {};
inline constexpr OptionalKey kOptional{};
/// The number may be NaN (e.g. a summary metric of an empty interval). Parameters may not.
struct AllowNanTag {};
inline constexpr AllowNanTag kAllowNan{};

/// Everything the attributes say about one field.
struct FieldSpec {
  std::string_view unit;
  bool has_range = false;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  std::size_t min_size = 0;
  std::size_t max_size = std::numeric_limits<std::size_t>::max();
  bool optional = false;
  bool allow_nan = false;
  std::string_view doc;
};

namespace detail {
constexpr void Apply(FieldSpec& s, Unit u) { s.unit = u.symbol; }
constexpr void Apply(FieldSpec& s, Range r) {
  s.has_range = true;
  s.lo = r.lo;
  s.hi = r.hi;
}
constexpr void Apply(FieldSpec& s, Size n) {
  s.min_size = n.min;
  s.max_size = n.max;
}
constexpr void Apply(FieldSpec& s, OptionalKey) { s.optional = true; }
constexpr void Apply(FieldSpec& s, AllowNanTag) { s.allow_nan = true; }
constexpr void Apply(FieldSpec& s, std::string_view doc) { s.doc = doc; }
template <class... A>
constexpr FieldSpec MakeSpec(const A&... attrs) {
  FieldSpec spec;
  (Apply(spec, attrs), ...);
  return spec;
}

}  // namespace detail

// ---------------------------------------------------------------------------------------
// Enums: declare the name table once, next to the enum, as an ADL function
//   constexpr auto EnumNames(CoordinatorType) {
//     return std::array{std::pair{std::string_view("none"), CoordinatorType::kNone}, ...};
//   }

template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  { EnumNames(e).begin()->first } -> std::convertible_to<std::string_view>;
};

template <NamedEnum E>
std::string_view EnumName(E value) {
  for (const auto& [name, v] : EnumNames(E{})) {
    if (v == value) return name;
  }
  return {};
}
template <NamedEnum E>
std::optional<E> ParseEnum(std::string_view name) {
  for (const auto& [n, v] : EnumNames(E{})) {
    if (n == name) return v;
  }
  return std::nullopt;
}
template <NamedEnum E>
std::vector<std::string_view> EnumNameList() {
  std::vector<std::string_view> names;
  for (const auto& entry : EnumNames(E{})) names.push_back(entry.first);
  return names;
}

}  // namespace fhc::config
