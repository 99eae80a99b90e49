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
// ClosedFormCentroid gets the same value without any breakpoint list when no three terms
// overlap and neighbours overlap edge to edge (partitions such as the coordinator's N, Z, P):
// the aggregate is then the sum of the clipped terms minus the pairwise minima, each a
// clipped trapezoid with a closed-form area and moment precomputed up to its height
// (PlanCentroid, at build time). The engine uses it whenever the plan allows and falls back
// to ExactCentroid otherwise.
//
// When nothing fires (every alpha_k = 0) or the fired sets have no area inside the range,
// the centroid is undefined and `default_value` is returned (fuzzylite's `default:`).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <type_traits>
#include <utility>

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

/// One closed-form piece of the aggregate: mu(x) = min(h, (x - a)/u, (d - x)/v) on [a, d]
/// (0 outside), a clipped trapezoid of height h with edge widths per unit height u, v >= 0
/// (u = 0: a vertical edge, as where a shoulder meets the range end). Coordinates are about
/// the output range's centre. With L = a + h u, R = d - h v the ends of the flat top:
///   2 ∫ mu dx     = h (d - a + R - L),
///   6 ∫ x mu dx   = h (d² - a² + R² - L² + d R - a L)
/// (sum of the rising triangle, the top rectangle and the falling triangle). A clip above
/// `apex` = (d - a)/(u + v), where the edges meet, has no effect: h is capped there.
template <typename T>
struct CentroidShape {
  T a = T(0);
  T d = T(0);
  T u = T(0);
  T v = T(0);
  T apex = T(1);
  T d2_minus_a2 = T(0);  ///< d² - a², fixed by the shape

  // Adds 2 ∫ mu and 6 ∫ x mu at height h (already capped, > 0) with the given sign.
  void Accumulate(const T& h, T& area2, T& moment6) const noexcept {
    const T left = a + h * u;
    const T right = d - h * v;
    const T top = right - left;
    area2 += h * (d - a + top);
    moment6 += h * (d2_minus_a2 + top * (right + left) + d * right - a * left);
  }
};

/// What ClosedFormCentroid needs of an output variable, derived once from its terms and range
/// (non-real-time, by PlanCentroid). closed_form is false when the terms do not have the
/// structure below; the engine then uses ExactCentroid.
template <typename T, std::size_t K>
struct CentroidPlan {
  bool closed_form = false;
  T centre = T(0);
  std::array<CentroidShape<T>, K> terms{};
  /// Pairs of terms whose supports overlap: left term first, and min(left, right) on the
  /// overlap as a shape (its height is min of the two clip levels).
  int num_overlaps = 0;
  std::array<std::array<std::int8_t, 2>, K> overlap_terms{};
  std::array<CentroidShape<T>, K> overlaps{};
};

/// Decides whether an output's centroid has the closed form of ClosedFormCentroid and
/// precomputes it. The aggregate mu = max_k min(alpha_k, mu_k) has
///   ∫ mu = Σ_k ∫ min(alpha_k, mu_k) - Σ_{k<l} ∫ min(alpha_k, alpha_l, mu_k, mu_l)
/// (and the same with x mu) exactly when no three terms are positive at one point
/// (max(f, g) = f + g - min(f, g); with a third set the triple minimum would enter). Required,
/// judged on the values of the parameters:
///  - every term is piecewise linear and, restricted to [minimum, maximum], is one shape:
///    finite vertices inside the range, or a shoulder whose flat part reaches into it (it
///    becomes a vertical edge at the range end);
///  - no three supports share a point;
///  - two overlapping terms f (left), g overlap "edge to edge": f is past its rise where g
///    starts (b_f <= a_g) and g has not begun to fall where f ends (d_f <= c_g). Then on the
///    overlap (a_g, d_f) f = min(alpha_f, falling edge), g = min(alpha_g, rising edge), so
///    min(f, g) is the shape (a_g, d_f, u_g, v_f) at height min(alpha_f, alpha_g).
/// Partitions of unity such as the coordinator's N, Z, P triangles all qualify.
template <typename T, std::size_t K>
CentroidPlan<T, K> PlanCentroid(const std::array<MembershipFunction<T>, K>& terms, int num_terms,
                                const T& minimum, const T& maximum) {
  CentroidPlan<T, K> plan;
  plan.centre = (minimum + maximum) * T(0.5);
  const double lo = ScalarValue(minimum);
  const double hi = ScalarValue(maximum);
  // Vertices restricted to the range, as values, for the structural decisions.
  std::array<std::array<double, 4>, K> q{};
  for (int k = 0; k < num_terms; ++k) {
    const MembershipFunction<T>& mf = terms[k];
    if (!mf.IsPiecewiseLinear()) return plan;
    CentroidShape<T>& s = plan.terms[k];
    if (mf.HasLeftEdge()) {
      if (ScalarValue(mf.p[0]) < lo) return plan;
      s.a = mf.p[0] - plan.centre;
      s.u = mf.p[1] - mf.p[0];
    } else {
      if (ScalarValue(mf.p[2]) < lo) return plan;
      s.a = minimum - plan.centre;
      s.u = T(0);
    }
    if (mf.HasRightEdge()) {
      if (hi < ScalarValue(mf.p[3])) return plan;
      s.d = mf.p[3] - plan.centre;
      s.v = mf.p[3] - mf.p[2];
    } else {
      if (hi < ScalarValue(mf.p[1])) return plan;
      s.d = maximum - plan.centre;
      s.v = T(0);
    }
    if (!(ScalarValue(s.a) < ScalarValue(s.d))) return plan;
    // A trapezoid's edges meet at height >= 1 >= any clip level: no cap needed.
    s.apex = T(1);
    s.d2_minus_a2 = s.d * s.d - s.a * s.a;
    const double a = ScalarValue(s.a);
    const double d = ScalarValue(s.d);
    q[k] = {a, a + ScalarValue(s.u), d - ScalarValue(s.v), d};
  }
  auto overlap = [&](int i, int j) {
    return std::max(q[i][0], q[j][0]) < std::min(q[i][3], q[j][3]);
  };
  for (int i = 0; i < num_terms; ++i) {
    for (int j = i + 1; j < num_terms; ++j) {
      if (!overlap(i, j)) continue;
      for (int k = j + 1; k < num_terms; ++k) {
        const double start = std::max({q[i][0], q[j][0], q[k][0]});
        const double end = std::min({q[i][3], q[j][3], q[k][3]});
        if (start < end) return plan;
      }
      int f = i;
      int g = j;
      auto edge_to_edge = [&] {
        return q[f][1] <= q[g][0] && q[f][3] <= q[g][2] &&
               0 < ScalarValue(plan.terms[f].v) + ScalarValue(plan.terms[g].u);
      };
      if (!edge_to_edge()) {
        std::swap(f, g);
        if (!edge_to_edge()) return plan;
      }
      const CentroidShape<T>& left = plan.terms[f];
      const CentroidShape<T>& right = plan.terms[g];
      CentroidShape<T>& s = plan.overlaps[plan.num_overlaps];
      s.a = right.a;
      s.d = left.d;
      s.u = right.u;
      s.v = left.v;
      s.apex = (s.d - s.a) / (s.u + s.v);
      s.d2_minus_a2 = s.d * s.d - s.a * s.a;
      plan.overlap_terms[plan.num_overlaps] = {static_cast<std::int8_t>(f),
                                               static_cast<std::int8_t>(g)};
      // Without triple overlaps the overlap graph of intervals is a union of paths: fewer
      // than K edges.
      ++plan.num_overlaps;
    }
  }
  plan.closed_form = true;
  return plan;
}

/// Exact centre of area from a CentroidPlan with closed_form set: the same value as
/// ExactCentroid up to rounding, in a fixed number of operations per fired term and overlap
/// (no breakpoint sorting). Terms and overlaps with a zero clip level contribute nothing and
/// are skipped; `default_value` when nothing fired.
template <typename T, std::size_t K>
T ClosedFormCentroid(const CentroidPlan<T, K>& plan, int num_terms, const std::array<T, K>& clip,
                     const T& default_value) noexcept {
  T area2 = T(0);
  T moment6 = T(0);
  bool fired = false;
  for (int k = 0; k < num_terms; ++k) {
    if (!(T(0) < clip[k])) continue;
    fired = true;
    plan.terms[k].Accumulate(Min(clip[k], T(1)), area2, moment6);
  }
  if (!fired) return default_value;
  T overlap_area2 = T(0);
  T overlap_moment6 = T(0);
  for (int m = 0; m < plan.num_overlaps; ++m) {
    const T& cf = clip[plan.overlap_terms[m][0]];
    const T& cg = clip[plan.overlap_terms[m][1]];
    if (!(T(0) < cf) || !(T(0) < cg)) continue;
    const CentroidShape<T>& s = plan.overlaps[m];
    s.Accumulate(Min(Min(Min(cf, cg), T(1)), s.apex), overlap_area2, overlap_moment6);
  }
  area2 -= overlap_area2;
  moment6 -= overlap_moment6;
  if (!(T(0) < area2)) return default_value;
  // ∫ x mu / ∫ mu = (6 ∫ x mu) / (3 · 2 ∫ mu).
  return plan.centre + moment6 / (T(3) * area2);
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
