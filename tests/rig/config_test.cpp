// The capture config: the shipped files state exactly the C++ defaults
// (so those stay the single source of truth), overrides and shortcuts land where they
// should, derived defaults follow the rig, and malformed configs are refused with the
// file, line, key and the documented exit code.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fhc/core/paths.h"
#include "fhc/core/units.h"
#include "fhc/experiment/exercise.h"
#include "fhc/experiment/resolve.h"
#include "fhc/rig/capture.h"
#include "fhc/rig/sim_daq.h"
#include "fhc/rig/sim_run.h"

namespace fhc::rig {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kSource = FHC_SOURCE_DIR;

// Remove a key path ("a.b.c") from a YAML tree, if present.
void Erase(YAML::Node node, const std::vector<std::string>& path) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (!node.IsMap() || !node[path[i]]) return;
    node.reset(node[path[i]]);
  }
  if (node.IsMap()) node.remove(path.back());
}

TEST(ShippedConfigs, RigFileStatesExactlyTheDefaults) {
  experiment::CaptureConfig defaults = experiment::DefaultCaptureConfig(model::DefaultRigParams());
  experiment::RigFileView view{defaults};
  YAML::Node expected = YAML::Clone(config::WriteConfig(view));
  // Left to the code (the file's header says why): derived channel values, calibration.
  expected.remove("calibration");
  for (const char* joint : {"robot1_joint1", "robot1_joint2", "robot2_joint1", "robot2_joint2"}) {
    Erase(expected, {"daq", "channels", joint, "adc_bits"});
    Erase(expected, {"daq", "channels", joint, "amplifier_gain"});
  }
  const YAML::Node file = YAML::LoadFile((kSource / "configs/rig/sim.yaml").string());
  EXPECT_EQ(config::FirstDifference(file, expected), "");
}

TEST(ShippedConfigs, ControlFileStatesExactlyDefaultControlSetup) {
  const experiment::ControlSetup defaults =
      experiment::DefaultControlSetup(model::DefaultRigParams());
  YAML::Node expected = YAML::Clone(config::WriteConfig(defaults));
  for (const char* robot : {"robot1", "robot2"}) {
    Erase(expected, {robot, "elbow"});
    for (const char* joint : {"joint1", "joint2"}) {
      Erase(expected, {robot, joint, "ff_centres"});
      Erase(expected, {robot, joint, "voltage_limit"});
    }
  }
  const YAML::Node file = YAML::LoadFile((kSource / "configs/control.yaml").string());
  EXPECT_EQ(config::FirstDifference(file, expected), "");
  // And read through the binder over the derived defaults it is the setup itself.
  config::ConfigDocument doc;
  doc.AddFile(kSource / "configs/control.yaml");
  experiment::ControlSetup read = defaults;
  config::ReadConfig(doc, read);
  EXPECT_EQ(config::FirstDifference(config::WriteConfig(read), config::WriteConfig(defaults)), "");
}

TEST(ShippedConfigs, EachExerciseFileReadsBackAsTheBuiltIn) {
  for (const std::string& name : experiment::BuiltinExerciseNames()) {
    SCOPED_TRACE(name);
    const experiment::Exercise file =
        experiment::LoadExercise((kSource / "configs/exercises" / (name + ".yaml")).string());
    EXPECT_EQ(config::FirstDifference(config::WriteConfig(file),
                                      config::WriteConfig(experiment::BuiltinExercise(name))),
              "");
  }
}

TEST(ResolveConfig, ShippedFilesResolveToTheDefaults) {
  const experiment::ResolvedConfig r = experiment::ResolveConfig({{}, {}, "elbow_flexion", {}});
  experiment::CaptureConfig expected = experiment::DefaultCaptureConfig(model::DefaultRigParams());
  expected.exercise = experiment::BuiltinExercise("elbow_flexion");
  EXPECT_EQ(config::FirstDifference(r.resolved, config::WriteConfig(expected)), "");
  // The resolved tree reads back to the same config (what a replay of the session does).
  config::ConfigDocument again;
  again.AddNode(r.resolved, "session.yaml");
  experiment::CaptureConfig reread = experiment::DefaultCaptureConfig(model::DefaultRigParams());
  config::ReadConfig(again, reread);
  EXPECT_EQ(config::FirstDifference(config::WriteConfig(reread), r.resolved), "");
}

TEST(ResolveConfig, OverridesAndShortcutsLandOnTheirFields) {
  CaptureRequest request;
  request.sources.exercise = "shoulder_sweep";
  request.sources.overrides = {"sim.robot1.joint2.drive.gear_ratio=150", "safety.twist_limit=20 mm",
                               "control.coordinator.type=none"};
  request.coordinator = "crisp";  // the shortcut comes after --set and wins
  request.epsilon = MmToM(5);     // the command layer parses --epsilon 5 to metres
  request.duration = 2.5;
  request.pace = "free";
  experiment::ConfigSources sources = request.sources;
  for (const std::string& o : ShortcutOverrides(request)) sources.overrides.push_back(o);
  const experiment::CaptureConfig c = experiment::ResolveConfig(sources).config;
  EXPECT_EQ(c.sim.rig.robot[0].drive[1].gear_ratio, 150);
  EXPECT_EQ(c.safety.twist_limit, 20 * 1e-3);  // one multiplication by the unit factor
  EXPECT_EQ(c.control.coordinator, coord::CoordinatorType::kCrisp);
  EXPECT_EQ(c.control.coordinator_params.epsilon, 5 * 1e-3);
  EXPECT_EQ(c.exercise.duration, 2.5);
  EXPECT_EQ(c.loop.pace, experiment::Pace::kFree);
  EXPECT_EQ(c.exercise.name, "shoulder_sweep");
}

TEST(ResolveConfig, DerivedDefaultsFollowTheSimulatedRig) {
  // 12-bit sensors: the channel map's default resolution and the calibration follow, so
  // the sim backend's own consistency check passes and counts still map to the true angle.
  const experiment::ResolvedConfig r = experiment::ResolveConfig(
      {{},
       {},
       "elbow_flexion",
       {"sim.robot2.joint1.sensor.bits=12", "sim.robot1.joint1.drive.amplifier_gain=3",
        "loop.rate_hz=2000"}});
  const experiment::CaptureConfig& c = r.config;
  EXPECT_EQ(c.daq.channels.joints[2].adc_bits, 12);
  EXPECT_EQ(c.daq.channels.joints[0].amplifier_gain, 3);
  const model::AdcCalibration expected = model::NominalCalibration(c.sim.rig.sensor[1][0]);
  EXPECT_EQ(c.control.calibration[1][0].gain, expected.gain);
  EXPECT_EQ(c.control.calibration[1][0].offset, expected.offset);
  EXPECT_EQ(c.control.rate_hz, 2000);
  EXPECT_EQ(experiment::SimRigFor(c).control_period, 1.0 / 2000);
}

TEST(ResolveConfig, SimRigMergesTheRigAndExerciseLoadEventsInTimeOrder) {
  const fs::path rig = fs::path(::testing::TempDir()) / "extra_events_rig.yaml";
  std::ofstream(rig) << "sim:\n  load_events:\n"
                        "    - {time: 5 s, joint: shoulder, kind: torque, value: 0.5}\n"
                        "    - {time: 12 s, joint: elbow, kind: torque, value: -0.25}\n";
  const experiment::ResolvedConfig r = experiment::ResolveConfig({rig, {}, "elbow_flexion", {}});
  const model::RigParams sim = experiment::SimRigFor(r.config);
  ASSERT_EQ(sim.load_events.size(), 3u);
  EXPECT_EQ(sim.load_events[0].time, 5);
  EXPECT_EQ(sim.load_events[1].time, 10);  // the exercise's own elbow load
  EXPECT_EQ(sim.load_events[1].joint, model::ArmJoint::kElbow);
  EXPECT_EQ(sim.load_events[2].time, 12);
  EXPECT_EQ(sim.load_events[2].value, -0.25);
}

// ---- Malformed configs: each a clear message and the documented exit code.

struct BadCase {
  const char* name;
  std::string rig_yaml;      // "" = shipped
  std::string control_yaml;  // "" = shipped
  std::string exercise;      // reference or, starting with "yaml:", an exercise file's text
  std::vector<std::string> overrides;
  ExitCode code;
  std::string message;
};

class MalformedConfig : public ::testing::TestWithParam<BadCase> {};

fs::path WriteTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(::testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p;
}

TEST_P(MalformedConfig, IsRefusedWithFileLineKeyAndCode) {
  const BadCase& b = GetParam();
  experiment::ConfigSources s;
  if (b.rig_yaml == "MISSING") {
    s.rig_file = "/nonexistent/fhc/rig.yaml";
  } else if (!b.rig_yaml.empty()) {
    s.rig_file = WriteTemp(std::string(b.name) + "_rig.yaml", b.rig_yaml);
  }
  if (!b.control_yaml.empty()) {
    s.control_file = WriteTemp(std::string(b.name) + "_control.yaml", b.control_yaml);
  }
  s.exercise = b.exercise.rfind("yaml:", 0) == 0
                   ? WriteTemp(std::string(b.name) + "_ex.yaml", b.exercise.substr(5)).string()
                   : b.exercise;
  s.overrides = b.overrides;
  try {
    experiment::ResolveConfig(s);
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), b.code) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(b.message));
  }
}

const std::string kOkExercise = "elbow_flexion";

INSTANTIATE_TEST_SUITE_P(
    Cases, MalformedConfig,
    ::testing::Values(
        BadCase{"unknown_rig_key",
                "safty: {}\n",
                "",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "did you mean 'safety'"},
        BadCase{"rig_line_number",
                "loop:\n  rate_hz: 1000\n  pace: fast\n",
                "",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "_rig.yaml:3: loop.pace"},
        BadCase{"wrong_type",
                "loop: {rate_hz: quick}\n",
                "",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "loop.rate_hz: expected a number"},
        BadCase{"out_of_range",
                "safety: {max_joint_speed: -1}\n",
                "",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "safety.max_joint_speed: -1 is out of range"},
        BadCase{"unit_mismatch",
                "safety: {twist_limit: 5 kg}\n",
                "",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "safety.twist_limit"},
        BadCase{"malformed_yaml",
                "loop: {rate_hz: [1000\n",
                "",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "_rig.yaml"},
        BadCase{"unknown_backend",
                "backend: daq2501\n",
                "",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "unknown DAQ backend 'daq2501'"},
        BadCase{"free_on_hardware",
                "backend: d2k\nloop: {pace: free}\n",
                "",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "'free' runs only on the sim"},
        BadCase{"fault_on_hardware",
                "backend: comedi\nsim: {faults: {twist: {time: 1}}}\n",
                "",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "only on the sim backend"},
        BadCase{"sensor_vs_channel_map",
                "",
                "",
                kOkExercise,
                {"daq.channels.robot1_joint2.adc_bits=12"},
                ExitCode::kConfig,
                "daq.channels.robot1_joint2.adc_bits: 12 does not match"},
        BadCase{"unknown_control_key",
                "",
                "robot1: {imc: {lamda: 0.03}}\n",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "did you mean 'lambda'"},
        BadCase{"bad_coordinator_type",
                "",
                "coordinator: {type: fuzy}\n",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "control.coordinator.type"},
        BadCase{"imc_cross_check",
                "",
                "robot2: {imc: {model_tau: 0.5, model_tau_max: 0.2}}\n",
                kOkExercise,
                {},
                ExitCode::kConfig,
                "model_tau_min <= model_tau <= model_tau_max"},
        BadCase{"missing_rig_file",
                "MISSING",
                "",
                kOkExercise,
                {},
                ExitCode::kNoInput,
                "/nonexistent/fhc/rig.yaml"},
        BadCase{"unknown_exercise",
                "",
                "",
                "elbow_flexon",
                {},
                ExitCode::kNoInput,
                "built-in: elbow_flexion"},
        BadCase{"exercise_neither_csv_nor_path",
                "",
                "",
                "yaml:name: x\nduration: 3\n",
                {},
                ExitCode::kConfig,
                "give either csv or at least two waypoints"},
        BadCase{"exercise_csv_missing",
                "",
                "",
                "yaml:csv: trajectories/none.csv\n",
                {},
                ExitCode::kNoInput,
                "trajectories/none.csv"},
        BadCase{"exercise_waypoint_no_angles",
                "",
                "",
                "yaml:waypoints: [{move_time: 1}, {angles: [0, 1]}]\n",
                {},
                ExitCode::kConfig,
                "exercise.waypoints[0].angles: missing required key"},
        BadCase{"exercise_event_joint",
                "",
                "",
                "yaml:waypoints: [{angles: [1, 1.2]}, {angles: [1, 1.5], move_time: 2}]\n"
                "load_events: [{time: 2, joint: wrist, value: 1}]\n",
                {},
                ExitCode::kConfig,
                "exercise.load_events[0].joint"},
        BadCase{"set_gear_typo",
                "",
                "",
                kOkExercise,
                {"sim.robot1.joint1.drive.gear_ratoi=100"},
                ExitCode::kConfig,
                "did you mean 'gear_ratio'"},
        BadCase{"set_out_of_range",
                "",
                "",
                kOkExercise,
                {"sim.robot1.joint1.drive.gear_ratio=0"},
                ExitCode::kConfig,
                "--set sim.robot1.joint1.drive.gear_ratio=0"},
        BadCase{"set_not_integer",
                "",
                "",
                kOkExercise,
                {"sim.substeps=2.5"},
                ExitCode::kConfig,
                "sim.substeps"},
        BadCase{"set_no_equals", "", "", kOkExercise, {"loop.rate_hz"}, ExitCode::kUsage, "="},
        BadCase{"set_unknown_top_level",
                "",
                "",
                kOkExercise,
                {"safty.twist_limit=1"},
                ExitCode::kConfig,
                "unknown top-level key 'safty'"},
        BadCase{"set_fault_robot_range",
                "",
                "",
                kOkExercise,
                {"sim.faults.sensor_rail.robot=3", "sim.faults.sensor_rail.time=1"},
                ExitCode::kConfig,
                "sim.faults.sensor_rail.robot"},
        BadCase{"set_overrun_fault_free",
                "",
                "",
                kOkExercise,
                {"loop.pace=free", "sim.faults.overrun_burst.time=1"},
                ExitCode::kConfig,
                "needs loop.pace realtime"},
        BadCase{"set_negative_duration",
                "",
                "",
                kOkExercise,
                {"exercise.duration=-3"},
                ExitCode::kConfig,
                "exercise.duration"},
        BadCase{"zero_substeps",
                "",
                "",
                kOkExercise,
                {"sim.substeps=0"},
                ExitCode::kConfig,
                "sim.substeps: 0 is out of range [1, 1000]"},
        BadCase{"negative_inductance",
                "",
                "",
                kOkExercise,
                {"sim.robot2.joint1.drive.inductance=-1e-4"},
                ExitCode::kConfig,
                "sim.robot2.joint1.drive.inductance: -1e-4 is out of range [0, 1] H"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace fhc::rig
