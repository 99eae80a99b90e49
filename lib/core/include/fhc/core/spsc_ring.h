// Lock-free single-producer / single-consumer ring buffer.
//
// The control tick (producer) pushes one record per tick; the session writer thread
// (consumer) drains them. Push and Pop are wait-free, noexcept and never allocate: the
// storage is a fixed array sized at compile time. Head and tail live on separate cache
// lines so the two threads do not false-share. Capacity must be a power of two; one slot
// is not wasted because head/tail are free-running counters (wrap is harmless for size_t).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <new>
#include <optional>
#include <type_traits>

namespace fhc {

template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0,
                "SpscRing capacity must be a power of two");
  static_assert(std::is_trivially_copyable_v<T>,
                "SpscRing holds trivially copyable records (no allocation on copy)");

 public:
  static constexpr std::size_t kCapacity = Capacity;

  /// Producer side. Returns false (and drops nothing already queued) when full.
  bool TryPush(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ >= Capacity) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - cached_tail_ >= Capacity) return false;
    }
    slots_[head & kMask] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side. Returns false when empty.
  bool TryPop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (cached_head_ == tail) {
      cached_head_ = head_.load(std::memory_order_acquire);
      if (cached_head_ == tail) return false;
    }
    out = slots_[tail & kMask];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Approximate number of queued items (exact when called from either side while the
  /// other is idle).
  std::size_t SizeApprox() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  bool EmptyApprox() const noexcept { return SizeApprox() == 0; }

 private:
  static constexpr std::size_t kMask = Capacity - 1;
  static constexpr std::size_t kLine = 64;

  alignas(kLine) std::atomic<std::size_t> head_{0};  // written by producer
  alignas(kLine) std::size_t cached_tail_ = 0;       // producer's view of tail
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by consumer
  alignas(kLine) std::size_t cached_head_ = 0;       // consumer's view of head
  alignas(kLine) std::array<T, Capacity> slots_{};
};

}  // namespace fhc
