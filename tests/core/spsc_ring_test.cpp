#include "fhc/core/spsc_ring.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

namespace fhc {
namespace {

TEST(SpscRing, FifoOrderAndFullEmptyReporting) {
  SpscRing<int, 4> ring;
  int out = 0;
  EXPECT_FALSE(ring.TryPop(out));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.TryPush(i));
  EXPECT_FALSE(ring.TryPush(99)) << "a full ring must refuse, not overwrite";
  EXPECT_EQ(ring.SizeApprox(), 4u);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.TryPop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(ring.TryPop(out));
}

// A record like the per-tick log record: several words that must arrive untorn.
struct Record {
  std::uint64_t sequence;
  std::uint64_t check;  // = ~sequence
  double payload[6];
};

TEST(SpscRing, TwoThreadsTransferEveryRecordIntactAndInOrder) {
  // Small capacity so producer and consumer constantly overtake each other and the
  // full/empty paths are exercised millions of times.
  constexpr std::uint64_t kCount = 2'000'000;
  static SpscRing<Record, 64> ring;
  std::uint64_t producer_full_spins = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount; ++i) {
      Record r{i, ~i, {}};
      for (int k = 0; k < 6; ++k) r.payload[k] = static_cast<double>(i) + k;
      while (!ring.TryPush(r)) ++producer_full_spins;
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t corrupt = 0;
  Record r{};
  while (expected < kCount) {
    if (!ring.TryPop(r)) continue;
    if (r.sequence != expected || r.check != ~expected) ++corrupt;
    for (int k = 0; k < 6; ++k) {
      if (r.payload[k] != static_cast<double>(r.sequence) + k) ++corrupt;
    }
    expected = r.sequence + 1;
  }
  producer.join();
  EXPECT_EQ(corrupt, 0u);
  EXPECT_EQ(expected, kCount);
  EXPECT_TRUE(ring.EmptyApprox());
}

}  // namespace
}  // namespace fhc
