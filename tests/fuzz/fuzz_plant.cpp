// Fuzz harness: a plant.yaml as fhc-fit writes it and closed replay, tune and plot read it.
#include <cstddef>
#include <cstdint>

#include "fhc/ident/plant_file.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fhc::fuzz::WriteFile("plant.yaml", fhc::fuzz::AsText(data, size));
  fhc::fuzz::ExpectCleanRejection([&] { (void)fhc::ident::ReadPlantFile(path); });
  return 0;
}
