// The config schema of lib/model: the simulated rig (geometry, inertia, drives, friction, sensors,
// arm, load events). One Visit function per parameter struct, in the struct's namespace (the
// binder, lib/config/binder.h, finds it by argument-dependent lookup), so reading configs/*.yaml
// with validation, writing the resolved config into session.yaml and generating the annotated
// shipped files all come from one field list. Every number is SI; a file may write it in any unit
// that converts ("3 mm", "55 deg"). Every key is optional: the C++ defaults are the single source
// of truth. Only the field attributes are needed here (fhc/config/field.h: no YAML, no Eigen
// dependency).
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include "fhc/config/field.h"
#include "fhc/model/rig.h"

namespace fhc::model {

constexpr auto EnumNames(Elbow) {
  return std::array{std::pair{std::string_view("positive"), Elbow::kPositive},
                    std::pair{std::string_view("negative"), Elbow::kNegative}};
}
constexpr auto EnumNames(ArmJoint) {
  return std::array{std::pair{std::string_view("shoulder"), ArmJoint::kShoulder},
                    std::pair{std::string_view("elbow"), ArmJoint::kElbow}};
}
constexpr auto EnumNames(LoadEventKind) {
  return std::array{std::pair{std::string_view("stiffness"), LoadEventKind::kStiffness},
                    std::pair{std::string_view("torque"), LoadEventKind::kTorque}};
}

namespace schema {
using config::kOptional;
using config::Range;
using config::Size;
using config::Unit;
inline constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace schema

template <class V>
void Visit(V& v, BasePose& p) {
  using namespace schema;
  v.Field("x", p.x, Unit("m"), Range(-5, 5), kOptional, "base position in the table frame");
  v.Field("y", p.y, Unit("m"), Range(-5, 5), kOptional, "base position in the table frame");
  v.Field("theta", p.theta, Unit("rad"), Range(-7, 7), kOptional,
          "rotation of the base x axis from the table x axis");
}

template <class V>
void Visit(V& v, ScaraGeometry& g) {
  using namespace schema;
  v.Field("l1", g.l1, Unit("m"), Range(0.01, 2), kOptional, "joint 1 to joint 2");
  v.Field("l2", g.l2, Unit("m"), Range(0.01, 2), kOptional, "joint 2 to the cuff centre");
  v.Section("base", g.base, kOptional, "base pose in the table frame");
  v.Field("q_min", g.q_min, Unit("rad"), Range(-3.2, 3.2), kOptional,
          "mechanical stops, joints 1 and 2 (lower)");
  v.Field("q_max", g.q_max, Unit("rad"), Range(-3.2, 3.2), kOptional,
          "mechanical stops, joints 1 and 2 (upper)");
  v.Check(g.q_min[0] < g.q_max[0] && g.q_min[1] < g.q_max[1], "q_min must be below q_max");
}

template <class V>
void Visit(V& v, LinkInertial& l) {
  using namespace schema;
  v.Field("mass", l.mass, Unit("kg"), Range(1e-3, 100), kOptional, "mass");
  v.Field("com", l.com, Unit("m"), Range(0, 2), kOptional,
          "centre of mass from the proximal joint");
  v.Field("inertia", l.inertia, Unit("kg·m²"), Range(0, 10), kOptional,
          "inertia about the centre of mass, normal to the table");
}

template <class V>
void Visit(V& v, Drive& d) {
  using namespace schema;
  v.Field("torque_constant", d.torque_constant, Unit("N·m/A"), Range(1e-4, 10), kOptional,
          "Kt (= back-EMF constant in V·s/rad)");
  v.Field("resistance", d.resistance, Unit("Ω"), Range(1e-3, 1e3), kOptional,
          "terminal resistance R");
  v.Field("inductance", d.inductance, Unit("H"), Range(0, 1), kOptional,
          "armature inductance L (0: algebraic current)");
  v.Field("gear_ratio", d.gear_ratio, Unit("1"), Range(1, 1e4), kOptional,
          "motor turns per joint turn N (paper §5: 224 link 1, 111 link 2)");
  v.Field("efficiency", d.efficiency, Unit("1"), Range(0.05, 1), kOptional,
          "gear head efficiency η when driving");
  v.Field("amplifier_gain", d.amplifier_gain, Unit("1"), Range(1e-3, 1e3), kOptional,
          "motor volts per DAQ output volt");
  v.Field("voltage_limit", d.voltage_limit, Unit("V"), Range(0.1, 1e3), kOptional,
          "amplifier saturation ±V_max");
  v.Field("current_smoothing", d.current_smoothing, Unit("A"), Range(1e-9, 1), kOptional,
          "width of the smoothed |i| in the gear loss");
  v.Field("speed_smoothing", d.speed_smoothing, Unit("rad/s"), Range(1e-6, 10), kOptional,
          "width of the smoothed sign(q̇) in the gear loss");
}

template <class V>
void Visit(V& v, JointFriction& f) {
  using namespace schema;
  v.Field("viscous", f.viscous, Unit("N·m·s/rad"), Range(0, 100), kOptional, "viscous b");
  v.Field("coulomb", f.coulomb, Unit("N·m"), Range(0, 100), kOptional, "Coulomb level τc");
  v.Field("stribeck_peak", f.stribeck_peak, Unit("N·m"), Range(0, 100), kOptional,
          "break-away torque τs (= τc: no Stribeck effect)");
  v.Field("stribeck_speed", f.stribeck_speed, Unit("rad/s"), Range(1e-6, 10), kOptional,
          "Stribeck speed vs");
  v.Field("smoothing_speed", f.smoothing_speed, Unit("rad/s"), Range(1e-9, 1), kOptional,
          "width of the smoothed sign");
}

template <class V>
void Visit(V& v, PotentiometerAdc& s) {
  using namespace schema;
  v.Field("bits", s.bits, Range(1, 24), kOptional, "ADC resolution (DAQ-2501: 14)");
  v.Field("angle_low", s.angle_low, Unit("rad"), Range(-7, 7), kOptional,
          "joint angle read as 0 counts");
  v.Field("angle_high", s.angle_high, Unit("rad"), Range(-7, 7), kOptional,
          "joint angle read as full scale");
  v.Field("noise_counts", s.noise_counts, Unit("1"), Range(0, 1e3), kOptional,
          "σ of the Gaussian wiper/ADC noise [counts]");
  v.Check(s.angle_low < s.angle_high, "angle_low must be below angle_high");
}

template <class V>
void Visit(V& v, AdcCalibration& c) {
  using namespace schema;
  v.Field("gain", c.gain, Range(-1, 1), kOptional, "[rad/count]");
  v.Field("offset", c.offset, Unit("rad"), Range(-100, 100), kOptional, "angle at 0 counts");
}

/// One joint of a simulated robot: the fields of RobotParams and RigParams::sensor that
/// belong to it, grouped so a file reads robot1.joint2.drive.gear_ratio.
struct SimJointView {
  LinkInertial& link;
  double& rotor_inertia;
  Drive& drive;
  JointFriction& friction;
  PotentiometerAdc& sensor;
};
template <class V>
void Visit(V& v, SimJointView& j) {
  using namespace schema;
  v.Section("link", j.link, kOptional, "the link this joint drives");
  v.Field("rotor_inertia", j.rotor_inertia, Unit("kg·m²"), Range(0, 1), kOptional,
          "motor rotor + gear input stage Jm (reflected: Jm·N²)");
  v.Section("drive", j.drive, kOptional, "geared DC drive (drive.h)");
  v.Section("friction", j.friction, kOptional, "joint friction at the output");
  v.Section("sensor", j.sensor, kOptional, "potentiometer + ADC (sensor.h)");
}

struct SimRobotView {
  RobotParams& robot;
  std::array<PotentiometerAdc, 2>& sensor;
};
template <class V>
void Visit(V& v, SimRobotView& r) {
  using namespace schema;
  v.Section("geometry", r.robot.geometry, kOptional, "link lengths, base pose, stops");
  v.Field("elbow", r.robot.elbow, kOptional, "working configuration: sign of q2");
  for (int j = 0; j < 2; ++j) {
    const auto k = static_cast<std::size_t>(j);
    SimJointView view{r.robot.link[k], r.robot.rotor_inertia[k], r.robot.drive[k],
                      r.robot.friction[k], r.sensor[k]};
    v.Section(j == 0 ? "joint1" : "joint2", view, kOptional,
              j == 0 ? "joint 1 (shoulder of the SCARA)" : "joint 2 (elbow of the SCARA)");
  }
}

template <class V>
void Visit(V& v, ArmParams& a) {
  using namespace schema;
  v.Field("shoulder", a.shoulder, Unit("m"), Range(-5, 5), kOptional,
          "fixed shoulder joint in the table frame");
  v.Field("upper_arm_length", a.upper_arm_length, Unit("m"), Range(0.05, 1), kOptional,
          "shoulder to elbow l_u");
  v.Field("forearm_length", a.forearm_length, Unit("m"), Range(0.05, 1), kOptional,
          "elbow to wrist l_f");
  v.Section("upper_arm", a.upper_arm, kOptional, "upper arm mass properties (com from shoulder)");
  v.Section("forearm", a.forearm, kOptional, "forearm + hand mass properties (com from elbow)");
  v.Field("upper_arm_cuff", a.upper_arm_cuff, Unit("m"), Range(0, 1), kOptional,
          "robot 2's cuff, distance from the shoulder a2");
  v.Field("forearm_cuff", a.forearm_cuff, Unit("m"), Range(0, 1), kOptional,
          "robot 1's cuff, distance from the elbow a1");
  v.Field("tissue_stiffness", a.tissue_stiffness, Unit("N/m"), Range(0, 1e6), kOptional,
          "cuff tissue springs k [forearm cuff, upper-arm cuff]");
  v.Field("tissue_damping", a.tissue_damping, Unit("N·s/m"), Range(0, 1e4), kOptional,
          "cuff tissue dampers d [forearm cuff, upper-arm cuff]");
  v.Field("joint_stiffness", a.joint_stiffness, Unit("N·m/rad"), Range(0, 1e3), kOptional,
          "torsion springs κ [shoulder, elbow] (paper §5)");
  v.Field("joint_rest", a.joint_rest, Unit("rad"), Range(-7, 7), kOptional,
          "spring rest angles = rest posture [shoulder, elbow]");
  v.Field("joint_damping", a.joint_damping, Unit("N·m·s/rad"), Range(0, 100), kOptional,
          "joint viscosity β [shoulder, elbow]");
}

template <class V>
void Visit(V& v, LoadEvent& e) {
  using namespace schema;
  v.Field("time", e.time, Unit("s"), Range(0, 1e6), "takes effect at exactly this time");
  v.Field("joint", e.joint, kOptional, "arm joint");
  v.Field("kind", e.kind, kOptional,
          "stiffness: new torsion stiffness [N·m/rad]; torque: new added torque [N·m]");
  v.Field("value", e.value, Range(-1e3, 1e3), "[N·m/rad] or [N·m] by kind");
}

/// The simulated rig (DESIGN §4). control_period is not listed: it is 1 / loop.rate_hz, so
/// the loop rate has one source.
template <class V>
void Visit(V& v, RigParams& p) {
  using namespace schema;
  for (int r = 0; r < kNumRobots; ++r) {
    const auto k = static_cast<std::size_t>(r);
    SimRobotView view{p.robot[k], p.sensor[k]};
    v.Section(r == 0 ? "robot1" : "robot2", view, kOptional,
              r == 0 ? "robot 1, holding the forearm" : "robot 2, holding the upper arm");
  }
  v.Section("arm", p.arm, kOptional, "the patient's arm model (arm.h)");
  v.Field("substeps", p.substeps, Range(1, 1000), kOptional,
          "integration steps per control period (ETDRK4: RK4 with the currents exact)");
  v.Field("seed", p.seed, kOptional, "sensor noise seed");
  v.Field("arm_attached", p.arm_attached, kOptional,
          "false: robots move free (identification); the exercise may also detach it");
  v.List("load_events", p.load_events, kOptional,
         "load changes on top of the exercise's own (sorted by time)");
}

}  // namespace fhc::model
