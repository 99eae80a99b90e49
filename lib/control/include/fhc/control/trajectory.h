// Taught cuff trajectories x1d(t), x2d(t) (DESIGN §5) at the control rate, with velocities
// and accelerations. Memory follows the trajectory's own definition, never the run's
// length: a generated one is sampled once, before the loop starts, up to where its function
// comes to rest (after that one held sample serves every tick), so the per-tick lookup is
// an index; a CSV one keeps its rows (the spline's knots) and is evaluated tick by tick.
//
// Sources: a teach-in / user CSV (t, x1d, y1d, x2d, y2d; metres, seconds) interpolated by a
// natural cubic spline (C² so the feedforward sees continuous accelerations), or a built-in
// exercise generator: minimum-jerk segments in arm joint space mapped to cuff positions by
// the arm kinematics. Past the end the trajectory holds its last point at rest.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace fhc::control {

/// One tick of the desired motion of both cuffs (table frame).
struct CuffTarget {
  Eigen::Vector2d x1 = Eigen::Vector2d::Zero(), v1 = Eigen::Vector2d::Zero(),
                  a1 = Eigen::Vector2d::Zero();
  Eigen::Vector2d x2 = Eigen::Vector2d::Zero(), v2 = Eigen::Vector2d::Zero(),
                  a2 = Eigen::Vector2d::Zero();
  /// Planned connection vector A_o = x1d − x2d (paper eq. 6).
  Eigen::Vector2d ConnectionVector() const { return x1 - x2; }
};

class Trajectory {
 public:
  /// Cuff positions (x1, x2) as a function of time, for generators.
  using PositionFunction = std::function<void(double t, Eigen::Vector2d& x1, Eigen::Vector2d& x2)>;

  Trajectory() = default;

  /// Sample `position` on [0, duration] at `rate_hz`; velocities and accelerations by
  /// fourth-order central differences of the exact function (step 1e-4 s), which is accurate
  /// to ~1e-12 m/s for the smooth generators used here. `constant_after`: a time from which
  /// on `position` returns the same values whatever t (a generator holding its end posture);
  /// samples whose stencil lies wholly past it are all the same bits, so one of them is kept
  /// for all (bit-identical to sampling them all, and memory independent of `duration`).
  static Trajectory FromFunction(double duration, double rate_hz, const PositionFunction& position,
                                 double constant_after = std::numeric_limits<double>::infinity());

  /// Natural cubic spline through (t, x1, x2) knots (t strictly increasing from 0), resampled at
  /// `rate_hz`. Throws fhc::Error (kDataError) naming the offending knot.
  static Trajectory FromKnots(const std::vector<double>& t, const std::vector<Eigen::Vector2d>& x1,
                              const std::vector<Eigen::Vector2d>& x2, double rate_hz);

  /// Read a CSV with header "t,x1d,y1d,x2d,y2d", optionally preceded by "# ..." comment
  /// lines (ReadCuffCsvAttributes). Throws fhc::Error: kNoInput (missing file), kDataError
  /// (bad header, non-numeric, non-finite, non-increasing time; message has line).
  static Trajectory LoadCsv(const std::filesystem::path& path, double rate_hz);
  /// Write the sampled positions in the same CSV format (round trip with LoadCsv).
  void SaveCsv(const std::filesystem::path& path) const;

  /// Sample k (0-based tick). Ticks past the end return the final pose with zero rates.
  /// Real-time safe (no allocation): an index, or for a CSV trajectory the spline evaluated.
  CuffTarget At(long k) const noexcept {
    if (k < 0) k = 0;
    if (k >= ticks_) return rest_;
    if (spline_) return SplineAt(k);
    return samples_[static_cast<std::size_t>(std::min(k, stored() - 1))];
  }
  long size() const noexcept { return ticks_; }
  double rate_hz() const noexcept { return rate_hz_; }
  double duration() const noexcept { return ticks_ == 0 ? 0.0 : (size() - 1) / rate_hz_; }
  bool empty() const noexcept { return ticks_ == 0; }

  /// Samples held in memory: At(k) for k < size() is the stored sample min(k, stored() − 1).
  /// 0 for a CSV trajectory, which is evaluated each tick from its knots.
  long stored() const noexcept { return static_cast<long>(samples_.size()); }

  /// A CSV row the trajectory was made from (LoadCsv): its line in the file, time and cuffs.
  struct SourceRow {
    int line = 0;
    double t = 0.0;
    Eigen::Vector2d x1 = Eigen::Vector2d::Zero(), x2 = Eigen::Vector2d::Zero();
  };
  /// The CSV file the trajectory was read from (empty for generated ones) and its rows.
  const std::filesystem::path& source_file() const noexcept { return source_file_; }
  const std::vector<SourceRow>& source_rows() const noexcept { return source_rows_; }

 private:
  struct Splines;
  CuffTarget SplineAt(long k) const noexcept;
  void FinishSampling(const CuffTarget& last);
  std::vector<CuffTarget> samples_;
  std::shared_ptr<const Splines> spline_;  // CSV / knots: the four coordinate splines
  long ticks_ = 0;
  std::filesystem::path source_file_;
  std::vector<SourceRow> source_rows_;
  CuffTarget rest_;
  double rate_hz_ = 1000.0;
};

/// Minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on τ ∈ [0, 1] (Flash & Hogan 1985): zero
/// velocity and acceleration at both ends, the standard model of a smooth human reach.
double MinimumJerk(double tau) noexcept;

/// A path through arm joint space (shoulder, elbow angles in rad) made of minimum-jerk segments
/// between waypoints, each with its own duration, optionally followed by a dwell.
struct ArmWaypoint {
  Eigen::Vector2d angles = Eigen::Vector2d::Zero();  ///< shoulder, elbow (rad)
  double move_time = 1.0;                            ///< s to reach this waypoint from the last
  double dwell_time = 0.0;                           ///< s to rest here afterwards
};

class ArmJointPath {
 public:
  /// The first waypoint is the start posture (its move_time is ignored). Throws fhc::Error
  /// (kConfig) for fewer than two waypoints or non-positive move times.
  explicit ArmJointPath(std::vector<ArmWaypoint> waypoints);
  Eigen::Vector2d AnglesAt(double t) const noexcept;
  double duration() const noexcept { return duration_; }

 private:
  std::vector<ArmWaypoint> waypoints_;
  std::vector<double> start_times_;  // start of the move into waypoint i
  double duration_ = 0.0;
};

/// One row of a taught-trajectory CSV: t [s], x1d, y1d, x2d, y2d [m].
using CuffCsvRow = std::array<double, 5>;

/// Attributes of a taught-trajectory CSV: "# key: value" lines before its header. Known key:
/// "arm_attached" (true | false), how the trajectory is meant to run (a CSV exercise without
/// it runs with the arm attached). Other "#" lines are comments.
using CuffCsvAttributes = std::vector<std::pair<std::string, std::string>>;

/// The attributes of a taught-trajectory CSV, in file order. Throws fhc::Error: kNoInput
/// (cannot open), kDataError (a known key with a value it does not take; names the line).
CuffCsvAttributes ReadCuffCsvAttributes(const std::filesystem::path& path);

/// Write rows as a taught-trajectory CSV (the attributes as "# key: value" lines, then the
/// header "t,x1d,y1d,x2d,y2d", the format Trajectory::LoadCsv reads), numbers in shortest
/// round-trip form. The one writer of the format: sampled trajectories, teach-in output and
/// the identification excitation use it.
/// Written whole or not at all (WriteFileAtomically). Throws fhc::Error: kCantCreate (cannot
/// create), kIoError (a write failed).
void WriteCuffCsv(const std::filesystem::path& path, std::span<const CuffCsvRow> rows,
                  const CuffCsvAttributes& attributes = {});

}  // namespace fhc::control
