// The statistics of one run (DESIGN §9): how well each robot tracked its taught path, how
// far the connection vector strayed and how much the coordinator intervened. Computed from
// tick records alone, so a capture (its session.yaml summary, accumulated tick by tick), a
// logged session, a signal replay and a closed-loop replay (fhc-replay's summary.csv and
// the replayed session's summary) are measured by this one implementation.
#pragma once

#include <map>
#include <span>
#include <string>

#include "fhc/session/record.h"

namespace fhc::session {

struct RunMetrics {
  long samples = 0;
  /// [robot][axis] RMS and max |e_i|, e_i = x_i − x_i^d (eq. 1) [m].
  double rms_e[2][2] = {};
  double max_e[2][2] = {};
  /// [axis] max |e_A| (eq. 6) [m].
  double max_e_a_axis[2] = {};
  /// max over ticks and both axes of |e_A| [m]: the band is per Cartesian axis.
  double max_e_a = 0;
  /// max over ticks of the Euclidean |e_A| [m] (what twists the arm).
  double max_e_a_norm = 0;
  /// Fraction of ticks with |e_A| > ε on at least one axis (the tolerance of eq. 5 violated).
  double frac_outside = 0;
  /// [axis] fraction of ticks with that axis's hysteresis switch engaged.
  double engaged_frac_axis[2] = {};
  /// Fraction of ticks with the switch engaged on at least one axis.
  double engaged_frac = 0;
  /// Engagements: off→on transitions of the switch, summed over both axes (a run that
  /// starts engaged is not possible: the loop starts disengaged).
  long switches = 0;
  /// RMS over ticks of the stacked compensation |(R1, R2)| = sqrt(R1x²+R1y²+R2x²+R2y²) [m].
  double rms_r = 0;
};

/// RunMetrics tick by tick: Add does not allocate, lock or throw (a capture calls it every
/// control tick).
class MetricsAccumulator {
 public:
  /// `epsilon` [m]: the tolerance frac_outside counts against.
  explicit MetricsAccumulator(double epsilon) noexcept : epsilon_(epsilon) {}

  void Add(const TickRecord& r) noexcept;
  /// The statistics of the records added so far; none: all zero.
  RunMetrics Result() const noexcept;

 private:
  double epsilon_;
  RunMetrics m_;
  double sum_sq_[2][2] = {};
  double sum_r_sq_ = 0;
  long outside_ = 0;
  long engaged_ = 0;
  long engaged_axis_[2] = {};
  bool previous_[2] = {false, false};
};

/// The statistics of `records` against the tolerance `epsilon` [m]. Empty input: all zero.
RunMetrics ComputeMetrics(std::span<const TickRecord> records, double epsilon);

/// The metrics as keys of session.yaml's summary (SI, a unit suffix on lengths; the README's
/// file-format section lists them): samples, rms_e{1,2}_{x,y}_m, max_abs_e{1,2}_{x,y}_m,
/// max_abs_e_a_{x,y}_m, max_abs_e_a_m, max_e_a_norm_m, frac_outside, engaged_frac_{x,y},
/// engaged_frac, switches, rms_r_m. Existing keys of `summary` with these names are replaced.
void AddMetricsToSummary(const RunMetrics& m, std::map<std::string, double>& summary);

}  // namespace fhc::session
