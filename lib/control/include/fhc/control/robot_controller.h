// The controller of one robot: neuro-fuzzy Cartesian IMC around two neuro-fuzzy joint
// controllers (paper Figs. 2–3). Per tick:
//     x   = FK(q_measured)                              measured cuff position
//     c   = x_d + IMC(R_i, x − x̂)                         Cartesian command (R_i: coordinator)
//     q_r = IK(c, elbow)                                 joint references
//     q_d, q̇_d, q̈_d from the taught x_d, ẋ_d, ẍ_d:
//         q_d = IK(x_d), q̇_d = J⁻¹ ẋ_d, q̈_d = J⁻¹ (ẍ_d − J̇ q̇_d)
//     u_j = joint controller j (q_r, q_d, q_measured)
// If IK of the command fails (out of reach or outside the joint limits), the last valid joint
// reference is held and the status says so; the safety supervisor decides what to do.
#pragma once

#include <Eigen/Core>
#include <array>

#include "fhc/control/imc.h"
#include "fhc/control/joint_controller.h"
#include "fhc/model/scara.h"

namespace fhc::control {

struct RobotControllerParams {
  ImcParams imc{};
  std::array<JointControllerParams, 2> joints{};
  model::Elbow elbow = model::Elbow::kPositive;
  /// false: the Cartesian loop is bypassed (q_ref = IK(x_d + R_i)): joint control alone, for
  /// comparison with the IMC.
  bool cartesian_loop = true;
};

enum class RobotControlStatus { kOk, kCommandUnreachable, kDesiredUnreachable };

/// What one tick computed (for the log record and the supervisor).
struct RobotControlOutput {
  Eigen::Vector2d voltage = Eigen::Vector2d::Zero();  ///< V, joints 1 and 2
  Eigen::Vector2d x = Eigen::Vector2d::Zero();        ///< measured cuff position, m
  Eigen::Vector2d x_ref = Eigen::Vector2d::Zero();    ///< x_d + R_i, m
  Eigen::Vector2d command = Eigen::Vector2d::Zero();  ///< IMC output c, m
  Eigen::Vector2d q_ref = Eigen::Vector2d::Zero();    ///< joint references, rad
  RobotControlStatus status = RobotControlStatus::kOk;
  /// The IK status of `command` (kOk, or why it is unreachable): reported even when a
  /// failed desired point sets `status`, so the supervisor sees both.
  model::IkStatus command_ik = model::IkStatus::kOk;
};

/// Desired joint motion from a desired Cartesian motion (see header comment). Returns false
/// when x_d is unreachable (outputs untouched).
bool DesiredJointMotion(const model::ScaraGeometry& geometry, model::Elbow elbow,
                        const Eigen::Vector2d& x, const Eigen::Vector2d& v,
                        const Eigen::Vector2d& a, std::array<JointTarget, 2>& out) noexcept;

class RobotController {
 public:
  RobotController() = default;
  /// Throws fhc::Error (kConfig) for invalid parameters.
  RobotController(const model::ScaraGeometry& geometry, const RobotControllerParams& params);

  /// Start at rest at the measured joint angles (keeps learned weights).
  void Reset(const Eigen::Vector2d& q_measured) noexcept;

  /// One tick: desired cuff motion (x_d, ẋ_d, ẍ_d), coordinator shift R_i, measured joint
  /// angles (rad), sample time (s).
  RobotControlOutput Step(const Eigen::Vector2d& x_d, const Eigen::Vector2d& v_d,
                          const Eigen::Vector2d& a_d, const Eigen::Vector2d& shift,
                          const Eigen::Vector2d& q_measured, double ts) noexcept;
  /// The same with the desired joint motion already computed (DesiredJointMotion of x_d,
  /// ẋ_d, ẍ_d; nullptr when x_d was unreachable): the loop precomputes it for the whole
  /// taught trajectory, since it does not depend on the measurements.
  RobotControlOutput Step(const Eigen::Vector2d& x_d, const std::array<JointTarget, 2>* desired,
                          const Eigen::Vector2d& shift, const Eigen::Vector2d& q_measured,
                          double ts) noexcept;
  /// The same with the measured cuff position x = ForwardKinematics(geometry(), q_measured)
  /// already computed (the control loop has it for the coordinator): the same result, one
  /// forward kinematics less per tick.
  RobotControlOutput Step(const Eigen::Vector2d& x_d, const std::array<JointTarget, 2>* desired,
                          const Eigen::Vector2d& shift, const Eigen::Vector2d& q_measured,
                          const Eigen::Vector2d& x_measured, double ts) noexcept;

  /// Freeze or resume learning in both joint networks.
  void SetLearningEnabled(bool enabled) noexcept;
  NeuroFuzzyJointController& joint(int j) noexcept { return joints_[static_cast<std::size_t>(j)]; }
  const NeuroFuzzyJointController& joint(int j) const noexcept {
    return joints_[static_cast<std::size_t>(j)];
  }
  const CartesianImc& imc() const noexcept { return imc_; }
  const model::ScaraGeometry& geometry() const noexcept { return geometry_; }
  const RobotControllerParams& params() const noexcept { return params_; }

  /// Fault injection (tests, the capture's sim faults): added to the IMC's output from the
  /// next Step on, as a corrupted command would be. Zero by default; Reset keeps it.
  void SetCommandOffset(const Eigen::Vector2d& offset) noexcept { command_offset_ = offset; }

 private:
  model::ScaraGeometry geometry_{};
  RobotControllerParams params_{};
  CartesianImc imc_{};
  std::array<NeuroFuzzyJointController, 2> joints_{};
  Eigen::Vector2d q_ref_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d command_offset_ = Eigen::Vector2d::Zero();
  std::array<JointTarget, 2> desired_{};
};

}  // namespace fhc::control
