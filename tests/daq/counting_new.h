// Counts global operator new calls in this test binary, to show that the real-time side
// (Read, Write, Deactivate) never allocates.
#pragma once

#include <cstddef>

namespace fhc::daq::testing {
/// Number of operator new calls so far (all threads).
std::size_t AllocationCount() noexcept;
}  // namespace fhc::daq::testing
