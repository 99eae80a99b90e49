// Default parameters of the simulated lab rig. The paper (§5) gives only the gear ratios
// (224:1 link 1, 111:1 link 2), the sensors (potentiometers, DAQ-2501 with 14-bit inputs)
// and ε = 3 mm; everything else is a plausible small lab set-up, with its reasoning here.
#include <cmath>

#include "fhc/core/units.h"
#include "fhc/model/rig.h"

namespace fhc::model {
namespace {

// Small brushed DC motor of the Maxon RE 25 (20 W, 24 V winding) class — data-sheet values
// rounded: torque constant 23.5 mN·m/A, terminal resistance 2.18 Ω, inductance 0.24 mH
// (electrical time constant 0.11 ms), rotor 10.8 g·cm² plus ≈ 0.7 g·cm² for the planetary
// gear head's input stage. No-load speed 24 V / Kt ≈ 1020 rad/s (9750 rpm), i.e. 4.6 rad/s
// at joint 1 and 9.2 rad/s at joint 2.
constexpr double kTorqueConstant = 0.0235;  // N·m/A
constexpr double kResistance = 2.18;        // Ω
constexpr double kInductance = 0.24e-3;     // H
constexpr double kRotorInertia = 1.15e-6;   // kg·m²

Drive LabDrive(double gear_ratio, double efficiency) {
  Drive d;
  d.torque_constant = kTorqueConstant;
  d.resistance = kResistance;
  d.inductance = kInductance;
  d.gear_ratio = gear_ratio;
  d.efficiency = efficiency;
  // A linear power amplifier maps the DAQ's ±10 V outputs onto the motors' 24 V rating.
  d.amplifier_gain = 2.4;
  d.voltage_limit = 24.0;
  return d;
}

RobotParams LabRobot(const BasePose& base) {
  RobotParams robot;
  // Small lab SCARA: two 0.28 m aluminium links; stops at ±137° (joint 1) and ±149°
  // (joint 2), short of the potentiometers' ±160° electrical range.
  robot.geometry.l1 = 0.28;
  robot.geometry.l2 = 0.28;
  robot.geometry.base = base;
  robot.geometry.q_min = Vector2(-2.4, -2.6);
  robot.geometry.q_max = Vector2(2.4, 2.6);
  // Link 1: 0.45 kg bar (com 0.14 m) + the link-2 drive (motor, gear head, bearing:
  // 0.6 kg) at 0.28 m ⇒ 1.05 kg, com 0.22 m, I_com = 0.45·(0.28²/12 + 0.08²) + 0.6·0.06²
  // = 0.0080 kg·m².
  robot.link[0] = {1.05, 0.22, 0.0080};
  // Link 2: 0.35 kg bar + 0.25 kg cuff and its bearing at the tip ⇒ 0.6 kg, com 0.198 m,
  // I_com = 0.35·(0.28²/12 + 0.058²) + 0.25·0.082² = 0.0051 kg·m².
  robot.link[1] = {0.60, 0.198, 0.0051};
  robot.rotor_inertia = {kRotorInertia, kRotorInertia};
  // Planetary heads: 224:1 needs four stages (η ≈ 0.72), 111:1 three (η ≈ 0.75).
  robot.drive = {LabDrive(224.0, 0.72), LabDrive(111.0, 0.75)};
  // Joint friction at the output: the motor's no-load friction (≈ 0.5 mN·m, ≈ 0.7 µN·m·s/rad)
  // reflected through N and N², plus bearings and gear mesh. Stribeck effect off (τs = τc)
  // so the default plant is linear in its friction parameters.
  robot.friction[0] = {0.05, 0.12, 0.12, 0.05, 1e-3};
  robot.friction[1] = {0.015, 0.06, 0.06, 0.05, 1e-3};
  robot.elbow = Elbow::kPositive;
  return robot;
}

ArmParams TestArm() {
  ArmParams arm;
  arm.shoulder = Vector2::Zero();
  // Winter, "Biomechanics and Motor Control of Human Movement" (4th ed., Table 4.1), for a
  // 70 kg, 1.75 m adult: upper arm 0.028·M, length 0.186·H, com 0.436·L, radius of gyration
  // 0.322·L; forearm + hand 0.022·M, forearm length 0.146·H, com 0.682·L, gyration 0.468·L.
  // The test model is scaled to 0.8× the length and 0.4× the mass (a light dummy limb):
  //   upper arm 0.26 m, 0.78 kg, com 0.113 m, I = 0.78·(0.322·0.26)² = 0.0055 kg·m²;
  //   forearm 0.204 m, 0.62 kg, com 0.139 m, I = 0.62·(0.468·0.204)² = 0.0056 kg·m².
  arm.upper_arm_length = 0.26;
  arm.forearm_length = 0.204;
  arm.upper_arm = {0.78, 0.113, 0.0055};
  arm.forearm = {0.62, 0.139, 0.0056};
  // Cuffs at mid upper arm (0.55·L) and on the distal forearm (0.75·L).
  arm.upper_arm_cuff = 0.143;
  arm.forearm_cuff = 0.153;
  // Soft tissue under a padded cuff: ≈ 2 N/mm, so the paper's ε = 3 mm of twist is ≈ 6 N.
  arm.tissue_stiffness = {2000.0, 2000.0};
  arm.tissue_damping = {15.0, 15.0};
  // Torsion springs "scaled to the rating of the test model": 0.6 N·m/rad at the shoulder,
  // 0.4 N·m/rad at the elbow, relaxed at the mid posture θs = 55°, θe = 70° (upper arm
  // pointing forward-right, elbow flexed) around which the exercises move ±40°. Sized so
  // the robots hold the arm at ±40° within their motors' continuous current even after a
  // load event doubles the springs (tests/model/rig_test.cpp).
  arm.joint_stiffness = Vector2(0.6, 0.4);
  arm.joint_rest = Vector2(DegToRad(55.0), DegToRad(70.0));
  arm.joint_damping = Vector2(0.05, 0.05);
  return arm;
}

}  // namespace

RigParams DefaultRigParams() {
  RigParams p;
  // Base poses chosen by a grid search (for l1 = l2 = 0.28 m, elbow q2 > 0) maximising the
  // smallest margin to joint limits, |q2| ≥ 20° (singularity) and |q2| ≤ 160° over the arm
  // box θs ∈ 55° ± 40°, θe ∈ 70° ± 40°, with both bases ≥ 0.56 m from the shoulder (clear
  // of the patient's arm) and 0.36 m apart: robot 1 (forearm cuff) faces the patient from
  // across the table, robot 2 (upper-arm cuff) stands to the right-front. The worst-case
  // margin is 28° for robot 1 and 39° for robot 2 (see tests/model/rig_test.cpp).
  p.robot[0] = LabRobot({0.12, 0.62, kPi});
  p.robot[1] = LabRobot({0.40, 0.40, DegToRad(-165.0)});
  p.arm = TestArm();
  for (auto& robot_sensors : p.sensor) {
    for (auto& s : robot_sensors) {
      // 14-bit DAQ input over the potentiometer's ±2.8 rad (±160°) electrical range:
      // 0.34 mrad per count (0.1 mm at the 0.28 m link tip), noise ½ count rms.
      s.bits = 14;
      s.angle_low = -2.8;
      s.angle_high = 2.8;
      s.noise_counts = 0.5;
    }
  }
  p.control_period = 1e-3;
  p.substeps = 4;
  p.seed = 1;
  p.arm_attached = true;
  return p;
}

}  // namespace fhc::model
