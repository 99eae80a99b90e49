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

#include "fhc/control/trajectory.h"
#include "fhc/model/arm.h"
#include "fhc/model/rig.h"

namespace fhc::rig {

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

}  // namespace fhc::rig
