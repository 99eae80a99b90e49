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

#include "fhc/config/binder.h"
#include "fhc/experiment/resolve.h"

namespace fhc::experiment {
namespace {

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

ExitCode CodeOf(const std::function<void()>& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (message != nullptr) *message = e.what();
    return e.code();
  }
  return ExitCode::kOk;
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

}  // namespace
}  // namespace fhc::experiment
