// The config schema of lib/coord: the coordinator parameters (paper §3–4) and the coordinator type.
// One Visit function per parameter struct, in the struct's namespace (the binder,
// lib/config/binder.h, finds it by argument-dependent lookup), so reading configs/*.yaml with
// validation, writing the resolved config into session.yaml and generating the annotated shipped
// files all come from one field list. Every number is SI; a file may write it in any unit that
// converts ("3 mm", "55 deg"). Every key is optional: the C++ defaults are the single source of
// truth. Only the field attributes are needed here (fhc/config/field.h: no YAML, no Eigen
// dependency).
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include "fhc/config/field.h"
#include "fhc/coord/coordinator.h"
#include "fhc/coord/params.h"

namespace fhc::coord {

constexpr auto EnumNames(CoordinatorType) {
  return std::array{std::pair{std::string_view("none"), CoordinatorType::kNone},
                    std::pair{std::string_view("crisp"), CoordinatorType::kCrisp},
                    std::pair{std::string_view("fuzzy"), CoordinatorType::kFuzzy},
                    std::pair{std::string_view("predictive"), CoordinatorType::kPredictive}};
}

template <class V>
void Visit(V& v, PredictiveParams& p) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("lookahead", p.lookahead, Unit("s"), Range(0, 1), kOptional,
          "T: the prediction looks T ahead, ê = e_A + T·de_A/dt");
  v.Field("rate_filter_tau", p.rate_filter_tau, Unit("s"), Range(1e-4, 1), kOptional,
          "τ_r: time constant of the e_A rate estimator (> the control period)");
  v.Field("engage_ratio", p.engage_ratio, Unit("1"), Range(0.05, 1), kOptional,
          "κ: engage when |ê| >= κ·ε");
  v.Field("release_ratio", p.release_ratio, Unit("1"), Range(0, 1), kOptional,
          "h_p: release once |e_A| and |ê| stayed <= h_p·ε for the dwell (h_p < κ)");
  v.Field("dwell", p.dwell, Unit("s"), Range(0, 10), kOptional,
          "T_d: how long the release condition must hold");
  v.Field("gain", p.gain, Unit("1"), Range(0, 100), kOptional,
          "K: wanted shift of e_A = −K·ê while engaged");
  v.Field("response_time", p.response_time, Unit("s"), Range(1e-4, 10), kOptional,
          "τ_c: time constant of the shift at the cuffs (after the lead)");
  v.Field("lead", p.lead, Unit("1"), Range(0, 2), kOptional,
          "ℓ: fraction of each robot's IMC lag λ the output's lead cancels");
  v.Field("fade", p.fade, Unit("s"), Range(1e-4, 10), kOptional,
          "τ_f: after release the shift decays with this time constant");
  v.Field("r_limit", p.r_limit, Unit("m"), Range(1e-6, 0.1), kOptional,
          "R_lim: bound on each robot's |R_i|");
  v.Field("share_floor", p.share_floor, Unit("m"), Range(0, 0.1), kOptional,
          "β: floor of each robot's share of the error in the split");
  v.Field("disturbance_gain", p.disturbance_gain, Unit("1"), Range(0, 0.95), kOptional,
          "g: weight of the disturbance estimate d̂ = e_A − (z_1 − z_2) fed forward while engaged");
}

template <class V>
void Visit(V& v, CoordinatorParams<double>& p) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("epsilon", p.epsilon, Unit("m"), Range(kMinEpsilon, kMaxEpsilon), kOptional,
          "tolerance ε on |e_A| (eq. 5), the therapist's; 3 mm in the paper (§5)");
  v.Field("release_ratio", p.release_ratio, Unit("1"), Range(0, 1), kOptional,
          "h: the switch releases at |e_A| <= h·ε");
  v.Field("zero_band", p.zero_band, Unit("m"), Range(0, 0.1), kOptional,
          "δ: |e_i| <= δ is 'zero' (Table 1) / fully Z (Table 2)");
  v.Field("error_slope", p.error_slope, Unit("m"), Range(1e-6, 0.1), kOptional,
          "width of the fuzzy e_i transitions beyond ±δ");
  v.Field("band_slope", p.band_slope, Unit("m"), Range(1e-6, 0.1), kOptional,
          "w: decaying slope of e_A's Z outside the band (Fig. 5)");
  v.Field("r_max", p.r_max, Unit("m"), Range(1e-6, 0.1), kOptional,
          "R_max: peak of the output sets N/P (Fig. 6)");
  v.Field("output_width", p.output_width, Unit("m"), Range(1e-6, 0.1), kOptional,
          "half-width of the output triangles");
  v.Section("predictive", p.predictive, kOptional,
            "the predictive coordinator (type predictive; predictive_coordinator.h)");
}

}  // namespace fhc::coord
