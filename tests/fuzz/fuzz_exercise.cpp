// Fuzz harness: an exercise file, YAML or taught-trajectory CSV (first byte chooses), loaded
// as fhc-capture loads it and, for a CSV, sampled into its trajectory.
#include <cstddef>
#include <cstdint>

#include "fhc/control/trajectory.h"
#include "fhc/experiment/resolve.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool csv = (data[0] & 1) != 0;
  const auto text = fhc::fuzz::AsText(data + 1, size - 1);
  const auto path = fhc::fuzz::WriteFile(csv ? "exercise.csv" : "exercise.yaml", text);
  fhc::fuzz::ExpectCleanRejection([&] { (void)fhc::experiment::LoadExercise(path.string()); });
  if (csv) {
    fhc::fuzz::ExpectCleanRejection([&] {
      (void)fhc::control::ReadCuffCsvAttributes(path);
      (void)fhc::control::Trajectory::LoadCsv(path, 1000.0);
    });
  }
  return 0;
}
