#include "fhc/coord/predictive_coordinator.h"

#include <string>

#include "fhc/fuzzy/spec.h"

namespace fhc::coord {

namespace {

[[noreturn]] void Bad(const std::string& what) {
  throw Error(ExitCode::kConfig, "coordinator: predictive." + what);
}

void CheckRange(const char* name, double v, double lo, double hi, const char* unit) {
  if (std::isfinite(v) && v >= lo && v <= hi) return;
  Bad(std::string(name) + " must be in [" + fuzzy::FormatNumber(lo) + ", " +
      fuzzy::FormatNumber(hi) + "] " + unit + ", got " + fuzzy::FormatNumber(v));
}

// 1 − exp(−dt/τ): the exact discretisation of x' = (u − x)/τ with u held over one period.
double HoldAlpha(double dt, double tau) { return -std::expm1(-dt / tau); }

}  // namespace

void Validate(const PredictiveParams& p) {
  CheckRange("lookahead", p.lookahead, 0.0, 1.0, "s");
  CheckRange("rate_filter_tau", p.rate_filter_tau, 1e-4, 1.0, "s");
  CheckRange("engage_ratio", p.engage_ratio, 0.05, 1.0, "");
  CheckRange("release_ratio", p.release_ratio, 0.0, 1.0, "");
  if (p.release_ratio >= p.engage_ratio) {
    Bad("release_ratio (" + fuzzy::FormatNumber(p.release_ratio) +
        ") must be below engage_ratio (" + fuzzy::FormatNumber(p.engage_ratio) +
        "): the switch needs a hysteresis");
  }
  CheckRange("dwell", p.dwell, 0.0, 10.0, "s");
  CheckRange("gain", p.gain, 0.0, 100.0, "");
  CheckRange("response_time", p.response_time, 1e-4, 10.0, "s");
  CheckRange("lead", p.lead, 0.0, 2.0, "");
  CheckRange("fade", p.fade, 1e-4, 10.0, "s");
  CheckRange("r_limit", p.r_limit, 1e-6, 0.1, "m");
  CheckRange("share_floor", p.share_floor, 0.0, 0.1, "m");
  CheckRange("disturbance_gain", p.disturbance_gain, 0.0, 0.95, "");
}

PredictiveCoordinator::PredictiveCoordinator(const CoordinatorParams<double>& params,
                                             const LoopTiming& timing)
    : params_(params.predictive),
      epsilon_(params.epsilon),
      zero_band_(params.zero_band),
      period_(timing.period) {
  Validate(params);
  Validate(params_);
  if (!(period_ > 0) || !std::isfinite(period_)) {
    throw Error(ExitCode::kConfig,
                "predictive coordinator: the control period is unknown or not positive (" +
                    fuzzy::FormatNumber(period_) + " s)");
  }
  for (int r = 0; r < 2; ++r) {
    const double lambda = timing.imc_lambda[static_cast<std::size_t>(r)];
    if (!(lambda > 0) || !std::isfinite(lambda)) {
      throw Error(ExitCode::kConfig, "predictive coordinator: robot " + std::to_string(r + 1) +
                                         "'s IMC λ is unknown or not positive (" +
                                         fuzzy::FormatNumber(lambda) + " s)");
    }
    lead_[static_cast<std::size_t>(r)] = params_.lead * lambda;
  }
  // The tracking filter is integrated with explicit Euler steps: stable for ω·dt < 1.
  if (period_ >= params_.rate_filter_tau) {
    Bad("rate_filter_tau (" + fuzzy::FormatNumber(params_.rate_filter_tau) +
        " s) must be longer than the control period (" + fuzzy::FormatNumber(period_) + " s)");
  }
  shift_alpha_ = HoldAlpha(period_, params_.response_time);
  fade_alpha_ = HoldAlpha(period_, params_.fade);
}

void PredictiveCoordinator::Reset() noexcept {
  primed_ = false;
  p_ = rate_ = predicted_ = 0.0;
  engaged_ = false;
  quiet_ = 0.0;
  z_ = {};
}

AxisOutput<double> PredictiveCoordinator::Step(double e_a, double e1, double e2) noexcept {
  const double dt = period_;
  // Rate estimator: p' = v + 2ω(e − p), v' = ω²(e − p).
  if (!primed_) {
    p_ = e_a;
    rate_ = 0.0;
    primed_ = true;
  } else {
    const double w = 1.0 / params_.rate_filter_tau;
    const double innovation = e_a - p_;
    p_ += dt * (rate_ + 2.0 * w * innovation);
    rate_ += dt * w * w * innovation;
  }
  predicted_ = e_a + params_.lookahead * rate_;
  const double predicted_mag = std::abs(predicted_);

  // Switch: engage on the prediction, release after the quiet condition held for the dwell.
  if (engaged_) {
    const double release = params_.release_ratio * epsilon_;
    if (std::abs(e_a) <= release && predicted_mag <= release) {
      quiet_ += dt;
      if (quiet_ >= params_.dwell) engaged_ = false;
    } else {
      quiet_ = 0.0;
    }
  } else if (predicted_mag >= params_.engage_ratio * epsilon_) {
    engaged_ = true;
    quiet_ = 0.0;
  }

  AxisOutput<double> out;
  out.engaged = engaged_;
  std::array<double, 2> target{};  // u_i, the wanted shift of each robot
  if (engaged_) {
    // PD on ê plus the load's e_A fed forward: d̂ = e_A − (z_1 − z_2), what e_A would be
    // without the coordinator's own shift at the cuffs.
    const double u =
        -params_.gain * predicted_ - params_.disturbance_gain * (e_a - (z_[0] - z_[1]));
    const double s = predicted_ < 0 ? -1.0 : 1.0;
    const double r1 = std::max(0.0, s * e1);
    const double r2 = std::max(0.0, -s * e2);
    const double floor = params_.share_floor;
    const double total = r1 + r2 + 2.0 * floor;
    const double w1 = total > 0 ? (r1 + floor) / total : 0.5;
    // The shift itself stays within R_lim (no wind-up behind the output clamp).
    const double lim = params_.r_limit;
    target = {std::clamp(w1 * u, -lim, lim), std::clamp(-(1.0 - w1) * u, -lim, lim)};
  }
  const double alpha = engaged_ ? shift_alpha_ : fade_alpha_;
  std::array<double, 2> r{};
  for (std::size_t i = 0; i < 2; ++i) {
    // z' = (u − z)/τ (τ_c engaged, τ_f fading to u = 0), and the lead ℓλ·z'.
    const double step = alpha * (target[i] - z_[i]);
    z_[i] += step;
    const double rate = step / dt;
    r[i] = std::clamp(z_[i] + lead_[i] * rate, -params_.r_limit, params_.r_limit);
  }
  out.r1 = r[0];
  out.r2 = r[1];
  return out;
}

}  // namespace fhc::coord
