#include "fhc/replay/shard.h"

#include <charconv>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "fhc/config/binder.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/paths.h"
#include "fhc/core/status.h"
#include "fhc/session/summary_csv.h"

namespace fhc::replay {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxShards = 100000;

std::size_t ParseCount(std::string_view text, std::string_view whole) {
  std::size_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    throw Error(ExitCode::kUsage,
                "--shard: '" + std::string(whole) + "' is not K/N (e.g. 2/4: the second of four)");
  }
  return value;
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(ExitCode::kIoError, file.string() + ": cannot read");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The records of an RFC 4180 text, each with its line break: a break inside quotes belongs
// to the field, so a note holding one stays in its row.
std::vector<std::string> CsvRecords(const std::string& text) {
  std::vector<std::string> records;
  std::string current;
  bool quoted = false;
  for (char c : text) {
    current += c;
    if (c == '"') quoted = !quoted;
    if (c == '\n' && !quoted) {
      records.push_back(std::move(current));
      current.clear();
    }
  }
  if (!current.empty()) records.push_back(current + "\n");
  return records;
}

// One shard directory as the merge sees it.
struct ShardInput {
  fs::path dir;
  std::size_t index = 0, count = 0;
  std::string provenance;                   // shard.yaml's provenance, as YAML text
  std::vector<std::string> runs;            // the full run list
  std::string header;                       // summary.csv's header record
  std::map<std::string, std::string> rows;  // run name → its row, verbatim
};

ShardInput ReadShard(const fs::path& dir) {
  ShardInput s;
  s.dir = dir;
  if (!fs::exists(dir)) throw Error(ExitCode::kNoInput, dir.string() + ": no such shard directory");
  const fs::path yaml_file = dir / kShardYaml;
  const fs::path csv_file = dir / "summary.csv";
  if (!fs::exists(yaml_file)) {
    throw Error(ExitCode::kDataError,
                dir.string() + ": not a shard (no shard.yaml: made without --shard)");
  }
  RequireRegularFile(yaml_file, ExitCode::kDataError, "shard.yaml");
  YAML::Node yaml;
  try {
    yaml = config::ParseYamlDocument(ReadText(yaml_file), yaml_file.string());
    s.index = yaml["shard"].as<std::size_t>();
    s.count = yaml["of"].as<std::size_t>();
    s.provenance = YAML::Dump(yaml["provenance"]);
    for (const auto& run : yaml["runs"]) s.runs.push_back(run.as<std::string>());
  } catch (const YAML::Exception& e) {
    throw Error(ExitCode::kDataError, yaml_file.string() + ": not a shard file: " + e.what());
  } catch (const Error& e) {
    throw Error(ExitCode::kDataError, e.what());
  }
  if (!yaml["provenance"].IsMap() || s.count == 0 || s.index < 1 || s.index > s.count) {
    throw Error(ExitCode::kDataError, yaml_file.string() +
                                          ": not a shard file (shard, of, "
                                          "provenance, runs)");
  }
  if (!fs::exists(csv_file)) {
    throw Error(ExitCode::kDataError,
                dir.string() +
                    ": no summary.csv (the shard never finished a pass: run it again "
                    "with --resume)");
  }
  RequireRegularFile(csv_file, ExitCode::kDataError, "summary.csv");
  const std::vector<std::string> records = CsvRecords(ReadText(csv_file));
  const std::vector<session::SummaryRow> rows = session::ReadSummaryCsv(csv_file);
  if (records.empty() || records.size() != rows.size() + 1) {
    throw Error(ExitCode::kDataError, csv_file.string() + ": unreadable summary");
  }
  s.header = records[0];
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!s.rows.emplace(rows[i].run_dir, records[i + 1]).second) {
      throw Error(ExitCode::kDataError,
                  csv_file.string() + ": run " + rows[i].run_dir + " appears twice");
    }
  }
  return s;
}

// Shards of one sweep: the same provenance, run list, shard count and summary columns.
void CheckSameSweep(const ShardInput& first, const ShardInput& s) {
  auto refuse = [&](const std::string& what) {
    throw Error(ExitCode::kDataError, s.dir.string() + " and " + first.dir.string() +
                                          " are shards of different sweeps (" + what +
                                          " differ): not merging them");
  };
  if (s.count != first.count)
    refuse("shard counts " + std::to_string(s.count) + " and " + std::to_string(first.count));
  if (s.provenance != first.provenance) {
    const YAML::Node a = YAML::Load(s.provenance), b = YAML::Load(first.provenance);
    refuse("their provenance: " + config::FirstDifference(a, b));
  }
  if (s.runs != first.runs) refuse("their run lists");
  if (s.header != first.header) refuse("their summary columns");
}

}  // namespace

ShardSpec ParseShard(std::string_view text) {
  const std::size_t slash = text.find('/');
  if (slash == text.npos) {
    throw Error(ExitCode::kUsage,
                "--shard: '" + std::string(text) + "' is not K/N (e.g. 2/4: the second of four)");
  }
  ShardSpec spec;
  spec.index = ParseCount(text.substr(0, slash), text);
  spec.count = ParseCount(text.substr(slash + 1), text);
  if (spec.count < 1 || spec.count > kMaxShards || spec.index < 1 || spec.index > spec.count) {
    throw Error(ExitCode::kUsage,
                "--shard: '" + std::string(text) + "': K must be in [1, N] and N in [1, 100000]");
  }
  return spec;
}

std::string ShardFileText(const ShardSpec& shard, const YAML::Node& provenance,
                          const std::vector<std::string>& runs) {
  YAML::Node node(YAML::NodeType::Map);
  node["shard"] = shard.index;
  node["of"] = shard.count;
  node["rule"] = "run k of the full list (0-based, summary order) is in shard (k mod N) + 1";
  node["provenance"] = provenance;
  YAML::Node list(YAML::NodeType::Sequence);
  for (const std::string& r : runs) list.push_back(r);
  node["runs"] = list;
  return YAML::Dump(node) + "\n";
}

MergeResult MergeShards(const std::vector<fs::path>& shard_dirs, const fs::path& out, bool force) {
  if (shard_dirs.empty()) throw Error(ExitCode::kUsage, "merge: no SHARD_DIR given");
  std::vector<ShardInput> shards;
  for (const fs::path& dir : shard_dirs) {
    shards.push_back(ReadShard(dir));
    CheckSameSweep(shards.front(), shards.back());
  }
  // Every run of the list from exactly one shard.
  std::map<std::string, const ShardInput*> owner;
  for (const ShardInput& s : shards) {
    for (const auto& [run, row] : s.rows) {
      const auto [it, fresh] = owner.emplace(run, &s);
      if (!fresh) {
        throw Error(ExitCode::kDataError, "run " + run + " is in two shards (" +
                                              it->second->dir.string() + " and " + s.dir.string() +
                                              "): overlapping shards");
      }
    }
  }
  const std::vector<std::string>& runs = shards.front().runs;
  const std::set<std::string> listed(runs.begin(), runs.end());
  for (const auto& [run, s] : owner) {
    if (!listed.count(run)) {
      throw Error(ExitCode::kDataError,
                  s->dir.string() + ": run " + run + " is not a run of the sweep's list");
    }
  }
  std::set<std::size_t> incomplete;
  std::size_t missing = 0;
  std::string first_missing;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (owner.count(runs[k])) continue;
    if (missing++ == 0) first_missing = runs[k];
    incomplete.insert(k % shards.front().count + 1);
  }
  if (missing > 0) {
    std::string which;
    for (std::size_t k : incomplete) {
      which += (which.empty() ? "" : ", ") + std::to_string(k);
    }
    throw Error(ExitCode::kDataError,
                std::to_string(missing) + " of " + std::to_string(runs.size()) +
                    " runs are in no shard (first: " + first_missing + "): complete shard(s) " +
                    which + " of " + std::to_string(shards.front().count) +
                    " (--resume) and give each directory");
  }
  std::string csv = shards.front().header;
  for (const std::string& run : runs) csv += owner.at(run)->rows.at(run);

  MergeResult result;
  result.summary_csv = out / "summary.csv";
  result.runs = runs.size();
  result.shards = shards.size();
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) {
    throw Error(ExitCode::kCantCreate, out.string() + ": cannot create the output directory");
  }
  if (!force && fs::exists(fs::symlink_status(result.summary_csv, ec))) {
    throw Error(ExitCode::kCantCreate,
                result.summary_csv.string() + " exists (use --force to replace it)");
  }
  WriteFileAtomically(result.summary_csv, csv);
  return result;
}

}  // namespace fhc::replay
