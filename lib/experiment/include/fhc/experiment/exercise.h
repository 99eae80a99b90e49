// Rehabilitation exercises (DESIGN §5): a taught cuff trajectory for each robot plus the
// load events that happen during it (the paper's sudden load change, §5).
//
// A trajectory comes either from a CSV (teach-in or user data: t, x1d, y1d, x2d, y2d) or
// from a minimum-jerk path through arm joint space (shoulder, elbow), mapped to the two
// cuff positions by the arm kinematics — the motion a physiotherapist would guide, so the
// planned connection vector A_o(t) = x1d − x2d is the one the patient's arm really has.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fhc/config/field.h"
#include "fhc/control/schema.h"
#include "fhc/control/trajectory.h"
#include "fhc/core/quantity.h"
#include "fhc/model/arm.h"
#include "fhc/model/rig.h"
#include "fhc/model/schema.h"

namespace fhc::experiment {

/// --duration on the command line: a bare number is in seconds ("90", "1.5 min", "500 ms"),
/// from one 1 kHz tick to the exercise schema's 1e5 s.
inline constexpr QuantitySpec kDurationQuantity{"the duration", "s", "s", 1e-3, 1e5};

struct Exercise {
  std::string name;
  std::string description;
  /// Minimum-jerk arm path (used when csv is empty). Angles in rad.
  std::vector<control::ArmWaypoint> waypoints;
  /// Or a taught trajectory file (t, x1d, y1d, x2d, y2d).
  std::filesystem::path csv;
  /// Total duration [s]; the trajectory holds its last pose after its own end. 0 = the
  /// trajectory's own length.
  double duration = 0.0;
  /// Arm posture at the start [rad] (for CSV exercises: found from the first cuff samples).
  std::vector<model::LoadEvent> load_events;
  /// false = the arm is detached (identification runs).
  bool arm_attached = true;
};

/// Sample the exercise's cuff trajectory at rate_hz. Throws fhc::Error (kConfig/kDataError).
control::Trajectory MakeTrajectory(const Exercise& exercise, const model::ArmParams& arm,
                                   double rate_hz);

/// The rig as the exercise uses it: its load events and arm attachment applied.
model::RigParams RigForExercise(const model::RigParams& rig, const Exercise& exercise);

/// Duration actually run [s].
double ExerciseDuration(const Exercise& exercise, const control::Trajectory& trajectory);

/// Arm angles at the start of the exercise: the first waypoint, or (CSV) the arm posture
/// whose cuffs are closest to the first samples (Gauss–Newton on the cuff kinematics).
Eigen::Vector2d StartArmAngles(const Exercise& exercise, const model::ArmParams& arm,
                               const control::Trajectory& trajectory);

/// The built-in exercises (the shipped configs/exercises/*.yaml describe the same ones):
/// "elbow_flexion" (the default), "shoulder_sweep", "combined_reach", each 20 s, with a
/// sudden load change at t = 10 s: the elbow suddenly resists with 2 N·m.
std::vector<std::string> BuiltinExerciseNames();
/// Throws fhc::Error (kNoInput) listing the names when unknown.
Exercise BuiltinExercise(const std::string& name);

/// An exercise (Exercise). `csv` is a taught trajectory (t, x1d, y1d, x2d, y2d), found
/// as given or under the data directory (fhc::ResolveShipped(csv, "data")).
template <class V>
void Visit(V& v, Exercise& e) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("name", e.name, kOptional, "exercise name");
  v.Field("description", e.description, kOptional, "what the patient's arm does");
  v.List("waypoints", e.waypoints, kOptional,
         "minimum-jerk arm path (first = start posture); used when csv is empty");
  std::string csv = e.csv.string();
  v.Field("csv", csv, kOptional, "or a taught trajectory CSV (t, x1d, y1d, x2d, y2d)");
  if constexpr (V::kReads) e.csv = csv;
  v.Field("duration", e.duration, Unit("s"), Range(0, 1e5), kOptional,
          "total duration (0: the trajectory's own length)");
  v.List("load_events", e.load_events, kOptional, "sudden load changes during the exercise");
  v.Field("arm_attached", e.arm_attached, kOptional, "false: the arm is detached");
  v.Check(e.csv.empty() ? e.waypoints.size() >= 2 : e.waypoints.empty(),
          "give either csv or at least two waypoints (not both)");
}

}  // namespace fhc::experiment
