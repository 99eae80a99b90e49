#include "plot_manifest.h"

#include <map>

#include "fhc/core/status.h"
#include "fhc/experiment/manifest.h"

namespace fhc::commands::detail {

namespace fs = std::filesystem;

std::vector<session::SummaryRow> RowsOfManifest(std::vector<session::SummaryRow> rows,
                                                const fs::path& summary, const fs::path& manifest) {
  // Plants are not read here: the column may name plants not fitted yet.
  const std::vector<experiment::ManifestEntry> entries =
      experiment::ReadManifest(manifest, experiment::ManifestPlants::kOutputs);
  std::map<fs::path, std::size_t> by_path;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    by_path.emplace(fs::weakly_canonical(entries[i].session), i);
  }
  std::vector<std::size_t> rows_of(entries.size(), 0);
  std::vector<std::size_t> extra;  // summary rows of sessions the manifest does not list
  std::map<fs::path, bool> extra_seen;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    session::SummaryRow& row = rows[r];
    if (row.source.empty()) {
      throw Error(ExitCode::kDataError,
                  summary.string() + ": row " + std::to_string(r + 1) + " (session '" +
                      row.session +
                      "') names no session path (no source column: a summary written before "
                      "it existed), so it cannot be matched to " +
                      manifest.string() + "; sweep the manifest again or leave out --manifest");
    }
    const fs::path key = fs::weakly_canonical(fs::path(row.source));
    const auto it = by_path.find(key);
    if (it == by_path.end()) {
      if (extra_seen.emplace(key, true).second) extra.push_back(r);
      continue;
    }
    const experiment::ManifestEntry& e = entries[it->second];
    ++rows_of[it->second];
    if (e.subject.empty()) continue;
    if (!row.subject_id.empty() && row.subject_id != e.subject) {
      throw Error(ExitCode::kDataError, summary.string() + ": row " + std::to_string(r + 1) +
                                            ": session " + row.source + " was swept as subject '" +
                                            row.subject_id + "' but " + manifest.string() + ":" +
                                            std::to_string(e.line) + " says '" + e.subject + "'");
    }
    row.subject_id = e.subject;
  }
  if (!extra.empty()) {
    const session::SummaryRow& first = rows[extra.front()];
    throw Error(ExitCode::kDataError, summary.string() + ": " + std::to_string(extra.size()) +
                                          " session(s) of the summary are not in " +
                                          manifest.string() + " (first: session '" + first.session +
                                          "', " + first.source + ", row " +
                                          std::to_string(extra.front() + 1) +
                                          "): give the manifest the sweep was made from");
  }
  std::size_t gaps = 0, first_gap = 0;
  for (std::size_t i = entries.size(); i-- > 0;) {
    if (rows_of[i] == 0) {
      ++gaps;
      first_gap = i;
    }
  }
  if (gaps > 0) {
    const experiment::ManifestEntry& e = entries[first_gap];
    throw Error(ExitCode::kDataError,
                summary.string() + ": " + std::to_string(gaps) + " of " +
                    std::to_string(entries.size()) + " sessions of " + manifest.string() +
                    " have no rows in the summary (first: line " + std::to_string(e.line) + ", " +
                    e.session.string() +
                    "): sweep them (fhc-replay --manifest, and merge every shard) before "
                    "drawing the cohort");
  }
  return rows;
}

}  // namespace fhc::commands::detail
