// What a per-axis coordinator produces each tick.
#pragma once

namespace fhc::coord {

/// R_i is added to robot i's reference on this axis: x_ref,i = x_d,i + R_i (metres).
template <typename T = double>
struct AxisOutput {
  T r1 = T(0);
  T r2 = T(0);
  bool engaged = false;
};

}  // namespace fhc::coord
