// Cartesian internal model controller of one robot (paper Fig. 3; DESIGN §5; a reconstruction
// of Pham & Fahmy 2005b, which is not available to us).
//
// The "plant" seen by this loop is the robot with its joint loops closed: command c (m, table
// frame) in, measured cuff position x out. Its forward model is a first-order lag per axis,
//     x̂' = (c − x̂) / τ_m,
// whose time constant τ_m is adapted online by normalised gradient descent on the model
// error (the neuro-fuzzy joint loops learn, so their closed-loop speed drifts; a fixed τ_m
// would leave the mismatch to the disturbance channel and slow the correction). Mismatch
// feedback d̂ = x − x̂ carries everything the model does not explain: load changes, tissue
// forces, model error. The IMC controller is Q = M⁻¹·F with the filter F = 1/(λs + 1):
//     f' = (v − f) / λ,  v = r − d̂,   c = f + τ_m f'   (exact inverse of the lag on f),
// so the loop from r to x is F when the model is exact, and under a constant disturbance d̂ → d
// and the steady-state error is zero (F(0) = 1) — IMC's integral action. The coordinator's
// compensation enters only as a shift of the reference, r = x_d + R_i (paper §3).
#pragma once

#include <Eigen/Core>

namespace fhc::control {

struct ImcParams {
  double lambda = 0.03;        ///< s: IMC filter time constant λ
  double model_tau = 0.02;     ///< s: initial forward-model time constant τ_m
  double model_tau_min = 0.005;
  double model_tau_max = 0.2;
  double adapt_rate = 0.0;     ///< normalised gradient step for τ_m (0 = fixed model)
  double max_correction = 0.02;  ///< m: bound on |c − r| per axis (the IMC never moves the
                                 ///< command further than this from the reference)
};

class CartesianImc {
 public:
  CartesianImc() = default;
  /// Throws fhc::Error (kConfig) for non-positive time constants or bounds.
  explicit CartesianImc(const ImcParams& params);

  /// Start at rest with command, model and filter at `x0` (no bump at the first tick).
  void Reset(const Eigen::Vector2d& x0) noexcept;

  /// One tick: reference r (m), measured position x (m), sample time ts (s). Returns the
  /// Cartesian command c (m) for inverse kinematics.
  Eigen::Vector2d Step(const Eigen::Vector2d& reference, const Eigen::Vector2d& measured, double ts) noexcept;

  const Eigen::Vector2d& disturbance_estimate() const noexcept { return d_hat_; }
  const Eigen::Vector2d& model_output() const noexcept { return x_hat_; }
  double model_tau() const noexcept { return tau_m_; }
  void set_model_tau(double tau) noexcept;
  const ImcParams& params() const noexcept { return params_; }

 private:
  ImcParams params_{};
  Eigen::Vector2d x_hat_ = Eigen::Vector2d::Zero();    // forward-model output
  Eigen::Vector2d filter_ = Eigen::Vector2d::Zero();   // F(r − d̂)
  Eigen::Vector2d command_ = Eigen::Vector2d::Zero();  // c of the previous tick
  Eigen::Vector2d d_hat_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d sensitivity_ = Eigen::Vector2d::Zero();  // ∂x̂/∂τ_m, for adaptation
  double tau_m_ = 0.02;
};

}  // namespace fhc::control
