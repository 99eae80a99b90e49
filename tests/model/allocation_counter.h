// A counting global operator new for this test binary, so tests can assert that real-time
// code does not allocate (Eigen's fixed-size types never call malloc; dynamic ones would go
// through operator new in our code paths).
#pragma once

#include <cstddef>

namespace fhc::model::testing {

/// Number of global operator new calls so far in this process.
std::size_t AllocationCount() noexcept;

}  // namespace fhc::model::testing
