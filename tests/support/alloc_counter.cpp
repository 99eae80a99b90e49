#include "alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::size_t> g_total{0};
thread_local bool g_counting = false;
thread_local std::size_t g_count = 0;
}  // namespace

void* operator new(std::size_t size) {
  g_total.fetch_add(1, std::memory_order_relaxed);
  if (g_counting) ++g_count;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

// The nothrow forms too (std::stable_sort's temporary buffer uses them): otherwise the
// sanitizer runtime's own nothrow new would be paired with the replaced delete above.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return ::operator new(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return ::operator new[](size);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p, const std::nothrow_t&) noexcept { ::operator delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { ::operator delete[](p); }

namespace fhc::testing {
std::size_t AllocationCount() noexcept { return g_total.load(std::memory_order_relaxed); }
}  // namespace fhc::testing

namespace fhc::testing_alloc {
void StartCounting() {
  g_count = 0;
  g_counting = true;
}
std::size_t StopCounting() {
  g_counting = false;
  return g_count;
}
}  // namespace fhc::testing_alloc
