// fhc-plot with a cohort manifest (experiment/manifest.h) instead of positional sessions:
// a sweep summary checked to cover exactly the manifest's sessions, with their subjects.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fhc/session/summary_csv.h"

namespace fhc::commands::detail {

/// `rows` (read from `summary`) when they are the runs of exactly the sessions `manifest`
/// lists, matched by each row's `source` path: every row's session is a manifest row and every
/// manifest session has rows, else fhc::Error(kDataError) naming the first session missing on
/// either side and how many. A row without a subject_id takes its manifest row's subject; one
/// with another subject is refused (kDataError). A summary without `source` paths cannot be
/// matched (kDataError). Missing manifest or session: kNoInput; a malformed manifest:
/// kDataError (ReadManifest).
std::vector<session::SummaryRow> RowsOfManifest(std::vector<session::SummaryRow> rows,
                                                const std::filesystem::path& summary,
                                                const std::filesystem::path& manifest);

}  // namespace fhc::commands::detail
