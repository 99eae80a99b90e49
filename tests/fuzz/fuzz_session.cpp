// Fuzz harness: a session directory (session.yaml, then samples.csv after a "--samples--"
// line) read as every tool reads it, and its config as replay and plot interpret it.
#include <cstddef>
#include <cstdint>

#include "fhc/experiment/session_config.h"
#include "fhc/session/session.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = fhc::fuzz::SplitParts(fhc::fuzz::AsText(data, size), "--samples--", 2);
  fhc::fuzz::WriteFile("session/session.yaml", parts[0]);
  if (parts.size() > 1) {
    fhc::fuzz::WriteFile("session/samples.csv", parts[1]);
  } else {
    fhc::fuzz::RemoveFile("session/samples.csv");
  }
  fhc::fuzz::ExpectCleanRejection([&] {
    const fhc::session::Session s = fhc::session::ReadSession(fhc::fuzz::ScratchDir() / "session");
    const auto config = fhc::experiment::ReadSessionConfig(s);
    (void)fhc::experiment::LoadChangeTimes(s, config);
  });
  return 0;
}
