// Fuzz harness: an exported coordinator edited elsewhere and read back by fhc-tune import:
// the sidecar, then the engaged and the disengaged engine files after "--engine--" lines.
// The first byte chooses the format (FLL or .fis).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fhc/tune/coordinator_files.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string format = (data[0] & 1) != 0 ? "fis" : "fll";
  const auto parts = fhc::fuzz::SplitParts(fhc::fuzz::AsText(data + 1, size - 1), "--engine--", 3);
  const auto sidecar = fhc::fuzz::WriteFile("c.yaml", parts[0]);
  const char* names[] = {"c_engaged.", "c_disengaged."};
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string name = names[i] + format;
    if (i + 1 < parts.size()) {
      fhc::fuzz::WriteFile(name, parts[i + 1]);
    } else {
      fhc::fuzz::RemoveFile(name);
    }
  }
  fhc::fuzz::ExpectCleanRejection([&] { (void)fhc::tune::ImportCoordinator(sidecar, format); });
  return 0;
}
