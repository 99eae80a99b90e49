#include "fhc/daq/channel_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "fhc/core/status.h"

namespace fhc::daq {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(ChannelMap, JointIndexOrdersRobotThenJoint) {
  EXPECT_EQ(JointIndex(1, 1), 0);
  EXPECT_EQ(JointIndex(1, 2), 1);
  EXPECT_EQ(JointIndex(2, 1), 2);
  EXPECT_EQ(JointIndex(2, 2), 3);
  EXPECT_STREQ(JointName(JointIndex(2, 1)), "robot 2 joint 1");
}

TEST(ChannelMap, DefaultMapIsValid) { EXPECT_NO_THROW(ValidateChannelMap(DefaultChannelMap())); }

struct BadMapCase {
  const char* what;
  std::function<void(DaqChannelMap&)> mutate;
  std::vector<std::string> message_parts;
};

TEST(ChannelMap, RejectsBadMapsNamingJointFieldAndValue) {
  const std::vector<BadMapCase> cases = {
      {"duplicate AI",
       [](DaqChannelMap& m) { m.joints[2].ai_channel = 0; },
       {"robot 2 joint 1", "ai_channel = 0", "already used by robot 1 joint 1"}},
      {"duplicate AO",
       [](DaqChannelMap& m) { m.joints[3].ao_channel = 1; },
       {"robot 2 joint 2", "ao_channel = 1", "robot 1 joint 2"}},
      {"negative AI",
       [](DaqChannelMap& m) { m.joints[0].ai_channel = -1; },
       {"robot 1 joint 1", "ai_channel = -1"}},
      {"AI beyond the card",
       [](DaqChannelMap& m) { m.joints[1].ai_channel = 64; },
       {"ai_channel = 64", "[0, 63]"}},
      {"AO beyond the card",
       [](DaqChannelMap& m) { m.joints[1].ao_channel = 99; },
       {"ao_channel = 99"}},
      {"empty ADC range",
       [](DaqChannelMap& m) { m.joints[2].adc_min_v = 10.0; },
       {"robot 2 joint 1", "adc range", "[10, 10] V"}},
      {"NaN ADC range",
       [](DaqChannelMap& m) { m.joints[2].adc_max_v = std::numeric_limits<double>::quiet_NaN(); },
       {"adc range", "finite"}},
      {"zero bits", [](DaqChannelMap& m) { m.joints[0].adc_bits = 0; }, {"adc_bits = 0"}},
      {"too many bits", [](DaqChannelMap& m) { m.joints[0].adc_bits = 25; }, {"adc_bits = 25"}},
      {"sensor polarity 0",
       [](DaqChannelMap& m) { m.joints[1].sensor_polarity = 0; },
       {"sensor_polarity = 0", "+1 or -1"}},
      {"AO range without 0 V",
       [](DaqChannelMap& m) { m.joints[3].ao_min_v = 1.0; },
       {"robot 2 joint 2", "ao range", "[1, 10] V", "0 V"}},
      {"reversed AO range",
       [](DaqChannelMap& m) {
         m.joints[3].ao_min_v = 5.0;
         m.joints[3].ao_max_v = -5.0;
       },
       {"ao range", "min < max"}},
      {"zero amplifier gain",
       [](DaqChannelMap& m) { m.joints[0].amplifier_gain = 0.0; },
       {"amplifier_gain = 0"}},
      {"negative amplifier gain",
       [](DaqChannelMap& m) { m.joints[0].amplifier_gain = -2.0; },
       {"amplifier_gain = -2", "motor_polarity"}},
      {"infinite amplifier gain",
       [](DaqChannelMap& m) {
         m.joints[0].amplifier_gain = std::numeric_limits<double>::infinity();
       },
       {"amplifier_gain = inf"}},
      {"motor polarity 2",
       [](DaqChannelMap& m) { m.joints[2].motor_polarity = 2; },
       {"motor_polarity = 2"}},
  };
  for (const BadMapCase& c : cases) {
    SCOPED_TRACE(c.what);
    DaqChannelMap map = DefaultChannelMap();
    c.mutate(map);
    try {
      ValidateChannelMap(map);
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kConfig);
      for (const std::string& part : c.message_parts) EXPECT_THAT(e.what(), HasSubstr(part));
    }
  }
}

TEST(ChannelMap, CardChannelCountBoundsTheChannels) {
  DaqChannelMap map = DefaultChannelMap();
  map.joints[3].ao_channel = 4;
  map.joints[0].ao_channel = 3;  // keep AO unique: 3, 1, 2, 4
  EXPECT_NO_THROW(ValidateChannelMap(map, 8, 5));
  try {
    ValidateChannelMap(map, 8, 4);  // a DAQ-2501 has AO 0…3
    ADD_FAILURE() << "accepted AO 4 on a 4-output card";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("robot 2 joint 2"), HasSubstr("ao_channel = 4"),
                                HasSubstr("[0, 3]")));
  }
}

JointChannels Joint(double lo, double hi, int bits, int polarity) {
  JointChannels joint;
  joint.adc_min_v = lo;
  joint.adc_max_v = hi;
  joint.adc_bits = bits;
  joint.sensor_polarity = polarity;
  return joint;
}

TEST(ChannelMap, RangeEndsAreTheRailCodes) {
  const JointChannels joint = Joint(-10.0, 10.0, 14, 1);
  EXPECT_EQ(MaxCount(joint), 16383);
  EXPECT_EQ(AiVoltsToCounts(-10.0, joint), 0);
  EXPECT_EQ(AiVoltsToCounts(10.0, joint), 16383);
  // Beyond the range the ADC saturates at its rails.
  EXPECT_EQ(AiVoltsToCounts(-25.0, joint), 0);
  EXPECT_EQ(AiVoltsToCounts(25.0, joint), 16383);
  // A dead channel (NaN) reads as the lower rail, mirrored with the polarity.
  EXPECT_EQ(AiVoltsToCounts(std::numeric_limits<double>::quiet_NaN(), joint), 0);
  EXPECT_EQ(AiVoltsToCounts(std::numeric_limits<double>::quiet_NaN(), Joint(-10, 10, 14, -1)),
            16383);
}

TEST(ChannelMap, EveryCodeRoundTripsThroughItsVoltage) {
  // Exhaustive over all 2^14 codes of both polarities and two ranges: counts → V → counts is
  // the identity, so no code is unreachable or doubled.
  for (const JointChannels& joint :
       {Joint(-10, 10, 14, 1), Joint(-10, 10, 14, -1), Joint(0, 5, 14, 1), Joint(0, 5, 14, -1)}) {
    for (std::int32_t c = 0; c <= MaxCount(joint); ++c) {
      ASSERT_EQ(AiVoltsToCounts(CountsToAiVolts(c, joint), joint), c) << c;
    }
  }
}

TEST(ChannelMap, QuantisationErrorIsAtMostHalfAnLsb) {
  const JointChannels joint = Joint(-5.0, 5.0, 12, 1);
  const double lsb = 10.0 / 4095.0;
  std::int32_t previous = -1;
  for (int i = 0; i <= 100000; ++i) {
    const double v = -5.0 + 10.0 * i / 100000.0;
    const std::int32_t c = AiVoltsToCounts(v, joint);
    // Rounding to the nearest code: |error| ≤ LSB/2, plus 1e-12 V for the double arithmetic.
    ASSERT_LE(std::abs(CountsToAiVolts(c, joint) - v), 0.5 * lsb + 1e-12) << v;
    ASSERT_GE(c, previous) << "counts must not fall as the voltage rises";
    previous = c;
  }
}

TEST(ChannelMap, ReversePolarityMirrorsTheCode) {
  const JointChannels normal = Joint(-10, 10, 14, 1);
  const JointChannels mirrored = Joint(-10, 10, 14, -1);
  for (int i = 0; i <= 1000; ++i) {
    const double v = -11.0 + 22.0 * i / 1000.0;
    ASSERT_EQ(AiVoltsToCounts(v, normal) + AiVoltsToCounts(v, mirrored), 16383) << v;
  }
}

TEST(ChannelMap, MotorVoltsMapThroughGainPolarityAndAoRange) {
  JointChannels joint;
  joint.amplifier_gain = 4.0;  // 4 motor V per AO V
  joint.motor_polarity = -1;
  joint.ao_min_v = -10.0;
  joint.ao_max_v = 10.0;
  // Powers of two keep these exact in binary floating point.
  EXPECT_EQ(MotorVoltsToAo(6.0, joint).volts, -1.5);
  EXPECT_FALSE(MotorVoltsToAo(6.0, joint).clamped);
  EXPECT_EQ(MotorVoltsToAo(-24.0, joint).volts, 6.0);
  // 48 V at the motor would need −12 V at the AO: saturated at the AO range end.
  const AoVolts saturated = MotorVoltsToAo(48.0, joint);
  EXPECT_EQ(saturated.volts, -10.0);
  EXPECT_TRUE(saturated.clamped);
  EXPECT_EQ(MotorVoltsToAo(40.0, joint).volts, -10.0);
  EXPECT_FALSE(MotorVoltsToAo(40.0, joint).clamped) << "exactly at the range end is not clamped";
}

}  // namespace
}  // namespace fhc::daq
