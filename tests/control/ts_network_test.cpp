#include "fhc/control/ts_network.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace fhc::control {
namespace {

using Net = TakagiSugenoNetwork<3, 3>;

// A smooth nonlinear "inverse dynamics" the network has to discover from its error signal
// alone: linear terms (back-EMF, inertia) plus a smoothed Coulomb step in the velocity.
double Target(const Net::Input& x) {
  return 0.5 + 4.0 * x[1] + 2.0 * x[2] + 1.5 * std::tanh(20.0 * x[1]) + 0.3 * x[0];
}

Net MakeNet(double rate) {
  Net net;
  net.Configure(Net::Input::Zero(), Net::Input(1.0, 1.0, 1.0), 0.5,
                TsLearning{.rate = rate, .momentum = 0.5, .max_step = 0.5});
  return net;
}

double RmsError(Net& net, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double sum = 0;
  for (int i = 0; i < 2000; ++i) {
    const Net::Input x(u(rng), u(rng), u(rng));
    const double e = Target(x) - net.Evaluate(x);
    sum += e * e;
  }
  return std::sqrt(sum / 2000);
}

TEST(TakagiSugenoNetwork, FeedbackErrorLearningConvergesToTheTarget) {
  Net net = MakeNet(0.5);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const bool was = net.learning_enabled();
  net.SetLearningEnabled(false);
  const double before = RmsError(net, rng);
  net.SetLearningEnabled(was);
  for (int i = 0; i < 200000; ++i) {
    const Net::Input x(u(rng), u(rng), u(rng));
    const double y = net.Evaluate(x);
    net.Learn(Target(x) - y);  // the residual a feedback loop would have to supply
  }
  net.SetLearningEnabled(false);
  const double after = RmsError(net, rng);
  // The local linear models cannot represent the tanh step exactly; 10× below the untrained
  // error is a clear, conservative sign of learning (typical: ~30×).
  EXPECT_LT(after, before / 10.0) << "before " << before << " after " << after;
}

TEST(TakagiSugenoNetwork, FrozenNetworkKeepsItsWeightsAndRestoreReproducesOutput) {
  Net net = MakeNet(0.5);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 5000; ++i) {
    const Net::Input x(u(rng), u(rng), u(rng));
    net.Learn(Target(x) - net.Evaluate(x));
  }
  const Net::Weights saved = net.weights();
  net.SetLearningEnabled(false);
  const Net::Input probe(0.1, -0.3, 0.7);
  const double y = net.Evaluate(probe);
  net.Learn(100.0);
  EXPECT_EQ(net.weights(), saved) << "a frozen network must not change";

  Net restored = MakeNet(0.5);
  restored.SetWeights(saved);
  EXPECT_DOUBLE_EQ(restored.Evaluate(probe), y);
}

TEST(TakagiSugenoNetwork, OutputIsClippedAndStepsAreBounded) {
  Net net;
  net.Configure(Net::Input::Zero(), Net::Input(1.0, 1.0, 1.0), 0.5,
                TsLearning{.rate = 1.0, .momentum = 0.0, .max_step = 0.01, .output_limit = 2.0});
  const Net::Input x(0.0, 0.0, 0.0);
  net.Evaluate(x);
  net.Learn(1e6);
  EXPECT_LE(net.weights().cwiseAbs().maxCoeff(), 0.01 + 1e-15);
  for (int i = 0; i < 100000; ++i) {
    net.Evaluate(x);
    net.Learn(1e6);
  }
  EXPECT_DOUBLE_EQ(net.Evaluate(x), 2.0);
}

// The network's definition evaluated directly in long double: 27 Gaussian rule strengths
// w_r = Π_k exp(−(z_k − c)²/2σ²) normalised by their sum, y = Σ_r ŵ_r·θ_rᵀ·φ. The network
// computes each input's memberships with one exp and normalises per input; both must agree
// to rounding, also where a direct evaluation in double would lose its memberships.
long double DirectOutput(const Net::Weights& theta, const Net::Input& z, double sigma) {
  long double w[Net::kRules];
  long double total = 0;
  for (int r = 0; r < Net::kRules; ++r) {
    long double e = 0;
    for (int k = 0, rest = r; k < 3; ++k, rest /= 3) {
      const long double d = static_cast<long double>(z[k]) - (-1.0L + (rest % 3));
      e += d * d;
    }
    w[r] = std::exp(-e / (2.0L * sigma * sigma));
    total += w[r];
  }
  long double y = 0;
  for (int r = 0; r < Net::kRules; ++r) {
    long double lm = theta(0, r);
    for (int k = 0; k < 3; ++k) lm += theta(k + 1, r) * static_cast<long double>(z[k]);
    y += w[r] / total * lm;
  }
  return y;
}

TEST(TakagiSugenoNetwork, OutputEqualsTheNormalisedGaussianRuleBlend) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Net::Weights theta;
  for (int i = 0; i < theta.size(); ++i) theta.data()[i] = 2.0 * u(rng);
  for (const double sigma : {0.6, 0.25, 1.5, 0.05}) {
    Net net;
    net.Configure(Net::Input::Zero(), Net::Input(1.0, 1.0, 1.0), sigma,
                  TsLearning{.output_limit = 1e9});
    net.SetWeights(theta);
    double worst = 0;
    for (int i = 0; i < 2000; ++i) {
      // Beyond ±1 too (the inputs are clipped at ±1.5), and exactly on centres and midpoints.
      Net::Input z(1.5 * u(rng), 1.5 * u(rng), 1.5 * u(rng));
      if (i < 27) z = Net::Input(i % 3 - 1.0, (i / 3) % 3 * 0.5 - 0.5, i / 9 * 1.25 - 1.25);
      const double y = net.Evaluate(z);
      ASSERT_TRUE(std::isfinite(y)) << "sigma " << sigma;
      worst = std::max(worst, static_cast<double>(std::fabs(y - DirectOutput(theta, z, sigma))));
    }
    // |y| is a few V at most; rounding of ~30 products and sums stays near 1e-15.
    EXPECT_LT(worst, 1e-13) << "sigma " << sigma;
  }
}

}  // namespace
}  // namespace fhc::control
