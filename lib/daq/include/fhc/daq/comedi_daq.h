// comedilib backend: any card with a Comedi driver (Debian libcomedi-dev). Built only when
// FHC_WITH_COMEDI is on (FHC_DAQ_HAVE_COMEDI is then defined).
//
// Every comedilib call goes through ComediApi, a table of function pointers that defaults to
// the real library, so tests can substitute a fake device while still using comedilib's own
// comedi_to_phys / comedi_from_phys conversions.
//
// Per joint: the AI channel is read with comedi_data_read on the range comedi_find_range picks
// for [adc_min_v, adc_max_v]; the raw sample becomes volts by comedi_to_phys with that range
// and the channel's maxdata and then counts in fhc's convention (channel_map.h), so a 16-bit
// card serves a 14-bit channel map. The AO voltage is coded by comedi_from_phys on the range
// found for [ao_min_v, ao_max_v] and written with comedi_data_write. 0 V is written as
// comedi_from_phys(0.0), the code nearest 0 V.
#pragma once

#include <comedilib.h>

#include <memory>
#include <string_view>

#include "fhc/daq/daq_device.h"

namespace fhc::daq {

/// The comedilib functions the backend calls (signatures of comedilib.h, 0.11).
struct ComediApi {
  comedi_t* (*open)(const char* filename);
  int (*close)(comedi_t* device);
  int (*errno_value)();
  const char* (*strerror)(int errnum);
  int (*find_subdevice_by_type)(comedi_t* device, int type, unsigned start_subdevice);
  int (*get_n_channels)(comedi_t* device, unsigned subdevice);
  lsampl_t (*get_maxdata)(comedi_t* device, unsigned subdevice, unsigned channel);
  int (*find_range)(comedi_t* device, unsigned subdevice, unsigned channel, unsigned unit,
                    double min, double max);
  comedi_range* (*get_range)(comedi_t* device, unsigned subdevice, unsigned channel,
                             unsigned range);
  int (*data_read)(comedi_t* device, unsigned subdevice, unsigned channel, unsigned range,
                   unsigned aref, lsampl_t* data);
  int (*data_write)(comedi_t* device, unsigned subdevice, unsigned channel, unsigned range,
                    unsigned aref, lsampl_t data);
  double (*to_phys)(lsampl_t data, comedi_range* range, lsampl_t maxdata);
  lsampl_t (*from_phys)(double volts, comedi_range* range, lsampl_t maxdata);
};

/// The table of the real comedilib functions.
ComediApi RealComediApi() noexcept;

class ComediDaq final : public DaqDevice {
 public:
  explicit ComediDaq(const ComediApi& api = RealComediApi());
  ~ComediDaq() override;

  std::string_view Backend() const noexcept override { return "comedi"; }

 protected:
  void OnConfigure(const DaqConfig& config) override;
  DaqStatus OnRead(DaqReading& reading, DaqFault& fault) noexcept override;
  DaqStatus OnWriteAo(const std::array<double, kNumJoints>& ao_volts,
                      DaqFault& fault) noexcept override;
  void OnRelease() noexcept override;

 private:
  struct Channel {
    unsigned channel = 0;
    unsigned range = 0;
    lsampl_t maxdata = 0;
    comedi_range* range_info = nullptr;
  };
  ComediApi api_;
  comedi_t* device_ = nullptr;
  unsigned ai_subdevice_ = 0;
  unsigned ao_subdevice_ = 0;
  unsigned ai_aref_ = 0;
  std::array<Channel, kNumJoints> ai_{};
  std::array<Channel, kNumJoints> ao_{};
  std::array<JointChannels, kNumJoints> joints_{};
};

}  // namespace fhc::daq
