#include "fhc/daq/channel_map.h"

#include <cmath>
#include <sstream>
#include <string>

#include "fhc/core/math.h"
#include "fhc/core/status.h"

namespace fhc::daq {
namespace {

[[noreturn]] void Reject(int k, const char* field, const std::string& value,
                         const std::string& why) {
  std::ostringstream message;
  message << "DAQ channel map: " << JointName(k) << ": " << field << " = " << value << ": " << why;
  throw Error(ExitCode::kConfig, message.str());
}

std::string Str(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void CheckRange(int k, const char* min_field, double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    Reject(k, min_field, "[" + Str(lo) + ", " + Str(hi) + "] V",
           "the range must be finite with min < max");
  }
}

void CheckPolarity(int k, const char* field, int polarity) {
  if (polarity != 1 && polarity != -1) {
    Reject(k, field, std::to_string(polarity), "polarity must be +1 or -1");
  }
}

void CheckChannel(const DaqChannelMap& map, int k, const char* field, int JointChannels::*member,
                  int max_channels) {
  const int channel = map.joints[k].*member;
  if (channel < 0 || channel >= max_channels) {
    Reject(k, field, std::to_string(channel),
           "must lie in [0, " + std::to_string(max_channels - 1) + "] for this card");
  }
  for (int other = 0; other < k; ++other) {
    if (map.joints[other].*member == channel) {
      Reject(k, field, std::to_string(channel), std::string("already used by ") + JointName(other));
    }
  }
}

}  // namespace

DaqChannelMap DefaultChannelMap() {
  DaqChannelMap map;
  for (int k = 0; k < kNumJoints; ++k) {
    map.joints[k].ai_channel = k;
    map.joints[k].ao_channel = k;
  }
  return map;
}

const char* JointName(int k) noexcept {
  static constexpr const char* kNames[kNumJoints] = {"robot 1 joint 1", "robot 1 joint 2",
                                                     "robot 2 joint 1", "robot 2 joint 2"};
  return (k >= 0 && k < kNumJoints) ? kNames[k] : "unknown joint";
}

void ValidateChannelMap(const DaqChannelMap& map, int max_ai_channels, int max_ao_channels) {
  for (int k = 0; k < kNumJoints; ++k) {
    const JointChannels& joint = map.joints[k];
    CheckChannel(map, k, "ai_channel", &JointChannels::ai_channel, max_ai_channels);
    CheckChannel(map, k, "ao_channel", &JointChannels::ao_channel, max_ao_channels);
    CheckRange(k, "adc range", joint.adc_min_v, joint.adc_max_v);
    // 24 bits keeps 2^b − 1 and every code exactly representable in int32 and double.
    if (joint.adc_bits < 1 || joint.adc_bits > 24) {
      Reject(k, "adc_bits", std::to_string(joint.adc_bits), "must lie in [1, 24]");
    }
    CheckPolarity(k, "sensor_polarity", joint.sensor_polarity);
    CheckRange(k, "ao range", joint.ao_min_v, joint.ao_max_v);
    // Deactivate and every fault path write 0 V; a range without 0 V could not stop a motor.
    if (joint.ao_min_v > 0.0 || joint.ao_max_v < 0.0) {
      Reject(k, "ao range", "[" + Str(joint.ao_min_v) + ", " + Str(joint.ao_max_v) + "] V",
             "must include 0 V (the safe output)");
    }
    if (!std::isfinite(joint.amplifier_gain) || !(joint.amplifier_gain > 0.0)) {
      Reject(k, "amplifier_gain", Str(joint.amplifier_gain),
             "must be finite and > 0 (motor V per AO V; reverse wiring is motor_polarity)");
    }
    CheckPolarity(k, "motor_polarity", joint.motor_polarity);
  }
}

std::int32_t AiVoltsToCounts(double volts, const JointChannels& joint) noexcept {
  const std::int32_t max_count = MaxCount(joint);
  std::int32_t code = 0;
  if (!std::isnan(volts)) {
    const double span = joint.adc_max_v - joint.adc_min_v;
    const double scaled = (volts - joint.adc_min_v) / span * static_cast<double>(max_count);
    code = static_cast<std::int32_t>(
        std::lround(Saturate(scaled, 0.0, static_cast<double>(max_count))));
  }
  return joint.sensor_polarity < 0 ? max_count - code : code;
}

double CountsToAiVolts(std::int32_t counts, const JointChannels& joint) noexcept {
  const std::int32_t max_count = MaxCount(joint);
  const std::int32_t code = joint.sensor_polarity < 0 ? max_count - counts : counts;
  return joint.adc_min_v + (joint.adc_max_v - joint.adc_min_v) * static_cast<double>(code) /
                               static_cast<double>(max_count);
}

AoVolts MotorVoltsToAo(double motor_volts, const JointChannels& joint) noexcept {
  const double wanted =
      static_cast<double>(joint.motor_polarity) * motor_volts / joint.amplifier_gain;
  const double volts = Saturate(wanted, joint.ao_min_v, joint.ao_max_v);
  return {volts, volts != wanted};
}

}  // namespace fhc::daq
