// Scalar helpers shared by the fuzzy engine and its users: the same code runs on double and
// on ceres::Jet (fhc-tune differentiates through the engine), so nothing here may assume a
// built-in floating-point type. Only the value part of a Jet decides branches and messages.
#pragma once

#include <limits>

namespace fhc::fuzzy {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// The real value of a scalar: x itself for arithmetic types, the value part `a` of a
/// ceres::Jet (detected structurally so lib/fuzzy does not depend on Ceres).
template <typename T>
constexpr double ScalarValue(const T& x) noexcept {
  if constexpr (requires { x.a; }) {
    return static_cast<double>(x.a);
  } else {
    return static_cast<double>(x);
  }
}

/// min/max that keep the derivative of the selected argument (std::min is not defined for
/// Jets, fmin would be, but the branch form keeps ties on the first argument).
template <typename T>
constexpr T Min(const T& a, const T& b) noexcept {
  return b < a ? b : a;
}
template <typename T>
constexpr T Max(const T& a, const T& b) noexcept {
  return a < b ? b : a;
}

}  // namespace fhc::fuzzy
