// The d2k backend against a fake D2K-DASK shared library loaded by path (fake_d2k.h).
#include "fhc/daq/d2k_daq.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <time.h>

#include <cmath>
#include <limits>
#include <memory>

#include "alloc_counter.h"
#include "fake_d2k.h"
#include "fhc/core/status.h"

namespace fhc::daq {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr short kFakeCardId = 3;  // the fake's default D2K_Register_Card result

// A deliberately scrambled map: channels permuted, mixed ranges, resolutions and polarities,
// so a swapped channel or an ignored field changes some expected value.
DaqConfig FakeCardConfig() {
  DaqConfig config;
  config.d2k.library = FHC_FAKE_D2K_PATH;
  config.d2k.card_number = 1;
  config.d2k.ai_reference = D2kOptions::AiReference::kDiff;
  auto& j = config.channels.joints;
  j[0] = {.ai_channel = 5,
          .adc_min_v = -10,
          .adc_max_v = 10,
          .adc_bits = 14,
          .sensor_polarity = 1,
          .ao_channel = 3,
          .ao_min_v = -10,
          .ao_max_v = 10,
          .amplifier_gain = 2.0,
          .motor_polarity = 1};
  j[1] = {.ai_channel = 2,
          .adc_min_v = -5,
          .adc_max_v = 5,
          .adc_bits = 12,
          .sensor_polarity = -1,
          .ao_channel = 1,
          .ao_min_v = -10,
          .ao_max_v = 10,
          .amplifier_gain = 1.0,
          .motor_polarity = -1};
  j[2] = {.ai_channel = 7,
          .adc_min_v = 0,
          .adc_max_v = 10,
          .adc_bits = 14,
          .sensor_polarity = 1,
          .ao_channel = 0,
          .ao_min_v = -10,
          .ao_max_v = 10,
          .amplifier_gain = 4.0,
          .motor_polarity = -1};
  j[3] = {.ai_channel = 0,
          .adc_min_v = 0,
          .adc_max_v = 5,
          .adc_bits = 16,
          .sensor_polarity = -1,
          .ao_channel = 2,
          .ao_min_v = -5,
          .ao_max_v = 5,
          .amplifier_gain = 0.5,
          .motor_polarity = 1};
  return config;
}

std::int64_t NowNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

class D2kDaqTest : public ::testing::Test {
 protected:
  void SetUp() override { FakeD2k_Reset(); }

  std::unique_ptr<D2kDaq> ActiveDevice(const DaqConfig& config = FakeCardConfig()) {
    auto device = std::make_unique<D2kDaq>();
    device->Configure(config);
    device->Activate();
    return device;
  }

  // AO channel of each joint in FakeCardConfig.
  static constexpr int kAo[kNumJoints] = {3, 1, 0, 2};

  static void ExpectAllOutputsExactlyZero() {
    for (int k = 0; k < kNumJoints; ++k) {
      const double v = FakeD2k_AoVolts(kAo[k]);
      EXPECT_EQ(v, 0.0) << JointName(k);
      EXPECT_FALSE(std::signbit(v)) << JointName(k) << " got -0 V";
    }
  }

  static void ExpectNonZeroOutputs() {
    for (int k = 0; k < kNumJoints; ++k) EXPECT_NE(FakeD2k_AoVolts(kAo[k]), 0.0) << k;
  }
};

TEST_F(D2kDaqTest, ConfigureRegistersTheCardAndConfiguresEveryChannel) {
  D2kDaq device;
  device.Configure(FakeCardConfig());
  EXPECT_EQ(device.state(), DaqState::kConfigured);
  EXPECT_EQ(FakeD2k_RegisteredCards(), 1);

  const FakeD2kCall reg = FakeD2k_Call(0);
  EXPECT_EQ(reg.op, kFakeRegister);
  EXPECT_EQ(reg.card, 7) << "card type DAQ_2501";
  EXPECT_EQ(reg.channel, 1) << "card_num from the options";

  // D2kDask.h: AD_B_10_V = 1, AD_B_5_V = 2, AD_U_10_V = 15, AD_U_5_V = 16; AI_DIFF = 0x100.
  const int expected_ai[kNumJoints][2] = {{5, 0x101}, {2, 0x102}, {7, 0x10F}, {0, 0x110}};
  // DAQ2K_DA_BiPolar = 1; internal reference (0) for 10 V, external (1) for the ±5 V output.
  const struct {
    int channel, polarity, ref_source;
    double ref;
  } expected_ao[kNumJoints] = {{3, 1, 0, 10.0}, {1, 1, 0, 10.0}, {0, 1, 0, 10.0}, {2, 1, 1, 5.0}};
  int ai_seen = 0, ao_seen = 0;
  for (int i = 0; i < FakeD2k_CallCount(); ++i) {
    const FakeD2kCall call = FakeD2k_Call(i);
    if (call.op != kFakeRegister) {
      EXPECT_EQ(call.card, kFakeCardId) << "must use the returned id";
    }
    if (call.op == kFakeAiChConfig) {
      ASSERT_LT(ai_seen, kNumJoints);
      EXPECT_EQ(call.channel, expected_ai[ai_seen][0]);
      EXPECT_EQ(call.arg1, expected_ai[ai_seen][1]);
      ++ai_seen;
    }
    if (call.op == kFakeAoChConfig) {
      ASSERT_LT(ao_seen, kNumJoints);
      EXPECT_EQ(call.channel, expected_ao[ao_seen].channel);
      EXPECT_EQ(call.arg1, expected_ao[ao_seen].polarity);
      EXPECT_EQ(call.arg2, expected_ao[ao_seen].ref_source);
      EXPECT_EQ(call.value, expected_ao[ao_seen].ref);
      ++ao_seen;
    }
  }
  EXPECT_EQ(ai_seen, kNumJoints);
  EXPECT_EQ(ao_seen, kNumJoints);
  // From configuration on, the motors are at 0 V.
  ExpectAllOutputsExactlyZero();
}

TEST_F(D2kDaqTest, ReadMapsChannelsAndRescalesTheCardsNativeCodes) {
  auto device = ActiveDevice();
  const DaqConfig config = FakeCardConfig();
  // Code centres of each joint's ADC (CountsToAiVolts is the identity-tested inverse). The
  // fake card quantises to 16 bit: ≤ 1/8 LSB of a 14-bit map, so the code must survive.
  const std::int32_t wanted[kNumJoints] = {1234, 3000, 16000, 40000};
  for (int k = 0; k < kNumJoints; ++k) {
    FakeD2k_SetAiVolts(config.channels.joints[k].ai_channel,
                       CountsToAiVolts(wanted[k], config.channels.joints[k]));
  }
  DaqReading reading;
  const std::int64_t before = NowNs();
  ASSERT_EQ(device->Read(reading), DaqStatus::kOk);
  const std::int64_t after = NowNs();
  for (int k = 0; k < kNumJoints; ++k) EXPECT_EQ(reading.counts[k], wanted[k]) << JointName(k);
  EXPECT_GE(reading.timestamp_ns, before);
  EXPECT_LE(reading.timestamp_ns, after);
}

TEST_F(D2kDaqTest, ReadReportsRailsAndHonoursPolarity) {
  auto device = ActiveDevice();
  // Joint 0 (AI 5, ±10 V, +1) and joint 1 (AI 2, ±5 V, 12 bit, −1) at their range ends.
  FakeD2k_SetAiVolts(5, 10.0);
  FakeD2k_SetAiVolts(2, 5.0);
  DaqReading reading;
  ASSERT_EQ(device->Read(reading), DaqStatus::kOk);
  EXPECT_EQ(reading.counts[0], 16383);
  EXPECT_EQ(reading.counts[1], 0) << "reverse polarity: the top of the range is code 0";
  FakeD2k_SetAiVolts(5, -10.0);
  FakeD2k_SetAiVolts(2, -5.0);
  ASSERT_EQ(device->Read(reading), DaqStatus::kOk);
  EXPECT_EQ(reading.counts[0], 0);
  EXPECT_EQ(reading.counts[1], 4095);
  // Rising voltage on a reversed potentiometer lowers its counts.
  FakeD2k_SetAiVolts(2, 1.0);
  ASSERT_EQ(device->Read(reading), DaqStatus::kOk);
  const std::int32_t at_1v = reading.counts[1];
  FakeD2k_SetAiVolts(2, 2.0);
  ASSERT_EQ(device->Read(reading), DaqStatus::kOk);
  EXPECT_LT(reading.counts[1], at_1v);
  // 1 V on ±5 V, 12 bit, mirrored: the 1 V step is 4095/10 ≈ 409.5 codes.
  EXPECT_NEAR(at_1v - reading.counts[1], 409.5, 1.0);
}

TEST_F(D2kDaqTest, WriteAppliesGainPolarityAndChannelMap) {
  auto device = ActiveDevice();
  // Motor volts → AO volts = polarity · V / gain (powers of two: exact).
  DaqCommand command;
  command.motor_volts = {3.0, 2.5, 6.0, 1.0};
  ASSERT_EQ(device->Write(command), DaqStatus::kOk);
  EXPECT_EQ(FakeD2k_AoVolts(3), 1.5);   // joint 0: 3 V / gain 2
  EXPECT_EQ(FakeD2k_AoVolts(1), -2.5);  // joint 1: reversed motor
  EXPECT_EQ(FakeD2k_AoVolts(0), -1.5);  // joint 2: 6 V / gain 4, reversed
  EXPECT_EQ(FakeD2k_AoVolts(2), 2.0);   // joint 3: 1 V / gain 0.5
}

TEST_F(D2kDaqTest, WriteSaturatesAtTheAoRangeAndSaysSo) {
  auto device = ActiveDevice();
  DaqCommand command;
  command.motor_volts = {0.0, 0.0, 0.0, 4.0};  // joint 3 would need 8 V on a ±5 V output
  EXPECT_EQ(device->Write(command), DaqStatus::kClamped);
  EXPECT_EQ(FakeD2k_AoVolts(2), 5.0);
  EXPECT_EQ(device->state(), DaqState::kActive) << "saturation is not a fault";
}

TEST_F(D2kDaqTest, DeactivateWritesExactlyZeroOnEveryOutputAndIsIdempotent) {
  auto device = ActiveDevice();
  DaqCommand command;
  command.motor_volts = {3.0, 2.5, 6.0, 1.0};
  ASSERT_EQ(device->Write(command), DaqStatus::kOk);
  ExpectNonZeroOutputs();
  EXPECT_EQ(device->Deactivate(), DaqStatus::kOk);
  EXPECT_EQ(device->state(), DaqState::kConfigured);
  ExpectAllOutputsExactlyZero();
  const int writes = FakeD2k_AoWriteCount(3);
  EXPECT_EQ(device->Deactivate(), DaqStatus::kOk);
  EXPECT_EQ(FakeD2k_AoWriteCount(3), writes + 1) << "a repeated deactivate writes 0 V again";
  ExpectAllOutputsExactlyZero();
  // Inactive: the real-time calls touch nothing.
  const int calls = FakeD2k_CallCount();
  DaqReading reading;
  EXPECT_EQ(device->Read(reading), DaqStatus::kNotActive);
  EXPECT_EQ(device->Write(command), DaqStatus::kNotActive);
  EXPECT_EQ(FakeD2k_CallCount(), calls);
  // And it can be activated again.
  device->Activate();
  EXPECT_EQ(device->Write(command), DaqStatus::kOk);
}

TEST_F(D2kDaqTest, DestructorAfterActivateZeroesOutputsThenReleasesTheCard) {
  {
    auto device = ActiveDevice();
    DaqCommand command;
    command.motor_volts = {3.0, 2.5, 6.0, 1.0};
    ASSERT_EQ(device->Write(command), DaqStatus::kOk);
    ExpectNonZeroOutputs();
  }  // e.g. an exception unwinding past the capture loop
  ExpectAllOutputsExactlyZero();
  EXPECT_EQ(FakeD2k_RegisteredCards(), 0);
  const int n = FakeD2k_CallCount();
  ASSERT_GE(n, 5);
  EXPECT_EQ(FakeD2k_Call(n - 1).op, kFakeRelease);
  for (int i = n - 5; i < n - 1; ++i) {
    EXPECT_EQ(FakeD2k_Call(i).op, kFakeAoWrite) << "0 V goes out before the card is released";
    EXPECT_EQ(FakeD2k_Call(i).value, 0.0);
  }
}

TEST_F(D2kDaqTest, FailedReadZeroesOutputsAndLatchesTheFault) {
  auto device = ActiveDevice();
  DaqCommand command;
  command.motor_volts = {3.0, 2.5, 6.0, 1.0};
  ASSERT_EQ(device->Write(command), DaqStatus::kOk);
  FakeD2k_FailNextAiRead(-24);  // ErrorAdTimeOut
  DaqReading reading;
  EXPECT_EQ(device->Read(reading), DaqStatus::kHardwareError);
  ExpectAllOutputsExactlyZero();
  EXPECT_EQ(device->state(), DaqState::kFaulted);
  EXPECT_EQ(device->last_fault().driver_code, -24);
  EXPECT_EQ(device->last_fault().joint, 0);
  EXPECT_STREQ(device->last_fault().operation, "D2K_AI_ReadChannel");
  EXPECT_EQ(D2kErrorName(-24), "ErrorAdTimeOut");
  // Latched: no output reaches the motors until the device is re-armed.
  const int writes = FakeD2k_AoWriteCount(3);
  EXPECT_EQ(device->Write(command), DaqStatus::kFaulted);
  EXPECT_EQ(device->Read(reading), DaqStatus::kFaulted);
  EXPECT_EQ(FakeD2k_AoWriteCount(3), writes);
  EXPECT_EQ(device->Deactivate(), DaqStatus::kOk);
  device->Activate();
  EXPECT_EQ(device->Read(reading), DaqStatus::kOk);
}

TEST_F(D2kDaqTest, FailedOutputStillZeroesTheOtherOutputs) {
  auto device = ActiveDevice();
  DaqCommand command;
  command.motor_volts = {3.0, 2.5, 6.0, 1.0};
  ASSERT_EQ(device->Write(command), DaqStatus::kOk);
  FakeD2k_FailAoWrites(0, -207);  // joint 2's AO: ErrorPIOIoctl
  EXPECT_EQ(device->Write(command), DaqStatus::kHardwareError);
  EXPECT_EQ(device->last_fault().joint, 2);
  EXPECT_EQ(device->last_fault().driver_code, -207);
  for (int channel : {3, 1, 2}) EXPECT_EQ(FakeD2k_AoVolts(channel), 0.0) << channel;
  // Deactivate still attempts every output and reports the one it could not zero.
  EXPECT_EQ(device->Deactivate(), DaqStatus::kHardwareError);
  for (int channel : {3, 1, 2}) EXPECT_EQ(FakeD2k_AoVolts(channel), 0.0) << channel;
}

TEST_F(D2kDaqTest, NonFiniteCommandIsRefusedWithZeroVolts) {
  auto device = ActiveDevice();
  DaqCommand command;
  command.motor_volts = {3.0, 2.5, 6.0, 1.0};
  ASSERT_EQ(device->Write(command), DaqStatus::kOk);
  command.motor_volts[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(device->Write(command), DaqStatus::kInvalidCommand);
  ExpectAllOutputsExactlyZero();
  EXPECT_EQ(device->state(), DaqState::kFaulted);
  EXPECT_EQ(device->last_fault().joint, 1);
}

TEST_F(D2kDaqTest, ReadWriteAndDeactivateNeverAllocate) {
  auto device = ActiveDevice();
  DaqReading reading;
  DaqCommand command;
  const std::size_t before = testing::AllocationCount();
  for (int tick = 0; tick < 1000; ++tick) {
    FakeD2k_SetAiVolts(5, 0.001 * tick);
    command.motor_volts = {0.01 * tick, -0.01 * tick, 0.0, 100.0};  // joint 3 saturates
    if (device->Read(reading) != DaqStatus::kOk) break;
    device->Write(command);
  }
  FakeD2k_FailNextAiRead(-24);
  device->Read(reading);  // the fault path
  device->Deactivate();
  device->Deactivate();
  EXPECT_EQ(testing::AllocationCount(), before);
  EXPECT_EQ(device->state(), DaqState::kConfigured);
}

TEST_F(D2kDaqTest, MissingLibraryNamesThePathAndDlerror) {
  DaqConfig config = FakeCardConfig();
  config.d2k.library = "/nonexistent/dir/libpci_dask2k.so";
  D2kDaq device;
  try {
    device.Configure(config);
    FAIL() << "configured without a library";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUnavailable);
    EXPECT_THAT(e.what(),
                AllOf(HasSubstr("/nonexistent/dir/libpci_dask2k.so"), HasSubstr("No such file")));
  }
  EXPECT_EQ(device.state(), DaqState::kUnconfigured);
}

TEST_F(D2kDaqTest, DefaultLibraryIsTheVendorsAndIsNeverReplacedBySimulation) {
  EXPECT_EQ(D2kOptions{}.library, "libpci_dask2k.so");
  DaqConfig config = FakeCardConfig();
  config.d2k = D2kOptions{};
  D2kDaq device;
  // This machine has no D2K-DASK: the backend must fail, not quietly simulate.
  EXPECT_THROW(device.Configure(config), Error);
  EXPECT_EQ(device.state(), DaqState::kUnconfigured);
}

TEST_F(D2kDaqTest, MissingSymbolNamesTheSymbolAndLibrary) {
  DaqConfig config = FakeCardConfig();
  config.d2k.library = FHC_FAKE_D2K_NO_AO_PATH;
  D2kDaq device;
  try {
    device.Configure(config);
    FAIL() << "configured from a library without D2K_AO_VWriteChannel";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUnavailable);
    EXPECT_THAT(e.what(),
                AllOf(HasSubstr("D2K_AO_VWriteChannel"), HasSubstr(FHC_FAKE_D2K_NO_AO_PATH)));
  }
}

TEST_F(D2kDaqTest, RegistrationFailureNamesCardAndD2kError) {
  FakeD2k_SetRegisterResult(-13);  // ErrorOpenDriverFailed
  D2kDaq device;
  try {
    device.Configure(FakeCardConfig());
    FAIL() << "configured without a card";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUnavailable);
    EXPECT_THAT(e.what(), AllOf(HasSubstr("card number 1"), HasSubstr("DAQ-2501"), HasSubstr("-13"),
                                HasSubstr("ErrorOpenDriverFailed")));
  }
}

TEST_F(D2kDaqTest, ChannelConfigFailureReleasesTheCard) {
  FakeD2k_FailAiChConfig(7, -6);  // joint 2's AI: ErrorInvalidIoChannel
  D2kDaq device;
  try {
    device.Configure(FakeCardConfig());
    FAIL() << "configured despite a rejected channel";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), AllOf(HasSubstr("robot 2 joint 1"), HasSubstr("channel 7"),
                                HasSubstr("ErrorInvalidIoChannel")));
  }
  EXPECT_EQ(FakeD2k_RegisteredCards(), 0) << "a failed configure must not leak the card";
}

TEST_F(D2kDaqTest, RejectsRangesAndChannelsTheCardCannotDo) {
  {
    DaqConfig config = FakeCardConfig();
    config.channels.joints[1].adc_min_v = -7.0;
    config.channels.joints[1].adc_max_v = 7.0;
    D2kDaq device;
    try {
      device.Configure(config);
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kConfig);
      EXPECT_THAT(e.what(), AllOf(HasSubstr("robot 1 joint 2"), HasSubstr("[-7, 7] V")));
    }
  }
  {
    DaqConfig config = FakeCardConfig();
    config.channels.joints[0].ao_channel = 4;  // a DAQ-2501 has AO 0…3
    D2kDaq device;
    try {
      device.Configure(config);
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kConfig);
      EXPECT_THAT(e.what(), AllOf(HasSubstr("ao_channel = 4"), HasSubstr("[0, 3]")));
    }
  }
  {
    DaqConfig config = FakeCardConfig();
    config.channels.joints[0].ao_min_v = -2.0;  // neither ±ref nor 0…ref
    D2kDaq device;
    EXPECT_THROW(device.Configure(config), Error);
  }
  EXPECT_EQ(FakeD2k_CallCount(), 0) << "config errors are found before touching the card";
}

TEST(D2kTables, AdRangeCodesAndErrorNamesFollowD2kDaskH) {
  EXPECT_EQ(D2kAdRangeCode(-10, 10), 1);      // AD_B_10_V
  EXPECT_EQ(D2kAdRangeCode(-1.25, 1.25), 4);  // AD_B_1_25_V
  EXPECT_EQ(D2kAdRangeCode(0, 10), 15);       // AD_U_10_V
  EXPECT_EQ(D2kAdRangeCode(0, 4), 26);        // AD_U_4_V
  EXPECT_EQ(D2kAdRangeCode(-2, 2), 23);       // AD_B_2_V
  EXPECT_EQ(D2kAdRangeCode(-10, 5), -1);
  EXPECT_EQ(D2kErrorName(0), "NoError");
  EXPECT_EQ(D2kErrorName(-1), "ErrorUnknownCardType");
  EXPECT_EQ(D2kErrorName(-49), "ErrorDAQEvent");
  EXPECT_EQ(D2kErrorName(-201), "ErrorConfigIoctl");
  EXPECT_EQ(D2kErrorName(-215), "ErrorGetResIoctl");
  EXPECT_EQ(D2kErrorName(-100), "unknown error");
}

}  // namespace
}  // namespace fhc::daq
