// The statistics of one run that a sweep compares across ε (DESIGN §9): how well
// each robot tracked its taught path, how far the connection vector strayed, and how much
// the coordinator intervened. Computed from tick records alone, so a logged session, a
// signal replay and a closed-loop replay are measured the same way.
#pragma once

#include <span>

#include "fhc/session/record.h"

namespace fhc::replay {

struct RunMetrics {
  long samples = 0;
  /// [robot][axis] RMS and max |e_i|, e_i = x_i − x_i^d (eq. 1) [m].
  double rms_e[2][2] = {};
  double max_e[2][2] = {};
  /// max over ticks and both axes of |e_A| (eq. 6) [m]: the band is per Cartesian axis.
  double max_e_a = 0;
  /// Fraction of ticks with |e_A| > ε on at least one axis (the tolerance of eq. 5 violated).
  double frac_outside = 0;
  /// Fraction of ticks with the hysteresis switch engaged on at least one axis.
  double engaged_frac = 0;
  /// Engagements: off→on transitions of the switch, summed over both axes (a run that
  /// starts engaged is not possible: the loop starts disengaged).
  long switches = 0;
  /// RMS over ticks of the stacked compensation |(R1, R2)| = sqrt(R1x²+R1y²+R2x²+R2y²) [m].
  double rms_r = 0;
};

/// The statistics of `records` against the tolerance `epsilon` [m]. Empty input: all zero.
RunMetrics ComputeMetrics(std::span<const session::TickRecord> records, double epsilon);

}  // namespace fhc::replay
