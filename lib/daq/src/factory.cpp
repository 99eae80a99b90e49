#include "fhc/daq/factory.h"

#include <map>
#include <mutex>

#include "fhc/core/status.h"
#include "fhc/daq/d2k_daq.h"
#ifdef FHC_DAQ_HAVE_COMEDI
#include "fhc/daq/comedi_daq.h"
#endif

namespace fhc::daq {
namespace {

struct Registry {
  Registry();
  std::mutex mutex;
  std::map<std::string, DaqBackendFactory, std::less<>> factories;
};

// Built-ins are inserted on first use (not by static initialisers, which a static library
// link could drop and whose order across libraries is unspecified).
Registry::Registry() {
  factories.emplace("d2k", [] { return std::make_unique<D2kDaq>(); });
#ifdef FHC_DAQ_HAVE_COMEDI
  factories.emplace("comedi", [] { return std::make_unique<ComediDaq>(); });
#else
  factories.emplace("comedi", []() -> std::unique_ptr<DaqDevice> {
    throw Error(ExitCode::kUnavailable,
                "comedi DAQ: this fhc was built without comedilib; install libcomedi-dev and "
                "reconfigure with -DFHC_WITH_COMEDI=ON");
  });
#endif
}

Registry& GetRegistry() {
  static Registry registry;
  return registry;
}

}  // namespace

void RegisterDaqBackend(const std::string& name, DaqBackendFactory factory) {
  if (name.empty() || !factory) {
    throw Error(ExitCode::kSoftware, "RegisterDaqBackend: empty backend name or factory");
  }
  Registry& registry = GetRegistry();
  std::lock_guard lock(registry.mutex);
  if (!registry.factories.emplace(name, std::move(factory)).second) {
    throw Error(ExitCode::kSoftware,
                "RegisterDaqBackend: backend '" + name + "' is already registered");
  }
}

std::vector<std::string> KnownDaqBackends() {
  Registry& registry = GetRegistry();
  std::lock_guard lock(registry.mutex);
  std::vector<std::string> names;
  for (const auto& entry : registry.factories) names.push_back(entry.first);
  return names;
}

std::unique_ptr<DaqDevice> MakeDaqDevice(std::string_view name, const DaqConfig& config) {
  DaqBackendFactory factory;
  {
    Registry& registry = GetRegistry();
    std::lock_guard lock(registry.mutex);
    const auto found = registry.factories.find(name);
    if (found == registry.factories.end()) {
      std::string known;
      for (const auto& entry : registry.factories) {
        known += (known.empty() ? "" : ", ") + entry.first;
      }
      throw Error(ExitCode::kConfig,
                  "unknown DAQ backend '" + std::string(name) + "'; known backends: " + known);
    }
    factory = found->second;
  }
  std::unique_ptr<DaqDevice> device = factory();
  device->Configure(config);
  return device;
}

}  // namespace fhc::daq
