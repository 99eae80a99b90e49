// Counting replacement of the global operator new for the no-allocation tests, shared by
// every test binary that asserts real-time code allocates nothing (linked as the object
// library fhc_test_alloc). Two views of the same replaced new:
//  - AllocationCount(): every operator new call in the process so far (compare before and
//    after a loop that runs on the calling thread only);
//  - StartCounting()/StopCounting(): calls on the calling thread between the two, so other
//    threads' (allowed) allocations do not interfere.
// It lives in its own translation unit so the compiler never inlines the replaced
// new/delete pair into gtest code.
#pragma once

#include <cstddef>

namespace fhc::testing {
/// Number of global operator new calls since program start (all threads).
std::size_t AllocationCount() noexcept;
}  // namespace fhc::testing

namespace fhc::testing_alloc {
void StartCounting();
/// Allocations on this thread since StartCounting().
std::size_t StopCounting();
}  // namespace fhc::testing_alloc
