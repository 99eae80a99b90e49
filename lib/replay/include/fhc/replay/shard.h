// Sharded sweeps: a deterministic partition of a sweep's run list (--shard K/N) so N
// processes, on one machine or N cluster nodes, compute disjoint parts of one sweep, and
// the merge of their summaries into the summary one process would have written.
//
//   SHARD_DIR/shard.yaml    the shard (K of N), the sweep's provenance and its full run list
//   SHARD_DIR/summary.csv   the rows of the runs of this shard that are done
//
// The rule: run k of the full list (0-based, in summary order: session, then coordinator,
// then ε, as the arguments give them) belongs to shard (k mod N) + 1. The list depends only
// on the arguments, so every machine given the same arguments draws the same partition.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace fhc::replay {

/// Shard K of N (1 ≤ K ≤ N); count 0: not sharded (every run).
struct ShardSpec {
  std::size_t index = 0;  ///< K, 1-based
  std::size_t count = 0;  ///< N
  bool Sharded() const { return count > 0; }
  /// Whether run k (0-based, of the full run list) is this shard's.
  bool Contains(std::size_t k) const { return count == 0 || k % count == index - 1; }
};

/// "K/N" → the spec; anything else (K outside [1, N], N outside [1, 100000]): fhc::Error
/// (kUsage) naming --shard.
ShardSpec ParseShard(std::string_view text);

/// The file a sharded sweep writes beside its summary.csv.
inline constexpr std::string_view kShardYaml = "shard.yaml";

/// shard.yaml's text: the shard, the sweep's provenance (a map: everything that decides the
/// runs and their rows but the shard) and the full run list (run names in summary order).
std::string ShardFileText(const ShardSpec& shard, const YAML::Node& provenance,
                          const std::vector<std::string>& runs);

struct MergeResult {
  std::filesystem::path summary_csv;
  std::size_t runs = 0;    ///< rows written (the full run list)
  std::size_t shards = 0;  ///< shard directories merged
};

/// Combines the summaries of shard directories into out/summary.csv: one row per run of the
/// full list, in its order, each row verbatim, so the file equals an unsharded sweep's.
/// Refused with kDataError (nothing written): a directory without shard.yaml or summary.csv,
/// shards of different sweeps (provenance, run list or shard count differ), a run in two
/// shards (overlap), a run of the list in none (gap: the shards to complete are named), a row
/// that is not a run of the list; kNoInput for a missing directory; an existing
/// out/summary.csv without force: kCantCreate.
MergeResult MergeShards(const std::vector<std::filesystem::path>& shard_dirs,
                        const std::filesystem::path& out, bool force);

}  // namespace fhc::replay
