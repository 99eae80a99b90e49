// UsableCpus: the affinity mask bounds the count, a Slurm allocation bounds it further,
// malformed Slurm values are ignored. The process-level check (taskset -c 0) is in
// tests/apps/replay_scale_cli_test.cpp.
#include "fhc/core/cpus.h"

#include <gtest/gtest.h>
#include <sched.h>

namespace fhc {
namespace {

TEST(UsableCpus, AffinityBoundedBySlurmPerTaskThenPerNode) {
  EXPECT_EQ(UsableCpus(8, std::nullopt, std::nullopt), 8u);
  EXPECT_EQ(UsableCpus(8, "2", std::nullopt), 2u);
  EXPECT_EQ(UsableCpus(8, std::nullopt, "3"), 3u);
  EXPECT_EQ(UsableCpus(8, "2", "6"), 2u) << "the task's share wins over the node's";
  EXPECT_EQ(UsableCpus(1, "4", std::nullopt), 1u) << "Slurm never raises the mask's count";
}

TEST(UsableCpus, MalformedSlurmValuesAreIgnored) {
  for (const char* bad : {"", "0", "-2", "2x", "two", " 2"}) {
    EXPECT_EQ(UsableCpus(4, bad, std::nullopt), 4u) << "'" << bad << "'";
  }
  EXPECT_EQ(UsableCpus(4, "zero", "2"), 2u) << "a bad per-task value falls back to the node's";
}

TEST(UsableCpus, ThisProcessCountsItsAffinityMask) {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  ASSERT_EQ(sched_getaffinity(0, sizeof mask, &mask), 0);
  const unsigned in_mask = static_cast<unsigned>(CPU_COUNT(&mask));
  const unsigned usable = UsableCpus();
  EXPECT_GE(usable, 1u);
  EXPECT_LE(usable, in_mask);
}

}  // namespace
}  // namespace fhc
