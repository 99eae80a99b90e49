#include "fhc/control/joint_controller.h"

#include <cmath>
#include <string>

#include "fhc/core/math.h"
#include "fhc/core/status.h"

namespace fhc::control {

NeuroFuzzyJointController::NeuroFuzzyJointController(const JointControllerParams& params)
    : params_(params), feedback_(params.feedback) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw Error(ExitCode::kConfig, "joint controller: " + what);
  };
  require((params.ff_scales.array() > 0.0).all(), "ff_scales must all be > 0");
  require(params.ff_sigma > 0.0, "ff_sigma must be > 0");
  require(params.rate_filter_tau >= 0.0, "rate_filter_tau must be >= 0 s");
  require(params.voltage_limit > 0.0, "voltage_limit must be > 0 V");
  require(params.learning.rate >= 0.0 && params.learning.momentum >= 0.0 &&
              params.learning.momentum < 1.0,
          "learning rate must be >= 0 and momentum in [0, 1)");
  require(params.learning.max_step > 0.0 && params.learning.output_limit > 0.0,
          "learning max_step and output_limit must be > 0");
  network_.Configure(params.ff_centres, params.ff_scales, params.ff_sigma, params.learning);
}

void NeuroFuzzyJointController::Reset(double q0) noexcept {
  feedback_.Reset();
  previous_q_ = q0;
  rate_ = 0.0;
  u_fb_ = u_ff_ = 0.0;
}

double NeuroFuzzyJointController::Step(double q_ref, const JointTarget& desired, double q_measured,
                                       double ts) noexcept {
  // Filtered backward difference: exact discretisation of 1/(τs + 1) on Δq/ts.
  const double raw_rate = (q_measured - previous_q_) / ts;
  previous_q_ = q_measured;
  if (ts != cached_ts_) {
    cached_ts_ = ts;
    rate_alpha_ = params_.rate_filter_tau > 0.0 ? -std::expm1(-ts / params_.rate_filter_tau) : 1.0;
  }
  rate_ += rate_alpha_ * (raw_rate - rate_);

  u_ff_ = network_.Evaluate(Eigen::Vector3d(desired.q, desired.qd, desired.qdd));
  u_fb_ = feedback_.Step(q_ref - q_measured, desired.qd - rate_, ts);
  network_.Learn(u_fb_);
  return Saturate(u_ff_ + u_fb_, params_.voltage_limit);
}

}  // namespace fhc::control
