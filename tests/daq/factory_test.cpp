#include "fhc/daq/factory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "fake_d2k.h"
#include "fhc/core/status.h"

namespace fhc::daq {
namespace {

using ::testing::AllOf;
using ::testing::Contains;
using ::testing::HasSubstr;

// A backend outside this library, as the sim in lib/rig will be: its AI reads back the
// last AO voltages, so the base class's state machine and output mapping show through.
class LoopbackDaq final : public DaqDevice {
 public:
  ~LoopbackDaq() override { Shutdown(); }
  std::string_view Backend() const noexcept override { return "loopback_test"; }
  int releases = 0;

 protected:
  void OnConfigure(const DaqConfig&) override {}
  DaqStatus OnRead(DaqReading& reading, DaqFault&) noexcept override {
    for (int k = 0; k < kNumJoints; ++k) {
      reading.counts[k] = AiVoltsToCounts(ao_[k], channel_map().joints[k]);
    }
    return DaqStatus::kOk;
  }
  DaqStatus OnWriteAo(const std::array<double, kNumJoints>& ao, DaqFault&) noexcept override {
    ao_ = ao;
    return DaqStatus::kOk;
  }
  void OnRelease() noexcept override { ++releases; }

 private:
  std::array<double, kNumJoints> ao_{};
};

TEST(DaqFactory, KnowsTheBuiltInHardwareBackends) {
  const auto names = KnownDaqBackends();
  EXPECT_THAT(names, Contains("d2k"));
  EXPECT_THAT(names, Contains("comedi"));
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
}

TEST(DaqFactory, UnknownBackendListsTheKnownOnes) {
  try {
    MakeDaqDevice("ni-daqmx", DaqConfig{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), AllOf(HasSubstr("'ni-daqmx'"), HasSubstr("comedi"), HasSubstr("d2k")));
  }
}

TEST(DaqFactory, RegisteredBackendIsMadeConfiguredAndListed) {
  RegisterDaqBackend("loopback_test", [] { return std::make_unique<LoopbackDaq>(); });
  EXPECT_THAT(KnownDaqBackends(), Contains("loopback_test"));
  try {
    RegisterDaqBackend("loopback_test", [] { return std::make_unique<LoopbackDaq>(); });
    ADD_FAILURE() << "registered twice";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kSoftware);
  }
  try {
    MakeDaqDevice("nope", DaqConfig{});
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("loopback_test"));
  }

  DaqConfig config;
  config.channels.joints[0].amplifier_gain = 2.0;
  auto device = MakeDaqDevice("loopback_test", config);
  EXPECT_EQ(device->Backend(), "loopback_test");
  EXPECT_EQ(device->state(), DaqState::kConfigured);
  device->Activate();
  DaqCommand command;
  command.motor_volts = {10.0, 0.0, 0.0, 0.0};  // 5 V at AO 0 with gain 2
  ASSERT_EQ(device->Write(command), DaqStatus::kOk);
  DaqReading reading;
  ASSERT_EQ(device->Read(reading), DaqStatus::kOk);
  // 5 V on ±10 V, 14 bit: three quarters of full scale, 0.75 · 16383 = 12287.25.
  EXPECT_EQ(reading.counts[0], 12287);
}

TEST(DaqFactory, MakesTheD2kBackendFromItsOptions) {
  FakeD2k_Reset();
  DaqConfig config;
  config.d2k.library = FHC_FAKE_D2K_PATH;
  auto device = MakeDaqDevice("d2k", config);
  EXPECT_EQ(device->Backend(), "d2k");
  EXPECT_EQ(device->state(), DaqState::kConfigured);
  EXPECT_EQ(FakeD2k_RegisteredCards(), 1);
  device.reset();
  EXPECT_EQ(FakeD2k_RegisteredCards(), 0);
}

TEST(DaqFactory, ComediWithoutItsDeviceFailsLoudlyInsteadOfSimulating) {
  // No /dev/comedi0 here; a build without comedilib says so instead. Either way: unavailable.
  try {
    MakeDaqDevice("comedi", DaqConfig{});
    FAIL() << "a comedi device was made without a card";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUnavailable);
#ifdef FHC_DAQ_HAVE_COMEDI
    EXPECT_THAT(e.what(), AllOf(HasSubstr("/dev/comedi0"), HasSubstr("comedi_open failed")));
#else
    EXPECT_THAT(e.what(), HasSubstr("FHC_WITH_COMEDI"));
#endif
  }
}

TEST(DaqFactory, BadChannelMapIsRejectedBeforeAnyHardwareIsTouched) {
  FakeD2k_Reset();
  DaqConfig config;
  config.d2k.library = FHC_FAKE_D2K_PATH;
  config.channels.joints[1].ai_channel = 0;  // duplicates joint 0's AI
  try {
    MakeDaqDevice("d2k", config);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("robot 1 joint 2"));
  }
  EXPECT_EQ(FakeD2k_CallCount(), 0);
}

TEST(DaqLifecycle, OutOfOrderCallsAreRejected) {
  LoopbackDaq device;
  DaqReading reading;
  DaqCommand command;
  EXPECT_EQ(device.Read(reading), DaqStatus::kNotActive);
  EXPECT_EQ(device.Write(command), DaqStatus::kNotActive);
  EXPECT_EQ(device.Deactivate(), DaqStatus::kOk) << "a no-op when unconfigured";
  EXPECT_THROW(device.Activate(), Error);
  device.Configure(DaqConfig{});
  EXPECT_THROW(device.Configure(DaqConfig{}), Error);
  device.Activate();
  EXPECT_THROW(device.Activate(), Error);
  device.Shutdown();
  device.Shutdown();
  EXPECT_EQ(device.releases, 1) << "Shutdown releases once";
  EXPECT_EQ(device.state(), DaqState::kUnconfigured);
}

}  // namespace
}  // namespace fhc::daq
