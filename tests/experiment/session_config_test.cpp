// ReadSessionConfig, the one reader of a session's resolved config: every config a session
// carries — a capture of each shipped exercise and coordinator, a teach-in, a session that
// fhc-replay wrote (with its provenance key), a session without a config — reads back to the
// CaptureConfig that produced it (checked by identity: writing the read config gives the
// stored tree again), and malformed ones are refused with the documented exit codes.
#include "fhc/experiment/session_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "exit_code.h"
#include "fhc/config/binder.h"
#include "fhc/experiment/resolve.h"

namespace fhc::experiment {
namespace {

using ::fhc::testing::CodeOf;

using ::testing::HasSubstr;

// A session as the capture writes its config: the resolved tree plus "mode".
session::Session SessionWith(const YAML::Node& config) {
  session::Session s;
  s.dir = "sessions/test";
  s.metadata.config = config;
  return s;
}

ResolvedConfig Resolve(const std::string& exercise, std::vector<std::string> overrides = {}) {
  ConfigSources sources;
  sources.exercise = exercise;
  sources.overrides = std::move(overrides);
  return ResolveConfig(sources);
}

TEST(ReadSessionConfig, EveryShippedCaptureReadsBackToTheConfigThatRanIt) {
  for (const std::string exercise :
       {"elbow_flexion", "shoulder_sweep", "combined_reach", "excitation"}) {
    for (const std::string coordinator : {"none", "crisp", "fuzzy"}) {
      const ResolvedConfig resolved =
          Resolve(exercise, {"control.coordinator.type=" + coordinator,
                             "control.coordinator.epsilon=2.5 mm", "loop.rate_hz=500"});
      YAML::Node stored = YAML::Clone(resolved.resolved);
      stored["mode"] = "exercise";
      const SessionConfig read = ReadSessionConfig(SessionWith(stored));
      EXPECT_TRUE(read.has_config);
      EXPECT_EQ(read.capture_mode, "exercise");
      EXPECT_TRUE(read.replay.IsNull());
      EXPECT_EQ(config::FirstDifference(config::WriteConfig(read.config), resolved.resolved), "")
          << exercise << " / " << coordinator;
      // The derivations capture applies hold for the reader too.
      EXPECT_EQ(read.config.control.rate_hz, 500.0);
      EXPECT_EQ(read.config.sim.rig.control_period, 1.0 / 500.0);
      EXPECT_EQ(read.config.control.coordinator_params.epsilon, 2.5e-3);
    }
  }
}

TEST(ReadSessionConfig, TeachInAndReplayedSessionsKeepTheirExtraKeysApart) {
  const ResolvedConfig resolved = Resolve("elbow_flexion");
  YAML::Node teach = YAML::Clone(resolved.resolved);
  teach["mode"] = "teach";
  EXPECT_EQ(ReadSessionConfig(SessionWith(teach)).capture_mode, "teach");

  YAML::Node replayed = YAML::Clone(resolved.resolved);
  replayed["mode"] = "exercise";
  replayed[kReplayConfigKey]["mode"] = "closed";
  replayed[kReplayConfigKey]["epsilon"] = "0.004";
  const SessionConfig read = ReadSessionConfig(SessionWith(replayed));
  ASSERT_TRUE(read.replay.IsMap());
  EXPECT_EQ(read.replay["mode"].Scalar(), "closed");
  EXPECT_EQ(config::FirstDifference(config::WriteConfig(read.config), resolved.resolved), "");

  // The replay of a session without a config carries only the provenance: no config (not
  // the defaults passed off as the run's).
  YAML::Node bare(YAML::NodeType::Map);
  bare[kReplayConfigKey]["mode"] = "signal";
  const SessionConfig provenance_only = ReadSessionConfig(SessionWith(bare));
  EXPECT_FALSE(provenance_only.has_config);
  EXPECT_TRUE(provenance_only.replay.IsMap());
}

TEST(ReadSessionConfig, OverridesApplyAsOnTheCaptureCommandLine) {
  const ResolvedConfig resolved = Resolve("elbow_flexion");
  const std::vector<std::string> overrides = {"control.coordinator.epsilon=4 mm"};
  const SessionConfig read = ReadSessionConfig(SessionWith(resolved.resolved), overrides);
  EXPECT_EQ(read.config.control.coordinator_params.epsilon, 4e-3);
  std::string message;
  const std::vector<std::string> bad = {"control.coordinator.epsilon=0.5"};
  EXPECT_EQ(CodeOf([&] { ReadSessionConfig(SessionWith(resolved.resolved), bad); }, &message),
            ExitCode::kConfig);
  EXPECT_THAT(message, HasSubstr("control.coordinator.epsilon"));
}

TEST(ReadSessionConfig, NoConfigGivesTheSimulatedRigDefaults) {
  const SessionConfig read = ReadSessionConfig(SessionWith(YAML::Node()));
  EXPECT_FALSE(read.has_config);
  EXPECT_EQ(read.config.backend, "sim");
  EXPECT_EQ(config::FirstDifference(config::WriteConfig(read.config),
                                    config::WriteConfig(DefaultCaptureConfig(
                                        model::DefaultRigParams(), read.config.loop.rate_hz))),
            "");
}

TEST(ReadSessionConfig, MalformedConfigsAreRefusedNamingTheSession) {
  std::string message;
  EXPECT_EQ(CodeOf([&] { ReadSessionConfig(SessionWith(YAML::Node("text"))); }, &message),
            ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("sessions/test/session.yaml"));

  YAML::Node unknown = YAML::Clone(Resolve("elbow_flexion").resolved);
  unknown["control"]["coordinator"]["epsilonn"] = "0.003";
  EXPECT_EQ(CodeOf([&] { ReadSessionConfig(SessionWith(unknown)); }, &message), ExitCode::kConfig);
  EXPECT_THAT(message, HasSubstr("epsilon"));

  YAML::Node mode = YAML::Clone(Resolve("elbow_flexion").resolved);
  mode["mode"]["nested"] = "x";
  EXPECT_EQ(CodeOf([&] { ReadSessionConfig(SessionWith(mode)); }), ExitCode::kDataError);
}

// The coordinator a session ran with is the control section's, read through coord's
// schema: units converted, defaults kept for what is not stated, values validated.
TEST(ReadSessionConfig, CoordinatorWithUnitsDefaultsAndValidation) {
  const YAML::Node nested = YAML::Load(
      "control:\n  coordinator:\n    type: crisp\n    epsilon: 2 mm\n    band_slope: 0.004\n");
  const SessionConfig read = ReadSessionConfig(SessionWith(nested));
  const coord::CoordinatorParams<double>& p = read.config.control.coordinator_params;
  EXPECT_EQ(read.config.control.coordinator, coord::CoordinatorType::kCrisp);
  EXPECT_DOUBLE_EQ(p.epsilon, 2e-3);
  EXPECT_DOUBLE_EQ(p.band_slope, 4e-3);
  EXPECT_DOUBLE_EQ(p.r_max, coord::CoordinatorParams<double>{}.r_max);  // default kept

  // An epsilon elsewhere is not the coordinator's: it is refused, not taken for ε.
  std::string message;
  EXPECT_EQ(CodeOf([&] { ReadSessionConfig(SessionWith(YAML::Load("safety: {epsilon: 0.1}"))); },
                   &message),
            ExitCode::kConfig);
  EXPECT_THAT(message, HasSubstr("epsilon"));

  for (const char* bad :
       {"control: {coordinator: {epsilon: -1}}", "control: {coordinator: {epsilon: 3 V}}",
        "control: {coordinator: {epsilon: 0.003, release_ratio: 2}}"}) {
    EXPECT_EQ(CodeOf([&] { ReadSessionConfig(SessionWith(YAML::Load(bad))); }, &message),
              ExitCode::kConfig)
        << bad;
    EXPECT_THAT(message, HasSubstr("sessions/test/session.yaml")) << bad;
  }
}

// Load changes: the logged load_change events and the configured load events are one list,
// an event logged within half a control period of a configured instant is the same change.
TEST(LoadChangeTimes, MergeEventsAndConfig) {
  auto session = [](bool in_config, std::vector<double> events) {
    const ResolvedConfig resolved =
        Resolve("elbow_flexion",
                {in_config ? "exercise.load_events.0.time=0.75" : "exercise.load_events=[]"});
    session::Session s = SessionWith(resolved.resolved);
    s.metadata.rate_hz = 1000.0;
    for (double t : events) s.metadata.events.push_back({t, "load_change", {}});
    return s;
  };
  auto times = [](const session::Session& s) { return LoadChangeTimes(s, ReadSessionConfig(s)); };
  EXPECT_EQ(times(session(true, {0.75})), std::vector<double>{0.75});
  EXPECT_EQ(times(session(false, {0.75})), std::vector<double>{0.75});
  EXPECT_EQ(times(session(true, {})), std::vector<double>{0.75});
  EXPECT_EQ(times(session(true, {0.7504})), std::vector<double>{0.75});
  EXPECT_EQ(times(session(true, {0.7506})), (std::vector<double>{0.75, 0.7506}));
  // Without a config only the logged events count.
  session::Session bare = SessionWith(YAML::Node());
  bare.metadata.rate_hz = 1000.0;
  bare.metadata.events.push_back({2.5, "load_change", {}});
  bare.metadata.events.push_back({1.0, "safety_stop", {}});
  EXPECT_EQ(times(bare), std::vector<double>{2.5});
}

}  // namespace
}  // namespace fhc::experiment
