// The fuzzy hysteresis coordinator (paper §4, Table 2, Figs. 5–6) for one Cartesian axis.
//
// Inputs (metres): eA = e_A, e1, e2; outputs R1, R2 (added to the robots' references).
// Input sets, each variable a partition of unity (N + Z + P = 1, at most two non-zero):
//   e_A: Z = trapezoid(-b - w, -b, b, b + w), flat over the current band b and decaying over
//        the slope width w (Fig. 5); N, P = ramps from ∓b to ∓(b + w). The band is b = ε
//        while the switch is disengaged and b = h·ε once engaged — the hysteresis loop lives
//        in the central set.
//   e_i: Z = trapezoid(-δ - s, -δ, δ, δ + s) (flat over the zero band δ of Table 1), N, P =
//        ramps from ∓δ to ∓(δ + s).
// Output sets (Fig. 6): triangles of half-width W at -R_max, 0, +R_max; range ±(R_max + W).
// Inference: min AND, clipping, max aggregation, exact centre of area (fhc::fuzzy).
//
// Rule base: Table 2's ten rows and its "Z - -" row, read as "e_A is Z ⇒ R1 = R2 = Z" (the
// paper adds it "to cover the output when the connection vector error lies inside the
// tolerance band"; both outputs are then zero). Table 2 leaves 8 of the 27 (e_A, e1, e2)
// combinations without a rule: for e_A = P the (e1, e2) pairs ZZ, ZP, NZ, NP, for e_A = N
// the mirror pairs ZZ, PZ, ZN, PN — exactly the combinations Table 1 maps to zero. The
// completion gives each of them the consequent "R1 is Z and R2 is Z", so fuzzy and crisp
// agree there. With all 27 combinations covered, some rule fires with strength >= 1/2 on each
// output everywhere (each variable has a term with membership >= 1/2), the aggregate's area
// stays >= 3W/4 and the centre of area is Lipschitz in the inputs within each switch state;
// without the completion the area can vanish and the output would jump to the default.
//
// Gating: disengaged ⇒ R1 = R2 = 0 (DESIGN §6). The disengaged engine is kept because its
// band is ε: whenever the switch is disengaged |e_A| < ε, e_A is fully Z, only the Z rule
// fires and that engine's centre of area is 0 as well — the gate only removes rounding noise
// and the cost of an evaluation. On release (|e_A| <= h·ε) the engaged engine is also fully Z,
// so the output returns to 0 continuously; on engagement it steps to the engaged engine's
// value — that step is the hysteresis.
#pragma once

#include <array>
#include <string>

#include "fhc/coord/axis_output.h"
#include "fhc/coord/hysteresis_switch.h"
#include "fhc/coord/params.h"
#include "fhc/fuzzy/engine.h"
#include "fhc/fuzzy/membership.h"
#include "fhc/fuzzy/spec.h"

namespace fhc::coord {

/// 3 inputs, 2 outputs, 3 terms, 10 + 1 Table-2 rules + 8 completion rules.
inline constexpr fuzzy::EngineCapacity kCoordinatorCapacity{3, 2, 3, 19};
template <typename T>
using CoordinatorEngine = fuzzy::Engine<T, kCoordinatorCapacity>;

/// The rules of the coordinator in FLL text, Table 2 first (row order of the paper).
inline constexpr std::array<const char*, 19> kCoordinatorRules = {
    // Table 2, rows 1–10.
    "if eA is P and e1 is P and e2 is P then R1 is N and R2 is Z",
    "if eA is P and e1 is P and e2 is Z then R1 is N and R2 is Z",
    "if eA is P and e1 is N and e2 is N then R1 is Z and R2 is P",
    "if eA is P and e1 is Z and e2 is N then R1 is Z and R2 is P",
    "if eA is N and e1 is P and e2 is P then R1 is Z and R2 is N",
    "if eA is N and e1 is N and e2 is N then R1 is P and R2 is Z",
    "if eA is N and e1 is N and e2 is Z then R1 is P and R2 is Z",
    "if eA is N and e1 is Z and e2 is P then R1 is Z and R2 is N",
    "if eA is P and e1 is P and e2 is N then R1 is N and R2 is P",
    "if eA is N and e1 is N and e2 is P then R1 is P and R2 is N",
    // Table 2, row 11: inside the tolerance band nothing is corrected.
    "if eA is Z then R1 is Z and R2 is Z",
    // Completion: the combinations Table 1 maps to zero.
    "if eA is P and e1 is Z and e2 is Z then R1 is Z and R2 is Z",
    "if eA is P and e1 is Z and e2 is P then R1 is Z and R2 is Z",
    "if eA is P and e1 is N and e2 is Z then R1 is Z and R2 is Z",
    "if eA is P and e1 is N and e2 is P then R1 is Z and R2 is Z",
    "if eA is N and e1 is Z and e2 is Z then R1 is Z and R2 is Z",
    "if eA is N and e1 is P and e2 is Z then R1 is Z and R2 is Z",
    "if eA is N and e1 is Z and e2 is N then R1 is Z and R2 is Z",
    "if eA is N and e1 is P and e2 is N then R1 is Z and R2 is Z",
};
inline constexpr int kTable2RuleCount = 11;

/// The coordinator's engine description for one switch state (band ε or h·ε).
template <typename T>
fuzzy::EngineSpec<T> FuzzyCoordinatorSpec(const CoordinatorParams<T>& p, bool engaged) {
  using MF = fuzzy::MembershipFunction<T>;
  Validate(p);
  const T b = engaged ? T(p.epsilon * p.release_ratio) : p.epsilon;
  const T w = p.band_slope;
  const T d = p.zero_band;
  const T s = p.error_slope;
  const T r = p.r_max;
  const T wo = p.output_width;
  // Input ranges are documentation for other tools (inputs are not clamped): twice the span
  // over which the sets change.
  const T ea_span = T(2) * (p.epsilon + w);
  const T e_span = T(2) * (d + s);
  fuzzy::EngineBuilder<T> builder(engaged ? "fhc_coordinator_engaged"
                                          : "fhc_coordinator_disengaged");
  builder.AddInput("eA", -ea_span, ea_span)
      .AddTerm("N", MF::Ramp(-b, T(-b - w)))
      .AddTerm("Z", MF::Trapezoid(T(-b - w), -b, b, T(b + w)))
      .AddTerm("P", MF::Ramp(b, T(b + w)));
  for (const char* name : {"e1", "e2"}) {
    builder.AddInput(name, -e_span, e_span)
        .AddTerm("N", MF::Ramp(-d, T(-d - s)))
        .AddTerm("Z", MF::Trapezoid(T(-d - s), -d, d, T(d + s)))
        .AddTerm("P", MF::Ramp(d, T(d + s)));
  }
  for (const char* name : {"R1", "R2"}) {
    builder.AddOutput(name, T(-r - wo), T(r + wo), T(0))
        .AddTerm("N", MF::Triangle(T(-r - wo), -r, T(-r + wo)))
        .AddTerm("Z", MF::Triangle(-wo, T(0), wo))
        .AddTerm("P", MF::Triangle(T(r - wo), r, T(r + wo)));
  }
  for (const char* rule : kCoordinatorRules) builder.AddRule(rule);
  return builder.spec();
}

template <typename T = double>
class FuzzyCoordinator {
 public:
  /// Builds both engines; throws fhc::Error(kConfig) on bad parameters.
  explicit FuzzyCoordinator(const CoordinatorParams<T>& params)
      : params_(params),
        switch_(params.epsilon, params.release_ratio),
        engines_{fuzzy::Build<kCoordinatorCapacity>(FuzzyCoordinatorSpec(params, false)),
                 fuzzy::Build<kCoordinatorCapacity>(FuzzyCoordinatorSpec(params, true))} {}

  AxisOutput<T> Step(const T& e_a, const T& e1, const T& e2) noexcept {
    AxisOutput<T> out;
    out.engaged = switch_.Update(e_a);
    if (!out.engaged) return out;
    const auto y = engines_[1].Evaluate({e_a, e1, e2});
    out.r1 = y[0];
    out.r2 = y[1];
    return out;
  }

  void Reset() noexcept { switch_.Reset(); }
  const HysteresisSwitch<T>& hysteresis() const noexcept { return switch_; }
  const CoordinatorParams<T>& params() const noexcept { return params_; }
  /// The engine of a switch state (band ε when disengaged, h·ε when engaged).
  const CoordinatorEngine<T>& engine(bool engaged) const noexcept { return engines_[engaged]; }

 private:
  CoordinatorParams<T> params_;
  HysteresisSwitch<T> switch_;
  std::array<CoordinatorEngine<T>, 2> engines_;
};

}  // namespace fhc::coord
