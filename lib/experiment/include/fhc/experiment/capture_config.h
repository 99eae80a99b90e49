// The resolved configuration of one capture (DESIGN §7–8): the rig file
// (configs/rig/sim.yaml: backend, DAQ channel map, loop, safety limits, the simulated rig
// and its injectable faults, the controllers' calibration), the control file
// (configs/control.yaml: controllers and coordinator) and the exercise
// (configs/exercises/NAME.yaml), merged into one document whose top-level keys are
//   backend, daq, loop, safety, calibration, sim      (rig file)
//   control                                           (control file)
//   exercise                                          (exercise file)
// and to which --set key.path=value overrides apply. The whole document is stored in
// session.yaml, so a session can be re-run exactly.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/config/field.h"
#include "fhc/daq/daq_device.h"
#include "fhc/daq/schema.h"
#include "fhc/experiment/control_setup.h"
#include "fhc/experiment/exercise.h"
#include "fhc/model/rig.h"
#include "fhc/model/schema.h"

namespace fhc::experiment {

enum class Pace { kRealtime, kFree };
constexpr auto EnumNames(Pace) {
  return std::array{std::pair{std::string_view("realtime"), Pace::kRealtime},
                    std::pair{std::string_view("free"), Pace::kFree}};
}

/// How the loop runs (DESIGN §7). The scheduling wishes are applied when permitted; when
/// not, the capture says so once and runs anyway.
struct LoopSettings {
  double rate_hz = 1000.0;  ///< control rate; the sim's zero-order-hold period is 1/rate
  /// realtime: absolute deadlines on CLOCK_MONOTONIC; free: as fast as possible (sim only).
  Pace pace = Pace::kRealtime;
  bool sched_fifo = true;  ///< ask for SCHED_FIFO
  /// 49: below the kernel's threaded interrupt handlers (50), above everything else.
  int fifo_priority = 49;
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  int cpu = -1;             ///< pin the loop thread to this CPU (-1: no pinning)
};
template <class V>
void Visit(V& v, LoopSettings& l) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("rate_hz", l.rate_hz, Unit("Hz"), Range(10, 20000), kOptional,
          "control rate (the sim's zero-order-hold period is 1 / rate)");
  v.Field("pace", l.pace, kOptional, "realtime: absolute deadlines; free: sim only, no waiting");
  v.Field("sched_fifo", l.sched_fifo, kOptional, "run the loop SCHED_FIFO when permitted");
  v.Field("fifo_priority", l.fifo_priority, Range(1, 99), kOptional, "SCHED_FIFO priority");
  v.Field("lock_memory", l.lock_memory, kOptional, "mlockall when permitted");
  v.Field("cpu", l.cpu, Range(-1, 1023), kOptional, "pin the loop to this CPU (-1: none)");
}

/// What the safety supervisor enforces every tick (supervisor.h). A trip latches, writes
/// 0 V in the same tick and ends the capture with status safety_stop (exit code 3).
struct SafetyLimits {
  /// Software range of motion: this far inside each joint's mechanical stops [rad].
  double joint_margin = 0.1;
  /// |q̇| per joint, from the measured angle over speed_window ticks [rad/s]. The
  /// exercises peak near 1 rad/s; the drives' no-load speeds are 4.6 and 9.2 rad/s.
  double max_joint_speed = 3.0;
  /// Window of the speed estimate [ticks]: 10 ms keeps the quantisation noise of a 14-bit
  /// potentiometer (0.34 mrad/count) at 0.03 rad/s per count.
  int speed_window = 10;
  /// |u| per joint [V]. The controllers saturate at the drives' 24 V, so only a
  /// non-finite or runaway command trips this.
  double max_motor_volts = 24.0;
  /// A reading within this many counts of 0 or full scale is a rail: a broken wiper or
  /// cable, never a joint inside its stops (the stops sit 400+ counts inside).
  int rail_margin_counts = 2;
  /// One-tick change of a joint angle above this is a jump: 0.05 rad in 1 ms is 50 rad/s.
  double max_angle_step = 0.05;
  /// Identical counts on a joint for this long while it is driven is a frozen sensor: the
  /// ADC noise of a live potentiometer changes the code every few ticks.
  double frozen_time = 0.2;
  /// "Driven": |u| above this on the joint [V].
  double frozen_min_volts = 2.0;
  /// |e_A| (Euclidean, both axes) above this twists the patient's arm [m]. 5 ε: the
  /// coordinated exercises stay within about ε = 3 mm.
  double twist_limit = 0.015;
  /// This many consecutive overrun ticks end the run: the loop has lost 10 ms of real time
  /// (single late wake-ups of a few ms happen on a loaded machine even at SCHED_FIFO).
  int max_consecutive_overruns = 10;
};
template <class V>
void Visit(V& v, SafetyLimits& s) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("joint_margin", s.joint_margin, Unit("rad"), Range(0, 1), kOptional,
          "software range of motion: this far inside the mechanical stops");
  v.Field("max_joint_speed", s.max_joint_speed, Unit("rad/s"), Range(0.01, 100), kOptional,
          "joint speed limit");
  v.Field("speed_window", s.speed_window, Range(1, 100), kOptional,
          "ticks over which the joint speed is measured");
  v.Field("max_motor_volts", s.max_motor_volts, Unit("V"), Range(0, 1000), kOptional,
          "motor voltage limit per joint");
  v.Field("rail_margin_counts", s.rail_margin_counts, Range(0, 1 << 20), kOptional,
          "a reading this close to 0 or full scale is a rail [counts]");
  v.Field("max_angle_step", s.max_angle_step, Unit("rad"), Range(1e-6, 7), kOptional,
          "largest plausible one-tick change of a joint angle");
  v.Field("frozen_time", s.frozen_time, Unit("s"), Range(0.001, 100), kOptional,
          "identical counts this long on a driven joint: frozen sensor");
  v.Field("frozen_min_volts", s.frozen_min_volts, Unit("V"), Range(0, 1000), kOptional,
          "a joint counts as driven above this |u|");
  v.Field("twist_limit", s.twist_limit, Unit("m"), Range(1e-4, 1), kOptional,
          "largest |e_A| allowed (arm twist)");
  v.Field("max_consecutive_overruns", s.max_consecutive_overruns, Range(1, 1000000), kOptional,
          "consecutive overrun ticks that end the run");
}

/// Faults the sim can inject, so that every supervisor trip has a test. Each is optional and set
/// with --set sim.faults.NAME.time=T (plus its other keys). Joints are robot 1..2, joint 1..2.
struct SensorFault {
  double time = 0.0;  ///< [s]
  int robot = 1;
  int joint = 1;
};
template <class V>
void Visit(V& v, SensorFault& f) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("time", f.time, Unit("s"), Range(0, 1e6), "when it happens");
  v.Field("robot", f.robot, Range(1, 2), kOptional, "robot 1 or 2");
  v.Field("joint", f.joint, Range(1, 2), kOptional, "joint 1 or 2");
}
struct RailFault {
  double time = 0.0;
  int robot = 1;
  int joint = 1;
  bool high = true;  ///< full scale (true) or 0 counts
};
template <class V>
void Visit(V& v, RailFault& f) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("time", f.time, Unit("s"), Range(0, 1e6), "when the reading goes to the rail");
  v.Field("robot", f.robot, Range(1, 2), kOptional, "robot 1 or 2");
  v.Field("joint", f.joint, Range(1, 2), kOptional, "joint 1 or 2");
  v.Field("high", f.high, kOptional, "true: full scale; false: 0 counts");
}
struct JumpFault {
  double time = 0.0;
  int robot = 1;
  int joint = 1;
  int counts = 400;  ///< added to the reading from `time` on (0.14 rad on 14 bits)
};
template <class V>
void Visit(V& v, JumpFault& f) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("time", f.time, Unit("s"), Range(0, 1e6), "when the reading jumps");
  v.Field("robot", f.robot, Range(1, 2), kOptional, "robot 1 or 2");
  v.Field("joint", f.joint, Range(1, 2), kOptional, "joint 1 or 2");
  v.Field("counts", f.counts, Range(-100000, 100000), kOptional, "offset added from then on");
}
struct PushFault {
  double time = 0.0;
  int robot = 1;
  int joint = 1;
  /// [rad/s] the joint is forced along at this speed on top of its own motion (someone
  /// shoves the robot), for `duration`.
  double speed = 5.0;
  double duration = 0.1;  ///< [s]
};
template <class V>
void Visit(V& v, PushFault& f) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("time", f.time, Unit("s"), Range(0, 1e6), "when the joint is pushed");
  v.Field("robot", f.robot, Range(1, 2), kOptional, "robot 1 or 2");
  v.Field("joint", f.joint, Range(1, 2), kOptional, "joint 1 or 2");
  v.Field("speed", f.speed, Unit("rad/s"), Range(-100, 100), kOptional,
          "speed the joint is forced along at, on top of its own motion");
  v.Field("duration", f.duration, Unit("s"), Range(0, 1e6), kOptional, "how long");
}
struct TwistFault {
  /// [s] from then on robot 1's amplifiers fail (its motors get 0 V whatever the
  /// controller commands), so robot 2 carries on along its path and the two cuffs drift
  /// apart: the connection vector error e_A (eqs. 5–6) grows and twists the arm.
  double time = 0.0;
};
template <class V>
void Visit(V& v, TwistFault& f) {
  using config::Range;
  using config::Unit;
  v.Field("time", f.time, Unit("s"), Range(0, 1e6), "when robot 1's amplifiers fail");
}
struct CommandOffsetFault {
  /// [s] from then on robot `robot`'s IMC command carries `offset` on top (a corrupted
  /// command): with a large offset it leaves the robot's workspace in that tick.
  double time = 0.0;
  int robot = 1;
  Eigen::Vector2d offset{1.0, 0.0};  ///< [m]
};
template <class V>
void Visit(V& v, CommandOffsetFault& f) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("time", f.time, Unit("s"), Range(0, 1e6), "when the command is displaced");
  v.Field("robot", f.robot, Range(1, 2), kOptional, "robot 1 or 2");
  v.Field("offset", f.offset, Unit("m"), Range(-100, 100), kOptional,
          "added to the robot's IMC command from then on (x, y)");
}
struct OverrunFault {
  double time = 0.0;
  int ticks = 20;       ///< stalled ticks
  double stall = 3e-3;  ///< [s] extra time spent in each of them
};
template <class V>
void Visit(V& v, OverrunFault& f) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("time", f.time, Unit("s"), Range(0, 1e6), "when the loop starts to stall");
  v.Field("ticks", f.ticks, Range(1, 1000000), kOptional, "how many ticks stall");
  v.Field("stall", f.stall, Unit("s"), Range(0, 1), kOptional, "extra time in each");
}
struct SimFaults {
  std::optional<SensorFault> sensor_stuck;
  std::optional<RailFault> sensor_rail;
  std::optional<JumpFault> sensor_jump;
  std::optional<PushFault> joint_push;
  std::optional<TwistFault> twist;
  std::optional<OverrunFault> overrun_burst;
  std::optional<CommandOffsetFault> command_offset;
};
template <class V>
void Visit(V& v, SimFaults& f) {
  using config::kOptional;
  v.Section("sensor_stuck", f.sensor_stuck, kOptional, "a potentiometer reading freezes");
  v.Section("sensor_rail", f.sensor_rail, kOptional, "a reading goes to an ADC rail");
  v.Section("sensor_jump", f.sensor_jump, kOptional, "a reading jumps by an offset");
  v.Section("joint_push", f.joint_push, kOptional, "a joint is knocked");
  v.Section("twist", f.twist, kOptional, "robot 1's amplifiers fail: robot 2 twists the arm");
  v.Section("overrun_burst", f.overrun_burst, kOptional, "the loop stalls for some ticks");
  v.Section("command_offset", f.command_offset, kOptional,
            "a robot's command is displaced (e.g. out of its workspace)");
}

/// The `sim` section: the simulated rig (the truth on the sim backend, and on every
/// backend the nominal description the controllers' geometry and calibration come from).
struct SimSection {
  model::RigParams rig = model::DefaultRigParams();
  SimFaults faults;
};
template <class V>
void Visit(V& v, SimSection& s) {
  Visit(v, s.rig);
  v.Section("faults", s.faults, config::kOptional, "faults to inject (sim backend only)");
}

/// counts → rad of each joint as the controllers apply it (q = gain·counts + offset).
struct CalibrationView {
  std::array<std::array<model::AdcCalibration, 2>, 2>& cal;
};
template <class V>
void Visit(V& v, CalibrationView& c) {
  static constexpr const char* kNames[4] = {"robot1_joint1", "robot1_joint2", "robot2_joint1",
                                            "robot2_joint2"};
  for (int k = 0; k < 4; ++k) {
    v.Section(kNames[k], c.cal[static_cast<std::size_t>(k / 2)][static_cast<std::size_t>(k % 2)],
              config::kOptional, "potentiometer calibration");
  }
}

/// Everything a capture runs from.
/// Who a session was recorded with. fhc-replay carries id and group into every summary row
/// (subject_id, subject_group), so a cohort's sweeps group by subject.
struct SubjectInfo {
  std::string id;     ///< e.g. P01
  std::string group;  ///< e.g. stroke, control
  std::string notes;  ///< free text
};
/// An id or group: empty, or at most 64 letters, digits, '_', '-', '.' (they name rows,
/// figure legends and file names).
inline bool IsSubjectToken(std::string_view text) {
  if (text.size() > 64) return false;
  for (char c : text) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}
template <class V>
void Visit(V& v, SubjectInfo& s) {
  using config::kOptional;
  v.Field("id", s.id, kOptional, "subject (patient) id, e.g. P01: letters, digits, _ - . (<= 64)");
  v.Field("group", s.group, kOptional, "the subject's cohort group, e.g. stroke; as id");
  v.Field("notes", s.notes, kOptional, "free notes");
  v.Check(IsSubjectToken(s.id), "id must be at most 64 letters, digits, '_', '-' or '.'");
  v.Check(IsSubjectToken(s.group), "group must be at most 64 letters, digits, '_', '-' or '.'");
}

struct CaptureConfig {
  std::string backend = "sim";  ///< sim | d2k | comedi (daq::KnownDaqBackends)
  daq::DaqConfig daq;           ///< default: the channel map matching the simulated rig
  LoopSettings loop;
  SafetyLimits safety;
  SimSection sim;
  ControlSetup control;  ///< default: DefaultControlSetup(sim.rig)
  Exercise exercise;
  SubjectInfo subject;
};
/// The sections of the rig file (configs/rig/*.yaml), which sit at the document's top level.
struct RigFileView {
  CaptureConfig& config;
};
template <class V>
void Visit(V& v, RigFileView& r) {
  using config::kOptional;
  CaptureConfig& c = r.config;
  v.Field("backend", c.backend, kOptional, "DAQ backend: sim | d2k | comedi");
  v.Section("daq", c.daq, kOptional, "DAQ channel map and backend options");
  v.Section("loop", c.loop, kOptional, "loop rate, pacing and scheduling");
  v.Section("safety", c.safety, kOptional, "safety supervisor limits");
  CalibrationView calibration{c.control.calibration};
  v.Section("calibration", calibration, kOptional,
            "counts -> rad per joint as the controllers apply it (default: the nominal "
            "calibration of the simulated sensors)");
  v.Section("sim", c.sim, kOptional, "the simulated rig (model/rig.h) and injected faults");
}
template <class V>
void Visit(V& v, CaptureConfig& c) {
  RigFileView rig{c};
  Visit(v, rig);
  v.Section("control", c.control, config::kOptional, "controllers and coordinator");
  v.Section("exercise", c.exercise, config::kOptional, "the exercise to run");
  v.Section("subject", c.subject, config::kOptional,
            "who the session is recorded with (e.g. --set subject.id=P01)");
}

/// The channel map matching the simulated rig's sensors and amplifiers (the sim backend's
/// default: ADC resolution and amplifier gain per joint as the rig has them).
daq::DaqChannelMap SimChannelMap(const model::RigParams& rig);

/// The defaults of every section that derive from the simulated rig `rig` (channel map,
/// controller setup and calibration) with the loop at `rate_hz`.
CaptureConfig DefaultCaptureConfig(const model::RigParams& rig, double rate_hz = 1000.0);

/// The rig the sim backend runs: sim.rig with the exercise's load events merged in (sorted
/// by time), the arm attached only if both say so, and the control period 1/loop.rate_hz.
model::RigParams SimRigFor(const CaptureConfig& config);

/// Cross-section checks that the binder cannot express (the sim's sensors against the
/// channel map, fault joints, pace on hardware). Throws kConfig.
void ValidateCaptureConfig(const CaptureConfig& config);

}  // namespace fhc::experiment
