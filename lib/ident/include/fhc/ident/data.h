// What identification reads from a session: per robot the measured joint angles (the
// calibrated ADC counts, r<i>_q1/q2) and the DAQ commands (r<i>_u1/u2) on a uniform tick
// grid, plus the simulated true angles when the session has them. Validation is loud:
// every refusal says which column, row and value, and why.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "fhc/model/robot.h"
#include "fhc/model/types.h"
#include "fhc/session/record.h"

namespace fhc::ident {

/// One robot's excitation data. u[k] is held over [t_k, t_k + period) and q[k] was read at
/// t_k (simulate.h states the session convention).
struct RobotSeries {
  int robot = 0;                  ///< 0 = robot 1, 1 = robot 2
  double period = 0.0;            ///< [s] control period
  double t0 = 0.0;                ///< [s] session time of sample 0
  std::vector<model::Vector2> q;  ///< measured joint angles [rad]
  /// Drive voltage commands [V]: as logged, the motor volts (amplifier output, the session's
  /// u column); ToDaqVolts gives the DAQ volts the identified model's gains k_j are per.
  std::vector<model::Vector2> u;
  std::vector<model::Vector2> q_true;  ///< simulated true angles [rad]; empty without truth
  std::size_t size() const { return q.size(); }
  double duration() const { return period * static_cast<double>(q.size()); }
};

/// Shortest session fhc-fit accepts [s]: the inertias need several periods of the slowest
/// mechanical mode (≈ 30 ms) in many postures, and the held-out validation needs its own.
inline constexpr double kMinSessionSeconds = 4.0;

/// Extract robot `robot` (0 or 1). Throws fhc::Error(kDataError) for fewer than
/// kMinSessionSeconds of data, a non-finite angle or command (naming column, row and t),
/// non-uniform or non-increasing time stamps. `with_truth` copies the true_ angles (the
/// caller knows from the session metadata whether they exist).
RobotSeries ExtractRobotSeries(std::span<const session::TickRecord> records, int robot,
                               bool with_truth);

/// The same series built from records that arrive a chunk at a time (session::SampleReader),
/// so a session is never held whole: per row it keeps the time stamp and each robot's
/// angles and commands (8 + 32 bytes per robot, + 16 with truth). Finish makes
/// ExtractRobotSeries's checks, in its order and with its messages (ExtractRobotSeries is
/// this builder fed everything at once).
class RobotSeriesBuilder {
 public:
  /// `robots`: 0 and/or 1. Throws fhc::Error(kSoftware) for another index.
  RobotSeriesBuilder(std::vector<int> robots, bool with_truth, std::size_t expected_rows = 0);
  void Add(std::span<const session::TickRecord> records);
  /// One series per robot of the constructor, in its order. Throws as ExtractRobotSeries.
  std::vector<RobotSeries> Finish();

 private:
  std::vector<int> robots_;
  bool with_truth_;
  std::vector<double> t_;
  std::vector<RobotSeries> series_;
  std::string first_problem_;  ///< the first non-finite value, reported after the time checks
};

/// The series with u in DAQ volts, u_daq = u / G_j (G_j the amplifier gain of `robot`'s
/// drive j): the identified drive gain k_j = N·Kt·G/R is per DAQ volt (parameters.h), while
/// the session logs the controllers' motor-volt commands.
RobotSeries ToDaqVolts(const RobotSeries& series, const model::RobotParams& robot);

/// Samples [begin, end) of a series.
RobotSeries Slice(const RobotSeries& series, std::size_t begin, std::size_t end);

/// Splits `series` at sample `at`: returns samples [at, size) and keeps [0, at) in `series`
/// (no copy of the first part).
RobotSeries SplitOff(RobotSeries& series, std::size_t at);

}  // namespace fhc::ident
