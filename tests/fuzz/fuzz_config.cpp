// Fuzz harness: a rig file or a control file (first byte chooses) as fhc-capture reads it:
// merged with the shipped other one, bound to the capture config and validated.
#include <cstddef>
#include <cstdint>

#include "fhc/experiment/resolve.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  fhc::experiment::ConfigSources sources;
  const auto text = fhc::fuzz::AsText(data + 1, size - 1);
  if ((data[0] & 1) != 0) {
    sources.rig_file = fhc::fuzz::WriteFile("rig.yaml", text);
  } else {
    sources.control_file = fhc::fuzz::WriteFile("control.yaml", text);
  }
  fhc::fuzz::ExpectCleanRejection([&] { (void)fhc::experiment::ResolveConfig(sources); });
  return 0;
}
