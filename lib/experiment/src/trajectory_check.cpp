#include "fhc/experiment/trajectory_check.h"

#include <cmath>
#include <cstdio>

#include "fhc/control/robot_controller.h"
#include "fhc/core/status.h"
#include "fhc/model/scara.h"

namespace fhc::experiment {
namespace {

std::string G(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string Point(const Eigen::Vector2d& x) { return "(" + G(x.x()) + ", " + G(x.y()) + ") m"; }

// Why the robot cannot hold its cuff at x (reach, stops, software range), or "".
std::string PointProblem(const model::ScaraGeometry& g, model::Elbow elbow,
                         const Eigen::Vector2d& x, double joint_margin) {
  const model::IkResult ik = model::InverseKinematics(g, x, elbow);
  if (ik.status == model::IkStatus::kOutOfReach) {
    const double d = std::hypot(x.x() - g.base.x, x.y() - g.base.y);
    return "cuff position " + Point(x) + " is out of reach: " + G(d) +
           " m from the robot's base, which reaches " + G(std::abs(g.l1 - g.l2)) + " to " +
           G(g.l1 + g.l2) + " m (link lengths)";
  }
  if (ik.status == model::IkStatus::kOutsideJointLimits) {
    return "cuff position " + Point(x) + " needs joint angles outside the stops [" + G(g.q_min[0]) +
           ", " + G(g.q_max[0]) + "] and [" + G(g.q_min[1]) + ", " + G(g.q_max[1]) + "] rad";
  }
  for (int j = 0; j < 2; ++j) {
    const double low = g.q_min[j] + joint_margin, high = g.q_max[j] - joint_margin;
    if (!(ik.q[j] >= low && ik.q[j] <= high)) {
      return "cuff position " + Point(x) + " puts joint " + std::to_string(j + 1) + " at " +
             G(ik.q[j]) + " rad, outside the software range [" + G(low) + ", " + G(high) +
             "] rad (safety.joint_margin " + G(joint_margin) + " rad inside the stops)";
    }
  }
  return {};
}

// Why the joint speeds the motion asks for are too high, or "".
std::string SpeedProblem(const model::ScaraGeometry& g, model::Elbow elbow,
                         const Eigen::Vector2d& x, const Eigen::Vector2d& v,
                         const Eigen::Vector2d& a, double max_joint_speed) {
  std::array<control::JointTarget, 2> joint{};
  if (!control::DesiredJointMotion(g, elbow, x, v, a, joint)) return {};  // PointProblem's
  for (int j = 0; j < 2; ++j) {
    const double qd = joint[static_cast<std::size_t>(j)].qd;
    if (!(std::abs(qd) <= max_joint_speed)) {
      return "the cuff moves at " + G(v.norm()) + " m/s, which needs joint " +
             std::to_string(j + 1) + " to turn at " + G(std::abs(qd)) +
             " rad/s, above safety.max_joint_speed = " + G(max_joint_speed) + " rad/s";
    }
  }
  return {};
}

// The CSV row nearest to time t (rows sorted by time, at least two).
std::size_t NearestRow(const std::vector<control::Trajectory::SourceRow>& rows, double t) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (std::abs(rows[i].t - t) < std::abs(rows[best].t - t)) best = i;
  }
  return best;
}

[[noreturn]] void Refuse(const std::string& where, int robot, const std::string& why) {
  throw Error(ExitCode::kConfig, where + ": robot " + std::to_string(robot) + ": " + why +
                                     "; the trajectory is refused (nothing was run)");
}

}  // namespace

void CheckTrajectory(const control::Trajectory& trajectory, const ControlSetup& setup,
                     const TrajectoryLimits& limits, const std::string& source) {
  const auto& rows = trajectory.source_rows();
  auto row_name = [&](std::size_t i) {
    return source + ":" + std::to_string(rows[i].line) + ": row " + std::to_string(i + 1) +
           " (t = " + G(rows[i].t) + " s)";
  };
  // The rows as written first, so the message names the row the user wrote.
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (int r = 0; r < 2; ++r) {
      const std::string why = PointProblem(setup.geometry[static_cast<std::size_t>(r)],
                                           setup.controller[static_cast<std::size_t>(r)].elbow,
                                           r == 0 ? rows[i].x1 : rows[i].x2, limits.joint_margin);
      if (!why.empty()) Refuse(row_name(i), r + 1, why);
    }
  }
  // Then every sample the loop will command: the spline between rows and its speeds.
  for (long k = 0; k < trajectory.size(); ++k) {
    const control::CuffTarget& c = trajectory.At(k);
    const double t = static_cast<double>(k) / trajectory.rate_hz();
    for (int r = 0; r < 2; ++r) {
      const model::ScaraGeometry& g = setup.geometry[static_cast<std::size_t>(r)];
      const model::Elbow elbow = setup.controller[static_cast<std::size_t>(r)].elbow;
      const Eigen::Vector2d& x = r == 0 ? c.x1 : c.x2;
      std::string why = PointProblem(g, elbow, x, limits.joint_margin);
      if (why.empty()) {
        why = SpeedProblem(g, elbow, x, r == 0 ? c.v1 : c.v2, r == 0 ? c.a1 : c.a2,
                           limits.max_joint_speed);
      }
      if (why.empty()) continue;
      const std::string at = "at t = " + G(t) + " s";
      Refuse(rows.empty() ? source + ": " + at : row_name(NearestRow(rows, t)) + ", " + at, r + 1,
             why);
    }
  }
}

}  // namespace fhc::experiment
