// Joint-space excitation for identification runs (arm detached): per joint a multi-sine
//   q_j(t) = c_j + w(t)·s_j(t),   s_j(t) = a_j·Σ_l c_l·sin(2π·f_l·t + φ_l)/(2π·f_l)
// on harmonics f_l of a base frequency f0, joint 1 on the odd and joint 2 on the even
// multiples so the two joints' inputs are orthogonal over a period; Schroeder phases
// φ_l = −π·l·(l − 1)/L keep the crest factor low; the 1/(2π·f_l) weights give every
// harmonic the same speed amplitude (times its relative weight c_l: all 1 in the hand design,
// chosen by the information criterion in excitation_design.h otherwise), so the acceleration
// content (which identifies the inertias) grows with frequency while the excursion stays bounded.
// w(t) is a quintic smoothstep fade in and out (continuous acceleration), so the motion starts and
// ends at rest at the centre c_j (the robot's posture when the exercise begins). The scale a_j is
// the largest that keeps |q_j − c_j| ≤ amplitude_j and |q̇_j| ≤ max_speed_j over the whole run
// (found on a 1 ms grid), where the amplitude is capped by the distance from c_j to the nearer
// joint stop (minus a margin).
#pragma once

#include <array>
#include <vector>

#include "fhc/model/scara.h"

namespace fhc::ident {

/// Smallest swing [rad] worth running: less than this cannot vary cos q2 (which separates
/// p3 from P1) or accelerate the joint well above its friction.
inline constexpr double kMinAmplitude = 0.2;

struct ExcitationOptions {
  double duration = 20.0;       ///< [s] whole run including the fades
  double base_frequency = 0.1;  ///< f0 [Hz] harmonic spacing (period 1/f0)
  double max_frequency = 2.0;   ///< [Hz] highest harmonic (mechanical pole ≈ 6 Hz)
  double fade = 1.0;            ///< [s] smoothstep fade in at the start and out at the end
  std::array<double, 2> amplitude{0.7, 1.0};  ///< [rad] largest |q_j − c_j| wanted
  std::array<double, 2> max_speed{1.5, 3.0};  ///< [rad/s] largest |q̇_j|
  double limit_margin = 0.1;                  ///< [rad] kept clear of the joint stops
  /// Relative weight c_l of each harmonic, per robot and joint ([robot][joint], in the order
  /// of Excitation::frequencies). Empty: the hand design (every weight 1). A non-empty vector
  /// must have one finite weight ≥ 0 per harmonic, not all 0.
  std::array<std::array<std::vector<double>, 2>, 2> harmonic_weight;
};

/// Reference of one joint: q, q̇, q̈ at time t.
struct JointReference {
  double q = 0.0, qd = 0.0, qdd = 0.0;
};

class Excitation {
 public:
  Excitation() = default;
  /// Reference of joint j ∈ {0, 1} at time t [s]; outside [0, duration] it rests at c_j.
  JointReference Evaluate(int joint, double t) const noexcept;
  double duration() const noexcept { return duration_; }
  double centre(int joint) const noexcept { return centre_[joint]; }
  const std::vector<double>& frequencies(int joint) const noexcept { return frequency_[joint]; }

 private:
  friend Excitation DesignExcitation(const model::ScaraGeometry&, const model::Vector2&,
                                     const ExcitationOptions&, int);
  double duration_ = 0.0;
  double fade_ = 0.0;
  std::array<double, 2> centre_{};
  std::array<double, 2> scale_{};
  std::array<std::vector<double>, 2> frequency_;
  std::array<std::vector<double>, 2> phase_;
  std::array<std::vector<double>, 2> weight_;
};

/// Design the excitation of one robot around posture `centre` [rad]. Throws
/// fhc::Error(kConfig) naming the option and value when the options are inconsistent
/// (no harmonic below max_frequency, fades longer than half the run, ...) or when the
/// centre lies closer than kMinAmplitude to a joint stop (minus the margin). `robot` (0 or 1)
/// selects the harmonic weights of options.harmonic_weight.
Excitation DesignExcitation(const model::ScaraGeometry& geometry, const model::Vector2& centre,
                            const ExcitationOptions& options, int robot = 0);

/// The number of harmonics joint `joint` gets under `options` (joint 1 odd, joint 2 even
/// multiples of base_frequency up to max_frequency).
int HarmonicCount(const ExcitationOptions& options, int joint);

}  // namespace fhc::ident
