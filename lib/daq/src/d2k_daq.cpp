#include "fhc/daq/d2k_daq.h"

#include <dlfcn.h>
#include <time.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>

#include "fhc/core/status.h"

namespace fhc::daq {
namespace {

// D2kDask.h data types (Linux build of D2K-DASK: no __stdcall).
using I16 = short;
using U16 = unsigned short;
using F64 = double;

// D2kDask.h constants used here.
constexpr U16 kDaBiPolar = 0x1;          // DAQ2K_DA_BiPolar
constexpr U16 kDaUniPolar = 0x0;         // DAQ2K_DA_UniPolar
constexpr U16 kDaIntRef = 0x0;           // DAQ2K_DA_Int_REF
constexpr U16 kDaExtRef = 0x1;           // DAQ2K_DA_Ext_REF
constexpr double kDaIntRefVolts = 10.0;  // the DAQ-250x internal D/A reference

// The vendor functions this backend resolves with dlsym, in D2kDask.h's signatures.
struct D2kApi {
  I16 (*register_card)(U16 card_type, U16 card_num);
  I16 (*release_card)(U16 card);
  I16 (*ai_ch_config)(U16 card, U16 channel, U16 ad_range_ref_gnd);
  I16 (*ai_read_channel)(U16 card, U16 channel, U16* value);
  I16 (*ai_volt_scale)(U16 card, U16 ad_range, I16 reading, F64* voltage);
  I16 (*ao_ch_config)(U16 card, U16 channel, U16 polarity, U16 int_or_ext_ref, F64 ref_volts);
  I16 (*ao_vwrite_channel)(U16 card, U16 channel, F64 voltage);
};

const char* CardTypeName(U16 type) {
  static constexpr const char* kNames[] = {"?",        "DAQ-2010", "DAQ-2205", "DAQ-2206",
                                           "DAQ-2005", "DAQ-2204", "DAQ-2006", "DAQ-2501",
                                           "DAQ-2502", "DAQ-2208", "DAQ-2213", "DAQ-2214"};
  return (type >= 1 && type <= 11) ? kNames[type] : "unknown card type";
}

std::string D2kErrorText(int code) {
  return "D2K error " + std::to_string(code) + " (" + std::string(D2kErrorName(code)) + ")";
}

std::string Volts(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

template <typename Fn>
void Resolve(void* handle, const std::string& library, const char* name, Fn& fn) {
  dlerror();
  void* symbol = dlsym(handle, name);
  if (symbol == nullptr) {
    const char* why = dlerror();
    throw Error(ExitCode::kUnavailable,
                "d2k DAQ: '" + library + "' has no symbol " + name +
                    " (not an ADLINK D2K-DASK library?): " + (why ? why : "symbol is null"));
  }
  // POSIX guarantees dlsym results convert to function pointers; memcpy keeps -Wpedantic quiet.
  static_assert(sizeof(fn) == sizeof(symbol));
  std::memcpy(&fn, &symbol, sizeof(fn));
}

std::int64_t MonotonicNs() noexcept {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

}  // namespace

std::string_view D2kErrorName(int code) noexcept {
  // D2kDask.h error numbers −1 … −49 and the driver-API errors −201 … −215.
  static constexpr const char* kGeneral[] = {"NoError",
                                             "ErrorUnknownCardType",
                                             "ErrorInvalidCardNumber",
                                             "ErrorTooManyCardRegistered",
                                             "ErrorCardNotRegistered",
                                             "ErrorFuncNotSupport",
                                             "ErrorInvalidIoChannel",
                                             "ErrorInvalidAdRange",
                                             "ErrorContIoNotAllowed",
                                             "ErrorDiffRangeNotSupport",
                                             "ErrorLastChannelNotZero",
                                             "ErrorChannelNotDescending",
                                             "ErrorChannelNotAscending",
                                             "ErrorOpenDriverFailed",
                                             "ErrorOpenEventFailed",
                                             "ErrorTransferCountTooLarge",
                                             "ErrorNotDoubleBufferMode",
                                             "ErrorInvalidSampleRate",
                                             "ErrorInvalidCounterMode",
                                             "ErrorInvalidCounter",
                                             "ErrorInvalidCounterState",
                                             "ErrorInvalidBinBcdParam",
                                             "ErrorBadCardType",
                                             "ErrorInvalidDaRefVoltage",
                                             "ErrorAdTimeOut",
                                             "ErrorNoAsyncAI",
                                             "ErrorNoAsyncAO",
                                             "ErrorNoAsyncDI",
                                             "ErrorNoAsyncDO",
                                             "ErrorNotInputPort",
                                             "ErrorNotOutputPort",
                                             "ErrorInvalidDioPort",
                                             "ErrorInvalidDioLine",
                                             "ErrorContIoActive",
                                             "ErrorDblBufModeNotAllowed",
                                             "ErrorConfigFailed",
                                             "ErrorInvalidPortDirection",
                                             "ErrorBeginThreadError",
                                             "ErrorInvalidPortWidth",
                                             "ErrorInvalidCtrSource",
                                             "ErrorOpenFile",
                                             "ErrorAllocateMemory",
                                             "ErrorDaVoltageOutOfRange",
                                             "ErrorInvalidSyncMode",
                                             "ErrorInvalidBufferID",
                                             "ErrorInvalidCNTInterval",
                                             "ErrorReTrigModeNotAllowed",
                                             "ErrorResetBufferNotAllowed",
                                             "ErrorAnaTriggerLevel",
                                             "ErrorDAQEvent"};
  static constexpr const char* kDriver[] = {
      "ErrorConfigIoctl",      "ErrorAsyncSetIoctl",  "ErrorDBSetIoctl",
      "ErrorDBHalfReadyIoctl", "ErrorContOPIoctl",    "ErrorContStatusIoctl",
      "ErrorPIOIoctl",         "ErrorDIntSetIoctl",   "ErrorWaitEvtIoctl",
      "ErrorOpenEvtIoctl",     "ErrorCOSIntSetIoctl", "ErrorMemMapIoctl",
      "ErrorMemUMapSetIoctl",  "ErrorCTRIoctl",       "ErrorGetResIoctl"};
  if (code <= 0 && code >= -49) return kGeneral[-code];
  if (code <= -201 && code >= -215) return kDriver[-201 - code];
  return "unknown error";
}

int D2kAdRangeCode(double min_v, double max_v) noexcept {
  // D2kDask.h "AD Range": AD_B_x_V is ±x V, AD_U_x_V is 0…x V.
  struct Entry {
    int code;
    bool bipolar;
    double volts;
  };
  static constexpr Entry kRanges[] = {
      {1, true, 10.0},   {2, true, 5.0},     {3, true, 2.5},    {4, true, 1.25},
      {5, true, 0.625},  {6, true, 0.3125},  {7, true, 0.5},    {8, true, 0.05},
      {9, true, 0.005},  {10, true, 1.0},    {11, true, 0.1},   {12, true, 0.01},
      {13, true, 0.001}, {14, false, 20.0},  {15, false, 10.0}, {16, false, 5.0},
      {17, false, 2.5},  {18, false, 1.25},  {19, false, 1.0},  {20, false, 0.1},
      {21, false, 0.01}, {22, false, 0.001}, {23, true, 2.0},   {24, true, 0.25},
      {25, true, 0.2},   {26, false, 4.0},   {27, false, 2.0},  {28, false, 0.5},
      {29, false, 0.4}};
  // Config values are decimal literals; 1e-9 relative absorbs their binary rounding only.
  const auto same = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::abs(b); };
  for (const Entry& entry : kRanges) {
    const double lo = entry.bipolar ? -entry.volts : 0.0;
    if (same(max_v, entry.volts) && (entry.bipolar ? same(min_v, lo) : min_v == 0.0)) {
      return entry.code;
    }
  }
  return -1;
}

struct D2kDaq::Impl {
  void* handle = nullptr;
  D2kApi api{};
  std::string library;
  U16 card = 0;
  bool registered = false;
  std::array<U16, kNumJoints> ai_channel{};
  std::array<U16, kNumJoints> ad_range{};
  std::array<U16, kNumJoints> ao_channel{};
  std::array<JointChannels, kNumJoints> joints{};

  ~Impl() { Close(); }
  void Close() noexcept {
    if (registered) api.release_card(card);
    registered = false;
    if (handle != nullptr) dlclose(handle);
    handle = nullptr;
  }
};

D2kDaq::D2kDaq() = default;

D2kDaq::~D2kDaq() { Shutdown(); }

namespace {

// Joint k's AD range code; its AO range must be ±ref or 0…ref.
U16 AdRange(int k, const JointChannels& joint) {
  const int code = D2kAdRangeCode(joint.adc_min_v, joint.adc_max_v);
  if (code < 0) {
    throw Error(ExitCode::kConfig, std::string("d2k DAQ: ") + JointName(k) + ": adc range [" +
                                       Volts(joint.adc_min_v) + ", " + Volts(joint.adc_max_v) +
                                       "] V is not a D2K-DASK AD range (e.g. ±10, ±5, "
                                       "±2.5, ±1.25, 0…10, 0…5 V)");
  }
  const bool bipolar = joint.ao_min_v == -joint.ao_max_v;
  if (!bipolar && joint.ao_min_v != 0.0) {
    throw Error(ExitCode::kConfig, std::string("d2k DAQ: ") + JointName(k) + ": ao range [" +
                                       Volts(joint.ao_min_v) + ", " + Volts(joint.ao_max_v) +
                                       "] V must be ±ref (bipolar) or 0…ref (unipolar)");
  }
  return static_cast<U16>(code);
}

void* OpenLibrary(const std::string& library) {
  dlerror();
  void* handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw Error(ExitCode::kUnavailable,
                "d2k DAQ: cannot load the ADLINK D2K-DASK library '" + library +
                    "' (install it or set the d2k library path): " + (why ? why : "?"));
  }
  return handle;
}

void ResolveApi(void* handle, const std::string& library, D2kApi* api) {
  Resolve(handle, library, "D2K_Register_Card", api->register_card);
  Resolve(handle, library, "D2K_Release_Card", api->release_card);
  Resolve(handle, library, "D2K_AI_CH_Config", api->ai_ch_config);
  Resolve(handle, library, "D2K_AI_ReadChannel", api->ai_read_channel);
  Resolve(handle, library, "D2K_AI_VoltScale", api->ai_volt_scale);
  Resolve(handle, library, "D2K_AO_CH_Config", api->ao_ch_config);
  Resolve(handle, library, "D2K_AO_VWriteChannel", api->ao_vwrite_channel);
}

U16 RegisterCard(const D2kApi& api, const D2kOptions& options) {
  const I16 card = api.register_card(options.card_type, options.card_number);
  if (card < 0) {
    throw Error(ExitCode::kUnavailable,
                "d2k DAQ: D2K_Register_Card(card type " + std::to_string(options.card_type) +
                    " = " + CardTypeName(options.card_type) + ", card number " +
                    std::to_string(options.card_number) + ") failed with " + D2kErrorText(card) +
                    "; is the card installed and its driver loaded?");
  }
  return static_cast<U16>(card);
}

// A rejected channel or range is the config's fault; anything else is the driver's.
[[noreturn]] void ThrowChannelError(int k, const char* call, int channel, I16 err) {
  const bool config_fault = err == -6 || err == -7 || err == -23;
  throw Error(config_fault ? ExitCode::kConfig : ExitCode::kUnavailable,
              std::string("d2k DAQ: ") + call + " for " + JointName(k) + " (channel " +
                  std::to_string(channel) + ") failed with " + D2kErrorText(err));
}

// Joint k's AI channel (range and reference) and AO channel (polarity and reference).
void ConfigureJoint(const D2kApi& api, U16 card, int k, const JointChannels& joint, U16 ai_channel,
                    U16 ad_range, U16 ao_channel, D2kOptions::AiReference ai_reference) {
  const U16 ref_gnd = static_cast<U16>(ad_range | static_cast<U16>(ai_reference));
  if (const I16 err = api.ai_ch_config(card, ai_channel, ref_gnd); err < 0) {
    ThrowChannelError(k, "D2K_AI_CH_Config", joint.ai_channel, err);
  }
  // The card outputs ±ref or 0…ref; 10 V is the internal reference, any other span needs
  // that voltage wired to the card's external D/A reference input.
  const double ref = joint.ao_max_v;
  const U16 polarity = joint.ao_min_v < 0.0 ? kDaBiPolar : kDaUniPolar;
  const U16 source = ref == kDaIntRefVolts ? kDaIntRef : kDaExtRef;
  if (const I16 err = api.ao_ch_config(card, ao_channel, polarity, source, ref); err < 0) {
    ThrowChannelError(k, "D2K_AO_CH_Config", joint.ao_channel, err);
  }
}

}  // namespace

void D2kDaq::OnConfigure(const DaqConfig& config) {
  const D2kOptions& options = config.d2k;
  if (options.ai_channels < 1 || options.ao_channels < 1) {
    throw Error(ExitCode::kConfig, "d2k DAQ: ai_channels and ao_channels must be >= 1 (got " +
                                       std::to_string(options.ai_channels) + ", " +
                                       std::to_string(options.ao_channels) + ")");
  }
  ValidateChannelMap(config.channels, options.ai_channels, options.ao_channels);

  // Everything opened below is released by Impl's destructor if a later step throws.
  auto impl = std::make_unique<Impl>();
  impl->library = options.library;
  impl->joints = config.channels.joints;
  for (int k = 0; k < kNumJoints; ++k) {
    const JointChannels& joint = config.channels.joints[k];
    impl->ad_range[k] = AdRange(k, joint);
    impl->ai_channel[k] = static_cast<U16>(joint.ai_channel);
    impl->ao_channel[k] = static_cast<U16>(joint.ao_channel);
  }

  impl->handle = OpenLibrary(options.library);
  ResolveApi(impl->handle, options.library, &impl->api);
  impl->card = RegisterCard(impl->api, options);
  impl->registered = true;

  for (int k = 0; k < kNumJoints; ++k) {
    ConfigureJoint(impl->api, impl->card, k, config.channels.joints[k], impl->ai_channel[k],
                   impl->ad_range[k], impl->ao_channel[k], options.ai_reference);
  }
  impl_ = std::move(impl);
}

DaqStatus D2kDaq::OnRead(DaqReading& reading, DaqFault& fault) noexcept {
  const Impl& impl = *impl_;
  reading.timestamp_ns = MonotonicNs();
  for (int k = 0; k < kNumJoints; ++k) {
    U16 raw = 0;
    if (const I16 err = impl.api.ai_read_channel(impl.card, impl.ai_channel[k], &raw); err < 0) {
      fault = {DaqStatus::kHardwareError, err, k, "D2K_AI_ReadChannel"};
      return DaqStatus::kHardwareError;
    }
    F64 volts = 0.0;
    // D2K_AI_VoltScale takes the code as I16 (ADLINK samples pass (I16)value); it knows the
    // card's native alignment, so fhc never has to.
    if (const I16 err =
            impl.api.ai_volt_scale(impl.card, impl.ad_range[k], static_cast<I16>(raw), &volts);
        err < 0) {
      fault = {DaqStatus::kHardwareError, err, k, "D2K_AI_VoltScale"};
      return DaqStatus::kHardwareError;
    }
    reading.counts[k] = AiVoltsToCounts(volts, impl.joints[k]);
  }
  return DaqStatus::kOk;
}

DaqStatus D2kDaq::OnWriteAo(const std::array<double, kNumJoints>& ao_volts,
                            DaqFault& fault) noexcept {
  const Impl& impl = *impl_;
  DaqStatus status = DaqStatus::kOk;
  for (int k = 0; k < kNumJoints; ++k) {
    const I16 err = impl.api.ao_vwrite_channel(impl.card, impl.ao_channel[k], ao_volts[k]);
    if (err < 0 && status == DaqStatus::kOk) {
      fault = {DaqStatus::kHardwareError, err, k, "D2K_AO_VWriteChannel"};
      status = DaqStatus::kHardwareError;
    }
  }
  return status;
}

void D2kDaq::OnRelease() noexcept { impl_.reset(); }

}  // namespace fhc::daq
