// sin and cos together, for the plant's inner loop.
//
// The rig evaluates 96 sine/cosine pairs per control period, and libm's sincos (≈ 25
// cycles) was over a third of the period's cost. SinCos(double) is a branch-light
// fdlibm-style kernel: Cody–Waite reduction r = x − k·π/2 with π/2 split in a 33-bit head
// and its tail (exact for |k| < 2^20), then fdlibm's minimax polynomials on |r| ≤ π/4
// (k_sin.c / k_cos.c), error < 1 ulp of the result plus 1e-16 absolute. Being our own
// code it also gives the same bits on every libm version. |x| beyond 1e5 rad (never a
// joint angle) or non-finite values fall back to std::sin/std::cos. For any other scalar
// (ceres::Jet) SinCos forwards to sin/cos found by argument-dependent lookup.
#pragma once

#include <cmath>

namespace fhc::model {

template <typename T>
inline void SinCos(const T& x, T& s, T& c) {
  using std::cos;
  using std::sin;
  s = sin(x);
  c = cos(x);
}

inline void SinCos(double x, double& s, double& c) noexcept {
  if (!(std::abs(x) <= 1e5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPiOver2Head = 1.57079632673412561417e+00;  // 33 bits: k·head is exact
  constexpr double kPiOver2Tail = 6.07710050650619224932e-11;  // π/2 − head
  // Round x·2/π to the nearest integer with the 1.5·2^52 trick (exact for |·| < 2^51).
  constexpr double kRound = 0x1.8p52;
  const double k = (x * kTwoOverPi + kRound) - kRound;
  const double r = (x - k * kPiOver2Head) - k * kPiOver2Tail;
  const double z = r * r;
  // fdlibm __kernel_sin / __kernel_cos coefficients.
  const double sin_r =
      r + r * z *
              (-1.66666666666666324348e-01 +
               z * (8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 +
                                                                z * 1.58969099521155010221e-10)))));
  const double poly_c =
      z * (4.16666666666666019037e-02 +
           z * (-1.38888888888741095749e-03 +
                z * (2.48015872894767294178e-05 +
                     z * (-2.75573143513906633035e-07 +
                          z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  const double cos_r = 1.0 - (0.5 * z - z * poly_c);
  switch (static_cast<long long>(k) & 3) {
    case 0:
      s = sin_r;
      c = cos_r;
      break;
    case 1:
      s = cos_r;
      c = -sin_r;
      break;
    case 2:
      s = -sin_r;
      c = -cos_r;
      break;
    default:
      s = -cos_r;
      c = sin_r;
      break;
  }
}

}  // namespace fhc::model
