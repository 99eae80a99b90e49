// ETDRK4 (etdrk4.h): exact for a constant forcing whatever h·λ (the steady current of a held
// voltage), accurate far beyond classic RK4's stability limit, fourth order on the drive
// pole, classic RK4 bit for bit on the entries it is not told about, and on Jets the
// derivative of the step is the derivative of the solution.
#include "fhc/model/etdrk4.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>

namespace fhc::model {
namespace {

// y0 = t (a clock, y0' = 1), y1' = −λ·y1 + cos t, y2' = y1 (classic entry driven by y1).
// Exact: y1 = (λ·cos t + sin t)/(λ² + 1) + C·e^(−λt), y2 = ∫ y1.
struct Forced {
  double lambda;
  template <typename T>
  void operator()(const Eigen::Matrix<T, 3, 1>& y, Eigen::Matrix<T, 3, 1>& dy) const {
    using std::cos;
    dy(0) = T(1);
    dy(1) = cos(y(0));  // N: the forcing only, −λ·y1 is the integrator's
    dy(2) = y(1);
  }
  // Closed form from y(0) = (0, y10, 0).
  Eigen::Vector3d Exact(double t, double y10) const {
    const double l = lambda, d = l * l + 1.0;
    const double c = y10 - l / d;
    const double y1 = (l * std::cos(t) + std::sin(t)) / d + c * std::exp(-l * t);
    const double y2 = (l * std::sin(t) - std::cos(t) + 1.0) / d + c * (1.0 - std::exp(-l * t)) / l;
    return {t, y1, y2};
  }
};

Eigen::Vector3d Integrate(const Forced& f, double t_end, int steps, double y10) {
  const double h = t_end / steps;
  const EtdRk4Coefficients<3, 1> c(h, {f.lambda});
  Eigen::Vector3d y(0.0, y10, 0.0);
  for (int k = 0; k < steps; ++k) EtdRk4Step(f, c, h, y);
  return y;
}

TEST(EtdRk4, ConstantForcingIsExactAtEveryStepSize) {
  // i' = −λ·i + g: i(t) = g/λ + (i0 − g/λ)·e^(−λt) to rounding, for h·λ from 1e-3 (series
  // φ-functions) through 1 (the switch to closed forms) to 100.
  for (const double hl : {1e-3, 0.3, 0.999, 1.0, 2.27, 4.5, 100.0}) {
    const double lambda = 9083.0, h = hl / lambda, g = 5e4, i0 = -3.0;
    const EtdRk4Coefficients<1, 0> c(h, {lambda});
    auto f = [&](const Eigen::Matrix<double, 1, 1>&, Eigen::Matrix<double, 1, 1>& dy) {
      dy(0) = g;
    };
    Eigen::Matrix<double, 1, 1> y(i0);
    for (int k = 1; k <= 20; ++k) {
      EtdRk4Step(f, c, h, y);
      const double exact = g / lambda + (i0 - g / lambda) * std::exp(-lambda * h * k);
      ASSERT_NEAR(y(0), exact, 1e-13 * (std::abs(i0) + g / lambda))
          << "h*lambda " << hl << " step " << k;
    }
  }
}

TEST(EtdRk4, PhiFunctionsAreContinuousAcrossTheSeriesSwitch) {
  double a1, a2, a3, b1, b2, b3;
  EtdRk4Coefficients<1, 1>::Phi(std::nextafter(-1.0, 0.0), a1, a2, a3);  // series
  EtdRk4Coefficients<1, 1>::Phi(-1.0, b1, b2, b3);                       // closed form
  EXPECT_NEAR(a1, b1, 1e-14);
  EXPECT_NEAR(a2, b2, 1e-14);
  EXPECT_NEAR(a3, b3, 1e-14);
  // φ_k(0) = 1/k!.
  EtdRk4Coefficients<1, 1>::Phi(0.0, a1, a2, a3);
  EXPECT_EQ(a1, 1.0);
  EXPECT_EQ(a2, 0.5);
  EXPECT_DOUBLE_EQ(a3, 1.0 / 6.0);
  // Closed form at z = −1: φ1 = 1 − 1/e, φ2 = 1/e, φ3 = 1/2 − 1/e.
  const long double e = std::exp(-1.0L);
  EXPECT_NEAR(b1, static_cast<double>(1.0L - e), 1e-15);
  EXPECT_NEAR(b2, static_cast<double>(e), 1e-15);
  EXPECT_NEAR(b3, static_cast<double>(0.5L - e), 1e-15);
}

TEST(EtdRk4, AccurateOnAStiffPoleFarBeyondClassicRk4Stability) {
  // λ = 1e5 1/s with h = 1 ms: h·λ = 100, where classic RK4 (limit 2.785) explodes.
  const Forced f{1e5};
  // From the forced response: y1 and its integral y2 stay on the exact solution.
  const double y_forced = f.lambda / (f.lambda * f.lambda + 1.0);
  Eigen::Vector3d y = Integrate(f, 0.5, 500, y_forced);
  Eigen::Vector3d exact = f.Exact(0.5, y_forced);
  EXPECT_NEAR(y(1), exact(1), 1e-12);
  EXPECT_NEAR(y(2), exact(2), 1e-9);  // y2 ≈ 4.8e-6: 2e-4 of it (measured 1.9e-10)
  // A unit initial transient vanishes within the first step (e^(−100)). Its area 1/λ in the
  // classic entry y2 is what a step this long cannot resolve: Simpson's weight h/6 on the
  // step's initial value replaces it, a bounded error of h/6 − 1/λ.
  y = Integrate(f, 0.5, 500, 1.0);
  exact = f.Exact(0.5, 1.0);
  EXPECT_NEAR(y(1), exact(1), 1e-12);
  EXPECT_NEAR(y(2) - exact(2), 1e-3 / 6.0 - 1.0 / f.lambda, 1e-8);
}

TEST(EtdRk4, FourthOrderOnTheDrivePole) {
  // The lab drive: R/L = 9083 1/s. Halving h from 0.5 ms divides the error by ≈ 16.
  const Forced f{9083.0};
  std::array<double, 3> err{};
  for (int i = 0; i < 3; ++i) {
    const int steps = 40 << i;  // h = 0.5, 0.25, 0.125 ms over 20 ms
    err[i] = (Integrate(f, 0.02, steps, 2e-3) - f.Exact(0.02, 2e-3)).norm();
  }
  EXPECT_LT(err[0], 1e-7);
  for (int i = 0; i + 1 < 3; ++i) {
    const double order = std::log2(err[i] / err[i + 1]);
    EXPECT_GT(order, 3.3) << "h ratio 2: errors " << err[i] << " -> " << err[i + 1];
  }
}

TEST(EtdRk4, UnlistedEntriesTakeClassicRk4BitForBit) {
  // A pendulum: entry 0 is not listed and must take exactly the textbook RK4 step; entry 1
  // is listed with λ = 0, whose coefficients are RK4's up to rounding.
  auto f = [](const Eigen::Vector2d& y, Eigen::Vector2d& dy) {
    dy(0) = y(1);
    dy(1) = -9.81 * std::sin(y(0));
  };
  const EtdRk4Coefficients<2, 1> c(1e-2, {0.0});
  Eigen::Vector2d y(1.2, -0.3), z = y;
  const double h = 1e-2;
  for (int k = 0; k < 100; ++k) {
    EtdRk4Step(f, c, h, y);
    Eigen::Vector2d k1, k2, k3, k4;
    f(z, k1);
    f(z + (0.5 * h) * k1, k2);
    f(z + (0.5 * h) * k2, k3);
    f(z + h * k3, k4);
    z(0) += (h / 6.0) * (k1(0) + 2.0 * k2(0) + 2.0 * k3(0) + k4(0));
    z(1) += (h / 6.0) * (k1(1) + 2.0 * k2(1) + 2.0 * k3(1) + k4(1));
    ASSERT_EQ(std::memcmp(&y(0), &z(0), sizeof(double)), 0) << "step " << k;
    ASSERT_NEAR(y(1), z(1), 1e-15 * (1.0 + std::abs(z(1))));
    y(1) = z(1);  // keep both on the same trajectory
  }
}

TEST(EtdRk4, JetDerivativeMatchesTheClosedForm) {
  // d y1(t)/d y10 = e^(−λt): the propagators enter the Jet like any constant (N does not
  // depend on y1, so the step's derivative is exactly E per step).
  using Jet = ceres::Jet<double, 1>;
  const Forced f{2000.0};
  const double h = 1e-3;
  const EtdRk4Coefficients<3, 1> c(h, {f.lambda});
  Eigen::Matrix<Jet, 3, 1> y(Jet(0.0), Jet(0.5, 0), Jet(0.0));
  for (int k = 0; k < 2; ++k) EtdRk4Step(f, c, h, y);
  EXPECT_NEAR(y(1).v[0], std::exp(-f.lambda * 2e-3), 1e-15);
  EXPECT_NEAR(y(1).a, f.Exact(2e-3, 0.5)(1), 1e-9);
}

// Two stiff currents driven by a pendulum-like pair, written twice: stiff entries at 1, 2
// (contiguous: the step updates them as one segment of doubles) and the same system permuted
// so they sit at 0, 2 (the per-entry loops). Both must give the same bits at every step.
template <int A, int B, int P, int Q>
struct TwoPoles {
  // Indices of the two stiff entries (A, B) and of the classic pair (P, Q) in y.
  template <typename T>
  void operator()(const Eigen::Matrix<T, 4, 1>& y, Eigen::Matrix<T, 4, 1>& dy) const {
    using std::sin;
    dy(P) = y(Q);
    dy(Q) = T(-9.81) * sin(y(P)) + T(0.3) * y(A) - T(0.2) * y(B);
    dy(A) = T(2.0) - T(0.7) * y(Q);  // forcing only: −λ·y is the integrator's
    dy(B) = T(-1.5) * sin(y(P));
  }
};

TEST(EtdRk4, ContiguousStiffEntriesGiveTheLoopsBitsBitForBit) {
  const double h = 2.5e-4;
  const std::array<double, 2> rates{9.1e3, 4.4e3};  // h·λ = 2.3 and 1.1
  const EtdRk4Coefficients<4, 1, 2> contiguous(h, rates);
  const EtdRk4Coefficients<4, 0, 2> scattered(h, rates);
  const TwoPoles<1, 2, 0, 3> f;  // stiff 1, 2; pendulum angle 0, speed 3
  const TwoPoles<0, 2, 1, 3> g;  // stiff 0, 2; pendulum angle 1, speed 3
  Eigen::Vector4d y(1.2, 0.4, -0.8, -0.3);
  Eigen::Vector4d z(0.4, 1.2, -0.8, -0.3);  // y with entries 0 and 1 exchanged
  for (int k = 0; k < 400; ++k) {
    EtdRk4Step(f, contiguous, h, y);
    EtdRk4Step(g, scattered, h, z);
    const Eigen::Vector4d z_as_y(z(1), z(0), z(2), z(3));
    ASSERT_EQ(std::memcmp(y.data(), z_as_y.data(), sizeof(double) * 4), 0) << "step " << k;
  }
  EXPECT_GT(std::abs(y(0) - 1.2), 1e-3);  // the pendulum moved
  EXPECT_GT(std::abs(y(1)), 1e-4);        // and the currents are not trivially zero
}

}  // namespace
}  // namespace fhc::model
