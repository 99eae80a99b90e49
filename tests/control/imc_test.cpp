#include "fhc/control/imc.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fhc/core/status.h"

namespace fhc::control {
namespace {

// A stand-in for "robot with joint loops closed" exactly as the IMC models it: the taught
// path x_d is followed without lag, corrections c − x_d through a first-order lag, plus an
// additive output disturbance. Exact discretisation, like the IMC's own model.
struct LagPlant {
  double tau;
  Eigen::Vector2d lagged = Eigen::Vector2d::Zero();
  Eigen::Vector2d Step(const Eigen::Vector2d& taught, const Eigen::Vector2d& command, double ts) {
    lagged += -std::expm1(-ts / tau) * ((command - taught) - lagged);
    return taught + lagged;
  }
};

TEST(CartesianImc, WithAnExactModelAShiftArrivesThroughTheImcFilter) {
  const double ts = 1e-3, lambda = 0.05;
  CartesianImc imc(ImcParams{.lambda = lambda, .model_tau = 0.02});
  LagPlant plant{0.02};
  imc.Reset();
  const Eigen::Vector2d taught(0.3, 0.1);
  Eigen::Vector2d x = taught;
  const Eigen::Vector2d shift(0.01, -0.005);
  const int n_lambda = static_cast<int>(lambda / ts);
  for (int k = 0; k < n_lambda; ++k) {
    const Eigen::Vector2d c = imc.Step(taught, shift, x, ts);
    x = plant.Step(taught, c, ts);
  }
  // x − x_d = F(s)·R = R/(λs+1): after t = λ the step response is 1 − 1/e. The one-tick
  // delay between command and model update shifts it by ≤ ts/λ = 2% of the step.
  EXPECT_NEAR((x - taught).x() / shift.x(), 1.0 - std::exp(-1.0), 0.02);
  EXPECT_NEAR((x - taught).y() / shift.y(), 1.0 - std::exp(-1.0), 0.02);
  EXPECT_LT(imc.disturbance_estimate().norm(), 1e-12) << "exact model ⇒ no mismatch";
}

TEST(CartesianImc, TaughtMotionIsNotDelayedByTheFilter) {
  // A moving taught path with no shift and no disturbance: the command is the taught path
  // itself, so a plant that follows it exactly has zero error (no λ·ẋ_d lag).
  const double ts = 1e-3;
  CartesianImc imc(ImcParams{.lambda = 0.05, .model_tau = 0.02});
  LagPlant plant{0.02};
  imc.Reset();
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector2d taught(0.3 + 0.1 * std::sin(2.0 * k * ts), 0.1);
    const Eigen::Vector2d c =
        imc.Step(taught, Eigen::Vector2d::Zero(), plant.Step(taught, taught, ts), ts);
    worst = std::max(worst, (c - taught).norm());
  }
  EXPECT_LT(worst, 1e-15);
}

TEST(CartesianImc, ConstantDisturbanceLeavesNoSteadyStateErrorEvenWithAWrongModel) {
  const double ts = 1e-3;
  CartesianImc imc(ImcParams{.lambda = 0.03, .model_tau = 0.02});
  LagPlant plant{0.035};  // 75% slower than the model believes
  const Eigen::Vector2d taught(0.3, 0.1);
  imc.Reset();
  const Eigen::Vector2d disturbance(0.004, -0.002);  // 4 mm, 2 mm load offset, from t = 0
  Eigen::Vector2d x = taught + disturbance;
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector2d c = imc.Step(taught, Eigen::Vector2d::Zero(), x, ts);
    x = plant.Step(taught, c, ts) + disturbance;
  }
  EXPECT_LT((x - taught).norm(), 1e-7) << "IMC must cancel a constant disturbance within 1 s";
  EXPECT_NEAR(imc.disturbance_estimate().x(), disturbance.x(), 1e-6);
}

TEST(CartesianImc, AdaptationMovesTheModelTowardsThePlant) {
  const double ts = 1e-3;
  CartesianImc imc(ImcParams{.lambda = 0.03,
                             .model_tau = 0.01,
                             .model_tau_min = 0.005,
                             .model_tau_max = 0.2,
                             .adapt_rate = 0.5});
  LagPlant plant{0.04};
  imc.Reset();
  const Eigen::Vector2d taught(0.3, 0.1);
  Eigen::Vector2d x = taught;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * ts;
    const Eigen::Vector2d shift(0.01 * std::sin(2.0 * t), 0.01 * std::cos(3.0 * t));
    x = plant.Step(taught, imc.Step(taught, shift, x, ts), ts);
  }
  RecordProperty("model_tau", std::to_string(imc.model_tau()));
  EXPECT_GT(imc.model_tau(), 0.02) << "τ_m should move from 10 ms towards the plant's 40 ms";
  EXPECT_LT(imc.model_tau(), 0.06);
}

TEST(CartesianImc, RejectsBadParameters) {
  EXPECT_THROW(CartesianImc(ImcParams{.lambda = 0.0}), Error);
  EXPECT_THROW(CartesianImc(ImcParams{.model_tau = 0.5}), Error);  // above model_tau_max
  EXPECT_THROW(CartesianImc(ImcParams{.max_correction = 0.0}), Error);
}

}  // namespace
}  // namespace fhc::control
