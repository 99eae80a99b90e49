#include "fhc/rig/sim_daq.h"

#include "fhc/core/status.h"
#include "fhc/experiment/capture_config.h"

namespace fhc::rig {

SimDaq::SimDaq(model::RigParams params) : plant_(std::move(params)) {}

SimDaq::~SimDaq() { Shutdown(); }

void SimDaq::OnConfigure(const daq::DaqConfig& config) {
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) {
      const int k = daq::JointIndex(r + 1, j + 1);
      const int sim_bits =
          plant_.params().sensor[static_cast<std::size_t>(r)][static_cast<std::size_t>(j)].bits;
      if (config.channels.joints[static_cast<std::size_t>(k)].adc_bits != sim_bits) {
        throw Error(
            ExitCode::kConfig,
            std::string("sim backend: channel map says ") +
                std::to_string(config.channels.joints[static_cast<std::size_t>(k)].adc_bits) +
                "-bit ADC for " + daq::JointName(k) + " but the simulated sensor has " +
                std::to_string(sim_bits) + " bits");
      }
    }
  }
  tick_pending_ = false;
}

daq::DaqStatus SimDaq::OnRead(daq::DaqReading& reading, daq::DaqFault&) noexcept {
  const model::RigCounts counts = plant_.ReadCounts();
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) {
      reading.counts[static_cast<std::size_t>(daq::JointIndex(r + 1, j + 1))] =
          counts[static_cast<std::size_t>(r)][static_cast<std::size_t>(j)];
    }
  }
  reading.timestamp_ns = static_cast<std::int64_t>(plant_.time() * 1e9 + 0.5);
  tick_pending_ = true;
  return daq::DaqStatus::kOk;
}

daq::DaqStatus SimDaq::OnWriteAo(const std::array<double, daq::kNumJoints>& ao_volts,
                                 daq::DaqFault&) noexcept {
  if (!tick_pending_) return daq::DaqStatus::kOk;  // a safety zero write between ticks
  model::RigCommand command{};
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) {
      command[static_cast<std::size_t>(r)][j] =
          ao_volts[static_cast<std::size_t>(daq::JointIndex(r + 1, j + 1))];
    }
  }
  plant_.Step(command);
  tick_pending_ = false;
  return daq::DaqStatus::kOk;
}

}  // namespace fhc::rig
