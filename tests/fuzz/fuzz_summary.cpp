// Fuzz harness: a sweep's summary.csv as fhc-plot sweep and --resume read it.
#include <cstddef>
#include <cstdint>

#include "fhc/session/summary_csv.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fhc::fuzz::WriteFile("summary.csv", fhc::fuzz::AsText(data, size));
  fhc::fuzz::ExpectCleanRejection([&] { (void)fhc::session::ReadSummaryCsv(path); });
  return 0;
}
