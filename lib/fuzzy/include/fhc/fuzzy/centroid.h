// Centre-of-area defuzzification of a Mamdani output: the aggregate
//   mu(x) = max_k min(alpha_k, mu_k(x)),  x in [minimum, maximum]
// (clipping implication, max aggregation, alpha_k = clip level of term k) and its centroid
//   y = ∫ x mu(x) dx / ∫ mu(x) dx
// over the output variable's range, as fuzzylite does.
//
// ExactCentroid integrates the piecewise-linear aggregate in closed form. Between two
// consecutive breakpoints — the range ends, the vertices of every fired term, and the points
// where a term's edge crosses its clip level — each clipped term is linear, so the aggregate
// there is the upper envelope of straight lines; splitting further at the pairwise crossings of
// those lines leaves pieces on which the aggregate is one straight line, integrated exactly:
//   ∫ mu dx   = h (f0 + f1) / 2,   ∫ u mu du = h (u0 (2 f0 + f1) + u1 (f0 + 2 f1)) / 6,
// with h = x1 - x0 and u = x - (minimum + maximum)/2 (centred to avoid cancellation).
// Everything is templated on the scalar so ceres::Jet carries d y / d(parameters) through
// the breakpoints. No allocation: all workspaces are fixed-size arrays on the stack.
//
// When nothing fires (every alpha_k = 0) or the fired sets have no area inside the range,
// the centroid is undefined and `default_value` is returned (fuzzylite's `default:`).
#pragma once

#include <array>
#include <type_traits>

#include "fhc/fuzzy/membership.h"
#include "fhc/fuzzy/scalar.h"

namespace fhc::fuzzy {
namespace internal {

// Insertion sort: the arrays hold a few tens of breakpoints, and std::sort's introsort
// machinery costs more than it saves at that size.
template <typename T, std::size_t N>
void SortPrefix(std::array<T, N>& values, int n) noexcept {
  for (int i = 1; i < n; ++i) {
    T v = values[i];
    int j = i - 1;
    while (j >= 0 && v < values[j]) {
      values[j + 1] = values[j];
      --j;
    }
    values[j + 1] = v;
  }
}

template <typename T>
struct AreaMoment {
  T area = T(0);
  T moment = T(0);  // about the range centre

  // One straight piece of the aggregate from (x0, f0) to (x1, f1); u = x - centre.
  void AddPiece(const T& u0, const T& f0, const T& u1, const T& f1) noexcept {
    const T h = u1 - u0;
    area += h * (f0 + f1) * T(0.5);
    moment += h * (u0 * (T(2) * f0 + f1) + u1 * (f0 + T(2) * f1)) * T(1.0 / 6.0);
  }
};

}  // namespace internal

/// Exact centroid of the clipped, max-aggregated piecewise-linear terms[0..num_terms) with
/// clip levels `clip`, over [minimum, maximum]. Precondition (checked by the engine
/// builder): every term with a positive clip level is piecewise linear.
template <typename T, std::size_t K>
T ExactCentroid(const std::array<MembershipFunction<T>, K>& terms, int num_terms,
                const std::array<T, K>& clip, const T& minimum, const T& maximum,
                const T& default_value) noexcept {
  std::array<int, K> active{};
  std::array<T, K> alpha{};
  int na = 0;
  for (int k = 0; k < num_terms; ++k) {
    if (T(0) < clip[k]) {
      active[na] = k;
      alpha[na] = Min(clip[k], T(1));
      ++na;
    }
  }
  if (na == 0) return default_value;

  // Breakpoints: 2 range ends + per term up to 4 vertices and 2 clip crossings.
  std::array<T, 6 * K + 2> x{};
  int nx = 0;
  x[nx++] = minimum;
  x[nx++] = maximum;
  auto add = [&](const T& v) noexcept {
    if (minimum < v && v < maximum) x[nx++] = v;
  };
  for (int i = 0; i < na; ++i) {
    const MembershipFunction<T>& mf = terms[active[i]];
    const auto& p = mf.p;
    const bool clipped = alpha[i] < T(1);
    if (mf.HasLeftEdge()) {
      add(p[0]);
      add(p[1]);
      if (clipped) add(p[0] + alpha[i] * (p[1] - p[0]));  // mu = alpha on the rising edge
    }
    if (mf.HasRightEdge()) {
      if (mf.kind != MembershipKind::kTriangle) add(p[2]);  // a triangle's p[2] is p[1]
      add(p[3]);
      if (clipped) add(p[3] - alpha[i] * (p[3] - p[2]));
    }
  }
  internal::SortPrefix(x, nx);

  const T centre = (minimum + maximum) * T(0.5);
  std::array<T, K> inv_rise;
  std::array<T, K> inv_fall;
  for (int i = 0; i < na; ++i) {
    inv_rise[i] = terms[active[i]].inverse_width[0];
    inv_fall[i] = terms[active[i]].inverse_width[1];
  }
  // On each interval every clipped term is one linear piece; it is chosen at the interval's
  // midpoint and then evaluated at both ends. Evaluating the clipped function at the ends
  // directly would be the same in value, but where breakpoints of different terms coincide
  // (e.g. one set's clip crossing on another's) a Jet would pick up the derivative of the
  // wrong side of a kink.
  std::array<T, K> v0{};
  std::array<T, K> v1{};
  internal::AreaMoment<T> sum;
  // Plain floating point has no derivatives to get wrong, so there each clipped term is
  // evaluated once per breakpoint and shared by the two intervals meeting there (same values).
  constexpr bool kShareEnds = std::is_floating_point_v<T>;
  auto clipped_at = [&](int i, const T& at) noexcept {
    const auto& p = terms[active[i]].p;
    if (at <= p[0] || p[3] <= at) return T(0);
    if (at < p[1]) return Min(alpha[i], T((at - p[0]) * inv_rise[i]));
    if (p[2] < at) return Min(alpha[i], T((p[3] - at) * inv_fall[i]));
    return alpha[i];
  };
  if constexpr (kShareEnds) {
    for (int i = 0; i < na; ++i) v1[i] = clipped_at(i, x[0]);
  }
  for (int j = 1; j < nx; ++j) {
    const T& xa = x[j - 1];
    const T& xb = x[j];
    if constexpr (kShareEnds) {
      v0 = v1;
      for (int i = 0; i < na; ++i) v1[i] = clipped_at(i, xb);
    } else {
      const T mid = (xa + xb) * T(0.5);
      for (int i = 0; i < na; ++i) {
        const auto& p = terms[active[i]].p;
        if (mid <= p[0] || p[3] <= mid) {
          v0[i] = v1[i] = T(0);
        } else if (mid < p[1] && (mid - p[0]) * inv_rise[i] < alpha[i]) {
          v0[i] = (xa - p[0]) * inv_rise[i];
          v1[i] = (xb - p[0]) * inv_rise[i];
        } else if (p[2] < mid && (p[3] - mid) * inv_fall[i] < alpha[i]) {
          v0[i] = (p[3] - xa) * inv_fall[i];
          v1[i] = (p[3] - xb) * inv_fall[i];
        } else {
          v0[i] = v1[i] = alpha[i];
        }
      }
    }
    // Zero-length intervals (coincident breakpoints) add no area but are kept: with Jets
    // their ends can move apart at different rates, and skipping them would drop that
    // derivative contribution (the pieces must tile the range in derivative too).
    const T u0 = xa - centre;
    const T u1 = xb - centre;
    // Lines that are 0 at both ends cannot be on top of the envelope (all lines are >= 0).
    int lit = 0;
    int last = 0;
    for (int i = 0; i < na; ++i) {
      if (T(0) < v0[i] || T(0) < v1[i]) {
        ++lit;
        last = i;
      }
    }
    if (lit == 0) continue;
    if (lit == 1) {
      sum.AddPiece(u0, v0[last], u1, v1[last]);
      continue;
    }
    // The aggregate is the upper envelope of these lines; where two of them swap order it
    // changes line. Crossing fractions s in (0, 1) of the interval:
    //   s = d0 / (d0 - d1),  d = difference of the two lines at the ends.
    std::array<T, K*(K - 1) / 2 + 1> t{};
    int nt = 0;
    for (int a = 0; a < na; ++a) {
      for (int b = a + 1; b < na; ++b) {
        const T d0 = v0[a] - v0[b];
        const T d1 = v1[a] - v1[b];
        if ((d0 < T(0) && T(0) < d1) || (T(0) < d0 && d1 < T(0))) t[nt++] = d0 / (d0 - d1);
      }
    }
    internal::SortPrefix(t, nt);
    t[nt++] = T(1);
    T s0 = T(0);
    T f0 = v0[0];
    for (int i = 1; i < na; ++i) f0 = Max(f0, v0[i]);
    for (int m = 0; m < nt; ++m) {
      const T s1 = t[m];
      T f1 = v0[0] + s1 * (v1[0] - v0[0]);
      for (int i = 1; i < na; ++i) f1 = Max(f1, v0[i] + s1 * (v1[i] - v0[i]));
      sum.AddPiece(u0 + s0 * (u1 - u0), f0, u0 + s1 * (u1 - u0), f1);
      s0 = s1;
      f0 = f1;
    }
  }
  if (!(T(0) < sum.area)) return default_value;
  return centre + sum.moment / sum.area;
}

/// Sampled centroid with the midpoint rule on `resolution` cells of [minimum, maximum] —
/// fuzzylite's Centroid(resolution) algorithm, for comparison with other tools and for
/// Gaussian output terms. Error O(h^2) per kink of the aggregate, h = range / resolution.
template <typename T, std::size_t K>
T SampledCentroid(const std::array<MembershipFunction<T>, K>& terms, int num_terms,
                  const std::array<T, K>& clip, const T& minimum, const T& maximum,
                  const T& default_value, int resolution) noexcept {
  std::array<int, K> active{};
  int na = 0;
  for (int k = 0; k < num_terms; ++k) {
    if (T(0) < clip[k]) active[na++] = k;
  }
  if (na == 0 || resolution <= 0) return default_value;
  const T dx = (maximum - minimum) / T(resolution);
  T area = T(0);
  T moment = T(0);
  for (int i = 0; i < resolution; ++i) {
    const T at = minimum + (T(i) + T(0.5)) * dx;
    T mu = T(0);
    for (int j = 0; j < na; ++j) mu = Max(mu, Min(clip[active[j]], terms[active[j]](at)));
    area += mu;
    moment += at * mu;
  }
  if (!(T(0) < area)) return default_value;
  return moment / area;
}

}  // namespace fhc::fuzzy
