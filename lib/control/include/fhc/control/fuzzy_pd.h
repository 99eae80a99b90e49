// Fuzzy PD(+I) feedback of the neuro-fuzzy joint controller (DESIGN §5; reconstruction of the
// joint controller of Pham & Fahmy 2005a, which is not available to us).
//
// Inputs: normalised error e_n = e / e_scale and error rate d_n = ė / de_scale, each clipped to
// [−1, 1] and partitioned by five uniform triangles NB NS Z PS PB centred at −1, −½, 0, ½, 1.
// Rules: the Macvicar-Whelan diagonal table, output singleton c_ij = clamp((i + j) / 2, −1, 1)
// for term indices i, j ∈ {−2..2}. With product AND and weighted-average defuzzification on a
// uniform triangular partition the firing strengths sum to one and the surface is the bilinear
// interpolation of the table: near the origin it is exactly the linear PD
//     u = u_scale · (e / e_scale + ė / de_scale)
// (proportional gain u_scale/e_scale, derivative gain u_scale/de_scale), and it saturates
// smoothly to ±u_scale for large errors — the usual reason to use a fuzzy PD on a geared drive.
// An optional integral term (k_i, clamped to ±i_limit, frozen while the output saturates:
// conditional-integration anti-windup) turns it into a fuzzy PID. Default k_i = 0: the Cartesian
// IMC loop removes steady-state offsets (DESIGN §5).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "fhc/core/math.h"

namespace fhc::control {

struct FuzzyPdParams {
  double e_scale = 0.02;  ///< rad: error at which e_n = 1
  double de_scale = 0.4;  ///< rad/s: error rate at which d_n = 1
  double u_scale = 12.0;  ///< V: output at full-scale rule consequent
  double k_i = 0.0;       ///< V/(rad·s): integral gain (0 = fuzzy PD)
  double i_limit = 2.0;   ///< V: bound on the integral contribution
};

class FuzzyPd {
 public:
  FuzzyPd() = default;
  /// Throws fhc::Error (kConfig) for non-positive scales or negative gains.
  explicit FuzzyPd(const FuzzyPdParams& params);

  /// One control tick: e, ė (rad, rad/s), sample time ts (s). Returns u_fb (V).
  double Step(double e, double de, double ts) noexcept {
    const double surface = Surface(e / params_.e_scale, de / params_.de_scale);
    const double u_pd = params_.u_scale * surface;
    // Conditional integration: integrate only while the fuzzy surface is not saturated.
    if (params_.k_i > 0.0 && std::abs(surface) < 1.0) {
      integral_ = Saturate(integral_ + params_.k_i * e * ts, params_.i_limit);
    }
    return u_pd + integral_;
  }

  void Reset() noexcept { integral_ = 0.0; }
  const FuzzyPdParams& params() const noexcept { return params_; }

  /// The normalised control surface in [−1, 1] (exposed for tests and plots).
  static double Surface(double e_n, double d_n) noexcept;

 private:
  FuzzyPdParams params_{};
  double integral_ = 0.0;
};

}  // namespace fhc::control
