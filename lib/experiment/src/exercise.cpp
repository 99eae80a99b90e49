#include "fhc/experiment/exercise.h"

#include <Eigen/Dense>
#include <cmath>

#include "fhc/core/status.h"
#include "fhc/core/units.h"

namespace fhc::experiment {

control::Trajectory MakeTrajectory(const Exercise& exercise, const model::ArmParams& arm,
                                   double rate_hz) {
  if (!exercise.csv.empty()) return control::Trajectory::LoadCsv(exercise.csv, rate_hz);
  const control::ArmJointPath path(exercise.waypoints);
  const double duration = exercise.duration > 0.0 ? exercise.duration : path.duration();
  return control::Trajectory::FromFunction(
      duration, rate_hz,
      [&](double t, Eigen::Vector2d& x1, Eigen::Vector2d& x2) {
        const auto cuffs = model::CuffPositions(arm, Eigen::Vector2d(path.AnglesAt(t)));
        x1 = cuffs[model::kForearmCuff];
        x2 = cuffs[model::kUpperArmCuff];
      },
      path.duration());  // the path holds its last posture from there on
}

model::RigParams RigForExercise(const model::RigParams& rig, const Exercise& exercise) {
  model::RigParams out = rig;
  out.load_events = exercise.load_events;
  out.arm_attached = exercise.arm_attached;
  return out;
}

double ExerciseDuration(const Exercise& exercise, const control::Trajectory& trajectory) {
  return exercise.duration > 0.0 ? exercise.duration : trajectory.duration();
}

Eigen::Vector2d StartArmAngles(const Exercise& exercise, const model::ArmParams& arm,
                               const control::Trajectory& trajectory) {
  if (exercise.csv.empty()) return exercise.waypoints.front().angles;
  // Least squares over both cuffs (4 equations, 2 unknowns), from the rest posture.
  Eigen::Vector2d theta = arm.joint_rest;
  const control::CuffTarget& first = trajectory.At(0);
  for (int iter = 0; iter < 50; ++iter) {
    const auto trig = model::ComputeArmTrig(theta);
    const auto c = model::CuffPositions(arm, trig);
    const auto j = model::CuffJacobians(arm, trig);
    Eigen::Vector4d r;
    r << first.x1 - c[model::kForearmCuff], first.x2 - c[model::kUpperArmCuff];
    Eigen::Matrix<double, 4, 2> jac;
    jac << j[model::kForearmCuff], j[model::kUpperArmCuff];
    const Eigen::Vector2d step = jac.colPivHouseholderQr().solve(r);
    theta += step;
    if (step.norm() < 1e-12) break;
  }
  return theta;
}

std::vector<std::string> BuiltinExerciseNames() {
  return {"elbow_flexion", "shoulder_sweep", "combined_reach"};
}

Exercise BuiltinExercise(const std::string& name) {
  // All three move around the arm's rest posture (θs = 55°, θe = 70°) within ±30°, at the
  // slow pace of passive rehabilitation (a 25–55° motion in 2 s, peak joint speeds of
  // about 50°/s). At t = 10 s, mid-motion, the patient's elbow suddenly resists with a
  // constant 2 N·m (a preloaded torsion spring engaging in the elbow — the paper imitates
  // the sudden load change "by introducing suitable torsion springs in the arm joints", §5;
  // 2 N·m is a mild spastic catch for an adult elbow and about 13 N at robot 1's cuff).
  auto deg = [](double s, double e) { return Eigen::Vector2d(DegToRad(s), DegToRad(e)); };
  Exercise ex;
  ex.name = name;
  ex.duration = 20.0;
  const model::LoadEvent elbow_catch{10.0, model::ArmJoint::kElbow, model::LoadEventKind::kTorque,
                                     2.0};
  ex.load_events = {elbow_catch};
  if (name == "elbow_flexion") {
    ex.description = "elbow flexion-extension between 45 and 100 deg, shoulder held at 55 deg";
    ex.waypoints = {{deg(55, 70), 0.0, 0.5}};
    for (int rep = 0; rep < 4; ++rep) {
      ex.waypoints.push_back({deg(55, 100), 2.0, 0.25});
      ex.waypoints.push_back({deg(55, 45), 2.0, 0.25});
    }
    ex.waypoints.push_back({deg(55, 70), 1.5, 0.0});
  } else if (name == "shoulder_sweep") {
    ex.description = "shoulder horizontal sweep between 30 and 80 deg, elbow held at 70 deg";
    ex.waypoints = {{deg(55, 70), 0.0, 0.5}};
    for (int rep = 0; rep < 4; ++rep) {
      ex.waypoints.push_back({deg(80, 70), 2.0, 0.25});
      ex.waypoints.push_back({deg(30, 70), 2.0, 0.25});
    }
    ex.waypoints.push_back({deg(55, 70), 1.5, 0.0});
  } else if (name == "combined_reach") {
    ex.description = "reach out and back: shoulder 40-75 deg with elbow 95-45 deg together";
    ex.waypoints = {{deg(55, 70), 0.0, 0.5}};
    for (int rep = 0; rep < 4; ++rep) {
      ex.waypoints.push_back({deg(75, 45), 2.0, 0.25});
      ex.waypoints.push_back({deg(40, 95), 2.0, 0.25});
    }
    ex.waypoints.push_back({deg(55, 70), 1.5, 0.0});
  } else {
    std::string known;
    for (const std::string& n : BuiltinExerciseNames()) known += (known.empty() ? "" : ", ") + n;
    throw Error(ExitCode::kNoInput, "unknown exercise '" + name + "' (built-in: " + known + ")");
  }
  return ex;
}

}  // namespace fhc::experiment
