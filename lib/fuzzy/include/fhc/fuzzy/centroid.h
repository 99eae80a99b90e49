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
      if (clipped) add(p[0] + alpha[i] * (p[1] - p[0]));
    }
    if (mf.HasRightEdge()) {
      add(p[2]);
      add(p[3]);
      if (clipped) add(p[3] - alpha[i] * (p[3] - p[2]));
    }
  }
  internal::SortPrefix(x, nx);

  const T centre = (minimum + maximum) * T(0.5);
  std::array<T, K> prev{};
  std::array<T, K> cur{};
  auto clipped_values = [&](const T& at, std::array<T, K>& out) noexcept {
    for (int i = 0; i < na; ++i) out[i] = Min(alpha[i], terms[active[i]](at));
  };
  clipped_values(x[0], prev);
  internal::AreaMoment<T> sum;
  for (int j = 1; j < nx; ++j) {
    clipped_values(x[j], cur);
    if (x[j - 1] < x[j]) {
      const T u0 = x[j - 1] - centre;
      const T u1 = x[j] - centre;
      if (na == 1) {
        sum.AddPiece(u0, prev[0], u1, cur[0]);
      } else {
        // Every clipped term is linear on [x0, x1]; where two of them swap order the envelope
        // changes line. Crossing fractions t in (0, 1) of the interval:
        //   t = d0 / (d0 - d1),  d = difference of the two lines at the ends.
        std::array<T, K*(K - 1) / 2 + 1> t{};
        int nt = 0;
        for (int a = 0; a < na; ++a) {
          for (int b = a + 1; b < na; ++b) {
            const T d0 = prev[a] - prev[b];
            const T d1 = cur[a] - cur[b];
            if ((d0 < T(0) && T(0) < d1) || (T(0) < d0 && d1 < T(0))) t[nt++] = d0 / (d0 - d1);
          }
        }
        internal::SortPrefix(t, nt);
        t[nt++] = T(1);
        T s0 = T(0);
        T f0 = prev[0];
        for (int i = 1; i < na; ++i) f0 = Max(f0, prev[i]);
        for (int m = 0; m < nt; ++m) {
          const T s1 = t[m];
          T f1 = prev[0] + s1 * (cur[0] - prev[0]);
          for (int i = 1; i < na; ++i) f1 = Max(f1, prev[i] + s1 * (cur[i] - prev[i]));
          sum.AddPiece(u0 + s0 * (u1 - u0), f0, u0 + s1 * (u1 - u0), f1);
          s0 = s1;
          f0 = f1;
        }
      }
    }
    prev = cur;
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
