// The config schema of lib/daq: the DAQ channel map and the backend options. One Visit function per
// parameter struct, in the struct's namespace (the binder, lib/config/binder.h, finds it by
// argument-dependent lookup), so reading configs/*.yaml with validation, writing the resolved
// config into session.yaml and generating the annotated shipped files all come from one field list.
// Every number is SI; a file may write it in any unit that converts ("3 mm", "55 deg").
// Every key is optional: the C++ defaults are the single source of truth. Only the field
// attributes are needed here (fhc/config/field.h: no YAML, no Eigen dependency).
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include "fhc/config/field.h"
#include "fhc/daq/channel_map.h"
#include "fhc/daq/daq_device.h"

namespace fhc::daq {

constexpr auto EnumNames(D2kOptions::AiReference) {
  using R = D2kOptions::AiReference;
  return std::array{std::pair{std::string_view("rse"), R::kRse},
                    std::pair{std::string_view("diff"), R::kDiff},
                    std::pair{std::string_view("nrse"), R::kNrse}};
}
constexpr auto EnumNames(ComediOptions::AiReference) {
  using R = ComediOptions::AiReference;
  return std::array{std::pair{std::string_view("ground"), R::kGround},
                    std::pair{std::string_view("common"), R::kCommon},
                    std::pair{std::string_view("diff"), R::kDiff},
                    std::pair{std::string_view("other"), R::kOther}};
}

template <class V>
void Visit(V& v, JointChannels& c) {
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("ai_channel", c.ai_channel, Range(0, 255), kOptional,
          "analog input of the potentiometer");
  v.Field("adc_min_v", c.adc_min_v, Unit("V"), Range(-100, 100), kOptional, "ADC range, lower end");
  v.Field("adc_max_v", c.adc_max_v, Unit("V"), Range(-100, 100), kOptional, "ADC range, upper end");
  v.Field("adc_bits", c.adc_bits, Range(1, 24), kOptional, "resolution of the counts");
  v.Field("sensor_polarity", c.sensor_polarity, Range(-1, 1), kOptional,
          "+1, or -1 when the voltage falls as the angle rises");
  v.Field("ao_channel", c.ao_channel, Range(0, 255), kOptional, "analog output to the amplifier");
  v.Field("ao_min_v", c.ao_min_v, Unit("V"), Range(-100, 0), kOptional, "AO range, lower end");
  v.Field("ao_max_v", c.ao_max_v, Unit("V"), Range(0, 100), kOptional, "AO range, upper end");
  v.Field("amplifier_gain", c.amplifier_gain, Unit("1"), Range(1e-3, 1e3), kOptional,
          "motor volts per AO volt");
  v.Field("motor_polarity", c.motor_polarity, Range(-1, 1), kOptional,
          "+1, or -1 for a motor wired in reverse");
}

template <class V>
void Visit(V& v, D2kOptions& o) {
  using config::kOptional;
  using config::Range;
  v.Field("library", o.library, kOptional, "dlopen() name or path of the D2K-DASK library");
  v.Field("card_type", o.card_type, kOptional, "D2K card type code (7 = DAQ_2501)");
  v.Field("card_number", o.card_number, kOptional, "card_num for D2K_Register_Card");
  v.Field("ai_reference", o.ai_reference, kOptional, "AI ground reference");
  v.Field("ai_channels", o.ai_channels, Range(1, 256), kOptional, "AI channels on the card");
  v.Field("ao_channels", o.ao_channels, Range(1, 256), kOptional, "AO channels on the card");
}

template <class V>
void Visit(V& v, ComediOptions& o) {
  using config::kOptional;
  using config::Range;
  v.Field("device", o.device, kOptional, "comedi device file");
  v.Field("ai_subdevice", o.ai_subdevice, Range(-1, 255), kOptional,
          "-1: the card's first analog-input subdevice");
  v.Field("ao_subdevice", o.ao_subdevice, Range(-1, 255), kOptional,
          "-1: the card's first analog-output subdevice");
  v.Field("ai_reference", o.ai_reference, kOptional, "AI ground reference");
}

/// The channel map as robot1.joint1 … robot2.joint2 (joint index k = 2·(r − 1) + (j − 1)).
struct ChannelMapView {
  DaqChannelMap& map;
};
template <class V>
void Visit(V& v, ChannelMapView& m) {
  static constexpr const char* kNames[kNumJoints] = {"robot1_joint1", "robot1_joint2",
                                                     "robot2_joint1", "robot2_joint2"};
  for (int k = 0; k < kNumJoints; ++k) {
    v.Section(kNames[k], m.map.joints[static_cast<std::size_t>(k)], config::kOptional,
              JointName(k));
  }
}

template <class V>
void Visit(V& v, DaqConfig& c) {
  ChannelMapView channels{c.channels};
  v.Section("channels", channels, config::kOptional,
            "which AI/AO carries which joint, ranges and amplifier gains");
  v.Section("d2k", c.d2k, config::kOptional, "ADLINK D2K-DASK backend options");
  v.Section("comedi", c.comedi, config::kOptional, "comedilib backend options");
}

}  // namespace fhc::daq
