// The predictive coordinator: fhc's own design beside the paper's Tables 1–2,
// for one Cartesian axis. The paper's coordinators engage when |e_A| has already reached ε,
// output a correction that reaches the cuffs only through the Cartesian IMC's filter
// F = 1/(λs + 1), and drop it the moment |e_A| <= h·ε — while the load that caused the error
// is still being rejected, so e_A rises again and the switch rings (80–90 ms cycles at
// ε = 2 mm). This coordinator changes the three things that make that happen:
//
// 1. Engagement on the predicted error. A second-order tracking filter (natural frequency
//    1/τ_r, critically damped) gives a smoothed e_A and its rate v (m/s) from the quantised
//    measurement:
//        p' = v + 2ω(e_A − p),  v' = ω²(e_A − p),  ω = 1/τ_r,
//    and the prediction ê = e_A + T·v looks T seconds ahead. The switch engages when
//    |ê| >= κ·ε, i.e. before e_A itself reaches ε when it is heading there fast.
// 2. Release without chatter. Engaged, it releases only after both |e_A| <= h_p·ε and
//    |ê| <= h_p·ε held for the dwell time T_d (the rate condition is inside ê: a small error
//    that is still moving fast keeps the switch on). After release the shift is not dropped
//    but fades with time constant τ_f, so the cuffs are not kicked back into the error.
// 3. Output shaped to the IMC's lag, with the load fed forward. While engaged the wanted shift
//    of e_A is u = −K·ê − g·d̂: a PD law on e_A plus the disturbance estimate
//        d̂ = e_A − (z_1 − z_2),
//    the e_A the load alone would cause (z_1 − z_2, below, is the coordinator's own shift of
//    e_A at the cuffs). The load change acts as a step torque the robots' own controllers reject
//    only slowly; a proportional law alone leaves e_A ≈ d/(1 + K) of the load's e_A d, and with
//    the estimate it settles at d·(1 − g)/(1 + K). Each robot's share u_i (below)
//    drives a first-order shift state z_i' = (u_i − z_i)/τ_c, and the output carries a lead
//    term that cancels the IMC filter: R_i = z_i + ℓ·λ_i·z_i'. With ℓ = 1 the cuff moves by
//    F·R_i = F·(1 + λ_i s)·z_i = z_i, so the correction arrives with τ_c instead of λ_i.
//    |u_i| <= R_lim and |R_i| <= R_lim (while the lead's transient hits the bound the
//    cancellation is partial).
// Distribution (the role of Table 1/2's e1, e2 columns, graded instead of crisp): with
// s = sign(ê), robot 1 "explains" r1 = max(0, s·e1) of the error and robot 2 r2 = max(0,
// −s·e2) (with consistent data e_A = e1 − e2, so r1 + r2 >= |e_A|). Robot 1 takes the share
// w1 = (r1 + δ)/(r1 + r2 + 2δ) of u and robot 2 w2 = 1 − w1 (δ = the paper's zero band: errors
// at noise level share evenly): u1 = w1·u, u2 = −w2·u, so R1 − R2 = u moves e_A = e1 − e2 by
// u and each robot is moved towards its own path in proportion to how far it left it —
// Table 2's "correct the robot with the most significant error", without the switching.
//
// Per tick: no allocation, no exceptions, no I/O (Step is noexcept); the constructor validates.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "fhc/coord/axis_output.h"
#include "fhc/coord/params.h"
#include "fhc/core/status.h"

namespace fhc::coord {

/// What the predictive coordinator needs to know about the loop it runs in: the tick period
/// and each robot's IMC filter time constant λ (the lag its lead term cancels). The loop
/// builds it from its control setup (experiment::CoordinatorTimingFor); the paper's
/// coordinators ignore it. Zero (the default) means unknown: the predictive coordinator
/// refuses to run on it.
struct LoopTiming {
  double period = 0.0;                 ///< s: control period
  std::array<double, 2> imc_lambda{};  ///< s: λ of robot 1 and robot 2's Cartesian IMC
};

/// One axis of the predictive coordinator (see the file comment for the equations).
class PredictiveCoordinator {
 public:
  /// Throws fhc::Error(kConfig) on bad parameters or an unknown timing.
  PredictiveCoordinator(const CoordinatorParams<double>& params, const LoopTiming& timing);

  AxisOutput<double> Step(double e_a, double e1, double e2) noexcept;
  void Reset() noexcept;

  bool engaged() const noexcept { return engaged_; }
  /// The rate estimate v (m/s) and the prediction ê = e_A + T·v (m) of the last Step.
  double rate() const noexcept { return rate_; }
  double predicted() const noexcept { return predicted_; }
  /// The shift states z_1, z_2 (m): what the cuffs are being moved by, after the IMC filter.
  const std::array<double, 2>& shift() const noexcept { return z_; }

 private:
  PredictiveParams params_;
  double epsilon_, zero_band_, period_;
  std::array<double, 2> lead_;  // ℓ·λ_i (s)
  // Discretisation of the shift and fade filters (exact for a held input over one period).
  double shift_alpha_, fade_alpha_;
  bool primed_ = false;  // the tracking filter starts on the first sample (no start-up jump)
  double p_ = 0.0, rate_ = 0.0, predicted_ = 0.0;
  bool engaged_ = false;
  double quiet_ = 0.0;  // s the release condition has held
  std::array<double, 2> z_{};
};

}  // namespace fhc::coord
