#include "fhc/core/cpus.h"

#include <sched.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <thread>

namespace fhc {
namespace {

std::optional<unsigned> PositiveCount(std::optional<std::string_view> text) {
  if (!text || text->empty()) return std::nullopt;
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (ec != std::errc() || end != text->data() + text->size() || value == 0) return std::nullopt;
  return value;
}

std::optional<std::string_view> Env(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr) return std::nullopt;
  return std::string_view(value);
}

}  // namespace

unsigned UsableCpus(unsigned affinity, std::optional<std::string_view> slurm_cpus_per_task,
                    std::optional<std::string_view> slurm_cpus_on_node) {
  unsigned cpus = affinity > 0 ? affinity : std::max(1u, std::thread::hardware_concurrency());
  // A task's share of the allocation first; the node's share when tasks have no CPU count.
  std::optional<unsigned> slurm = PositiveCount(slurm_cpus_per_task);
  if (!slurm) slurm = PositiveCount(slurm_cpus_on_node);
  if (slurm) cpus = std::min(cpus, *slurm);
  return std::max(1u, cpus);
}

unsigned UsableCpus() {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  unsigned affinity = 0;
  if (sched_getaffinity(0, sizeof mask, &mask) == 0) {
    affinity = static_cast<unsigned>(CPU_COUNT(&mask));
  }
  return UsableCpus(affinity, Env("SLURM_CPUS_PER_TASK"), Env("SLURM_CPUS_ON_NODE"));
}

}  // namespace fhc
