#include "fhc/control/ts_network.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace fhc::control
