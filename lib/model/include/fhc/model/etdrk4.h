// Fourth-order exponential time differencing Runge–Kutta step (ETDRK4, Cox & Matthews,
// "Exponential time differencing for stiff systems", J. Comput. Phys. 176, 2002) for
//   y' = −λ∘y + N(y)
// whose linear part is diagonal and non-zero only on a few listed ("stiff") entries: the
// drives' currents, whose poles R/L are ≈ 10⁴ 1/s (L/R = 0.11 ms against a 0.25 ms substep).
//
// Why not classic RK4: on such a pole it is stable only for h·λ ≤ 2.785 and, even inside
// that limit, wrong: at h·λ = 2.27 it decays a current transient by R(−2.27) = 0.46 per
// substep instead of e^(−2.27) = 0.10, so a voltage step settled three times slower than
// in the motor it models. Why not Lawson's integrating-factor RK4: it does not keep the
// fixed point of y' = −λy + g (its steady current is off by 0.7 % at h·λ = 2.27 and by 10 %
// at h·λ = 4.5, an error in every drive gain). ETDRK4 is exact for a constant N — the held
// terminal voltage minus a slowly varying back-EMF is nearly that — for every h·λ ≥ 0, and
// fourth order where N is smooth. With z = −λh, E = e^z, E½ = e^(z/2), φ_k the φ-functions
// (φ1 = (e^z − 1)/z, φ2 = (e^z − 1 − z)/z², φ3 = (e^z − 1 − z − z²/2)/z³):
//   a  = E½∘y + α∘N(y)                       α  = (h/2)·φ1(z/2)
//   b  = E½∘y + α∘N(a)
//   c  = E½∘a + α∘(2N(b) − N(y))
//   y' = E∘y + f1∘N(y) + f2∘(N(a) + N(b)) + f3∘N(c)
//        f1 = h(φ1 − 3φ2 + 4φ3),  f2 = 2h(φ2 − 2φ3),  f3 = h(4φ3 − φ2)
// For λ → 0 these are classic RK4's stages y + (h/2)k1, y + (h/2)k2, y + h·k3 and weights
// h/6, h/3, h/6, which the entries not listed take exactly (bit for bit), so the method is
// one RK4-shaped step with the stiff entries propagated exactly.
//
// N is what the caller's f returns: the state equation with the listed entries' linear
// terms left out (model::CurrentRate::kForcing).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <type_traits>

namespace fhc::model {

/// The stiff entries `Index...` of an EtdRk4Step on an N-vector and their coefficients for
/// one step size h and rates λ ≥ 0 (λ = 0 gives classic RK4's). The indices are template
/// arguments so the step addresses them directly.
template <int N, int... Index>
struct EtdRk4Coefficients {
  static constexpr int S = sizeof...(Index);
  static constexpr std::array<int, S> index{Index...};  ///< which entries of y
  double h = 0.0;
  std::array<double, S> half{};  ///< E½ = e^(−λh/2)
  std::array<double, S> full{};  ///< E = e^(−λh)
  std::array<double, S> alpha{}, f1{}, f2{}, f3{};

  EtdRk4Coefficients() = default;
  EtdRk4Coefficients(double step, const std::array<double, S>& rates) : h(step) {
    for (int s = 0; s < S; ++s) {
      const double z = -rates[s] * step;
      double p1 = 0.0, p2 = 0.0, p3 = 0.0, q1 = 0.0, q2 = 0.0, q3 = 0.0;
      Phi(z, p1, p2, p3);
      Phi(0.5 * z, q1, q2, q3);
      half[s] = std::exp(0.5 * z);
      full[s] = std::exp(z);
      alpha[s] = 0.5 * step * q1;
      f1[s] = step * (p1 - 3.0 * p2 + 4.0 * p3);
      f2[s] = 2.0 * step * (p2 - 2.0 * p3);
      f3[s] = step * (4.0 * p3 - p2);
    }
  }

  /// φ1, φ2, φ3 at z ≤ 0: closed forms where they do not cancel (|z| ≥ 1: the worst
  /// relative error is then ~1e-15), the Taylor series Σ zⁿ/(n + k)! below.
  static void Phi(double z, double& p1, double& p2, double& p3) {
    if (std::abs(z) >= 1.0) {
      const double em1 = std::expm1(z);
      p1 = em1 / z;
      p2 = (em1 - z) / (z * z);
      p3 = (em1 - z - 0.5 * z * z) / (z * z * z);
      return;
    }
    // Σ_{n=0}^{24} zⁿ/(n + k)!: the first omitted term is < 1/25! ≈ 6e-26.
    p1 = p2 = p3 = 0.0;
    double fact1 = 1.0, fact2 = 2.0, fact3 = 6.0;  // (n + k)! for n = 0
    double zn = 1.0;
    for (int n = 0; n < 25; ++n) {
      p1 += zn / fact1;
      p2 += zn / fact2;
      p3 += zn / fact3;
      zn *= z;
      fact1 *= n + 2;
      fact2 *= n + 3;
      fact3 *= n + 4;
    }
  }
};

/// Advance y by `h` (equal to c.h) given k1 = N(y), the first stage's evaluation (a caller
/// that already has it, such as the rig's truth update at the same state, saves one of the
/// four evaluations; the result is bit-identical to the overload below).
template <typename T, int N, int... Index, typename F>
void EtdRk4StepFrom(const F& f, const EtdRk4Coefficients<N, Index...>& c, double h_step,
                    const Eigen::Matrix<T, N, 1>& k1, Eigen::Matrix<T, N, 1>& y) {
  using Vec = Eigen::Matrix<T, N, 1>;
  constexpr int S = sizeof...(Index);
  const T h = T(h_step);
  const T h2 = T(0.5 * h_step);
  Vec k2, k3, k4, a, stage;
  // Stiff entries one after another (the rig's currents): their updates as whole-segment
  // (vector) operations, the same arithmetic per entry as the loops below, so the next
  // stage's vector loads do not wait on scalar stores.
  constexpr bool kContiguous = [] {
    constexpr std::array<int, S> index{Index...};
    for (int s = 1; s < S; ++s) {
      if (index[s] != index[0] + s) return false;
    }
    return S > 1;
  }();
  if constexpr (kContiguous && std::is_same_v<T, double>) {
    constexpr int i0 = std::array<int, S>{Index...}[0];
    using Arr = Eigen::Array<double, S, 1>;
    const Eigen::Map<const Arr> half(c.half.data()), full(c.full.data()), alpha(c.alpha.data()),
        f1(c.f1.data()), f2(c.f2.data()), f3(c.f3.data());
    const auto seg = [](const Vec& v) { return v.template segment<S>(i0).array(); };
    a = y + h2 * k1;
    a.template segment<S>(i0).array() = half * seg(y) + alpha * seg(k1);
    f(a, k2);
    stage = y + h2 * k2;
    stage.template segment<S>(i0).array() = half * seg(y) + alpha * seg(k2);
    f(stage, k3);
    // c = E½∘a + α∘(2N(b) − N(y)), from a before stage is overwritten.
    a.template segment<S>(i0).array() = half * seg(a) + alpha * (2.0 * seg(k3) - seg(k1));
    stage = y + h * k3;
    stage.template segment<S>(i0) = a.template segment<S>(i0);
    f(stage, k4);
    const Arr stiff = full * seg(y) + f1 * seg(k1) + f2 * (seg(k2) + seg(k3)) + f3 * seg(k4);
    y += (h / T(6)) * (k1 + T(2) * k2 + T(2) * k3 + k4);
    y.template segment<S>(i0).array() = stiff;
    return;
  }
  a = y + h2 * k1;
  for (int s = 0; s < S; ++s) {
    const int i = c.index[s];
    a(i) = T(c.half[s]) * y(i) + T(c.alpha[s]) * k1(i);
  }
  f(a, k2);
  stage = y + h2 * k2;
  for (int s = 0; s < S; ++s) {
    const int i = c.index[s];
    stage(i) = T(c.half[s]) * y(i) + T(c.alpha[s]) * k2(i);
  }
  f(stage, k3);
  for (int s = 0; s < S; ++s) {
    // c = E½∘a + α∘(2N(b) − N(y)), from a before stage is overwritten.
    const int i = c.index[s];
    a(i) = T(c.half[s]) * a(i) + T(c.alpha[s]) * (T(2) * k3(i) - k1(i));
  }
  stage = y + h * k3;
  for (int s = 0; s < S; ++s) stage(c.index[s]) = a(c.index[s]);
  f(stage, k4);
  std::array<T, S> stiff;
  for (int s = 0; s < S; ++s) {
    const int i = c.index[s];
    stiff[s] = T(c.full[s]) * y(i) + T(c.f1[s]) * k1(i) + T(c.f2[s]) * (k2(i) + k3(i)) +
               T(c.f3[s]) * k4(i);
  }
  y += (h / T(6)) * (k1 + T(2) * k2 + T(2) * k3 + k4);
  for (int s = 0; s < S; ++s) y(c.index[s]) = stiff[s];
}

/// Advance y by `h` (equal to c.h). `f(const Vec& y, Vec& dy)` evaluates N: the derivative,
/// except that the stiff entries listed in c leave out their −λ·y term. T may be a
/// ceres::Jet; the coefficients are plain numbers (they depend on R and L, never on θ).
template <typename T, int N, int... Index, typename F>
void EtdRk4Step(const F& f, const EtdRk4Coefficients<N, Index...>& c, double h_step,
                Eigen::Matrix<T, N, 1>& y) {
  Eigen::Matrix<T, N, 1> k1;
  f(y, k1);
  EtdRk4StepFrom(f, c, h_step, k1, y);
}

}  // namespace fhc::model
