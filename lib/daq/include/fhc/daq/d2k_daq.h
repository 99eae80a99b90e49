// ADLINK D2K-DASK backend: the DAQ/PXI-2501 card family used in the paper (§5, Fig. 7).
//
// The vendor library is loaded at run time with dlopen (D2kOptions::library, default
// "libpci_dask2k.so") so fhc builds and runs on machines without it; a missing library or
// symbol is a configure-time fhc::Error(kUnavailable) naming the path and dlerror(). It never
// falls back to simulation.
//
// Functions used, with the signatures of ADLINK's D2kDask.h (D2K-DASK function reference;
// U16 = unsigned short, I16 = short, F64 = double; __stdcall on Windows only):
//   I16 D2K_Register_Card(U16 CardType, U16 card_num)      → card id ≥ 0, or an error < 0
//   I16 D2K_Release_Card(U16 CardNumber)
//   I16 D2K_AI_CH_Config(U16 CardNumber, U16 Channel, U16 AdRange_RefGnd)  range | AI_RSE…
//   I16 D2K_AI_ReadChannel(U16 CardNumber, U16 Channel, U16* Value)  software-polled code
//   I16 D2K_AI_VoltScale(U16 CardNumber, U16 AdRange, I16 reading, F64* voltage)
//   I16 D2K_AO_CH_Config(U16 CardNumber, U16 Channel, U16 OutputPolarity, U16 IntOrExtRef,
//                        F64 refVoltage)              DAQ2K_DA_BiPolar/UniPolar, Int/Ext_REF
//   I16 D2K_AO_VWriteChannel(U16 CardNumber, U16 Channel, F64 Voltage)
// The raw AI code is converted by the vendor's own D2K_AI_VoltScale (which knows the card's
// data alignment and calibration) and then re-expressed in fhc's count convention
// (channel_map.h), so the reported counts do not depend on the card's native format.
#pragma once

#include <memory>
#include <string_view>

#include "fhc/daq/daq_device.h"

namespace fhc::daq {

/// Name of a D2K-DASK error number ("ErrorOpenDriverFailed" for −13), or "unknown error".
std::string_view D2kErrorName(int code) noexcept;

/// D2K-DASK AdRange code for an ADC range (AD_B_10_V = 1 for ±10 V, AD_U_10_V = 15 for
/// 0…10 V, …), or −1 when D2kDask.h has no such range.
int D2kAdRangeCode(double min_v, double max_v) noexcept;

class D2kDaq final : public DaqDevice {
 public:
  D2kDaq();
  ~D2kDaq() override;

  std::string_view Backend() const noexcept override { return "d2k"; }

 protected:
  void OnConfigure(const DaqConfig& config) override;
  DaqStatus OnRead(DaqReading& reading, DaqFault& fault) noexcept override;
  DaqStatus OnWriteAo(const std::array<double, kNumJoints>& ao_volts,
                      DaqFault& fault) noexcept override;
  void OnRelease() noexcept override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fhc::daq
