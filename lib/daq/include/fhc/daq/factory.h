// Backend registry: MakeDaqDevice("d2k" | "comedi" | "sim" | …, config).
//
// "d2k" and "comedi" are built in ("comedi" reports kUnavailable when fhc was built without
// comedilib). Other libraries add backends with RegisterDaqBackend — the simulated rig lives
// in lib/rig, above this library, and registers "sim" there, so this library never depends on
// the rig model.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/daq/daq_device.h"

namespace fhc::daq {

/// Creates an unconfigured device; MakeDaqDevice configures it.
using DaqBackendFactory = std::function<std::unique_ptr<DaqDevice>()>;

/// Adds a backend. Throws fhc::Error(kSoftware) if the name is empty or already taken.
/// Thread-safe.
void RegisterDaqBackend(const std::string& name, DaqBackendFactory factory);

/// Names of all registered backends, sorted.
std::vector<std::string> KnownDaqBackends();

/// Creates backend `name` and configures it from `config` (state kConfigured on return).
/// Unknown name: fhc::Error(kConfig) listing the known backends. Configure errors propagate.
std::unique_ptr<DaqDevice> MakeDaqDevice(std::string_view name, const DaqConfig& config);

}  // namespace fhc::daq
