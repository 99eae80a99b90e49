// Neuro-fuzzy joint controller of one joint (paper Fig. 2; DESIGN §5):
//     u = sat(u_ff + u_fb),
//     u_fb = fuzzy PD(+I) on e = q_ref − q and ė = q̇_d − q̂̇   (V),
//     u_ff = Takagi–Sugeno network on (q_d, q̇_d, q̈_d)       (V),
// the network trained online by feedback-error learning with u_fb as its error signal.
// The joint rate q̂̇ is the backward difference of the measured (quantised) angle through a
// first-order low-pass (time constant rate_filter_tau), because a raw 1 kHz difference of a
// 14-bit potentiometer jumps by ~0.4 rad/s per count.
#pragma once

#include <Eigen/Core>

#include "fhc/control/fuzzy_pd.h"
#include "fhc/control/ts_network.h"

namespace fhc::control {

/// Feedforward network of the joint controller: inputs q_d, q̇_d, q̈_d, three Gaussian terms
/// each (27 local linear models).
using FeedforwardNetwork = TakagiSugenoNetwork<3, 3>;

struct JointControllerParams {
  FuzzyPdParams feedback{};
  TsLearning learning{};
  /// Normalisation of the network inputs (q_d, q̇_d, q̈_d): the centre of the range the
  /// exercises cover and its half-width (rad, rad/s, rad/s²).
  Eigen::Vector3d ff_centres{0.0, 0.0, 0.0};
  Eigen::Vector3d ff_scales{1.0, 1.0, 4.0};
  double ff_sigma = 0.6;           ///< Gaussian width in normalised units
  double rate_filter_tau = 0.004;  ///< s
  double voltage_limit = 24.0;     ///< V: the amplifier's command range
};

/// Desired joint motion for one tick (from IK of the taught trajectory).
struct JointTarget {
  double q = 0.0, qd = 0.0, qdd = 0.0;
};

class NeuroFuzzyJointController {
 public:
  NeuroFuzzyJointController() = default;
  /// Throws fhc::Error (kConfig) for invalid parameters.
  explicit NeuroFuzzyJointController(const JointControllerParams& params);

  /// Start at rest at angle q0 (keeps the learned weights).
  void Reset(double q0) noexcept;

  /// One tick. q_ref: the joint reference from the Cartesian IMC (rad); desired: the taught
  /// motion for the feedforward; q_measured (rad); ts (s). Returns the voltage command (V).
  double Step(double q_ref, const JointTarget& desired, double q_measured, double ts) noexcept;

  double last_feedback() const noexcept { return u_fb_; }
  double last_feedforward() const noexcept { return u_ff_; }
  double rate_estimate() const noexcept { return rate_; }

  FeedforwardNetwork& network() noexcept { return network_; }
  const FeedforwardNetwork& network() const noexcept { return network_; }
  const JointControllerParams& params() const noexcept { return params_; }

 private:
  JointControllerParams params_{};
  FuzzyPd feedback_{};
  FeedforwardNetwork network_{};
  double previous_q_ = 0.0;
  double rate_ = 0.0;
  double u_fb_ = 0.0, u_ff_ = 0.0;
  double cached_ts_ = -1.0, rate_alpha_ = 1.0;  // filter coefficient for the last ts
};

}  // namespace fhc::control
