// Config binding: values read with units and defaults, written back and re-read identically,
// and every kind of malformed input refused with file, line, key path and exit code.
#include "fhc/config/binder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace fhc::config {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

// ---- Small parameter structs standing in for the real ones of lib/model and lib/coord.

enum class CoordinatorType { kNone, kCrisp, kFuzzy };
constexpr auto EnumNames(CoordinatorType) {
  return std::array{std::pair{std::string_view("none"), CoordinatorType::kNone},
                    std::pair{std::string_view("crisp"), CoordinatorType::kCrisp},
                    std::pair{std::string_view("fuzzy"), CoordinatorType::kFuzzy}};
}
enum class ArmJoint { kShoulder, kElbow };
constexpr auto EnumNames(ArmJoint) {
  return std::array{std::pair{std::string_view("shoulder"), ArmJoint::kShoulder},
                    std::pair{std::string_view("elbow"), ArmJoint::kElbow}};
}

struct Friction {
  double viscous = 0.5;
  double coulomb = 0.1;
};
template <class V>
void Visit(V& v, Friction& p) {
  v.Field("viscous", p.viscous, Unit("N·m·s/rad"), Range(0, 10), "viscous coefficient");
  v.Field("coulomb", p.coulomb, Unit("N·m"), Range(0, 5), "Coulomb level");
}

struct Stribeck {
  double velocity = 0.01;
};
template <class V>
void Visit(V& v, Stribeck& p) {
  v.Field("velocity", p.velocity, Unit("rad/s"), Range(1e-6, 10), "Stribeck velocity");
}

struct Drive {
  double gear_ratio = 224;
  double efficiency = 0.8;
  int adc_bits = 14;
  Friction friction;
  std::optional<Stribeck> stribeck;
};
template <class V>
void Visit(V& v, Drive& p) {
  v.Field("gear_ratio", p.gear_ratio, Unit("1"), Range(1, 1000), "planetary gear ratio N");
  v.Field("efficiency", p.efficiency, Unit("1"), Range(0.1, 1), "gear efficiency η");
  v.Field("adc_bits", p.adc_bits, Range(8, 24), "ADC resolution");
  v.Section("friction", p.friction, "joint friction");
  v.Section("stribeck", p.stribeck, "optional Stribeck effect");
}

struct Robot {
  std::array<double, 2> base_xy{0, 0};
  double base_theta = 0;
  Drive drive;
  Eigen::Vector2d cuff_offset{0.01, -0.02};
};
template <class V>
void Visit(V& v, Robot& p) {
  v.Field("base_xy", p.base_xy, Unit("m"), "base position in the table frame");
  v.Field("base_theta", p.base_theta, Unit("rad"), Range(-4, 4), kOptional, "base orientation");
  v.Section("drive", p.drive);
  v.Field("cuff_offset", p.cuff_offset, Unit("m"), Range(-0.1, 0.1), kOptional, "cuff offset");
}

struct Coordinator {
  CoordinatorType type = CoordinatorType::kFuzzy;
  double epsilon = 0.003;
  double hysteresis = 0.5;
  bool enabled = true;
  std::vector<double> gains{1, 2};
  std::string label = "default";
  std::optional<double> twist_limit;
  std::uint32_t seed = 7;
};
template <class V>
void Visit(V& v, Coordinator& p) {
  v.Field("type", p.type, "coordinator kind");
  v.Field("epsilon", p.epsilon, Unit("m"), Range(0, 0.05), "tolerance ε (eq. 5)");
  v.Field("hysteresis", p.hysteresis, Unit("1"), Range(0, 1), "ε_off / ε");
  v.Field("enabled", p.enabled, "coordination on");
  v.Field("gains", p.gains, Range(0, 100), Size(1, 4), "gain list");
  v.Field("label", p.label, kOptional, "free text");
  v.Field("twist_limit", p.twist_limit, Unit("m"), Range(0, 0.1), "optional |e_A| limit");
  v.Field("seed", p.seed, kOptional, "noise seed");
}

struct LoadEvent {
  double t = 0;
  ArmJoint joint = ArmJoint::kElbow;
  std::optional<double> stiffness;
  std::optional<double> torque;
};
template <class V>
void Visit(V& v, LoadEvent& p) {
  v.Field("t", p.t, Unit("s"), Range(0, 1e6), "time of the change");
  v.Field("joint", p.joint, "arm joint");
  v.Field("stiffness", p.stiffness, Unit("N·m/rad"), Range(0, 1e3), "new stiffness");
  v.Field("torque", p.torque, Unit("N·m"), Range(-50, 50), "added torque");
  v.Check(p.stiffness.has_value() != p.torque.has_value(),
          "give exactly one of stiffness or torque");
}

struct Rig {
  Robot robot1;
  Robot robot2;
  Coordinator coordinator;
  std::vector<LoadEvent> load_events;
};
template <class V>
void Visit(V& v, Rig& p) {
  v.Section("robot1", p.robot1, "robot on the forearm");
  v.Section("robot2", p.robot2, "robot on the upper arm");
  v.Section("coordinator", p.coordinator);
  v.List("load_events", p.load_events, kOptional, "sudden load changes");
}

// Line numbers below refer to this text (line 1 is "robot1:").
constexpr const char* kValid =
    "robot1:\n"                                       // 1
    "  base_xy: [0, 0]\n"                             // 2
    "  drive:\n"                                      // 3
    "    gear_ratio: 224\n"                           // 4
    "    efficiency: 0.8\n"                           // 5
    "    adc_bits: 14\n"                              // 6
    "    friction: {viscous: 0.5, coulomb: 0.1}\n"    // 7
    "robot2:\n"                                       // 8
    "  base_xy: [500 mm, 0.1]\n"                      // 9
    "  drive:\n"                                      // 10
    "    gear_ratio: 111\n"                           // 11
    "    efficiency: 0.75\n"                          // 12
    "    adc_bits: 14\n"                              // 13
    "    friction:\n"                                 // 14
    "      viscous: 0.4\n"                            // 15
    "      coulomb: 0.2\n"                            // 16
    "    stribeck: {velocity: 0.02}\n"                // 17
    "coordinator:\n"                                  // 18
    "  type: crisp\n"                                 // 19
    "  epsilon: 3 mm\n"                               // 20
    "  hysteresis: 0.5\n"                             // 21
    "  enabled: false\n"                              // 22
    "  gains: [1, 2.5, 3]\n"                          // 23
    "  twist_limit: 0.02\n"                           // 24
    "load_events:\n"                                  // 25
    "  - {t: 2.0, joint: elbow, stiffness: 5}\n"      // 26
    "  - {t: 4.0, joint: shoulder, torque: -0.5}\n";  // 27

constexpr const char* kSource = "configs/rig/sim.yaml";

ConfigDocument Doc(const std::string& text) {
  ConfigDocument doc;
  doc.AddText(text, kSource);
  return doc;
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the fixture";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(Config, ReadsEveryKindOfFieldWithUnitsAndDefaults) {
  const Rig rig = ReadConfig<Rig>(Doc(kValid));
  EXPECT_EQ(rig.robot1.drive.gear_ratio, 224);
  EXPECT_EQ(rig.robot2.drive.gear_ratio, 111);
  EXPECT_EQ(rig.robot2.drive.efficiency, 0.75);
  EXPECT_EQ(rig.robot1.drive.adc_bits, 14);
  EXPECT_EQ(rig.robot2.drive.friction.coulomb, 0.2);
  EXPECT_FALSE(rig.robot1.drive.stribeck.has_value()) << "absent optional section";
  ASSERT_TRUE(rig.robot2.drive.stribeck.has_value());
  EXPECT_EQ(rig.robot2.drive.stribeck->velocity, 0.02);
  // Unit conversions are one multiplication by the factor, so exact to the last bit of
  // 500 * 1e-3 and 90 * (π/180) computed the same way here.
  EXPECT_EQ(rig.robot2.base_xy[0], 500 * 1e-3);
  EXPECT_EQ(rig.robot2.base_xy[1], 0.1);
  EXPECT_EQ(rig.coordinator.epsilon, 3 * 1e-3);
  EXPECT_EQ(rig.coordinator.type, CoordinatorType::kCrisp);
  EXPECT_FALSE(rig.coordinator.enabled);
  EXPECT_EQ(rig.coordinator.gains, (std::vector<double>{1, 2.5, 3}));
  EXPECT_EQ(rig.coordinator.label, "default") << "optional key keeps the struct's default";
  EXPECT_EQ(rig.coordinator.seed, 7u);
  ASSERT_TRUE(rig.coordinator.twist_limit.has_value());
  EXPECT_EQ(*rig.coordinator.twist_limit, 0.02);
  EXPECT_EQ(rig.robot1.cuff_offset, Eigen::Vector2d(0.01, -0.02));
  ASSERT_EQ(rig.load_events.size(), 2u);
  EXPECT_EQ(rig.load_events[1].joint, ArmJoint::kShoulder);
  EXPECT_EQ(*rig.load_events[1].torque, -0.5);
  EXPECT_FALSE(rig.load_events[1].stiffness.has_value());
}

TEST(Config, WrittenConfigReadsBackBitIdentical) {
  Rig rig = ReadConfig<Rig>(Doc(kValid));
  // Values whose shortest decimal form needs all 17 digits, a denormal and a negative zero:
  // a writer with too few digits would change them.
  rig.robot1.drive.friction.viscous = 0.1 + 0.2;
  rig.robot1.drive.friction.coulomb = 4.9406564584124654e-324;
  rig.robot1.base_xy = {-0.0, 1.0 / 3.0};
  rig.robot1.base_theta = std::numbers::pi;
  rig.coordinator.label = "yes";  // a string that YAML 1.1 would read as a bool
  rig.coordinator.seed = 4294967295u;
  const YAML::Node written = WriteConfig(rig);

  ConfigDocument doc;
  doc.AddText(YAML::Dump(written), "session.yaml");
  const Rig back = ReadConfig<Rig>(doc);
  EXPECT_EQ(FirstDifference(WriteConfig(back), written), "");
  EXPECT_EQ(back.robot1.drive.friction.viscous, 0.1 + 0.2);
  EXPECT_EQ(back.robot1.drive.friction.coulomb, 4.9406564584124654e-324);
  EXPECT_TRUE(std::signbit(back.robot1.base_xy[0]));
  EXPECT_EQ(back.robot1.base_xy[1], 1.0 / 3.0);
  EXPECT_EQ(back.robot1.base_theta, std::numbers::pi);
  EXPECT_EQ(back.coordinator.label, "yes");
  EXPECT_EQ(back.coordinator.seed, 4294967295u);
  EXPECT_EQ(back.load_events.size(), 2u);
  EXPECT_FALSE(written["robot1"]["drive"]["stribeck"].IsDefined()) << "absent stays absent";
}

TEST(Config, FirstDifferenceFindsTheChangedKey) {
  Rig a = ReadConfig<Rig>(Doc(kValid));
  Rig b = a;
  b.robot2.drive.friction.coulomb = 0.25;
  EXPECT_EQ(FirstDifference(WriteConfig(a), WriteConfig(b)), "robot2.drive.friction.coulomb");
  b = a;
  b.load_events.pop_back();
  EXPECT_EQ(FirstDifference(WriteConfig(a), WriteConfig(b)), "load_events");
}

TEST(Config, AnnotatedDefaultsAreValidYamlThatBindsToTheDefaults) {
  Rig defaults;
  defaults.load_events.push_back({1.5, ArmJoint::kElbow, 3.0, std::nullopt});
  defaults.robot2.drive.stribeck = Stribeck{};
  const std::string text = WriteAnnotatedYaml(defaults);
  EXPECT_THAT(text, HasSubstr("gear_ratio: 224  # [1] range [1, 1000] planetary gear ratio N"));
  EXPECT_THAT(text, HasSubstr("one of none|crisp|fuzzy"));
  EXPECT_THAT(text, HasSubstr("# twist_limit: (optional, unset)"));
  EXPECT_THAT(text, HasSubstr("# stribeck: (optional section, absent)"));
  ConfigDocument doc;
  doc.AddText(text, "annotated.yaml");
  const Rig back = ReadConfig<Rig>(doc);
  EXPECT_EQ(FirstDifference(WriteConfig(back), WriteConfig(defaults)), "") << text;
}

TEST(Config, OverridesReplaceValuesAndAreNamedInMessages) {
  ConfigDocument doc = Doc(kValid);
  doc.ApplyOverride("robot1.drive.gear_ratio=300");
  doc.ApplyOverride("coordinator.gains=[4, 5]");
  doc.ApplyOverride("load_events[1].t=4.5");
  doc.ApplyOverride("load_events.0.stiffness=7");
  doc.ApplyOverride("coordinator.label=patient 3");         // a key the file does not have
  doc.ApplyOverride("robot1.drive.stribeck.velocity=0.5");  // a section the file lacks
  doc.ApplyOverride("robot2.base_theta=90 deg");
  const Rig rig = ReadConfig<Rig>(doc);
  EXPECT_EQ(rig.robot1.drive.gear_ratio, 300);
  EXPECT_EQ(rig.coordinator.gains, (std::vector<double>{4, 5}));
  EXPECT_EQ(rig.load_events[1].t, 4.5);
  EXPECT_EQ(*rig.load_events[0].stiffness, 7);
  EXPECT_EQ(rig.coordinator.label, "patient 3");
  ASSERT_TRUE(rig.robot1.drive.stribeck.has_value());
  EXPECT_EQ(rig.robot1.drive.stribeck->velocity, 0.5);
  EXPECT_EQ(rig.robot2.base_theta, 90 * (std::numbers::pi / 180.0));
  EXPECT_THAT(doc.Emit(), HasSubstr("gear_ratio: 300"));
}

TEST(Config, MergesFilesUnderTopLevelKeysAndLocatesEachValue) {
  const auto dir = std::filesystem::path(testing::TempDir()) / "fhc_config_merge";
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  const auto drive = write("drive.yaml",
                           "gear_ratio: 224\nefficiency: 0.8\nadc_bits: 14\n"
                           "friction: {viscous: 0.5, coulomb: 99}\n");
  const auto control = write("control.yaml",
                             "type: fuzzy\nepsilon: 0.004\nhysteresis: 0.3\n"
                             "enabled: true\ngains: [1]\n");
  ConfigDocument doc;
  doc.AddFile(drive, "drive");
  doc.AddFile(control, "control");
  try {
    ReadConfig<Drive>(doc, "drive");
    FAIL() << "coulomb 99 is out of range";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_EQ(std::string(e.what()),
              drive.string() + ":4: drive.friction.coulomb: 99 is out of range [0, 5] N·m");
  }
  EXPECT_EQ(ReadConfig<Coordinator>(doc, "control").epsilon, 0.004);

  ConfigDocument twice;
  twice.AddFile(control, "control");
  try {
    twice.AddFile(drive, "control");
    FAIL() << "a top-level key given by two files must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), AllOf(HasSubstr("'control'"), HasSubstr(control.string())));
  }
  std::filesystem::remove_all(dir);
}

// ---- Malformed input: each case is one mistake in the valid file, with the exit code and
// the text that must appear (file:line: key.path: what is wrong).

struct BadCase {
  const char* name;
  const char* from;
  const char* to;
  std::vector<std::string> fragments;
};

class MalformedConfig : public ::testing::TestWithParam<BadCase> {};

TEST_P(MalformedConfig, IsRefusedWithFileLineKeyAndReason) {
  const BadCase& c = GetParam();
  const std::string text = Replace(kValid, c.from, c.to);
  try {
    ReadConfig<Rig>(Doc(text));
    FAIL() << c.name << ": accepted\n" << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig) << e.what();
    for (const std::string& f : c.fragments) EXPECT_THAT(e.what(), HasSubstr(f)) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, MalformedConfig,
    ::testing::Values(
        BadCase{"UnknownKeySuggestsNearest",
                "    gear_ratio: 111",
                "    gear_ratoi: 111",
                {"configs/rig/sim.yaml:11: robot2.drive.gear_ratoi: unknown key (did you mean "
                 "'gear_ratio'?)",
                 "configs/rig/sim.yaml:11: robot2.drive.gear_ratio: missing required key "
                 "(planetary gear ratio N)"}},
        BadCase{"UnknownKeyFarFromAnyListsValidKeys",
                "  hysteresis: 0.5",
                "  hysteresis: 0.5\n  zzzzzzzz: 1",
                {"coordinator.zzzzzzzz: unknown key (valid: type, epsilon, hysteresis"}},
        BadCase{"OutOfRange",
                "    gear_ratio: 224",
                "    gear_ratio: 0",
                {"configs/rig/sim.yaml:4: robot1.drive.gear_ratio: 0 is out of range [1, 1000]"}},
        BadCase{"OutOfRangeAfterUnitConversion",
                "epsilon: 3 mm",
                "epsilon: 6 cm",
                {"sim.yaml:20: coordinator.epsilon: 6 cm is out of range [0, 0.05] m"}},
        BadCase{"TextForNumber",
                "efficiency: 0.8",
                "efficiency: high",
                {"sim.yaml:5: robot1.drive.efficiency: expected a number, got 'high'"}},
        BadCase{"ListForNumber",
                "efficiency: 0.8",
                "efficiency: [0.8]",
                {"sim.yaml:5: robot1.drive.efficiency: expected a number, got a list"}},
        BadCase{"MappingForNumber",
                "hysteresis: 0.5",
                "hysteresis: {value: 0.5}",
                {"sim.yaml:21: coordinator.hysteresis: expected a number, got a mapping"}},
        BadCase{"EmptyValue",
                "    efficiency: 0.75",
                "    efficiency:",
                {"robot2.drive.efficiency: expected a number, got nothing"}},
        BadCase{"ScalarForSection",
                "    friction: {viscous: 0.5, coulomb: 0.1}",
                "    friction: 0.5",
                {"sim.yaml:7: robot1.drive.friction: expected a section"}},
        BadCase{"MissingRequiredKey",
                "    adc_bits: 14\n    friction: {",
                "    friction: {",
                {"sim.yaml:4: robot1.drive.adc_bits: missing required key (ADC resolution)"}},
        BadCase{"MissingRequiredSection",
                "coordinator:\n  type: crisp",
                "coordinators:\n  type: crisp",
                {"coordinators: unknown key (did you mean 'coordinator'?)",
                 "coordinator: missing required key"}},
        BadCase{"FractionForInteger",
                "    adc_bits: 14\n    friction:",
                "    adc_bits: 12.5\n    friction:",
                {"sim.yaml:6: robot1.drive.adc_bits: expected an integer, got '12.5'"}},
        BadCase{"IntegerOutOfRange",
                "    adc_bits: 14\n    friction: {",
                "    adc_bits: 40\n    friction: {",
                {"robot1.drive.adc_bits: 40 is out of range [8, 24]"}},
        BadCase{"IntegerTooLargeForType",
                "  twist_limit: 0.02",
                "  twist_limit: 0.02\n  seed: -1",
                {"coordinator.seed: -1 is out of range [0, 4294967295]"}},
        BadCase{"NotABool",
                "enabled: false",
                "enabled: maybe",
                {"sim.yaml:22: coordinator.enabled: expected true or false, got 'maybe'"}},
        BadCase{"EnumTypoSuggests",
                "type: crisp",
                "type: fuzy",
                {"sim.yaml:19: coordinator.type: 'fuzy' is not one of none|crisp|fuzzy (did you "
                 "mean 'fuzzy'?)"}},
        BadCase{"FixedVectorWrongSize",
                "base_xy: [0, 0]",
                "base_xy: [0]",
                {"sim.yaml:2: robot1.base_xy: has 1 element, expected 2"}},
        BadCase{"VectorTooLong",
                "gains: [1, 2.5, 3]",
                "gains: [1, 2, 3, 4, 5]",
                {"coordinator.gains: has 5 elements, expected 1 to 4"}},
        BadCase{"VectorElementBad",
                "gains: [1, 2.5, 3]",
                "gains: [1, x, 300]",
                {"coordinator.gains[1]: expected a number, got 'x'",
                 "coordinator.gains[2]: 300 is out of range [0, 100]"}},
        BadCase{"WrongUnitDimension",
                "epsilon: 3 mm",
                "epsilon: 3 kg",
                {"coordinator.epsilon: '3 kg': unknown unit 'kg' (this value is in m)"}},
        BadCase{"UnitThatDoesNotConvert",
                "epsilon: 3 mm",
                "epsilon: 3 deg",
                {"coordinator.epsilon: '3 deg': unit 'deg' does not convert to m"}},
        BadCase{"UnitOnPlainNumber",
                "hysteresis: 0.5",
                "hysteresis: 50 mm",
                {"coordinator.hysteresis: '50 mm' has a unit, but this value is a plain number"}},
        BadCase{"NotANumberValue",
                "hysteresis: 0.5",
                "hysteresis: .nan",
                {"coordinator.hysteresis: '.nan' is not a number a parameter can take"}},
        BadCase{"InfiniteWithoutRange",
                "base_xy: [0, 0]",
                "base_xy: [0, .inf]",
                {"robot1.base_xy[1]: '.inf': the value must be finite"}},
        BadCase{"ListElementNotMapping",
                "  - {t: 4.0, joint: shoulder, torque: -0.5}",
                "  - 4.0",
                {"sim.yaml:27: load_events[1]: expected a section"}},
        BadCase{"CrossFieldCheck",
                "torque: -0.5",
                "torque: -0.5, stiffness: 2",
                {"sim.yaml:27: load_events[1]: give exactly one of stiffness or torque"}},
        BadCase{"ListGivenAsMapping",
                "load_events:\n  - {t: 2.0, joint: elbow, stiffness: 5}\n  - {t: 4.0, joint: "
                "shoulder, torque: -0.5}\n",
                "load_events: {t: 1}\n",
                {"load_events: expected a list of mappings, got a mapping"}},
        BadCase{"TwoMistakesBothReported",
                "    gear_ratio: 224",
                "    gear_ratio: -3\n    color: red",
                {"sim.yaml:4: robot1.drive.gear_ratio: -3 is out of range",
                 "sim.yaml:5: robot1.drive.color: unknown key"}}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

// Mistakes found while loading, before any binding.
TEST(Config, MalformedYamlNamesLineAndColumn) {
  try {
    Doc(Replace(kValid, "gains: [1, 2.5, 3]", "gains: [1, 2.5, 3"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), AllOf(HasSubstr("configs/rig/sim.yaml:"), HasSubstr("malformed YAML")));
  }
  try {
    Doc("robot1:\n  drive: {gear_ratio: 1\n\tbad");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("malformed YAML"));
  }
}

TEST(Config, DuplicateKeyIsRefusedNotSilentlyShadowed) {
  try {
    Doc(Replace(kValid, "    gear_ratio: 111\n", "    gear_ratio: 111\n    gear_ratio: 112\n"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("configs/rig/sim.yaml:12: robot2.drive.gear_ratio: duplicate "
                                    "key (first given at line 11)"));
  }
}

// Nine levels of nine aliases: 500 bytes that a tree walk visits 9⁹ times. The scan before
// the tree is built sees each alias once and refuses the expansion at once.
TEST(Config, AliasExpansionSecondDocumentsAndDeepNestingAreRefused) {
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'i'; ++c) {
    bomb += std::string(1, c) + ": &" + c + " [";
    for (int k = 0; k < 9; ++k) bomb += std::string(k ? ", " : "") + "*" + char(c - 1);
    bomb += "]\n";
  }
  ASSERT_LT(bomb.size(), 600u);
  try {
    ConfigDocument doc;
    doc.AddText(bomb, "bomb.yaml");
    FAIL() << "an alias bomb was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("bomb.yaml:7: the YAML expands to more than 1000000 nodes"));
  }
  // Aliases within the bound still work: they are YAML, and the key check sees them.
  ConfigDocument small;
  small.AddText("a: &a [1, 2]\nb: *a\n", "small.yaml");
  EXPECT_EQ(small.root()["b"][1].as<int>(), 2);

  try {
    ConfigDocument doc;
    doc.AddText("a: 1\n---\nb: 2\n", "two.yaml");
    FAIL() << "a second document was ignored";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("two.yaml:2: a second YAML document"));
  }
  std::string deep = "a: ";
  for (int k = 0; k < 100; ++k) deep += "[";
  for (int k = 0; k < 100; ++k) deep += "]";
  try {
    ConfigDocument doc;
    doc.AddText(deep + "\n", "deep.yaml");
    FAIL() << "100 levels of nesting were accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("deep.yaml:1: YAML nested deeper than 64 levels"));
  }
}

TEST(Config, TopLevelMustBeAMapping) {
  try {
    Doc("- 1\n- 2\n");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("the top level must be a mapping"));
  }
}

TEST(Config, MissingFileIsNoInput) {
  ConfigDocument doc;
  try {
    doc.AddFile("/nonexistent/fhc/rig.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/fhc/rig.yaml: no such config file"));
  }
}

TEST(Config, EmptyFileReportsEveryMissingSection) {
  try {
    ReadConfig<Rig>(Doc(""));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), AllOf(HasSubstr("robot1: missing required key"),
                                HasSubstr("coordinator: missing required key"),
                                Not(HasSubstr("load_events"))));
  }
}

TEST(Config, MissingSectionPathSuggests) {
  try {
    ReadConfig<Drive>(Doc(kValid), "robot3.drive");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("robot3: missing required section (did you mean 'robot1'?)"));
  }
}

// ---- --set mistakes.

struct BadOverride {
  const char* name;
  const char* assignment;
  ExitCode code;
  std::string fragment;
};

class MalformedOverride : public ::testing::TestWithParam<BadOverride> {};

TEST_P(MalformedOverride, IsRefusedSayingItCameFromSet) {
  const BadOverride& c = GetParam();
  ConfigDocument doc = Doc(kValid);
  try {
    doc.ApplyOverride(c.assignment);
    ReadConfig<Rig>(doc);
    FAIL() << c.name << " accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), c.code) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(c.fragment)) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, MalformedOverride,
    ::testing::Values(
        BadOverride{"NoEquals", "robot1.drive.gear_ratio", ExitCode::kUsage,
                    "--set robot1.drive.gear_ratio: expected key.path=value"},
        BadOverride{"EmptyPathSegment", "robot1..gear_ratio=3", ExitCode::kUsage,
                    "is not a key path"},
        BadOverride{"NoValue", "robot1.drive.gear_ratio=", ExitCode::kConfig, "no value after '='"},
        BadOverride{
            "MalformedValue", "coordinator.gains=[1, 2", ExitCode::kConfig,
            "--set coordinator.gains=[1, 2: malformed YAML: end of sequence flow not found"},
        BadOverride{"UnknownTopLevel", "robot3.drive.gear_ratio=3", ExitCode::kConfig,
                    "--set robot3.drive.gear_ratio=3: unknown top-level key 'robot3' (did you "
                    "mean 'robot1'?)"},
        BadOverride{"UnknownDeepKey", "robot1.drive.gear_ratoi=3", ExitCode::kConfig,
                    "--set robot1.drive.gear_ratoi=3: robot1.drive.gear_ratoi: unknown key (did "
                    "you mean 'gear_ratio'?)"},
        BadOverride{"OutOfRangeFromSet", "robot1.drive.gear_ratio=0", ExitCode::kConfig,
                    "--set robot1.drive.gear_ratio=0: robot1.drive.gear_ratio: 0 is out of range "
                    "[1, 1000]"},
        BadOverride{"IndexPastEnd", "load_events[5].t=1", ExitCode::kConfig,
                    "load_events has 2 elements, so [5] does not exist"},
        BadOverride{"IntoAScalar", "coordinator.epsilon.x=1", ExitCode::kConfig,
                    "coordinator.epsilon is not a section"}),
    [](const ::testing::TestParamInfo<BadOverride>& info) { return std::string(info.param.name); });

TEST(Config, EditDistanceCountsTranspositionsAsOneEdit) {
  EXPECT_EQ(EditDistance("gear_ratio", "gear_ratio"), 0u);
  EXPECT_EQ(EditDistance("gear_ratoi", "gear_ratio"), 1u);
  EXPECT_EQ(EditDistance("", "abc"), 3u);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
}

}  // namespace
}  // namespace fhc::config
