#include "fhc/control/fuzzy_pd.h"

#include <string>

#include "fhc/core/status.h"

namespace fhc::control {
namespace {

// Degrees of membership of x ∈ [−1, 1] in the five uniform triangles centred at −1, −½, 0, ½,
// 1 (half-width ½). At most two are non-zero and they sum to one.
struct Membership {
  int lower;       // index (−2..2) of the left active term
  double w_upper;  // membership in term lower + 1 (term `lower` has 1 − w_upper)
};

Membership Fuzzify(double x) noexcept {
  x = Saturate(x, -1.0, 1.0);
  const double pos = (x + 1.0) * 2.0;  // 0..4 across the five centres
  int lower = static_cast<int>(std::floor(pos));
  if (lower >= 4) lower = 3;
  return {lower - 2, pos - lower};
}

double Consequent(int i, int j) noexcept { return Saturate((i + j) / 2.0, -1.0, 1.0); }

}  // namespace

FuzzyPd::FuzzyPd(const FuzzyPdParams& params) : params_(params) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw Error(ExitCode::kConfig, "fuzzy PD: " + what);
  };
  require(params.e_scale > 0.0, "e_scale must be > 0 rad, got " + std::to_string(params.e_scale));
  require(params.de_scale > 0.0,
          "de_scale must be > 0 rad/s, got " + std::to_string(params.de_scale));
  require(params.u_scale > 0.0, "u_scale must be > 0 V, got " + std::to_string(params.u_scale));
  require(params.k_i >= 0.0, "k_i must be >= 0, got " + std::to_string(params.k_i));
  require(params.i_limit >= 0.0, "i_limit must be >= 0 V, got " + std::to_string(params.i_limit));
}

double FuzzyPd::Surface(double e_n, double d_n) noexcept {
  // Product AND over the 2×2 active rules; firing strengths sum to one, so the weighted
  // average needs no division.
  const Membership a = Fuzzify(e_n);
  const Membership b = Fuzzify(d_n);
  const double wa[2] = {1.0 - a.w_upper, a.w_upper};
  const double wb[2] = {1.0 - b.w_upper, b.w_upper};
  double u = 0.0;
  for (int p = 0; p < 2; ++p) {
    for (int q = 0; q < 2; ++q) u += wa[p] * wb[q] * Consequent(a.lower + p, b.lower + q);
  }
  return u;
}

}  // namespace fhc::control
