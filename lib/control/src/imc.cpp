#include "fhc/control/imc.h"

#include <cmath>
#include <string>

#include "fhc/core/math.h"
#include "fhc/core/status.h"

namespace fhc::control {

CartesianImc::CartesianImc(const ImcParams& params) : params_(params), tau_m_(params.model_tau) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw Error(ExitCode::kConfig, "Cartesian IMC: " + what);
  };
  require(params.lambda > 0.0, "lambda must be > 0 s");
  require(params.model_tau_min > 0.0 && params.model_tau_min <= params.model_tau &&
              params.model_tau <= params.model_tau_max,
          "need 0 < model_tau_min <= model_tau <= model_tau_max");
  require(params.adapt_rate >= 0.0, "adapt_rate must be >= 0");
  require(params.max_correction > 0.0, "max_correction must be > 0 m");
}

void CartesianImc::Reset() noexcept {
  x_hat_.setZero();
  lagged_.setZero();
  filter_.setZero();
  correction_.setZero();
  d_hat_.setZero();
  sensitivity_.setZero();
  tau_m_ = params_.model_tau;
}

void CartesianImc::set_model_tau(double tau) noexcept {
  tau_m_ = Saturate(tau, params_.model_tau_min, params_.model_tau_max);
}

Eigen::Vector2d CartesianImc::Step(const Eigen::Vector2d& taught, const Eigen::Vector2d& shift,
                                   const Eigen::Vector2d& measured, double ts) noexcept {
  // Forward model: the lag responds to last tick's correction (the plant responds to what
  // was sent). Exact discretisation: y ← y + a (δc − y), a = 1 − exp(−ts/τ_m).
  if (ts != cached_ts_ || tau_m_ != cached_tau_) {
    cached_ts_ = ts;
    cached_tau_ = tau_m_;
    lag_a_ = -std::expm1(-ts / tau_m_);
    // ∂a/∂τ_m = −(ts/τ_m²) exp(−ts/τ_m), for the sensitivity recursion below.
    lag_da_ = -(ts / (tau_m_ * tau_m_)) * std::exp(-ts / tau_m_);
    filter_b_ = -std::expm1(-ts / params_.lambda);
  }
  const double a = lag_a_;
  // ∂y/∂τ_m recursion (for the gradient of ½‖x − x̂‖² w.r.t. τ_m):
  // s ← (1 − a) s + (∂a/∂τ_m)(δc − y).
  const double da = lag_da_;
  sensitivity_ = (1.0 - a) * sensitivity_ + da * (correction_ - lagged_);
  lagged_ += a * (correction_ - lagged_);
  x_hat_ = taught + lagged_;

  d_hat_ = measured - x_hat_;
  if (params_.adapt_rate > 0.0) {
    // Normalised gradient step on τ_m; the model error d̂ is dominated by disturbances, so
    // the rate is small and τ_m is bounded.
    const double norm = 1e-12 + sensitivity_.squaredNorm();
    set_model_tau(tau_m_ + params_.adapt_rate * d_hat_.dot(sensitivity_) / norm * ts);
  }

  const Eigen::Vector2d v = shift - d_hat_;
  filter_ += filter_b_ * (v - filter_);
  const Eigen::Vector2d filter_rate = (v - filter_) / params_.lambda;
  for (int i = 0; i < 2; ++i) {
    correction_[i] = Saturate(filter_[i] + tau_m_ * filter_rate[i], params_.max_correction);
  }
  return taught + correction_;
}

}  // namespace fhc::control
