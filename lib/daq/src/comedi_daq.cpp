#include "fhc/daq/comedi_daq.h"

#include <time.h>

#include <cmath>
#include <sstream>
#include <string>

#include "fhc/core/status.h"

namespace fhc::daq {
namespace {

std::int64_t MonotonicNs() noexcept {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

std::string Volts(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

int ErrnoValue() { return comedi_errno(); }

}  // namespace

ComediApi RealComediApi() noexcept {
  ComediApi api{};
  api.open = &comedi_open;
  api.close = &comedi_close;
  api.errno_value = &ErrnoValue;
  api.strerror = &comedi_strerror;
  api.find_subdevice_by_type = &comedi_find_subdevice_by_type;
  api.get_n_channels = &comedi_get_n_channels;
  api.get_maxdata = &comedi_get_maxdata;
  api.find_range = &comedi_find_range;
  api.get_range = &comedi_get_range;
  api.data_read = &comedi_data_read;
  api.data_write = &comedi_data_write;
  api.to_phys = &comedi_to_phys;
  api.from_phys = &comedi_from_phys;
  return api;
}

ComediDaq::ComediDaq(const ComediApi& api) : api_(api) {}

ComediDaq::~ComediDaq() { Shutdown(); }

namespace {

std::string DriverError(const ComediApi& api) {
  const int err = api.errno_value();
  const char* text = api.strerror(err);
  return std::string(text ? text : "unknown error") + " (comedi errno " + std::to_string(err) + ")";
}

comedi_t* OpenDevice(const ComediApi& api, const std::string& path, const std::string& where) {
  comedi_t* device = api.open(path.c_str());
  if (device == nullptr) {
    throw Error(ExitCode::kUnavailable,
                where + ": comedi_open failed: " + DriverError(api) +
                    "; is the card's comedi driver loaded (e.g. comedi_config) and the device "
                    "node readable?");
  }
  return device;
}

// The configured subdevice, or (wanted < 0) the card's first of that type.
unsigned FindSubdevice(const ComediApi& api, comedi_t* device, const std::string& where, int wanted,
                       int type, const char* what) {
  const int found = wanted >= 0 ? wanted : api.find_subdevice_by_type(device, type, 0);
  if (found < 0) {
    throw Error(ExitCode::kUnavailable,
                where + ": the card has no " + what + " subdevice: " + DriverError(api));
  }
  return static_cast<unsigned>(found);
}

// Joint k's channel on `subdev` with a range covering [lo, hi] V. ChannelT is ComediDaq's
// (private) Channel.
template <typename ChannelT>
ChannelT OpenChannel(const ComediApi& api, comedi_t* device, const std::string& where, int k,
                     unsigned subdev, int chan, double lo, double hi, const char* what) {
  ChannelT out;
  out.channel = static_cast<unsigned>(chan);
  // comedi_find_range picks the smallest hardware range that contains the wanted one.
  const int range = api.find_range(device, subdev, out.channel, UNIT_volt, lo, hi);
  if (range < 0) {
    throw Error(ExitCode::kConfig, where + ": " + JointName(k) + ": no " + what +
                                       " range of subdevice " + std::to_string(subdev) +
                                       " channel " + std::to_string(chan) + " covers [" +
                                       Volts(lo) + ", " + Volts(hi) + "] V");
  }
  out.range = static_cast<unsigned>(range);
  out.range_info = api.get_range(device, subdev, out.channel, out.range);
  out.maxdata = api.get_maxdata(device, subdev, out.channel);
  if (out.range_info == nullptr || out.maxdata == 0) {
    throw Error(ExitCode::kUnavailable, where + ": " + JointName(k) +
                                            ": cannot query range/maxdata of subdevice " +
                                            std::to_string(subdev) + " channel " +
                                            std::to_string(chan) + ": " + DriverError(api));
  }
  return out;
}

}  // namespace

void ComediDaq::OnConfigure(const DaqConfig& config) {
  const ComediOptions& options = config.comedi;
  const std::string where = "comedi DAQ '" + options.device + "'";
  comedi_t* device = OpenDevice(api_, options.device, where);
  // Close the device again if any check below throws.
  struct CloseOnThrow {
    const ComediApi& api;
    comedi_t* device;
    ~CloseOnThrow() {
      if (device != nullptr) api.close(device);
    }
  } guard{api_, device};

  const unsigned ai_subdevice =
      FindSubdevice(api_, device, where, options.ai_subdevice, COMEDI_SUBD_AI, "analog input");
  const unsigned ao_subdevice =
      FindSubdevice(api_, device, where, options.ao_subdevice, COMEDI_SUBD_AO, "analog output");
  const int ai_count = api_.get_n_channels(device, ai_subdevice);
  const int ao_count = api_.get_n_channels(device, ao_subdevice);
  if (ai_count <= 0 || ao_count <= 0) {
    throw Error(ExitCode::kUnavailable, where + ": cannot count the channels of subdevices " +
                                            std::to_string(ai_subdevice) + " (AI) and " +
                                            std::to_string(ao_subdevice) +
                                            " (AO): " + DriverError(api_));
  }
  ValidateChannelMap(config.channels, ai_count, ao_count);

  for (int k = 0; k < kNumJoints; ++k) {
    const JointChannels& joint = config.channels.joints[k];
    ai_[k] = OpenChannel<Channel>(api_, device, where, k, ai_subdevice, joint.ai_channel,
                                  joint.adc_min_v, joint.adc_max_v, "analog-input");
    ao_[k] = OpenChannel<Channel>(api_, device, where, k, ao_subdevice, joint.ao_channel,
                                  joint.ao_min_v, joint.ao_max_v, "analog-output");
  }
  joints_ = config.channels.joints;
  ai_subdevice_ = ai_subdevice;
  ao_subdevice_ = ao_subdevice;
  ai_aref_ = static_cast<unsigned>(options.ai_reference);
  device_ = device;
  guard.device = nullptr;
}

DaqStatus ComediDaq::OnRead(DaqReading& reading, DaqFault& fault) noexcept {
  reading.timestamp_ns = MonotonicNs();
  for (int k = 0; k < kNumJoints; ++k) {
    const Channel& in = ai_[k];
    lsampl_t raw = 0;
    if (api_.data_read(device_, ai_subdevice_, in.channel, in.range, ai_aref_, &raw) < 0) {
      fault = {DaqStatus::kHardwareError, api_.errno_value(), k, "comedi_data_read"};
      return DaqStatus::kHardwareError;
    }
    double volts = api_.to_phys(raw, in.range_info, in.maxdata);
    // comedi_to_phys returns NaN for the rail codes 0 and maxdata by default (COMEDI_OOR_NAN);
    // those are the range ends, and the safety supervisor wants to see them as rails.
    if (std::isnan(volts)) volts = raw == 0 ? in.range_info->min : in.range_info->max;
    reading.counts[k] = AiVoltsToCounts(volts, joints_[k]);
  }
  return DaqStatus::kOk;
}

DaqStatus ComediDaq::OnWriteAo(const std::array<double, kNumJoints>& ao_volts,
                               DaqFault& fault) noexcept {
  DaqStatus status = DaqStatus::kOk;
  for (int k = 0; k < kNumJoints; ++k) {
    const Channel& out = ao_[k];
    const lsampl_t code = api_.from_phys(ao_volts[k], out.range_info, out.maxdata);
    // Analog outputs are single-ended: AREF_GROUND.
    if (api_.data_write(device_, ao_subdevice_, out.channel, out.range, AREF_GROUND, code) < 0 &&
        status == DaqStatus::kOk) {
      fault = {DaqStatus::kHardwareError, api_.errno_value(), k, "comedi_data_write"};
      status = DaqStatus::kHardwareError;
    }
  }
  return status;
}

void ComediDaq::OnRelease() noexcept {
  if (device_ != nullptr) api_.close(device_);
  device_ = nullptr;
}

}  // namespace fhc::daq
