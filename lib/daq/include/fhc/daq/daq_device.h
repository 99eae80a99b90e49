// The DAQ hardware object: one card (or the simulated rig) that reads the four joint
// potentiometers and drives the four motors (DESIGN §7).
//
// Lifecycle, after ros2_control's hardware components:
//
//   unconfigured ──Configure()──► configured ──Activate()──► active ──Read()/Write() per tick
//        ▲                          ▲    │                      │
//        └──────Shutdown()──────────┘    └◄──Deactivate()───────┤ (also from faulted)
//                                                               ▼
//                                          faulted (a failed read/write, or a NaN command)
//
// Configure may allocate, load libraries and open the device; it throws fhc::Error
// (kUnavailable: library or device missing; kConfig: bad channel map or options). Read and
// Write are the real-time side: noexcept, no allocation, no locks, no exceptions; they return
// a DaqStatus. Any failure on that side is fail-safe: the device writes 0 V on every output in
// the same call and latches kFaulted until Deactivate() + Activate(). Deactivate writes 0 V on
// every output, is noexcept, idempotent, and safe on any abort path. The destructor of every
// backend calls Shutdown() (deactivate, then release the hardware), so an exception that
// unwinds past an active device still leaves the motors at 0 V.
//
// DaqDevice owns the state machine and the motor-volts → AO-volts mapping once for every
// backend (non-virtual interface); backends implement the On… hooks.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "fhc/daq/channel_map.h"

namespace fhc::daq {

/// One sample of the four joint potentiometers.
struct DaqReading {
  /// When the sample was taken [ns]: CLOCK_MONOTONIC just before the first conversion on
  /// hardware; simulated time on the sim.
  std::int64_t timestamp_ns = 0;
  /// ADC codes per joint index (channel_map.h convention), polarity applied.
  std::array<std::int32_t, kNumJoints> counts{};
};

/// The voltage wanted at each motor [V], per joint index.
struct DaqCommand {
  std::array<double, kNumJoints> motor_volts{};
};

enum class DaqState : std::uint8_t { kUnconfigured, kConfigured, kActive, kFaulted };

enum class DaqStatus : std::uint8_t {
  kOk,
  kClamped,         ///< written; at least one output saturated at its AO range
  kNotActive,       ///< the device is not active: nothing was read or written
  kInvalidCommand,  ///< a non-finite motor voltage: 0 V written everywhere, device faulted
  kHardwareError,   ///< a driver call failed: 0 V written everywhere, device faulted
  kFaulted,         ///< an earlier failure is latched: Deactivate() then Activate()
};

std::string_view DaqStateName(DaqState state) noexcept;
std::string_view DaqStatusName(DaqStatus status) noexcept;

/// What went wrong on the real-time side, for the capture to log after the tick.
struct DaqFault {
  DaqStatus status = DaqStatus::kOk;
  int driver_code = 0;         ///< the driver's return value (D2K error number, comedi errno)
  int joint = -1;              ///< joint index involved, −1 if none
  const char* operation = "";  ///< static string naming the driver call ("D2K_AI_ReadChannel")
};

/// ADLINK D2K-DASK backend options (the paper's DAQ/PXI-2501 card family).
struct D2kOptions {
  std::string library = "libpci_dask2k.so";  ///< dlopen() name or path of the vendor library
  std::uint16_t card_type = 7;               ///< D2K card type code; 7 = DAQ_2501 (D2kDask.h)
  std::uint16_t card_number = 0;             ///< card_num passed to D2K_Register_Card
  enum class AiReference : std::uint16_t { kRse = 0x0000, kDiff = 0x0100, kNrse = 0x0200 };
  AiReference ai_reference = AiReference::kRse;  ///< D2kDask.h AI_RSE / AI_DIFF / AI_NRSE
  int ai_channels = 8;  ///< AI channels on the card (DAQ-2501: 8 single-ended)
  int ao_channels = 4;  ///< AO channels on the card (DAQ-2501: 4)
};

/// comedilib backend options.
struct ComediOptions {
  std::string device = "/dev/comedi0";
  int ai_subdevice = -1;  ///< −1: the first analog-input subdevice of the card
  int ao_subdevice = -1;  ///< −1: the first analog-output subdevice of the card
  enum class AiReference : unsigned { kGround = 0, kCommon = 1, kDiff = 2, kOther = 3 };
  AiReference ai_reference = AiReference::kGround;  ///< comedi.h AREF_GROUND … AREF_OTHER
};

/// Everything a backend is configured from: the channel map plus its own options.
struct DaqConfig {
  DaqChannelMap channels = DefaultChannelMap();
  D2kOptions d2k;
  ComediOptions comedi;
};

class DaqDevice {
 public:
  DaqDevice() = default;
  DaqDevice(const DaqDevice&) = delete;
  DaqDevice& operator=(const DaqDevice&) = delete;
  virtual ~DaqDevice() = default;

  /// Backend name as known to MakeDaqDevice ("d2k", "comedi", "sim").
  virtual std::string_view Backend() const noexcept = 0;

  /// Validates the channel map, opens the hardware and sets every output to 0 V.
  /// Only from kUnconfigured (kSoftware otherwise). On throw the device stays unconfigured.
  void Configure(const DaqConfig& config);
  /// Writes 0 V on every output once more and enters kActive. From kConfigured only.
  void Activate();

  /// Samples the four potentiometers. On failure: 0 V out, kFaulted latched.
  DaqStatus Read(DaqReading& reading) noexcept;
  /// Drives the four motors. Non-finite voltages: 0 V out, kInvalidCommand, faulted.
  DaqStatus Write(const DaqCommand& command) noexcept;

  /// 0 V on every output; from active or faulted returns to kConfigured. Idempotent; a
  /// no-op when unconfigured. Returns kHardwareError if a zero write failed (every output is
  /// still attempted).
  DaqStatus Deactivate() noexcept;
  /// Deactivate, then release the hardware (back to kUnconfigured). Idempotent.
  void Shutdown() noexcept;

  DaqState state() const noexcept { return state_; }
  const DaqChannelMap& channel_map() const noexcept { return map_; }
  /// The most recent real-time failure (status kOk if none since Activate()).
  const DaqFault& last_fault() const noexcept { return fault_; }

 protected:
  /// Open and set up the hardware from a validated config; throw fhc::Error on failure.
  virtual void OnConfigure(const DaqConfig& config) = 0;
  /// Fill reading (timestamp and counts). Return kOk or kHardwareError (then set *fault).
  virtual DaqStatus OnRead(DaqReading& reading, DaqFault& fault) noexcept = 0;
  /// Write these AO voltages [V] (per joint index, already within each AO range). Must try
  /// every output even after one fails. Return kOk or kHardwareError (then set *fault).
  virtual DaqStatus OnWriteAo(const std::array<double, kNumJoints>& ao_volts,
                              DaqFault& fault) noexcept = 0;
  /// Close the hardware. Called once per successful OnConfigure, after 0 V was written.
  virtual void OnRelease() noexcept = 0;

 private:
  DaqStatus WriteZero() noexcept;
  DaqStatus Fail(const DaqFault& fault) noexcept;

  DaqState state_ = DaqState::kUnconfigured;
  DaqChannelMap map_{};
  DaqFault fault_{};
};

}  // namespace fhc::daq
