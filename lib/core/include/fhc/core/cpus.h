// How many CPUs this process may use: the ones its affinity mask allows (taskset, cgroup
// cpusets, a Slurm task binding), no more than a Slurm allocation grants where one is set.
// std::thread::hardware_concurrency counts the machine's CPUs, which oversubscribes a
// process confined to fewer.
#pragma once

#include <optional>
#include <string_view>

namespace fhc {

/// min(CPUs in sched_getaffinity's mask, SLURM_CPUS_PER_TASK or else SLURM_CPUS_ON_NODE
/// when set to a positive integer), at least 1. Falls back to hardware_concurrency when
/// the mask cannot be read.
unsigned UsableCpus();

/// The same rule on given inputs: `affinity` CPUs in the mask (0: unknown), the two Slurm
/// variables' values (nullopt: unset). A value that is not a positive integer is ignored.
unsigned UsableCpus(unsigned affinity, std::optional<std::string_view> slurm_cpus_per_task,
                    std::optional<std::string_view> slurm_cpus_on_node);

}  // namespace fhc
