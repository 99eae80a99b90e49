// The comedi backend with an injected function table: a fake card for device access, and
// comedilib's real comedi_to_phys / comedi_from_phys for every conversion.
#include "fhc/daq/comedi_daq.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "alloc_counter.h"
#include "fhc/core/status.h"

namespace fhc::daq {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// A fake 16-bit-AI, 12-bit-AO card: subdevice 0 = AI (16 channels), 1 = AO (4 channels).
constexpr unsigned kAiSubdevice = 0;
constexpr unsigned kAoSubdevice = 1;
constexpr lsampl_t kAiMaxdata = 65535;
constexpr lsampl_t kAoMaxdata = 4095;

struct FakeCard {
  // Ranges in the order a typical comedi driver lists them.
  comedi_range ai_ranges[4] = {
      {-10, 10, UNIT_volt}, {-5, 5, UNIT_volt}, {-1, 1, UNIT_volt}, {0, 10, UNIT_volt}};
  comedi_range ao_ranges[2] = {{-10, 10, UNIT_volt}, {0, 5, UNIT_volt}};
  double ai_volts[16] = {};
  unsigned ai_range_used[16] = {};
  unsigned ai_aref_used[16] = {};
  lsampl_t ao_code[4] = {};
  int ao_writes[4] = {};
  unsigned ao_range_used[4] = {};
  int fail_next_read_errno = 0;
  int fail_write_channel = -1;
  int last_errno = 0;
  int opens = 0;
  int closes = 0;
  int dummy = 0;  // its address is the fake comedi_t*
};

FakeCard card;

comedi_t* Device() { return reinterpret_cast<comedi_t*>(&card.dummy); }

comedi_t* FakeOpen(const char* name) {
  if (std::strcmp(name, "/dev/comedi_fake") != 0) {
    card.last_errno = ENOENT;
    return nullptr;
  }
  ++card.opens;
  return Device();
}
int FakeClose(comedi_t* device) {
  EXPECT_EQ(device, Device());
  ++card.closes;
  return 0;
}
int FakeErrno() { return card.last_errno; }
int FakeFindSubdevice(comedi_t*, int type, unsigned) {
  if (type == COMEDI_SUBD_AI) return kAiSubdevice;
  if (type == COMEDI_SUBD_AO) return kAoSubdevice;
  return -1;
}
int FakeChannels(comedi_t*, unsigned subdevice) { return subdevice == kAiSubdevice ? 16 : 4; }
lsampl_t FakeMaxdata(comedi_t*, unsigned subdevice, unsigned) {
  return subdevice == kAiSubdevice ? kAiMaxdata : kAoMaxdata;
}
comedi_range* Ranges(unsigned subdevice, int* count) {
  *count = subdevice == kAiSubdevice ? 4 : 2;
  return subdevice == kAiSubdevice ? card.ai_ranges : card.ao_ranges;
}
// comedilib's rule: the smallest range that contains [min, max].
int FakeFindRange(comedi_t*, unsigned subdevice, unsigned, unsigned unit, double min, double max) {
  int count = 0;
  comedi_range* ranges = Ranges(subdevice, &count);
  int best = -1;
  for (int i = 0; i < count; ++i) {
    if (ranges[i].unit != unit || ranges[i].min > min || ranges[i].max < max) continue;
    if (best < 0 || ranges[i].max - ranges[i].min < ranges[best].max - ranges[best].min) best = i;
  }
  if (best < 0) card.last_errno = EINVAL;
  return best;
}
comedi_range* FakeGetRange(comedi_t*, unsigned subdevice, unsigned, unsigned range) {
  int count = 0;
  comedi_range* ranges = Ranges(subdevice, &count);
  return static_cast<int>(range) < count ? &ranges[range] : nullptr;
}
int FakeRead(comedi_t*, unsigned subdevice, unsigned channel, unsigned range, unsigned aref,
             lsampl_t* data) {
  EXPECT_EQ(subdevice, kAiSubdevice);
  if (card.fail_next_read_errno != 0) {
    card.last_errno = card.fail_next_read_errno;
    card.fail_next_read_errno = 0;
    return -1;
  }
  card.ai_range_used[channel] = range;
  card.ai_aref_used[channel] = aref;
  // The card's ADC: the real comedilib conversion on the range the backend asked for.
  *data = comedi_from_phys(card.ai_volts[channel], &card.ai_ranges[range], kAiMaxdata);
  return 1;
}
int FakeWrite(comedi_t*, unsigned subdevice, unsigned channel, unsigned range, unsigned,
              lsampl_t data) {
  EXPECT_EQ(subdevice, kAoSubdevice);
  if (static_cast<int>(channel) == card.fail_write_channel) {
    card.last_errno = EIO;
    return -1;
  }
  card.ao_code[channel] = data;
  card.ao_range_used[channel] = range;
  ++card.ao_writes[channel];
  return 1;
}

ComediApi FakeApi() {
  ComediApi api = RealComediApi();  // keeps strerror, to_phys, from_phys real
  api.open = &FakeOpen;
  api.close = &FakeClose;
  api.errno_value = &FakeErrno;
  api.find_subdevice_by_type = &FakeFindSubdevice;
  api.get_n_channels = &FakeChannels;
  api.get_maxdata = &FakeMaxdata;
  api.find_range = &FakeFindRange;
  api.get_range = &FakeGetRange;
  api.data_read = &FakeRead;
  api.data_write = &FakeWrite;
  return api;
}

DaqConfig FakeConfig() {
  DaqConfig config;
  config.comedi.device = "/dev/comedi_fake";
  config.comedi.ai_reference = ComediOptions::AiReference::kDiff;
  auto& j = config.channels.joints;
  j[0] = {.ai_channel = 9,
          .adc_min_v = -10,
          .adc_max_v = 10,
          .adc_bits = 14,
          .sensor_polarity = 1,
          .ao_channel = 2,
          .ao_min_v = -10,
          .ao_max_v = 10,
          .amplifier_gain = 2.0,
          .motor_polarity = 1};
  j[1] = {.ai_channel = 3,
          .adc_min_v = -5,
          .adc_max_v = 5,
          .adc_bits = 14,
          .sensor_polarity = -1,
          .ao_channel = 0,
          .ao_min_v = -10,
          .ao_max_v = 10,
          .amplifier_gain = 1.0,
          .motor_polarity = -1};
  j[2] = {.ai_channel = 0,
          .adc_min_v = -4,
          .adc_max_v = 4,
          .adc_bits = 12,
          .sensor_polarity = 1,
          .ao_channel = 3,
          .ao_min_v = -10,
          .ao_max_v = 10,
          .amplifier_gain = 4.0,
          .motor_polarity = 1};
  j[3] = {.ai_channel = 15,
          .adc_min_v = 0,
          .adc_max_v = 10,
          .adc_bits = 14,
          .sensor_polarity = 1,
          .ao_channel = 1,
          .ao_min_v = 0,
          .ao_max_v = 5,
          .amplifier_gain = 1.0,
          .motor_polarity = 1};
  return config;
}

constexpr unsigned kAo[kNumJoints] = {2, 0, 3, 1};

class ComediDaqTest : public ::testing::Test {
 protected:
  void SetUp() override { card = FakeCard{}; }

  std::unique_ptr<ComediDaq> ActiveDevice() {
    auto device = std::make_unique<ComediDaq>(FakeApi());
    device->Configure(FakeConfig());
    device->Activate();
    return device;
  }

  static double AoVolts(unsigned channel) {
    return comedi_to_phys(card.ao_code[channel], &card.ao_ranges[card.ao_range_used[channel]],
                          kAoMaxdata);
  }

  // 0 V is the code nearest 0 V: within half a 12-bit LSB of the range it was written on
  // (±10 V: 20/4095 V per code). For the 0…5 V output 0 V is the rail code 0 itself.
  static void ExpectOutputAtZero(int k) {
    comedi_range& r = card.ao_ranges[card.ao_range_used[kAo[k]]];
    const double lsb = (r.max - r.min) / kAoMaxdata;
    EXPECT_EQ(card.ao_code[kAo[k]], comedi_from_phys(0.0, &r, kAoMaxdata)) << JointName(k);
    if (r.min == 0.0) {
      EXPECT_EQ(card.ao_code[kAo[k]], 0u) << JointName(k);
    } else {
      EXPECT_LE(std::abs(AoVolts(kAo[k])), 0.5 * lsb) << JointName(k);
    }
  }
  static void ExpectAllOutputsAtZero() {
    for (int k = 0; k < kNumJoints; ++k) ExpectOutputAtZero(k);
  }
};

TEST_F(ComediDaqTest, ReadPicksRangesMapsChannelsAndRescales16BitSamples) {
  auto device = ActiveDevice();
  const DaqConfig config = FakeConfig();
  // Code centres of each joint's 12/14-bit map; the card's 16-bit quantisation error is at
  // most 1/8 of a 14-bit LSB, so each code must come back exactly.
  const std::int32_t wanted[kNumJoints] = {777, 15000, 4000, 9999};
  for (int k = 0; k < kNumJoints; ++k) {
    card.ai_volts[config.channels.joints[k].ai_channel] =
        CountsToAiVolts(wanted[k], config.channels.joints[k]);
  }
  DaqReading reading;
  ASSERT_EQ(device->Read(reading), DaqStatus::kOk);
  for (int k = 0; k < kNumJoints; ++k) EXPECT_EQ(reading.counts[k], wanted[k]) << JointName(k);
  // comedi_find_range's choice: ±10 V (0), ±5 V (1), ±5 V for ±4 V (1), 0…10 V (3).
  EXPECT_EQ(card.ai_range_used[9], 0u);
  EXPECT_EQ(card.ai_range_used[3], 1u);
  EXPECT_EQ(card.ai_range_used[0], 1u);
  EXPECT_EQ(card.ai_range_used[15], 3u);
  EXPECT_EQ(card.ai_aref_used[9], static_cast<unsigned>(AREF_DIFF));
}

TEST_F(ComediDaqTest, RailSamplesReadAsRailCountsDespiteComedisNan) {
  auto device = ActiveDevice();
  // comedi_to_phys returns NaN for codes 0 and maxdata by default; they are the range ends.
  card.ai_volts[9] = 10.0;   // joint 0, ±10 V: top rail
  card.ai_volts[3] = 5.0;    // joint 1, ±5 V, reversed: top rail → code 0
  card.ai_volts[15] = -1.0;  // joint 3, 0…10 V: below the range → bottom rail
  DaqReading reading;
  ASSERT_EQ(device->Read(reading), DaqStatus::kOk);
  EXPECT_EQ(reading.counts[0], 16383);
  EXPECT_EQ(reading.counts[1], 0);
  EXPECT_EQ(reading.counts[3], 0);
}

TEST_F(ComediDaqTest, WriteAppliesGainPolarityAndCodesOnTheAoRange) {
  auto device = ActiveDevice();
  DaqCommand command;
  command.motor_volts = {3.0, 2.5, 6.0, 4.0};
  ASSERT_EQ(device->Write(command), DaqStatus::kOk);
  // Expected AO volts: 1.5, −2.5, 1.5, 4 (on 0…5 V); coded with 12 bit, so within half an LSB.
  const double expected[kNumJoints] = {1.5, -2.5, 1.5, 4.0};
  for (int k = 0; k < kNumJoints; ++k) {
    const comedi_range& r = card.ao_ranges[card.ao_range_used[kAo[k]]];
    EXPECT_NEAR(AoVolts(kAo[k]), expected[k], 0.5 * (r.max - r.min) / kAoMaxdata) << k;
  }
  EXPECT_EQ(card.ao_range_used[1], 1u) << "0…5 V output uses the card's 0…5 V range";
  command.motor_volts = {0.0, 0.0, 0.0, -1.0};  // below a unipolar output: saturates at 0 V
  EXPECT_EQ(device->Write(command), DaqStatus::kClamped);
  EXPECT_EQ(card.ao_code[1], 0u);
}

TEST_F(ComediDaqTest, DeactivateAndDestructorWriteZeroVoltsOnEveryOutput) {
  {
    auto device = ActiveDevice();
    DaqCommand command;
    command.motor_volts = {3.0, 2.5, 6.0, 4.0};
    ASSERT_EQ(device->Write(command), DaqStatus::kOk);
    EXPECT_EQ(device->Deactivate(), DaqStatus::kOk);
    ExpectAllOutputsAtZero();
    EXPECT_EQ(device->Deactivate(), DaqStatus::kOk);
    device->Activate();
    ASSERT_EQ(device->Write(command), DaqStatus::kOk);
    EXPECT_EQ(card.closes, 0);
  }
  ExpectAllOutputsAtZero();
  EXPECT_EQ(card.opens, 1);
  EXPECT_EQ(card.closes, 1);
}

TEST_F(ComediDaqTest, FailedReadZeroesOutputsAndLatches) {
  auto device = ActiveDevice();
  DaqCommand command;
  command.motor_volts = {3.0, 2.5, 6.0, 4.0};
  ASSERT_EQ(device->Write(command), DaqStatus::kOk);
  card.fail_next_read_errno = EIO;
  DaqReading reading;
  EXPECT_EQ(device->Read(reading), DaqStatus::kHardwareError);
  ExpectAllOutputsAtZero();
  EXPECT_EQ(device->last_fault().driver_code, EIO);
  EXPECT_STREQ(device->last_fault().operation, "comedi_data_read");
  EXPECT_EQ(device->Write(command), DaqStatus::kFaulted);
  ExpectAllOutputsAtZero();
}

TEST_F(ComediDaqTest, FailedWriteOnOneOutputZeroesTheOthers) {
  auto device = ActiveDevice();
  DaqCommand command;
  command.motor_volts = {3.0, 2.5, 6.0, 4.0};
  ASSERT_EQ(device->Write(command), DaqStatus::kOk);
  card.fail_write_channel = 0;  // joint 1's AO
  EXPECT_EQ(device->Write(command), DaqStatus::kHardwareError);
  EXPECT_EQ(device->last_fault().joint, 1);
  for (int k : {0, 2, 3}) ExpectOutputAtZero(k);
}

TEST_F(ComediDaqTest, RealTimeSideNeverAllocates) {
  auto device = ActiveDevice();
  DaqReading reading;
  DaqCommand command;
  const std::size_t before = testing::AllocationCount();
  for (int tick = 0; tick < 1000; ++tick) {
    card.ai_volts[9] = 0.005 * tick;
    command.motor_volts = {0.01 * tick, -0.01 * tick, 50.0, 1.0};
    if (device->Read(reading) != DaqStatus::kOk) break;
    device->Write(command);
  }
  card.fail_next_read_errno = EIO;
  device->Read(reading);
  device->Deactivate();
  EXPECT_EQ(testing::AllocationCount(), before);
}

TEST_F(ComediDaqTest, MissingDeviceNamesItAndComedisReason) {
  // The real comedilib on a device node that does not exist.
  DaqConfig config = FakeConfig();
  config.comedi.device = "/dev/comedi7_does_not_exist";
  ComediDaq device;
  try {
    device.Configure(config);
    FAIL() << "configured without a device";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kUnavailable);
    EXPECT_THAT(e.what(), AllOf(HasSubstr("/dev/comedi7_does_not_exist"),
                                HasSubstr("comedi_open failed"), HasSubstr("No such file")));
  }
  EXPECT_EQ(device.state(), DaqState::kUnconfigured);
}

TEST_F(ComediDaqTest, RangeOrChannelTheCardLacksIsAConfigErrorAndClosesTheDevice) {
  {
    DaqConfig config = FakeConfig();
    config.channels.joints[2].adc_min_v = -12.0;  // no AI range covers ±12 V
    config.channels.joints[2].adc_max_v = 12.0;
    ComediDaq device(FakeApi());
    try {
      device.Configure(config);
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kConfig);
      EXPECT_THAT(e.what(), AllOf(HasSubstr("robot 2 joint 1"), HasSubstr("[-12, 12] V"),
                                  HasSubstr("channel 0")));
    }
  }
  {
    DaqConfig config = FakeConfig();
    config.channels.joints[3].ao_channel = 4;  // the fake card has AO 0…3
    ComediDaq device(FakeApi());
    EXPECT_THROW(device.Configure(config), Error);
  }
  EXPECT_EQ(card.opens, 2);
  EXPECT_EQ(card.closes, 2) << "a failed configure must close the device";
}

}  // namespace
}  // namespace fhc::daq
