// Membership functions of the fuzzy engine (triangle, trapezoid with optional open shoulders,
// ramp, Gaussian), with the same shapes and edge conventions as fuzzylite 6 so that an
// exported engine evaluates identically there.
//
// Every piecewise-linear shape is stored in one canonical form, the trapezoid (a, b, c, d):
//   mu(x) = 0 for x <= a or x >= d, (x - a)/(b - a) on (a, b), 1 on [b, c], (d - x)/(d - c)
//   on (c, d),
// with a = b = -inf for an open left shoulder and c = d = +inf for an open right shoulder.
// A triangle is (a, b, b, c); a rising ramp (start < end) is (start, end, +inf, +inf), a
// falling one is (-inf, -inf, end, start). One evaluation path then serves all of them, and
// the exact centre of area only has to know trapezoids. The kind is kept for export.
#pragma once

#include <array>
#include <cmath>
#include <string_view>

#include "fhc/fuzzy/scalar.h"

namespace fhc::fuzzy {

enum class MembershipKind { kTriangle, kTrapezoid, kRamp, kGaussian };

/// The name fuzzylite uses for the kind ("Triangle", ...).
std::string_view MembershipKindName(MembershipKind kind);

template <typename T>
struct MembershipFunction {
  MembershipKind kind = MembershipKind::kTriangle;
  /// Canonical parameters: trapezoid vertices (a, b, c, d) for the piecewise-linear kinds,
  /// (mean, sigma, -, -) for the Gaussian.
  std::array<T, 4> p{};
  /// Derived: 1/(b - a) and 1/(d - c) for finite edges (0 for open shoulders), 1/sigma for the
  /// Gaussian, so evaluation multiplies instead of dividing. Set by Make(); Build() re-derives
  /// it, so edit p only on an EngineSpec.
  std::array<T, 2> inverse_width{};

  static MembershipFunction Make(MembershipKind kind, const std::array<T, 4>& p) {
    MembershipFunction mf{kind, p, {T(0), T(0)}};
    if (kind == MembershipKind::kGaussian) {
      mf.inverse_width[0] = T(1) / p[1];
    } else {
      if (-kInfinity < ScalarValue(p[0]) && ScalarValue(p[0]) < ScalarValue(p[1])) {
        mf.inverse_width[0] = T(1) / (p[1] - p[0]);
      }
      if (ScalarValue(p[3]) < kInfinity && ScalarValue(p[2]) < ScalarValue(p[3])) {
        mf.inverse_width[1] = T(1) / (p[3] - p[2]);
      }
    }
    return mf;
  }
  static MembershipFunction Triangle(const T& a, const T& b, const T& c) {
    return Make(MembershipKind::kTriangle, {a, b, b, c});
  }
  static MembershipFunction Trapezoid(const T& a, const T& b, const T& c, const T& d) {
    return Make(MembershipKind::kTrapezoid, {a, b, c, d});
  }
  /// mu = 1 for x <= c, falling to 0 at d (fuzzylite: Trapezoid -inf -inf c d).
  static MembershipFunction LeftShoulder(const T& c, const T& d) {
    return Trapezoid(T(-kInfinity), T(-kInfinity), c, d);
  }
  /// mu = 0 for x <= a, rising to 1 at b and staying there (Trapezoid a b inf inf).
  static MembershipFunction RightShoulder(const T& a, const T& b) {
    return Trapezoid(a, b, T(kInfinity), T(kInfinity));
  }
  /// fuzzylite's Ramp: 0 at `start`, 1 at `end` and beyond; falling when end < start.
  static MembershipFunction Ramp(const T& start, const T& end) {
    if (ScalarValue(start) <= ScalarValue(end)) {
      return Make(MembershipKind::kRamp, {start, end, T(kInfinity), T(kInfinity)});
    }
    return Make(MembershipKind::kRamp, {T(-kInfinity), T(-kInfinity), end, start});
  }
  static MembershipFunction Gaussian(const T& mean, const T& sigma) {
    return Make(MembershipKind::kGaussian, {mean, sigma, T(0), T(0)});
  }

  bool IsPiecewiseLinear() const noexcept { return kind != MembershipKind::kGaussian; }
  bool HasLeftEdge() const noexcept {
    return IsPiecewiseLinear() && -kInfinity < ScalarValue(p[0]);
  }
  bool HasRightEdge() const noexcept {
    return IsPiecewiseLinear() && ScalarValue(p[3]) < kInfinity;
  }

  /// Membership degree in [0, 1]. Branches never evaluate an infinite vertex, so shoulders
  /// produce no NaN and Jet derivatives stay finite.
  T operator()(const T& x) const noexcept {
    if (kind == MembershipKind::kGaussian) {
      using std::exp;
      const T z = (x - p[0]) * inverse_width[0];
      return exp(T(-0.5) * z * z);
    }
    const T& a = p[0];
    const T& b = p[1];
    const T& c = p[2];
    const T& d = p[3];
    if (x <= a || d <= x) return T(0);
    if (x < b) return (x - a) * inverse_width[0];
    if (x <= c) return T(1);
    return (d - x) * inverse_width[1];
  }

  /// The same function with the parameters converted to another scalar type.
  template <typename U>
  MembershipFunction<U> Cast() const {
    return MembershipFunction<U>::Make(kind, {U(p[0]), U(p[1]), U(p[2]), U(p[3])});
  }
};

}  // namespace fhc::fuzzy
