// Fake ADLINK D2K-DASK library for the d2k backend tests (see fake_d2k.h). Signatures are
// those of ADLINK's D2kDask.h without __stdcall (the Linux build).
#include "fake_d2k.h"

#include <cmath>
#include <limits>

namespace {

using I16 = short;
using U16 = unsigned short;
using F64 = double;

constexpr I16 kNoError = 0;
constexpr I16 kErrorCardNotRegistered = -4;
constexpr I16 kErrorInvalidIoChannel = -6;
constexpr I16 kErrorInvalidAdRange = -7;
constexpr I16 kErrorDaVoltageOutOfRange = -42;
constexpr int kChannels = 16;
constexpr int kMaxCalls = 8192;

struct Range {
  bool bipolar;
  double volts;
};

struct State {
  I16 register_result = 3;  // not 0, so a backend mixing card number and card id is caught
  int registered = 0;
  I16 card = -1;
  double ai_volts[kChannels] = {};
  int ai_range_ref[kChannels] = {};  // 0 = not configured
  I16 ai_config_failure[kChannels] = {};
  I16 next_read_failure = 0;
  bool ao_configured[kChannels] = {};
  bool ao_bipolar[kChannels] = {};
  double ao_ref[kChannels] = {};
  I16 ao_failure[kChannels] = {};
  double ao_volts[kChannels] = {};
  int ao_writes[kChannels] = {};
  FakeD2kCall calls[kMaxCalls] = {};
  int call_count = 0;
};

State state;

void Record(int op, int card, int channel, int arg1 = 0, int arg2 = 0, double value = 0.0) {
  if (state.call_count < kMaxCalls) {
    state.calls[state.call_count++] = {op, card, channel, arg1, arg2, value};
  }
}

bool RangeOf(U16 ad_range, Range* range) {
  switch (ad_range) {
    case 1:
      *range = {true, 10.0};
      return true;  // AD_B_10_V
    case 2:
      *range = {true, 5.0};
      return true;  // AD_B_5_V
    case 15:
      *range = {false, 10.0};
      return true;  // AD_U_10_V
    case 16:
      *range = {false, 5.0};
      return true;  // AD_U_5_V
    default:
      return false;
  }
}

bool CardOk(U16 card) { return state.registered > 0 && card == static_cast<U16>(state.card); }

}  // namespace

extern "C" {

__attribute__((visibility("default"))) I16 D2K_Register_Card(U16 card_type, U16 card_num) {
  Record(kFakeRegister, card_type, card_num);
  if (state.register_result >= 0) {
    state.card = state.register_result;
    ++state.registered;
  }
  return state.register_result;
}

__attribute__((visibility("default"))) I16 D2K_Release_Card(U16 card) {
  Record(kFakeRelease, card, 0);
  if (!CardOk(card)) return kErrorCardNotRegistered;
  --state.registered;
  return kNoError;
}

__attribute__((visibility("default"))) I16 D2K_AI_CH_Config(U16 card, U16 channel, U16 range_ref) {
  Record(kFakeAiChConfig, card, channel, range_ref);
  if (!CardOk(card)) return kErrorCardNotRegistered;
  if (channel >= kChannels) return kErrorInvalidIoChannel;
  if (state.ai_config_failure[channel] < 0) return state.ai_config_failure[channel];
  Range range{};
  if (!RangeOf(range_ref & 0xFF, &range)) return kErrorInvalidAdRange;
  state.ai_range_ref[channel] = range_ref;
  return kNoError;
}

__attribute__((visibility("default"))) I16 D2K_AI_ReadChannel(U16 card, U16 channel, U16* value) {
  Record(kFakeAiRead, card, channel);
  if (!CardOk(card)) return kErrorCardNotRegistered;
  if (state.next_read_failure < 0) {
    const I16 code = state.next_read_failure;
    state.next_read_failure = 0;
    return code;
  }
  if (channel >= kChannels || state.ai_range_ref[channel] == 0) return kErrorInvalidIoChannel;
  Range range{};
  RangeOf(state.ai_range_ref[channel] & 0xFF, &range);
  const double v = state.ai_volts[channel];
  if (range.bipolar) {
    const double x = std::fmax(-1.0, std::fmin(1.0, v / range.volts));
    *value = static_cast<U16>(static_cast<I16>(std::lround(x * 32767.0)));
  } else {
    const double x = std::fmax(0.0, std::fmin(1.0, v / range.volts));
    *value = static_cast<U16>(std::lround(x * 65535.0));
  }
  return kNoError;
}

__attribute__((visibility("default"))) I16 D2K_AI_VoltScale(U16 card, U16 ad_range, I16 reading,
                                                            F64* voltage) {
  Record(kFakeAiVoltScale, card, 0, ad_range);
  Range range{};
  if (!RangeOf(ad_range, &range)) return kErrorInvalidAdRange;
  *voltage = range.bipolar ? reading * range.volts / 32767.0
                           : static_cast<U16>(reading) * range.volts / 65535.0;
  return kNoError;
}

__attribute__((visibility("default"))) I16 D2K_AO_CH_Config(U16 card, U16 channel, U16 polarity,
                                                            U16 int_or_ext_ref, F64 ref_volts) {
  Record(kFakeAoChConfig, card, channel, polarity, int_or_ext_ref, ref_volts);
  if (!CardOk(card)) return kErrorCardNotRegistered;
  if (channel >= kChannels) return kErrorInvalidIoChannel;
  state.ao_configured[channel] = true;
  state.ao_bipolar[channel] = polarity == 1;
  state.ao_ref[channel] = ref_volts;
  return kNoError;
}

#ifndef FAKE_D2K_WITHOUT_AO_WRITE
__attribute__((visibility("default"))) I16 D2K_AO_VWriteChannel(U16 card, U16 channel,
                                                                F64 voltage) {
  Record(kFakeAoWrite, card, channel, 0, 0, voltage);
  if (!CardOk(card)) return kErrorCardNotRegistered;
  if (channel >= kChannels || !state.ao_configured[channel]) return kErrorInvalidIoChannel;
  if (state.ao_failure[channel] < 0) return state.ao_failure[channel];
  const double lo = state.ao_bipolar[channel] ? -state.ao_ref[channel] : 0.0;
  if (!(voltage >= lo && voltage <= state.ao_ref[channel])) return kErrorDaVoltageOutOfRange;
  state.ao_volts[channel] = voltage;
  ++state.ao_writes[channel];
  return kNoError;
}
#endif

__attribute__((visibility("default"))) void FakeD2k_Reset() {
  state = State{};
  for (double& v : state.ao_volts) v = std::numeric_limits<double>::quiet_NaN();
}
__attribute__((visibility("default"))) void FakeD2k_SetRegisterResult(short result) {
  state.register_result = result;
}
__attribute__((visibility("default"))) void FakeD2k_SetAiVolts(int channel, double volts) {
  state.ai_volts[channel] = volts;
}
__attribute__((visibility("default"))) void FakeD2k_FailNextAiRead(short code) {
  state.next_read_failure = code;
}
__attribute__((visibility("default"))) void FakeD2k_FailAoWrites(int channel, short code) {
  state.ao_failure[channel] = code;
}
__attribute__((visibility("default"))) void FakeD2k_FailAiChConfig(int channel, short code) {
  state.ai_config_failure[channel] = code;
}
__attribute__((visibility("default"))) int FakeD2k_CallCount() { return state.call_count; }
__attribute__((visibility("default"))) FakeD2kCall FakeD2k_Call(int index) {
  return state.calls[index];
}
__attribute__((visibility("default"))) int FakeD2k_RegisteredCards() { return state.registered; }
__attribute__((visibility("default"))) double FakeD2k_AoVolts(int channel) {
  return state.ao_volts[channel];
}
__attribute__((visibility("default"))) int FakeD2k_AoWriteCount(int channel) {
  return state.ao_writes[channel];
}

}  // extern "C"
