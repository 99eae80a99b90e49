// The crisp coordinator: paper Table 1 ("error mapping logic"), gated by the hysteresis
// switch, for one Cartesian axis.
//
// Sign conventions (eqs. 1, 5, 6): e_i = x_i - x_i^d, A = x1 - x2, e_A = A - A_o with
// A_o = x1^d - x2^d, so with consistent data e_A = e1 - e2. R_i is added to robot i's
// reference. Table 1's "R1 = -e_A" for e_A > ε therefore moves robot 1 towards reducing
// x1 - x2, and "R2 = e_A" moves robot 2 the same way from the other end.
//
// Reading of the R columns. Printed literally, the e_A < -ε rows would have robot 1 and 2
// push e_A further from zero (row 6: R1 = e_A < 0 lowers x1 and so A = x1 - x2), which
// contradicts the paper's own text for the last row ("apply a positive ... signal to robot
// No.1 and a negative ... signal to robot No.2", where the printed entries are R1 = e_A,
// R2 = -e_A with e_A < 0) and its Table 2 (rows 5–8 and 10: N e_A gives R1 P / R2 N). The
// entries are therefore read as signed multiples of the magnitude |e_A| delivered by the
// "sign generator" of §3.1: "-e_A" = -|e_A|, "e_A" = +|e_A|. For e_A > ε this is the literal
// table; for e_A < -ε it flips the printed sign. In every row robot 1 is moved against e_A
// (R1 ∈ {-e_A, 0}) and robot 2 with it (R2 ∈ {e_A, 0}), each reducing e_A = e1 - e2.
//
// Classification: e_i is +ve / zero / -ve by SignWithDeadband(e_i, δ). e_A's row is chosen by
// its sign while the switch is engaged — which already means |e_A| >= ε on engagement and
// |e_A| > h·ε while it holds. The eight (e1, e2) combinations per sign of e_A that Table 1
// does not list (e.g. e_A > ε with both errors zero, or e1 < e2 against e_A > 0, which
// consistent data cannot produce) give R1 = R2 = 0: the table names no robot to correct.
#pragma once

#include <array>

#include "fhc/coord/axis_output.h"
#include "fhc/coord/hysteresis_switch.h"
#include "fhc/coord/params.h"
#include "fhc/core/math.h"

namespace fhc::coord {

/// One row of Table 1: signs of (e_A, e1, e2) and R_i = gain_i · |e_A| (see above).
struct Table1Row {
  int e_a, e1, e2;
  int r1_gain, r2_gain;
};

// Paper Table 1, rows in the paper's order; gains multiply |e_A|.
inline constexpr std::array<Table1Row, 10> kTable1 = {{
    {+1, +1, +1, -1, 0},   // 1: robot 1 is the most significant error: R1 = -e_A
    {+1, +1, 0, -1, 0},    // 2
    {+1, -1, -1, 0, +1},   // 3: robot 2 is the most significant error: R2 = e_A
    {+1, 0, -1, 0, +1},    // 4
    {-1, +1, +1, 0, -1},   // 5: printed R2 = -e_A, negative per Table 2 (N)
    {-1, -1, -1, +1, 0},   // 6: printed R1 = e_A, positive per Table 2 (P)
    {-1, -1, 0, +1, 0},    // 7
    {-1, 0, +1, 0, -1},    // 8
    {+1, +1, -1, -1, +1},  // 9: not certain which robot — both contribute
    {-1, -1, +1, +1, -1},  // 10: "positive to robot 1, negative to robot 2" (§3.2)
}};

/// Gains (r1, r2) of the Table 1 row matching the signs, or (0, 0) when none does.
constexpr std::array<int, 2> Table1Gains(int e_a_sign, int e1_sign, int e2_sign) noexcept {
  for (const Table1Row& row : kTable1) {
    if (row.e_a == e_a_sign && row.e1 == e1_sign && row.e2 == e2_sign) {
      return {row.r1_gain, row.r2_gain};
    }
  }
  return {0, 0};
}

template <typename T = double>
class CrispCoordinator {
 public:
  explicit CrispCoordinator(const CoordinatorParams<T>& params)
      : params_((Validate(params), params)), switch_(params.epsilon, params.release_ratio) {}

  AxisOutput<T> Step(const T& e_a, const T& e1, const T& e2) noexcept {
    AxisOutput<T> out;
    out.engaged = switch_.Update(e_a);
    if (!out.engaged) return out;
    const auto gains = Table1Gains(Sign(e_a), SignWithDeadband(e1, params_.zero_band),
                                   SignWithDeadband(e2, params_.zero_band));
    const T magnitude = e_a < T(0) ? T(-e_a) : e_a;
    out.r1 = T(gains[0]) * magnitude;
    out.r2 = T(gains[1]) * magnitude;
    return out;
  }

  void Reset() noexcept { switch_.Reset(); }
  const HysteresisSwitch<T>& hysteresis() const noexcept { return switch_; }
  const CoordinatorParams<T>& params() const noexcept { return params_; }

 private:
  CoordinatorParams<T> params_;
  HysteresisSwitch<T> switch_;
};

}  // namespace fhc::coord
