#include "fhc/experiment/control_setup.h"

#include <Eigen/Core>

#include "fhc/model/arm.h"

namespace fhc::experiment {
namespace {
std::size_t U(int i) { return static_cast<std::size_t>(i); }
}  // namespace

ControlSetup DefaultControlSetup(const model::RigParams& rig) {
  ControlSetup setup;
  setup.rate_hz = 1.0 / rig.control_period;
  const auto rest_cuffs = model::CuffPositions(rig.arm, rig.arm.joint_rest);
  for (int r = 0; r < 2; ++r) {
    setup.geometry[U(r)] = rig.robot[U(r)].geometry;
    control::RobotControllerParams& c = setup.controller[U(r)];
    c.elbow = rig.robot[U(r)].elbow;
    // Joint PD gains from the nominal drive: with back-EMF damping b = ηN²Kt²/R and
    // voltage-to-torque gain K = ηNKt/R, the joint is q/V ≈ (K/b)/(s(τs + 1)), τ = J/b
    // ≈ 15 ms for both joints. Kp, Kd place the closed-loop poles at ωn ≈ 60 rad/s with
    // ζ ≈ 0.8: joint 1 Kp = 300 V/rad, Kd = 2.8 V·s/rad; joint 2 Kp = 140, Kd = 1.15.
    // The fuzzy surface is linear up to |e/e_s + ė/ė_s| = 1 at u_scale = 24 V.
    c.joints[0].feedback = {.e_scale = 24.0 / 300.0, .de_scale = 24.0 / 2.8, .u_scale = 24.0};
    c.joints[1].feedback = {.e_scale = 24.0 / 140.0, .de_scale = 24.0 / 1.15, .u_scale = 24.0};
    const model::IkResult rest =
        model::InverseKinematics(rig.robot[U(r)].geometry, rest_cuffs[U(r)], c.elbow);
    for (int j = 0; j < 2; ++j) {
      control::JointControllerParams& jp = c.joints[U(j)];
      jp.voltage_limit = rig.robot[U(r)].drive[U(j)].voltage_limit;
      // The exercises stay within ±0.8 rad of the rest posture at up to ~1 rad/s.
      jp.ff_centres = Eigen::Vector3d(rest.ok() ? rest.q[j] : 0.0, 0.0, 0.0);
      jp.ff_scales = Eigen::Vector3d(0.8, 1.0, 4.0);
    }
    for (int j = 0; j < 2; ++j) {
      setup.calibration[U(r)][U(j)] = model::NominalCalibration(rig.sensor[U(r)][U(j)]);
    }
  }
  return setup;
}

}  // namespace fhc::experiment
