// Which DAQ channel carries which joint, and how volts on the card relate to the counts and
// motor voltages the rest of fhc works in.
//
// The rig has two 2R SCARA robots (paper §5): four joints, each with one potentiometer read
// by an analog input (AI) and one DC motor driven through a power amplifier from an analog
// output (AO). Joint index k = 2·(robot − 1) + (joint − 1), so k = 0, 1 are robot 1's
// shoulder and elbow and k = 2, 3 robot 2's (JointIndex below).
//
// Count convention (shared by every backend, the sim included): an ADC of b bits over the
// input range [v_min, v_max] reports the offset-binary code
//     c = round((v − v_min) / (v_max − v_min) · (2^b − 1)),   clamped to [0, 2^b − 1],
// i.e. code 0 is v_min and code 2^b − 1 is v_max (comedilib's comedi_to_phys convention,
// LSB = (v_max − v_min) / (2^b − 1)). A potentiometer wired so that its voltage falls as the
// joint angle rises has sensor_polarity = −1, and the code is mirrored, c' = 2^b − 1 − c, so
// counts always rise with the joint angle and calibration (counts → rad, lib/model) never
// needs to know about wiring.
//
// Output convention: DaqCommand holds the voltage wanted at each motor (V). The amplifier
// multiplies the AO voltage by amplifier_gain (motor V per AO V), and a motor wired the other
// way round has motor_polarity = −1, so the AO voltage is
//     v_ao = saturate(motor_polarity · v_motor / amplifier_gain, ao_min, ao_max).
#pragma once

#include <array>
#include <cstdint>

namespace fhc::daq {

inline constexpr int kNumRobots = 2;
inline constexpr int kJointsPerRobot = 2;
inline constexpr int kNumJoints = kNumRobots * kJointsPerRobot;

/// Joint index k ∈ [0, 4) of robot r ∈ {1, 2}, joint j ∈ {1, 2}.
constexpr int JointIndex(int robot, int joint) noexcept {
  return kJointsPerRobot * (robot - 1) + (joint - 1);
}

/// The wiring and scaling of one joint: its potentiometer input and its motor output.
struct JointChannels {
  // Potentiometer → AI.
  int ai_channel = 0;
  double adc_min_v = -10.0;  ///< ADC input range, lower end [V]
  double adc_max_v = 10.0;   ///< ADC input range, upper end [V]
  int adc_bits = 14;         ///< resolution of the reported counts (DAQ-2501: 14 bit)
  int sensor_polarity = 1;   ///< +1, or −1 to mirror the code (see file comment)
  // AO → amplifier → motor.
  int ao_channel = 0;
  double ao_min_v = -10.0;      ///< AO range, lower end [V]; must include 0 V
  double ao_max_v = 10.0;       ///< AO range, upper end [V]; must include 0 V
  double amplifier_gain = 1.0;  ///< motor volts per AO volt (> 0)
  int motor_polarity = 1;       ///< +1, or −1 for a motor wired in reverse
};

struct DaqChannelMap {
  std::array<JointChannels, kNumJoints> joints;
};

/// AI k and AO k for joint k, ±10 V, 14 bit, unity amplifier, both polarities +1.
DaqChannelMap DefaultChannelMap();

/// Throws fhc::Error(kConfig) naming the joint ("robot 2 joint 1"), the field and the bad
/// value: negative or duplicate AI/AO channels, channels ≥ max_ai_channels/max_ao_channels
/// (the card's channel count), non-finite or empty ranges, an AO range that excludes 0 V
/// (0 V is the safe state every backend must be able to write exactly), adc_bits outside
/// [1, 24], polarities other than ±1, and amplifier gains that are not finite and > 0.
void ValidateChannelMap(const DaqChannelMap& map, int max_ai_channels = 64,
                        int max_ao_channels = 64);

/// "robot R joint J" for joint index k, for messages.
const char* JointName(int k) noexcept;

/// Largest code of the joint's ADC, 2^b − 1.
constexpr std::int32_t MaxCount(const JointChannels& joint) noexcept {
  return static_cast<std::int32_t>((std::uint32_t{1} << joint.adc_bits) - 1u);
}

/// Volts at the AI pin → counts (file comment), polarity applied. NaN maps to the lower rail
/// of the unmirrored code, so a dead channel looks like a rail to the safety supervisor.
std::int32_t AiVoltsToCounts(double volts, const JointChannels& joint) noexcept;

/// Inverse of AiVoltsToCounts at the code centres (polarity undone): the AI voltage [V].
double CountsToAiVolts(std::int32_t counts, const JointChannels& joint) noexcept;

/// Result of mapping one motor voltage to the AO.
struct AoVolts {
  double volts;  ///< voltage to write on the AO channel [V]
  bool clamped;  ///< the request lay outside [ao_min_v, ao_max_v] and was saturated
};

/// Motor voltage [V] → AO voltage [V] (file comment). Requires a finite input.
AoVolts MotorVoltsToAo(double motor_volts, const JointChannels& joint) noexcept;

}  // namespace fhc::daq
