// First-order Takagi–Sugeno network: the feedforward ("neuro") half of the neuro-fuzzy joint
// controller (DESIGN §5), trained online by feedback-error learning (Kawato's FEL: the
// feedback command u_fb is the network's error signal, because u_fb ≠ 0 exactly when the
// feedforward misses the plant's inverse dynamics).
//
// Inputs z ∈ R^K are normalised (z_k = (input_k − centre_k) / scale_k) and each is covered by G
// Gaussian terms with centres evenly spread over [−1, 1] and a common width σ. Rule r (one per grid
// cell, G^K rules) fires w_r = Π_k exp(−(z_k − c_rk)² / 2σ²); with normalised strengths
// ŵ_r = w_r / Σ w the output is
//     y = Σ_r ŵ_r · θ_r · φ(z),   φ(z) = [1, z_1, …, z_K]
// i.e. a smooth blend of local linear models. FEL step (gradient of ½u_fb² treating the plant
// as identity, normalised so the rate does not depend on the input scale):
//     Δθ_r(k) = β Δθ_r(k−1) + η u_fb ŵ_r φ / (1 + ‖φ‖²),   |Δθ| ≤ max_step per element,
// and the output is clipped to ±output_limit (V) so an untrained or diverging network can
// never command more than the feedback can correct.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "fhc/core/math.h"

namespace fhc::control {

struct TsLearning {
  double rate = 0.02;          ///< η (dimensionless after normalisation)
  double momentum = 0.5;       ///< β ∈ [0, 1)
  double max_step = 0.05;      ///< V per parameter per tick
  double output_limit = 12.0;  ///< V
  bool enabled = true;         ///< false = frozen (weights kept, no updates)
};

template <int K, int G>
class TakagiSugenoNetwork {
 public:
  static constexpr int kInputs = K;
  static constexpr int kTermsPerInput = G;
  static constexpr int kRules = [] {
    int n = 1;
    for (int k = 0; k < K; ++k) n *= G;
    return n;
  }();
  static constexpr int kRegressors = K + 1;
  static constexpr int kParameters = kRules * kRegressors;
  using Input = Eigen::Matrix<double, K, 1>;
  using Weights = Eigen::Matrix<double, kRegressors, kRules>;

  TakagiSugenoNetwork() {
    inverse_scales_.setOnes();
    centres_.setZero();
    const double delta = G == 1 ? 0.0 : 2.0 / (G - 1);
    slope_ = delta / (sigma_ * sigma_);
    for (int k = 0; k < G; ++k) a_pow_[k] = std::exp(-0.5 * k * k * delta * slope_);
  }

  /// centres/scales: input values that map to z = 0 and the distance that maps to z = 1
  /// (units of each input); sigma: Gaussian width in normalised units. Non-real-time;
  /// caller validates (positive scales and sigma).
  void Configure(const Input& centres, const Input& scales, double sigma,
                 const TsLearning& learning) {
    centres_ = centres;
    inverse_scales_ = scales.cwiseInverse();
    sigma_ = sigma;
    // Centre spacing δ = 2/(G − 1); a_pow_[k] = exp(−k²δ²/2σ²) (see NormalisedMemberships).
    const double delta = G == 1 ? 0.0 : 2.0 / (G - 1);
    slope_ = delta / (sigma * sigma);
    for (int k = 0; k < G; ++k) a_pow_[k] = std::exp(-0.5 * k * k * delta * slope_);
    learning_ = learning;
    theta_.setZero();
    velocity_.setZero();
  }

  /// Forward pass; remembers the regressors for the next Learn(). noexcept, no allocation.
  double Evaluate(const Input& input) noexcept {
    Eigen::Matrix<double, K, 1> z;
    for (int k = 0; k < K; ++k) {
      z[k] = Saturate((input[k] - centres_[k]) * inverse_scales_[k], -1.5, 1.5);
    }
    // Each input's memberships normalised over its G terms: since Σ_r w_r = Π_k Σ_g μ_kg, the
    // products of normalised memberships are the normalised rule strengths ŵ_r themselves.
    std::array<std::array<double, G>, K> mu;
    for (int k = 0; k < K; ++k) NormalisedMemberships(z[k], mu[k]);
    // Rule r = Σ_k g_k·G^k fires ŵ_r = (…(mu[0][g_0]·mu[1][g_1])·…)·mu[K−1][g_{K−1}]: built
    // input by input, each level's products reused by the G^(k+1) rules that share them.
    // In a local array with every loop bound a constant (Level<k, span>): fully unrolled, each
    // product one multiply of the same two factors as in the loops it replaces.
    std::array<double, kRules> w;
    for (int g = 0; g < G; ++g) w[g] = mu[0][g];
    if constexpr (K > 1) Level<1, G>(mu, w);
    for (int r = 0; r < kRules; ++r) strength_[r] = w[r];
    phi_[0] = 1.0;
    phi_.template tail<K>() = z;
    const double y = phi_.dot(theta_ * strength_);
    return Saturate(y, learning_.output_limit);
  }

  /// FEL update with error signal u_fb (V) for the last Evaluate(). noexcept.
  void Learn(double feedback_command) noexcept {
    if (!learning_.enabled) return;
    const double gain = learning_.rate * feedback_command / (1.0 + phi_.squaredNorm());
    // β, the step limit and φ held in locals (registers) for all rules: read through the
    // members, the compiler reloads them for every rule, since the weight stores might alias.
    const Lanes lanes = MakeLanes();
    for (int r = 0; r < kRules; ++r) {
      // Rule r's regressor weights are one contiguous column of velocity_ and theta_.
      LearnColumn(lanes, gain * strength_[r], velocity_.col(r).data(), theta_.col(r).data());
    }
  }
  void SetLearningEnabled(bool enabled) noexcept { learning_.enabled = enabled; }
  bool learning_enabled() const noexcept { return learning_.enabled; }

  /// The learned state (part of a session's state: save, restore, freeze).
  const Weights& weights() const noexcept { return theta_; }
  void SetWeights(const Weights& weights) noexcept {
    theta_ = weights;
    velocity_.setZero();
  }

 private:
  // μ_g = exp(−(z − c_g)²/2σ²) / Σ_h exp(−(z − c_h)²/2σ²) with one exp: relative to the
  // centre c_m nearest z, term m + k is exp(−((z − c_{m+k})² − (z − c_m)²)/2σ²) = t^k·a^(k²),
  // t = exp(δ·(z − c_m)/σ²), a^(k²) = exp(−k²δ²/2σ²) (a_pow_). The common factor
  // exp(−(z − c_m)²/2σ²) cancels in the normalisation; every term is ≤ 1 and term m is 1,
  // so neither overflow nor a vanishing sum can occur, whatever σ.
  void NormalisedMemberships(double z, std::array<double, G>& mu) const noexcept {
    if constexpr (G == 1) {
      mu[0] = 1.0;
    } else {
      const double position = (z + 1.0) * (0.5 * (G - 1));  // z in centre spacings from c_0
      int m = static_cast<int>(position + 0.5);             // position + 0.5 > −0.25 here
      m = m < 0 ? 0 : (m > G - 1 ? G - 1 : m);
      const double t = std::exp(slope_ * (z - (-1.0 + 2.0 * m / (G - 1))));
      const double inverse_t = 1.0 / t;
      mu[m] = 1.0;
      double sum = 1.0;
      double power = 1.0;
      for (int g = m + 1; g < G; ++g) {
        power *= t;
        mu[g] = power * a_pow_[g - m];
        sum += mu[g];
      }
      power = 1.0;
      for (int g = m - 1; g >= 0; --g) {
        power *= inverse_t;
        mu[g] = power * a_pow_[m - g];
        sum += mu[g];
      }
      const double inverse_sum = 1.0 / sum;
      for (int g = 0; g < G; ++g) mu[g] *= inverse_sum;
    }
  }

  // Level k of the rule strengths: the span = G^k rules formed so far times input k's
  // memberships, highest g first (entries [0, span) are still the previous level's).
  template <int k, int span>
  static void Level(const std::array<std::array<double, G>, K>& mu,
                    std::array<double, kRules>& w) noexcept {
#pragma GCC unroll 32
    for (int g = G - 1; g >= 0; --g) {
      const double m = mu[k][g];
#pragma GCC unroll 32
      for (int j = 0; j < span; ++j) w[g * span + j] = w[j] * m;
    }
    if constexpr (k + 1 < K) Level<k + 1, span * G>(mu, w);
  }

  // What LearnColumn needs for every rule, loaded once per Learn.
  struct Lanes {
    double beta, limit;
    std::array<double, kRegressors> phi;
#if defined(__SSE2__)
    __m128d vbeta, hi, lo;
    __m128d vphi[kRegressors / 2 > 0 ? kRegressors / 2 : 1];
#endif
  };
  Lanes MakeLanes() const noexcept {
    Lanes l;
    l.beta = learning_.momentum;
    l.limit = learning_.max_step;
    for (int j = 0; j < kRegressors; ++j) l.phi[j] = phi_[j];
#if defined(__SSE2__)
    l.vbeta = _mm_set1_pd(l.beta);
    l.hi = _mm_set1_pd(l.limit);
    l.lo = _mm_set1_pd(-l.limit);
    for (int p = 0; p < kRegressors / 2; ++p) l.vphi[p] = _mm_loadu_pd(l.phi.data() + 2 * p);
#endif
    return l;
  }

  // velocity = Saturate(β·velocity + gs·φ, max_step), theta += velocity for one rule, gs its
  // gain times strength. Two regressors per SSE2 operation: the same IEEE operations in the
  // same order per element (maxpd(lo, x) and minpd(hi, x) are Saturate's x < lo ? lo : x and
  // hi < x ? hi : x, NaN passing through), so the weights are bit-identical to the scalar loop.
  static void LearnColumn(const Lanes& l, double gs, double* velocity, double* theta) noexcept {
    int j = 0;
#if defined(__SSE2__)
    const __m128d vgs = _mm_set1_pd(gs);
    for (int p = 0; p < kRegressors / 2; ++p, j += 2) {
      const __m128d step =
          _mm_add_pd(_mm_mul_pd(l.vbeta, _mm_loadu_pd(velocity + j)), _mm_mul_pd(vgs, l.vphi[p]));
      const __m128d v = _mm_min_pd(l.hi, _mm_max_pd(l.lo, step));
      _mm_storeu_pd(velocity + j, v);
      _mm_storeu_pd(theta + j, _mm_add_pd(_mm_loadu_pd(theta + j), v));
    }
#endif
    for (; j < kRegressors; ++j) {
      velocity[j] = Saturate(l.beta * velocity[j] + gs * l.phi[j], l.limit);
      theta[j] += velocity[j];
    }
  }

  Input centres_;
  Input inverse_scales_;
  double sigma_ = 0.5;
  double slope_ = 0.0;             // δ/σ²
  std::array<double, G> a_pow_{};  // exp(−k²δ²/2σ²), k = 0 … G − 1
  TsLearning learning_{};
  Weights theta_ = Weights::Zero();
  Weights velocity_ = Weights::Zero();
  Eigen::Matrix<double, kRules, 1> strength_ = Eigen::Matrix<double, kRules, 1>::Zero();
  Eigen::Matrix<double, kRegressors, 1> phi_ = Eigen::Matrix<double, kRegressors, 1>::Zero();
};

}  // namespace fhc::control
