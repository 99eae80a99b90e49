// Counting replacement of the global operator new for the no-allocation tests. It counts
// only on the calling thread between Start and Stop, so other threads' (allowed)
// allocations do not interfere. Lives in its own translation unit so the compiler never
// inlines the replaced new/delete pair into gtest code.
#pragma once

#include <cstddef>

namespace fhc::testing_alloc {
void StartCounting();
/// Allocations on this thread since StartCounting().
std::size_t StopCounting();
}  // namespace fhc::testing_alloc
