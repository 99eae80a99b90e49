// Small scalar helpers used by real-time code. Templated so the same functions work for
// double and ceres::Jet (comparisons on a Jet compare its value part).
#pragma once

namespace fhc {

/// Clamp x to [lo, hi]. Requires lo <= hi.
template <typename T>
constexpr T Saturate(const T& x, const T& lo, const T& hi) noexcept {
  if (x < lo) return lo;
  if (hi < x) return hi;
  return x;
}

/// Symmetric saturation to [-limit, limit], limit >= 0.
template <typename T>
constexpr T Saturate(const T& x, const T& limit) noexcept {
  return Saturate(x, T(-limit), limit);
}

/// Three-valued sign with a dead band: +1 if x > band, -1 if x < -band, else 0.
/// This is the "+ve / zero / -ve" classification of paper Table 1 (band = δ).
template <typename T>
constexpr int SignWithDeadband(const T& x, const T& band) noexcept {
  if (band < x) return 1;
  if (x < -band) return -1;
  return 0;
}

/// Plain sign: +1, -1 or 0.
template <typename T>
constexpr int Sign(const T& x) noexcept {
  return SignWithDeadband(x, T(0));
}

}  // namespace fhc
