// Cartesian internal model controller of one robot (paper Fig. 3; DESIGN §5; a reconstruction
// of Pham & Fahmy 2005b, which is not available to us).
//
// The "plant" seen by this loop is the robot with its joint loops closed. Its feedforward
// networks drive the joints along the taught trajectory, so the model assumes the taught
// motion x_d(t) is followed without lag and only corrections δc = c − x_d go through the
// closed joint loops, modelled as a first-order lag per axis:
//     x̂ = x_d + y,   y' = (δc − y) / τ_m,
// whose time constant τ_m may be adapted online by normalised gradient descent on the model
// error (the learning joint loops change their speed). Mismatch feedback d̂ = x − x̂ carries
// everything the model does not explain: load changes, tissue forces, imperfect
// feedforward. The IMC controller Q = M⁻¹·F with the filter F = 1/(λs + 1) acts on the
// deviation wanted from the taught path, the coordinator's shift R_i minus the disturbance:
//     f' = (v − f) / λ,  v = R_i − d̂,   δc = f + τ_m f'   (exact inverse of the lag on f),
// so with an exact model x = x_d + F·R_i + (1 − F)·d: the taught motion is followed with no
// filter lag, a shift R_i arrives through F, and a constant disturbance d is removed in
// steady state (F(0) = 1) — IMC's integral action. The coordinator's compensation enters
// only as a shift of the reference, x_ref = x_d + R_i (paper §3), never by changing the
// controller. (Filtering the whole reference r = x_d + R_i instead would make the cuff lag
// the taught motion by λ·ẋ_d, several millimetres at therapy speeds.)
#pragma once

#include <Eigen/Core>

namespace fhc::control {

struct ImcParams {
  double lambda = 0.03;     ///< s: IMC filter time constant λ
  double model_tau = 0.02;  ///< s: initial forward-model time constant τ_m
  double model_tau_min = 0.005;
  double model_tau_max = 0.2;
  double adapt_rate = 0.0;       ///< normalised gradient step for τ_m (0 = fixed model)
  double max_correction = 0.02;  ///< m: bound on |δc| per axis (the IMC never moves the
                                 ///< command further than this from the taught path)
};

class CartesianImc {
 public:
  CartesianImc() = default;
  /// Throws fhc::Error (kConfig) for non-positive time constants or bounds.
  explicit CartesianImc(const ImcParams& params);

  /// Start at rest: no correction, no mismatch (no bump at the first tick).
  void Reset() noexcept;

  /// One tick: taught position x_d (m), coordinator shift R_i (m), measured position x (m),
  /// sample time ts (s). Returns the Cartesian command c = x_d + δc (m) for inverse
  /// kinematics.
  Eigen::Vector2d Step(const Eigen::Vector2d& taught, const Eigen::Vector2d& shift,
                       const Eigen::Vector2d& measured, double ts) noexcept;

  const Eigen::Vector2d& disturbance_estimate() const noexcept { return d_hat_; }
  /// Model output x̂ of the last tick (m).
  const Eigen::Vector2d& model_output() const noexcept { return x_hat_; }
  /// Correction δc of the last tick (m).
  const Eigen::Vector2d& correction() const noexcept { return correction_; }
  double model_tau() const noexcept { return tau_m_; }
  void set_model_tau(double tau) noexcept;
  const ImcParams& params() const noexcept { return params_; }

 private:
  ImcParams params_{};
  Eigen::Vector2d x_hat_ = Eigen::Vector2d::Zero();       // forward-model output x_d + y
  Eigen::Vector2d lagged_ = Eigen::Vector2d::Zero();      // y: model response to δc
  Eigen::Vector2d filter_ = Eigen::Vector2d::Zero();      // F(R − d̂)
  Eigen::Vector2d correction_ = Eigen::Vector2d::Zero();  // δc of the previous tick
  Eigen::Vector2d d_hat_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d sensitivity_ = Eigen::Vector2d::Zero();  // ∂x̂/∂τ_m, for adaptation
  double tau_m_ = 0.02;
  // Discretisation coefficients, recomputed only when ts or τ_m change (exp is the costliest
  // part of a tick).
  double cached_ts_ = -1.0, cached_tau_ = -1.0;
  double lag_a_ = 0.0, lag_da_ = 0.0, filter_b_ = 0.0;
};

}  // namespace fhc::control
