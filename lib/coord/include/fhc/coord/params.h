// Parameters of the paper's coordinators (§3–4), shared by the crisp (Table 1) and the fuzzy
// (Table 2) coordinator. All lengths in metres. Templated so fhc-tune can carry the shape
// parameters as ceres::Jet (ε stays the therapist's and is not tuned).
#pragma once

#include <cmath>
#include <string>
#include <string_view>

#include "fhc/core/quantity.h"
#include "fhc/core/status.h"
#include "fhc/fuzzy/scalar.h"
#include "fhc/fuzzy/spec.h"

namespace fhc::coord {

/// The plausible range of the therapist's tolerance ε [m]: from 0.05 mm (a tenth of the
/// default zero band δ, half the potentiometer/FK noise: an ε below it means nothing) to
/// 50 mm (beyond any cuff offset an arm tolerates). The one statement of it: the config
/// schema (coord/schema.h), every --epsilon option (kEpsilonQuantity) and CheckEpsilon use
/// it. A value outside is almost always a unit slip ("--epsilon 0.003" meant metres).
inline constexpr double kMinEpsilon = 5e-5;
inline constexpr double kMaxEpsilon = 0.05;

/// --epsilon on every command line: a bare number is in mm; "3mm", "0.003 m", "3000 um" too.
inline constexpr QuantitySpec kEpsilonQuantity{"the tolerance ε", "m", "mm", kMinEpsilon,
                                               kMaxEpsilon};

/// Throws fhc::Error(code) "WHAT: the tolerance ε = V mm is outside [0.05, 50] mm" unless
/// epsilon [m] is finite and within [kMinEpsilon, kMaxEpsilon]. `what` names the source (an
/// option or a file).
void CheckEpsilon(double epsilon, const std::string& what, ExitCode code);

/// An ε option's text ("3", "3 mm", "0.003m") → metres, or Error(kUsage) "OPTION: …" with a
/// "did you mean" for a bare number in the wrong unit (fhc::ParseQuantityOption).
double ParseEpsilon(std::string_view text, std::string_view option);

/// Parameters of the predictive coordinator (predictive_coordinator.h; not the paper's). It
/// also uses ε and δ (zero_band) of CoordinatorParams. Defaults tuned on the three shipped
/// exercises with their load change; engage_ratio, release_ratio and lookahead retuned
/// against the oracle's bound on the 13 claim runs (README "A coordinator that does not ring").
struct PredictiveParams {
  /// T: look-ahead of the prediction ê = e_A + T·ė_A [s]; both engagement and the correction
  /// act on ê. 30 ms is about the time the shipped load change takes to push e_A from 0 to ε
  /// (it leaves the noise at ~10 ms after the change and reaches 3 mm at ~44 ms); 40 ms with
  /// the earlier engagement below (30 ms: max |e_A| 17.6 mm summed over the 13 claim runs,
  /// 40 ms: 17.2 mm).
  double lookahead = 0.04;
  /// τ_r: time constant of the rate estimator (critically damped second-order tracking
  /// filter) [s]. 5 ms smooths the ADC quantisation (~0.1 mm steps) to a rate noise whose
  /// T·ė_A is ~0.2 mm, well below ε.
  double rate_filter_tau = 0.005;
  /// κ: engage when |ê| >= κ·ε. Below 1 the coordinator acts before the prediction reaches ε.
  /// 0.5: the oracle's optimal R moves within 5 ms of the load change, long before ê reaches
  /// 0.8·ε; engaging at 0.5·ε lowered max |e_A| by 17 % over the 13 claim runs (0.8: 20.8 mm
  /// summed, 0.5: 17.2 mm) and each robot's peak error (worst excess over fuzzy +0.22 →
  /// +0.16 mm); 0.4 pushes a robot's error to +0.25 mm.
  double engage_ratio = 0.5;
  /// h_p: the release condition is |e_A| <= h_p·ε and |ê| <= h_p·ε (below κ: 0.2 with κ = 0.5).
  double release_ratio = 0.2;
  /// T_d: the release condition must hold this long before the switch lets go [s]. 100 ms is
  /// longer than the IMC's settling after a load change (3λ), so it does not let go into
  /// the disturbance's second swing.
  double dwell = 0.1;
  /// K: the wanted shift of e_A is −K·ê (− g·d̂, below) while engaged [1]. 4 with g = 0.3
  /// and τ_c = 20 ms (without the disturbance estimate 3 and 10 ms were best: 1 leaves
  /// max |e_A| near 0.8ε, 6 pushed a robot's own error beyond the fuzzy coordinator's).
  double gain = 4.0;
  /// τ_c: the shift follows −K·ê with this time constant once the lead cancelled the IMC
  /// filter [s]; smaller is faster and noisier.
  double response_time = 0.02;
  /// ℓ: fraction of each robot's IMC lag λ the lead term ℓ·λ·ż cancels [1] (1: all of it, 0:
  /// none, the shift then arrives through F as the paper's does).
  double lead = 1.0;
  /// τ_f: after release the shift decays to 0 with this time constant [s] instead of jumping.
  double fade = 0.05;
  /// R_lim: bound on each robot's output |R_i| [m].
  double r_limit = 0.01;
  /// β: floor added to each robot's share of the error before the split [m]; errors small
  /// against β are split evenly, larger ones in proportion. 0: strictly in proportion (a robot
  /// whose error does not point along e_A is not moved; β = δ = 0.5 mm moved the other robot
  /// off its path by up to 0.5 mm on the shipped exercises).
  double share_floor = 0.0;
  /// g: weight of the disturbance estimate fed forward while engaged [1], in [0, 0.95]. The
  /// coordinator's own shift of e_A is z_1 − z_2 (what the cuffs are moved by, after the lead
  /// cancelled the IMC lag), so d̂ = e_A − (z_1 − z_2) estimates the e_A the load alone causes;
  /// the wanted shift becomes u = −K·ê − g·d̂. A proportional law leaves e_A ≈ d/(1 + K) (the
  /// whole max |e_A| of the previous design: 4.28 mm uncoordinated / 4 ≈ 1.07 mm at K = 3);
  /// with the estimate it is d·(1 − g)/(1 + K) in the steady state. 0 is the previous design.
  /// 0.3 with K = 4, τ_c = 20 ms: max |e_A| summed over the 13 claim runs 17.18 → 14.57 mm
  /// (K = 4, τ_c = 20 ms alone: 15.96 mm); g = 0.6 with τ_c = 30 ms, the best on the shipped
  /// exercises alone, lowers it further (12.8 mm) but moves a robot off its path by up to
  /// 0.56 mm more than fuzzy on held-out variants (README, "A coordinator that does not ring").
  double disturbance_gain = 0.3;
};

/// Throws fhc::Error(kConfig) naming the parameter and value when p is unusable.
void Validate(const PredictiveParams& p);

template <typename T = double>
struct CoordinatorParams {
  /// ε: tolerance on the connection-vector error |e_A| (eq. 5), set by the therapist;
  /// 3 mm in the paper's experiment (§5). The switch engages at |e_A| >= ε.
  T epsilon = T(3e-3);
  /// h: the switch releases at |e_A| <= h·ε. 0.5 puts the release 1.5 mm below the engage
  /// level — far above the potentiometer/FK noise (~0.1 mm) so the switch cannot chatter,
  /// and the coordinator lets go only once e_A is well back inside the tolerance.
  T release_ratio = T(0.5);
  /// δ: |e_i| <= δ counts as "zero" (Table 1) / is fully Z (Table 2). 0.5 mm is a few noise
  /// amplitudes; it must stay below ε/2 so that |e_A| = |e1 - e2| > ε cannot have both
  /// errors "zero" in the crisp table.
  T zero_band = T(0.5e-3);
  /// s: width of the fuzzy e_i transitions Z↔P and Z↔N beyond ±δ (fully P at δ + s).
  /// 1 mm: comparable to δ, so a robot's error turns "significant" over about one noise-free
  /// millimetre instead of switching at a point.
  T error_slope = T(1e-3);
  /// w: width of the decaying slope of e_A's Z outside the current band (Fig. 5). With w = ε
  /// the compensation reaches its full size at |e_A| = h·ε + ε (4.5 mm) and is half of it
  /// right at engagement, a smooth onset instead of a step of R_max.
  T band_slope = T(3e-3);
  /// R_max: peak of the output sets N/P (Fig. 6). Equal to ε so the largest fuzzy correction
  /// matches the crisp one (R = ∓e_A) at the band edge.
  T r_max = T(3e-3);
  /// Half-width W of the output triangles N, Z, P around -R_max, 0, +R_max. W = R_max makes
  /// neighbouring sets cross at 1/2, so a single fully fired set defuzzifies to its peak and
  /// mixtures interpolate between peaks. The output range is ±(R_max + W).
  T output_width = T(3e-3);
  /// Only the predictive coordinator's (not Jet-typed; fhc-tune tunes five of them as doubles).
  PredictiveParams predictive{};
};

/// Throws fhc::Error(kConfig) naming the parameter and value when p is unusable.
template <typename T>
void Validate(const CoordinatorParams<T>& p) {
  using fuzzy::ScalarValue;
  auto positive = [](const char* name, const T& v) {
    const double x = ScalarValue(v);
    if (!(x > 0) || !std::isfinite(x)) {
      throw Error(ExitCode::kConfig, std::string("coordinator: ") + name +
                                         " must be positive and finite, got " +
                                         fuzzy::FormatNumber(x) + " m");
    }
  };
  positive("epsilon", p.epsilon);
  positive("band_slope", p.band_slope);
  positive("error_slope", p.error_slope);
  positive("r_max", p.r_max);
  positive("output_width", p.output_width);
  const double h = ScalarValue(p.release_ratio);
  if (!(h >= 0 && h <= 1)) {
    throw Error(ExitCode::kConfig,
                "coordinator: release_ratio must be in [0, 1], got " + fuzzy::FormatNumber(h));
  }
  const double delta = ScalarValue(p.zero_band);
  if (!(delta >= 0) || !std::isfinite(delta)) {
    throw Error(ExitCode::kConfig, "coordinator: zero_band must be >= 0 and finite, got " +
                                       fuzzy::FormatNumber(delta) + " m");
  }
}

}  // namespace fhc::coord
