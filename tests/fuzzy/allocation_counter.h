// Counts heap allocations made by this test binary (global operator new is replaced in
// allocation_counter.cpp), so tests can assert that real-time code allocates nothing.
#pragma once

#include <cstddef>

namespace fhc::testing {

/// Number of successful operator new calls since program start.
std::size_t AllocationCount() noexcept;

}  // namespace fhc::testing
