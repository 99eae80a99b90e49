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
//
// SinCos2 does two angles at once (a robot's q1, q2; the arm's θs, θe). With GCC or Clang
// it runs the same operations in the same order on two double lanes (SSE2 on x86-64), with the
// quadrant chosen by bit masks instead of a switch, so it returns exactly SinCos's bits for each
// angle in about half the instructions (the rig's state equation is throughput-bound:
// ~1,200 instructions per evaluation, a third of them sines and cosines).
#pragma once

#include <bit>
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

/// sin and cos of x0 and x1; bit-identical to two SinCos calls.
template <typename T>
inline void SinCos2(const T& x0, const T& x1, T& s0, T& c0, T& s1, T& c1) {
  SinCos(x0, s0, c0);
  SinCos(x1, s1, c1);
}

#if defined(__GNUC__)
namespace trig_detail {
// GCC/Clang vector extensions: two double lanes (SSE2 on x86-64).
using V = double __attribute__((vector_size(16)));
using I = long long __attribute__((vector_size(16)));
constexpr V Splat(double v) { return V{v, v}; }
enum : int {
  kTwoOverPi,
  kPiOver2Head,
  kPiOver2Tail,
  kRound,
  kS1,
  kS2,
  kS3,
  kS4,
  kS5,
  kS6,
  kC1,
  kC2,
  kC3,
  kC4,
  kC5,
  kC6,
  kOne,
  kHalf,
  kNumConstants
};
alignas(16) inline constexpr V kConstants[kNumConstants] = {Splat(6.36619772367581382433e-01),
                                                            Splat(1.57079632673412561417e+00),
                                                            Splat(6.07710050650619224932e-11),
                                                            Splat(0x1.8p52),
                                                            Splat(-1.66666666666666324348e-01),
                                                            Splat(8.33333333332248946124e-03),
                                                            Splat(-1.98412698298579493134e-04),
                                                            Splat(2.75573137070700676789e-06),
                                                            Splat(-2.50507602534068634195e-08),
                                                            Splat(1.58969099521155010221e-10),
                                                            Splat(4.16666666666666019037e-02),
                                                            Splat(-1.38888888888741095749e-03),
                                                            Splat(2.48015872894767294178e-05),
                                                            Splat(-2.75573143513906633035e-07),
                                                            Splat(2.08757232129817482790e-09),
                                                            Splat(-1.13596475577881948265e-11),
                                                            Splat(1.0),
                                                            Splat(0.5)};

// SinCos2's kernel on a pair already in lanes (the rig's state equation keeps its angles
// there); requires |x| <= 1e5 in both lanes (the caller checks, as SinCos2 does).
inline void SinCosLanes(V x, V& s, V& c) noexcept {
  // Read the constants through a pointer the optimiser cannot see through, so each one
  // stays a 16-byte memory operand of its multiply or add: GCC otherwise rebuilds every
  // uniform vector constant from a scalar load and a shuffle (two instructions each).
  const V* kc = kConstants;
  asm("" : "+r"(kc));
  const V two_over_pi = kc[kTwoOverPi], round = kc[kRound];
  // t's low mantissa bits hold k (mod 4) in two's complement: 1.5·2^52 ≡ 0 (mod 4).
  const V t = x * two_over_pi + round;
  const V k = t - round;
  const V r = (x - k * kc[kPiOver2Head]) - k * kc[kPiOver2Tail];
  const V z = r * r;
  const V sin_r =
      r +
      r * z *
          (kc[kS1] + z * (kc[kS2] + z * (kc[kS3] + z * (kc[kS4] + z * (kc[kS5] + z * kc[kS6])))));
  const V poly_c =
      z * (kc[kC1] + z * (kc[kC2] + z * (kc[kC3] + z * (kc[kC4] + z * (kc[kC5] + z * kc[kC6])))));
  const V cos_r = kc[kOne] - (kc[kHalf] * z - z * poly_c);
  // Quadrant q = k mod 4: odd q swaps sin and cos; sin flips sign for q = 2, 3 (bit 1 of
  // q), cos for q = 1, 2 (bit 1 of q + 1).
  const I q = std::bit_cast<I>(t);
  const I swap = -(q & 1);
  const I sin_sign = (q & 2) << 62;
  const I cos_sign = ((q + 1) & 2) << 62;
  const I si = std::bit_cast<I>(sin_r);
  const I ci = std::bit_cast<I>(cos_r);
  s = std::bit_cast<V>(((swap & ci) | (~swap & si)) ^ sin_sign);
  c = std::bit_cast<V>(((swap & si) | (~swap & ci)) ^ cos_sign);
}

/// Whether both lanes are within SinCosLanes' range (|x| <= 1e5, not NaN).
inline bool SinCosLanesInRange(V x) noexcept {
  const V a = std::bit_cast<V>(std::bit_cast<I>(x) & I{0x7fffffffffffffffLL, 0x7fffffffffffffffLL});
  return (a[0] <= 1e5) & (a[1] <= 1e5);
}
}  // namespace trig_detail

inline void SinCos2(double x0, double x1, double& s0, double& c0, double& s1, double& c1) noexcept {
  if (!(std::abs(x0) <= 1e5) || !(std::abs(x1) <= 1e5)) {
    SinCos(x0, s0, c0);
    SinCos(x1, s1, c1);
    return;
  }
  trig_detail::V s, c;
  trig_detail::SinCosLanes(trig_detail::V{x0, x1}, s, c);
  s0 = s[0];
  s1 = s[1];
  c0 = c[0];
  c1 = c[1];
}
#else
inline void SinCos2(double x0, double x1, double& s0, double& c0, double& s1, double& c1) noexcept {
  SinCos(x0, s0, c0);
  SinCos(x1, s1, c1);
}
#endif

}  // namespace fhc::model
