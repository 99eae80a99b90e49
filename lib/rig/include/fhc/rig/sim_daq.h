// The simulated rig as a DAQ backend ("sim", the default everywhere): a full DaqDevice whose
// card is the rig model (DESIGN §4, §7), not a mock. Read samples the potentiometers of the
// model; Write hands the AO voltages to the amplifiers and advances the model by one control
// period (zero-order hold), so the sequence read → compute → write is exactly one tick of
// the physical rig. The channel map's joint index k = 2·(robot−1) + (joint−1) maps onto the
// plant's [robot][joint]; ADC counts come from the model's own sensor chain.
#pragma once

#include <memory>

#include "fhc/daq/daq_device.h"
#include "fhc/model/rig.h"

namespace fhc::rig {

class SimDaq final : public daq::DaqDevice {
 public:
  /// Throws fhc::Error(kConfig) when the rig parameters are invalid.
  explicit SimDaq(model::RigParams params);
  ~SimDaq() override;

  std::string_view Backend() const noexcept override { return "sim"; }

  model::RigPlant& plant() noexcept { return plant_; }
  const model::RigPlant& plant() const noexcept { return plant_; }

 protected:
  void OnConfigure(const daq::DaqConfig& config) override;
  daq::DaqStatus OnRead(daq::DaqReading& reading, daq::DaqFault& fault) noexcept override;
  daq::DaqStatus OnWriteAo(const std::array<double, daq::kNumJoints>& ao_volts,
                           daq::DaqFault& fault) noexcept override;
  void OnRelease() noexcept override {}

 private:
  model::RigPlant plant_;
  // Deactivate() writes 0 V: that must not advance the simulated time, so a write advances
  // the plant only while the device is active and a tick is pending (a read happened).
  bool tick_pending_ = false;
};

}  // namespace fhc::rig
