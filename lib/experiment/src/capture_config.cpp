#include "fhc/experiment/capture_config.h"

#include <algorithm>
#include <string_view>

#include "fhc/config/binder.h"
#include "fhc/core/status.h"
#include "fhc/daq/channel_map.h"
#include "fhc/daq/factory.h"

namespace fhc::experiment {

daq::DaqChannelMap SimChannelMap(const model::RigParams& rig) {
  daq::DaqChannelMap map = daq::DefaultChannelMap();
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) {
      daq::JointChannels& ch = map.joints[static_cast<std::size_t>(daq::JointIndex(r + 1, j + 1))];
      ch.adc_bits = rig.sensor[static_cast<std::size_t>(r)][static_cast<std::size_t>(j)].bits;
      ch.amplifier_gain =
          rig.robot[static_cast<std::size_t>(r)].drive[static_cast<std::size_t>(j)].amplifier_gain;
    }
  }
  return map;
}

CaptureConfig DefaultCaptureConfig(const model::RigParams& rig, double rate_hz) {
  CaptureConfig c;
  c.loop.rate_hz = rate_hz;
  c.sim.rig = rig;
  c.sim.rig.control_period = 1.0 / rate_hz;
  c.daq.channels = SimChannelMap(c.sim.rig);
  c.control = DefaultControlSetup(c.sim.rig);
  return c;
}

model::RigParams SimRigFor(const CaptureConfig& config) {
  model::RigParams rig = config.sim.rig;
  rig.control_period = 1.0 / config.loop.rate_hz;
  rig.load_events.insert(rig.load_events.end(), config.exercise.load_events.begin(),
                         config.exercise.load_events.end());
  std::stable_sort(
      rig.load_events.begin(), rig.load_events.end(),
      [](const model::LoadEvent& a, const model::LoadEvent& b) { return a.time < b.time; });
  rig.arm_attached = rig.arm_attached && config.exercise.arm_attached;
  return rig;
}

void ValidateCaptureConfig(const CaptureConfig& config) {
  const bool sim = config.backend == "sim";
  if (!sim) {
    const std::vector<std::string> known = daq::KnownDaqBackends();
    if (std::find(known.begin(), known.end(), config.backend) == known.end()) {
      std::vector<std::string_view> names = {"sim"};
      for (const std::string& n : known) names.push_back(n);
      throw Error(ExitCode::kConfig, "backend: unknown DAQ backend '" + config.backend + "'" +
                                         SuggestNearest(config.backend, names));
    }
    if (config.loop.pace == Pace::kFree) {
      throw Error(ExitCode::kConfig, "loop.pace: 'free' runs only on the sim backend; the " +
                                         config.backend + " backend drives real motors and " +
                                         "runs realtime");
    }
    const SimFaults& f = config.sim.faults;
    if (f.sensor_stuck || f.sensor_rail || f.sensor_jump || f.joint_push || f.twist ||
        f.overrun_burst || f.command_offset) {
      throw Error(ExitCode::kConfig,
                  "sim.faults: faults can be injected only on the sim "
                  "backend (backend is " +
                      config.backend + ")");
    }
  }
  daq::ValidateChannelMap(config.daq.channels);
  model::ValidateRig(SimRigFor(config));
  if (sim) {
    for (int r = 0; r < 2; ++r) {
      for (int j = 0; j < 2; ++j) {
        const int k = daq::JointIndex(r + 1, j + 1);
        const int bits =
            config.sim.rig.sensor[static_cast<std::size_t>(r)][static_cast<std::size_t>(j)].bits;
        const int map_bits = config.daq.channels.joints[static_cast<std::size_t>(k)].adc_bits;
        if (bits != map_bits) {
          throw Error(ExitCode::kConfig,
                      "daq.channels." + std::string(k < 2 ? "robot1" : "robot2") + "_joint" +
                          std::to_string(j + 1) + ".adc_bits: " + std::to_string(map_bits) +
                          " does not match the simulated sensor's " + std::to_string(bits) +
                          " bits");
        }
      }
    }
  }
  if (config.loop.pace == Pace::kFree && config.sim.faults.overrun_burst) {
    throw Error(ExitCode::kConfig,
                "sim.faults.overrun_burst: needs loop.pace realtime (a "
                "free-running loop has no deadlines to miss)");
  }
}

}  // namespace fhc::experiment
