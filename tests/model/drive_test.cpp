// Geared DC drive: no-load steady speed under constant voltage equals the closed-form
// value; amplifier saturation; the gear loss is dissipative in both power directions.
#include "fhc/model/drive.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fhc/model/rig.h"

namespace fhc::model {
namespace {

TEST(Drive, ConstantVoltageNoLoadSteadySpeedMatchesAnalyticValue) {
  // Detached rig (no arm), link 2 balanced on its axis (com 0 ⇒ p3 = 0) so that at constant
  // joint speeds the Coriolis terms vanish and each joint settles independently. In steady
  // state (q̈ = 0, di/dt = 0), motoring:
  //   V = R·i + Kt·N·ω,   η·N·Kt·i = b·ω + τc
  //   ⇒ ω = (V − R·τc/(η·N·Kt)) / (R·b/(η·N·Kt) + Kt·N).
  // The model's smoothings bias this by < 1e-4 relative (the signs are exact beyond their
  // widths; smoothed |i| is |i| − 5e-6 A of ≈ 0.05 A), and 3 s are > 100 mechanical time
  // constants (≈ 15 ms), so 5e-4 relative is a safe bound that a wrong back-EMF, gear
  // ratio or efficiency (all ≥ 1 % effects) cannot meet.
  RigParams p = DefaultRigParams();
  p.arm_attached = false;
  p.robot[0].link[1].com = 0.0;
  RigPlant plant(p);
  const Vector2 command(4.0, -3.0);  // DAQ volts: 9.6 V and −7.2 V at the motors
  for (int k = 0; k < 3000; ++k) plant.Step({command, Vector2::Zero()});
  const RigTruth& truth = plant.truth();
  for (int j = 0; j < 2; ++j) {
    const Drive& d = p.robot[0].drive[j];
    const JointFriction& f = p.robot[0].friction[j];
    const double volts = d.amplifier_gain * command(j);
    const double sign = volts > 0 ? 1.0 : -1.0;
    const double k_out = d.efficiency * d.gear_ratio * d.torque_constant;
    const double omega = (volts - sign * d.resistance * f.coulomb / k_out) /
                         (d.resistance * f.viscous / k_out + d.torque_constant * d.gear_ratio);
    EXPECT_NEAR(truth.qd[0](j), omega, 5e-4 * std::abs(omega)) << "joint " << j + 1;
    EXPECT_EQ(truth.motor_volts[0](j), volts);
    // Still accelerating? The speed must be settled to the same bound.
    plant.Step({command, Vector2::Zero()});
    EXPECT_NEAR(plant.truth().qd[0](j), truth.qd[0](j), 1e-9);
  }
}

TEST(Drive, AmplifierSaturatesAtTheVoltageLimit) {
  const Drive d = DefaultRigParams().robot[0].drive[0];
  EXPECT_EQ(AmplifierOutput(d, 5.0), 12.0);
  EXPECT_EQ(AmplifierOutput(d, 10.0), 24.0);
  EXPECT_EQ(AmplifierOutput(d, 11.0), 24.0);
  EXPECT_EQ(AmplifierOutput(d, -20.0), -24.0);
}

TEST(Drive, GearLossDissipatesInBothPowerDirections) {
  // Mechanical power out of the gear minus electrical power converted by the motor,
  // τ·q̇ − Kt·N·i·q̇ = −(1 − η)·N·Kt·|i|·σ(q̇)·q̇, must be ≤ 0 whether the motor drives
  // (i·q̇ > 0) or is back-driven (i·q̇ < 0).
  const Drive d = DefaultRigParams().robot[0].drive[0];
  for (double i = -3.0; i <= 3.0; i += 0.25) {
    for (double qd = -4.0; qd <= 4.0; qd += 0.5) {
      const double converted = d.torque_constant * d.gear_ratio * i * qd;
      EXPECT_LE(DriveTorque(d, i, qd) * qd - converted, 1e-15) << i << " " << qd;
    }
  }
  // Motoring far from standstill is η·N·Kt·i (DESIGN §4), to the smoothing bias.
  EXPECT_NEAR(DriveTorque(d, 1.0, 2.0), d.efficiency * d.gear_ratio * d.torque_constant,
              2e-3 * d.gear_ratio * d.torque_constant * (1 - d.efficiency));
}

}  // namespace
}  // namespace fhc::model
