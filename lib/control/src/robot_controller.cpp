#include "fhc/control/robot_controller.h"

#include <Eigen/LU>

namespace fhc::control {

bool DesiredJointMotion(const model::ScaraGeometry& geometry, model::Elbow elbow,
                        const Eigen::Vector2d& x, const Eigen::Vector2d& v,
                        const Eigen::Vector2d& a, std::array<JointTarget, 2>& out) noexcept {
  const model::IkResult ik = model::InverseKinematics(geometry, x, elbow);
  if (!ik.ok()) return false;
  const model::ScaraTrig<double> trig = model::ComputeTrig(geometry.base.theta, ik.q);
  const Eigen::Matrix2d jac = model::Jacobian(geometry, trig);
  const Eigen::Matrix2d jac_inv = jac.inverse();  // 2×2 closed form; IK refuses singular poses
  const Eigen::Vector2d qd = jac_inv * v;
  // J̇ q̇ of a 2R arm is the centripetal acceleration of the cuff:
  //   −[l1 cos φ1 q̇1² + l2 cos φ12 (q̇1+q̇2)²,  l1 sin φ1 q̇1² + l2 sin φ12 (q̇1+q̇2)²].
  const double w1 = qd[0], w12 = qd[0] + qd[1];
  const Eigen::Vector2d jdot_qd(
      -geometry.l1 * trig.c1 * w1 * w1 - geometry.l2 * trig.c12 * w12 * w12,
      -geometry.l1 * trig.s1 * w1 * w1 - geometry.l2 * trig.s12 * w12 * w12);
  const Eigen::Vector2d qdd = jac_inv * (a - jdot_qd);
  for (int j = 0; j < 2; ++j) out[static_cast<std::size_t>(j)] = {ik.q[j], qd[j], qdd[j]};
  return true;
}

RobotController::RobotController(const model::ScaraGeometry& geometry,
                                 const RobotControllerParams& params)
    : geometry_(geometry),
      params_(params),
      imc_(params.imc),
      joints_{NeuroFuzzyJointController(params.joints[0]),
              NeuroFuzzyJointController(params.joints[1])} {}

void RobotController::Reset(const Eigen::Vector2d& q_measured) noexcept {
  imc_.Reset();
  q_ref_ = q_measured;
  for (int j = 0; j < 2; ++j) {
    joints_[static_cast<std::size_t>(j)].Reset(q_measured[j]);
    desired_[static_cast<std::size_t>(j)] = {q_measured[j], 0.0, 0.0};
  }
}

void RobotController::SetLearningEnabled(bool enabled) noexcept {
  for (NeuroFuzzyJointController& j : joints_) j.network().SetLearningEnabled(enabled);
}

RobotControlOutput RobotController::Step(const Eigen::Vector2d& x_d, const Eigen::Vector2d& v_d,
                                         const Eigen::Vector2d& a_d, const Eigen::Vector2d& shift,
                                         const Eigen::Vector2d& q_measured, double ts) noexcept {
  std::array<JointTarget, 2> desired;
  const bool reachable = DesiredJointMotion(geometry_, params_.elbow, x_d, v_d, a_d, desired);
  return Step(x_d, reachable ? &desired : nullptr, shift, q_measured, ts);
}

RobotControlOutput RobotController::Step(const Eigen::Vector2d& x_d,
                                         const std::array<JointTarget, 2>* desired,
                                         const Eigen::Vector2d& shift,
                                         const Eigen::Vector2d& q_measured, double ts) noexcept {
  return Step(x_d, desired, shift, q_measured, model::ForwardKinematics(geometry_, q_measured), ts);
}

RobotControlOutput RobotController::Step(const Eigen::Vector2d& x_d,
                                         const std::array<JointTarget, 2>* desired,
                                         const Eigen::Vector2d& shift,
                                         const Eigen::Vector2d& q_measured,
                                         const Eigen::Vector2d& x_measured, double ts) noexcept {
  RobotControlOutput out;
  out.x = x_measured;
  out.x_ref = x_d + shift;
  out.command =
      (params_.cartesian_loop ? imc_.Step(x_d, shift, out.x, ts) : out.x_ref) + command_offset_;
  const model::IkResult ik = model::InverseKinematics(geometry_, out.command, params_.elbow);
  out.command_ik = ik.status;
  if (ik.ok()) {
    q_ref_ = ik.q;
  } else {
    out.status = RobotControlStatus::kCommandUnreachable;
  }
  if (desired != nullptr) {
    desired_ = *desired;
  } else {
    out.status = RobotControlStatus::kDesiredUnreachable;  // keep last desired motion
  }
  out.q_ref = q_ref_;
  for (int j = 0; j < 2; ++j) {
    out.voltage[j] = joints_[static_cast<std::size_t>(j)].Step(
        q_ref_[j], desired_[static_cast<std::size_t>(j)], q_measured[j], ts);
  }
  return out;
}

}  // namespace fhc::control
