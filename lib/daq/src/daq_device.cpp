#include "fhc/daq/daq_device.h"

#include <cmath>
#include <string>

#include "fhc/core/status.h"

namespace fhc::daq {

std::string_view DaqStateName(DaqState state) noexcept {
  switch (state) {
    case DaqState::kUnconfigured:
      return "unconfigured";
    case DaqState::kConfigured:
      return "configured";
    case DaqState::kActive:
      return "active";
    case DaqState::kFaulted:
      return "faulted";
  }
  return "unknown";
}

std::string_view DaqStatusName(DaqStatus status) noexcept {
  switch (status) {
    case DaqStatus::kOk:
      return "ok";
    case DaqStatus::kClamped:
      return "clamped";
    case DaqStatus::kNotActive:
      return "not_active";
    case DaqStatus::kInvalidCommand:
      return "invalid_command";
    case DaqStatus::kHardwareError:
      return "hardware_error";
    case DaqStatus::kFaulted:
      return "faulted";
  }
  return "unknown";
}

void DaqDevice::Configure(const DaqConfig& config) {
  if (state_ != DaqState::kUnconfigured) {
    throw Error(ExitCode::kSoftware, std::string(Backend()) + " DAQ: Configure() while " +
                                         std::string(DaqStateName(state_)));
  }
  ValidateChannelMap(config.channels);  // the card-independent checks; backends add theirs
  map_ = config.channels;
  OnConfigure(config);
  state_ = DaqState::kConfigured;
  fault_ = {};
  // Power-on AO levels are the card's business; from here on the motors are at 0 V.
  if (WriteZero() != DaqStatus::kOk) {
    const DaqFault fault = fault_;
    Shutdown();
    throw Error(ExitCode::kUnavailable,
                std::string(Backend()) +
                    " DAQ: cannot write 0 V after configuring: " + fault.operation + " returned " +
                    std::to_string(fault.driver_code) + " on " + JointName(fault.joint));
  }
}

void DaqDevice::Activate() {
  if (state_ != DaqState::kConfigured) {
    throw Error(ExitCode::kSoftware, std::string(Backend()) + " DAQ: Activate() while " +
                                         std::string(DaqStateName(state_)));
  }
  fault_ = {};
  if (WriteZero() != DaqStatus::kOk) {
    throw Error(ExitCode::kUnavailable,
                std::string(Backend()) +
                    " DAQ: cannot write 0 V on activation: " + fault_.operation + " returned " +
                    std::to_string(fault_.driver_code) + " on " + JointName(fault_.joint));
  }
  state_ = DaqState::kActive;
}

DaqStatus DaqDevice::Read(DaqReading& reading) noexcept {
  if (state_ == DaqState::kFaulted) return DaqStatus::kFaulted;
  if (state_ != DaqState::kActive) return DaqStatus::kNotActive;
  DaqFault fault;
  const DaqStatus status = OnRead(reading, fault);
  if (status != DaqStatus::kOk) return Fail(fault);
  return DaqStatus::kOk;
}

DaqStatus DaqDevice::Write(const DaqCommand& command) noexcept {
  if (state_ == DaqState::kFaulted) return DaqStatus::kFaulted;
  if (state_ != DaqState::kActive) return DaqStatus::kNotActive;
  std::array<double, kNumJoints> ao{};
  bool clamped = false;
  for (int k = 0; k < kNumJoints; ++k) {
    // A NaN reaching the amplifier would be undefined hardware behaviour: fail safe instead.
    if (!std::isfinite(command.motor_volts[k])) {
      return Fail({DaqStatus::kInvalidCommand, 0, k, "DaqDevice::Write"});
    }
    const AoVolts out = MotorVoltsToAo(command.motor_volts[k], map_.joints[k]);
    ao[k] = out.volts;
    clamped = clamped || out.clamped;
  }
  DaqFault fault;
  if (OnWriteAo(ao, fault) != DaqStatus::kOk) return Fail(fault);
  return clamped ? DaqStatus::kClamped : DaqStatus::kOk;
}

DaqStatus DaqDevice::Deactivate() noexcept {
  if (state_ == DaqState::kUnconfigured) return DaqStatus::kOk;
  const DaqStatus status = WriteZero();
  state_ = DaqState::kConfigured;
  return status;
}

void DaqDevice::Shutdown() noexcept {
  if (state_ == DaqState::kUnconfigured) return;
  Deactivate();
  OnRelease();
  state_ = DaqState::kUnconfigured;
}

DaqStatus DaqDevice::WriteZero() noexcept {
  // Literal zeros, not MotorVoltsToAo(0): −1 · 0.0 would be −0.0, and the AO must see +0 V.
  static constexpr std::array<double, kNumJoints> kZero{};
  DaqFault fault;
  if (OnWriteAo(kZero, fault) != DaqStatus::kOk) {
    fault_ = fault;
    return DaqStatus::kHardwareError;
  }
  return DaqStatus::kOk;
}

DaqStatus DaqDevice::Fail(const DaqFault& fault) noexcept {
  WriteZero();
  // Keep the first cause: WriteZero may have recorded a secondary failure in fault_.
  fault_ = fault;
  if (fault_.status == DaqStatus::kOk) fault_.status = DaqStatus::kHardwareError;
  state_ = DaqState::kFaulted;
  return fault_.status;
}

}  // namespace fhc::daq
