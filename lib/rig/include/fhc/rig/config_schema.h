// The config schema of the rig and its controllers: one Visit function per parameter struct
// (lib/session/config.h explains the binding), so reading configs/*.yaml with validation,
// writing the resolved config into session.yaml and generating the annotated shipped files
// all come from the same field list. Every number is SI; a file may write it in any unit
// that converts ("3 mm", "55 deg", "1 kHz").
//
// The Visit functions live in the namespace of the struct they describe (lib/model,
// lib/control, lib/coord, lib/daq) because the binder finds them by argument-dependent
// lookup; the structs themselves stay free of any config dependency.
//
// Every key is optional: the C++ defaults (model::DefaultRigParams, rig::DefaultControlSetup,
// daq::DefaultChannelMap, ...) are the single source of truth, a file states what it
// changes, and unknown keys are refused with the nearest valid key suggested.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fhc/control/joint_controller.h"
#include "fhc/control/robot_controller.h"
#include "fhc/coord/coordinator.h"
#include "fhc/daq/daq_device.h"
#include "fhc/model/rig.h"
#include "fhc/rig/control_loop.h"
#include "fhc/rig/exercise.h"
#include "fhc/session/config.h"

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
using session::kOptional;
using session::Range;
using session::Size;
using session::Unit;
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

namespace fhc::control {

template <class V>
void Visit(V& v, FuzzyPdParams& p) {
  using session::kOptional;
  using session::Range;
  using session::Unit;
  v.Field("e_scale", p.e_scale, Unit("rad"), Range(1e-6, 10), kOptional,
          "error at which e_n = 1 (P gain = u_scale / e_scale)");
  v.Field("de_scale", p.de_scale, Unit("rad/s"), Range(1e-6, 1e3), kOptional,
          "error rate at which d_n = 1 (D gain = u_scale / de_scale)");
  v.Field("u_scale", p.u_scale, Unit("V"), Range(1e-3, 1e3), kOptional,
          "output at full-scale rule consequent");
  v.Field("k_i", p.k_i, Unit("V/(rad·s)"), Range(0, 1e6), kOptional,
          "integral gain (0 = fuzzy PD)");
  v.Field("i_limit", p.i_limit, Unit("V"), Range(0, 1e3), kOptional, "integral bound");
}

template <class V>
void Visit(V& v, TsLearning& p) {
  using session::kOptional;
  using session::Range;
  using session::Unit;
  v.Field("rate", p.rate, Unit("1"), Range(0, 10), kOptional, "FEL learning rate η");
  v.Field("momentum", p.momentum, Unit("1"), Range(0, 0.999), kOptional, "momentum β");
  v.Field("max_step", p.max_step, Unit("V"), Range(0, 100), kOptional,
          "bound per parameter per tick");
  v.Field("output_limit", p.output_limit, Unit("V"), Range(0, 1e3), kOptional,
          "feedforward output clip");
  v.Field("enabled", p.enabled, kOptional, "false: weights frozen");
}

template <class V>
void Visit(V& v, JointControllerParams& p) {
  using session::kOptional;
  using session::Range;
  using session::Unit;
  v.Section("feedback", p.feedback, kOptional, "fuzzy PD(+I) feedback (fuzzy_pd.h)");
  v.Section("learning", p.learning, kOptional, "Takagi–Sugeno feedforward learning");
  v.Field("ff_centres", p.ff_centres, Range(-1e3, 1e3), kOptional,
          "network input centres (q_d [rad], q̇_d [rad/s], q̈_d [rad/s²]); "
          "default: the joint angle at the arm's rest posture");
  v.Field("ff_scales", p.ff_scales, Range(1e-6, 1e3), kOptional,
          "network input half-widths (q_d [rad], q̇_d [rad/s], q̈_d [rad/s²])");
  v.Field("ff_sigma", p.ff_sigma, Unit("1"), Range(1e-3, 10), kOptional,
          "Gaussian width, normalised units");
  v.Field("rate_filter_tau", p.rate_filter_tau, Unit("s"), Range(0, 1), kOptional,
          "low-pass time constant of the joint rate estimate");
  v.Field("voltage_limit", p.voltage_limit, Unit("V"), Range(0.1, 1e3), kOptional,
          "command range; default: the drive's voltage_limit");
}

template <class V>
void Visit(V& v, ImcParams& p) {
  using session::kOptional;
  using session::Range;
  using session::Unit;
  v.Field("lambda", p.lambda, Unit("s"), Range(1e-4, 10), kOptional, "IMC filter time constant λ");
  v.Field("model_tau", p.model_tau, Unit("s"), Range(1e-4, 10), kOptional,
          "initial forward-model time constant τ_m");
  v.Field("model_tau_min", p.model_tau_min, Unit("s"), Range(1e-4, 10), kOptional,
          "lower bound of τ_m");
  v.Field("model_tau_max", p.model_tau_max, Unit("s"), Range(1e-4, 10), kOptional,
          "upper bound of τ_m");
  v.Field("adapt_rate", p.adapt_rate, Unit("1"), Range(0, 100), kOptional,
          "normalised gradient step for τ_m (0 = fixed model)");
  v.Field("max_correction", p.max_correction, Unit("m"), Range(0, 1), kOptional,
          "bound on |δc| per axis");
  v.Check(p.model_tau_min <= p.model_tau && p.model_tau <= p.model_tau_max,
          "need model_tau_min <= model_tau <= model_tau_max");
}

template <class V>
void Visit(V& v, RobotControllerParams& p) {
  using session::kOptional;
  v.Section("imc", p.imc, kOptional, "Cartesian internal model controller (imc.h)");
  v.Section("joint1", p.joints[0], kOptional, "neuro-fuzzy controller of joint 1");
  v.Section("joint2", p.joints[1], kOptional, "neuro-fuzzy controller of joint 2");
  v.Field("elbow", p.elbow, kOptional, "IK branch; default: the robot's working configuration");
  v.Field("cartesian_loop", p.cartesian_loop, kOptional,
          "false: bypass the IMC (joint control alone)");
}

}  // namespace fhc::control

namespace fhc::coord {

constexpr auto EnumNames(CoordinatorType) {
  return std::array{std::pair{std::string_view("none"), CoordinatorType::kNone},
                    std::pair{std::string_view("crisp"), CoordinatorType::kCrisp},
                    std::pair{std::string_view("fuzzy"), CoordinatorType::kFuzzy}};
}

template <class V>
void Visit(V& v, CoordinatorParams<double>& p) {
  using session::kOptional;
  using session::Range;
  using session::Unit;
  v.Field("epsilon", p.epsilon, Unit("m"), Range(1e-6, 0.1), kOptional,
          "tolerance ε on |e_A| (eq. 5), the therapist's; 3 mm in the paper (§5)");
  v.Field("release_ratio", p.release_ratio, Unit("1"), Range(0, 1), kOptional,
          "h: the switch releases at |e_A| <= h·ε");
  v.Field("zero_band", p.zero_band, Unit("m"), Range(0, 0.1), kOptional,
          "δ: |e_i| <= δ is 'zero' (Table 1) / fully Z (Table 2)");
  v.Field("error_slope", p.error_slope, Unit("m"), Range(1e-6, 0.1), kOptional,
          "width of the fuzzy e_i transitions beyond ±δ");
  v.Field("band_slope", p.band_slope, Unit("m"), Range(1e-6, 0.1), kOptional,
          "w: decaying slope of e_A's Z outside the band (Fig. 5)");
  v.Field("r_max", p.r_max, Unit("m"), Range(1e-6, 0.1), kOptional,
          "R_max: peak of the output sets N/P (Fig. 6)");
  v.Field("output_width", p.output_width, Unit("m"), Range(1e-6, 0.1), kOptional,
          "half-width of the output triangles");
}

}  // namespace fhc::coord

namespace fhc::daq {

constexpr auto EnumNames(D2kOptions::AiReference) {
  using R = D2kOptions::AiReference;
  return std::array{std::pair{std::string_view("rse"), R::kRse},
                    std::pair{std::string_view("diff"), R::kDiff},
                    std::pair{std::string_view("nrse"), R::kNrse}};
}
constexpr auto EnumNames(ComediOptions::AiReference) {
  using R = ComediOptions::AiReference;
  return std::array{std::pair{std::string_view("ground"), R::kGround},
                    std::pair{std::string_view("common"), R::kCommon},
                    std::pair{std::string_view("diff"), R::kDiff},
                    std::pair{std::string_view("other"), R::kOther}};
}

template <class V>
void Visit(V& v, JointChannels& c) {
  using session::kOptional;
  using session::Range;
  using session::Unit;
  v.Field("ai_channel", c.ai_channel, Range(0, 255), kOptional,
          "analog input of the potentiometer");
  v.Field("adc_min_v", c.adc_min_v, Unit("V"), Range(-100, 100), kOptional, "ADC range, lower end");
  v.Field("adc_max_v", c.adc_max_v, Unit("V"), Range(-100, 100), kOptional, "ADC range, upper end");
  v.Field("adc_bits", c.adc_bits, Range(1, 24), kOptional, "resolution of the counts");
  v.Field("sensor_polarity", c.sensor_polarity, Range(-1, 1), kOptional,
          "+1, or -1 when the voltage falls as the angle rises");
  v.Field("ao_channel", c.ao_channel, Range(0, 255), kOptional, "analog output to the amplifier");
  v.Field("ao_min_v", c.ao_min_v, Unit("V"), Range(-100, 0), kOptional, "AO range, lower end");
  v.Field("ao_max_v", c.ao_max_v, Unit("V"), Range(0, 100), kOptional, "AO range, upper end");
  v.Field("amplifier_gain", c.amplifier_gain, Unit("1"), Range(1e-3, 1e3), kOptional,
          "motor volts per AO volt");
  v.Field("motor_polarity", c.motor_polarity, Range(-1, 1), kOptional,
          "+1, or -1 for a motor wired in reverse");
}

template <class V>
void Visit(V& v, D2kOptions& o) {
  using session::kOptional;
  using session::Range;
  v.Field("library", o.library, kOptional, "dlopen() name or path of the D2K-DASK library");
  v.Field("card_type", o.card_type, kOptional, "D2K card type code (7 = DAQ_2501)");
  v.Field("card_number", o.card_number, kOptional, "card_num for D2K_Register_Card");
  v.Field("ai_reference", o.ai_reference, kOptional, "AI ground reference");
  v.Field("ai_channels", o.ai_channels, Range(1, 256), kOptional, "AI channels on the card");
  v.Field("ao_channels", o.ao_channels, Range(1, 256), kOptional, "AO channels on the card");
}

template <class V>
void Visit(V& v, ComediOptions& o) {
  using session::kOptional;
  using session::Range;
  v.Field("device", o.device, kOptional, "comedi device file");
  v.Field("ai_subdevice", o.ai_subdevice, Range(-1, 255), kOptional,
          "-1: the card's first analog-input subdevice");
  v.Field("ao_subdevice", o.ao_subdevice, Range(-1, 255), kOptional,
          "-1: the card's first analog-output subdevice");
  v.Field("ai_reference", o.ai_reference, kOptional, "AI ground reference");
}

/// The channel map as robot1.joint1 … robot2.joint2 (joint index k = 2·(r − 1) + (j − 1)).
struct ChannelMapView {
  DaqChannelMap& map;
};
template <class V>
void Visit(V& v, ChannelMapView& m) {
  static constexpr const char* kNames[kNumJoints] = {"robot1_joint1", "robot1_joint2",
                                                     "robot2_joint1", "robot2_joint2"};
  for (int k = 0; k < kNumJoints; ++k) {
    v.Section(kNames[k], m.map.joints[static_cast<std::size_t>(k)], session::kOptional,
              JointName(k));
  }
}

template <class V>
void Visit(V& v, DaqConfig& c) {
  ChannelMapView channels{c.channels};
  v.Section("channels", channels, session::kOptional,
            "which AI/AO carries which joint, ranges and amplifier gains");
  v.Section("d2k", c.d2k, session::kOptional, "ADLINK D2K-DASK backend options");
  v.Section("comedi", c.comedi, session::kOptional, "comedilib backend options");
}

}  // namespace fhc::daq

namespace fhc::control {

template <class V>
void Visit(V& v, ArmWaypoint& w) {
  using session::kOptional;
  using session::Range;
  using session::Unit;
  v.Field("angles", w.angles, Unit("rad"), Range(-7, 7), "arm [shoulder, elbow] angles");
  v.Field("move_time", w.move_time, Unit("s"), Range(0, 1e4), kOptional,
          "minimum-jerk move from the previous waypoint (ignored on the first)");
  v.Field("dwell_time", w.dwell_time, Unit("s"), Range(0, 1e4), kOptional, "rest here afterwards");
}

}  // namespace fhc::control

namespace fhc::rig {

/// An exercise (rig::Exercise). `csv` is a taught trajectory (t, x1d, y1d, x2d, y2d), found
/// as given or under the data directory (fhc::ResolveShipped(csv, "data")).
template <class V>
void Visit(V& v, Exercise& e) {
  using session::kOptional;
  using session::Range;
  using session::Unit;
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

/// The coordinator section: its type and parameters together (control.coordinator.type).
struct CoordinatorConfigView {
  coord::CoordinatorType& type;
  coord::CoordinatorParams<double>& params;
};
template <class V>
void Visit(V& v, CoordinatorConfigView& c) {
  v.Field("type", c.type, session::kOptional,
          "none: independent controllers; crisp: Table 1; fuzzy: Table 2 (paper §3–4)");
  Visit(v, c.params);
}

/// The control file: both robot controllers and the coordinator. Robot-specific values
/// that DefaultControlSetup derives from the rig (geometry, calibration, elbow, the
/// feedforward centres, the voltage limit) keep their derived defaults unless stated.
template <class V>
void Visit(V& v, ControlSetup& s) {
  using session::kOptional;
  v.Section("robot1", s.controller[0], kOptional, "controller of robot 1 (forearm)");
  v.Section("robot2", s.controller[1], kOptional, "controller of robot 2 (upper arm)");
  CoordinatorConfigView coordinator{s.coordinator, s.coordinator_params};
  v.Section("coordinator", coordinator, kOptional, "the coordinator (paper §3–4, params.h)");
}

}  // namespace fhc::rig
