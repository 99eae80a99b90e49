// summary.csv: the table of an ε sweep (fhc-replay writes it, fhc-plot sweep reads it),
// one row per replayed run. RFC 4180: comma-separated, a header row of column names, a
// field holding a comma, a double quote, a line break or edge spaces is quoted ("…", a
// quote inside doubled), so any session name or note round-trips. Lengths are in mm (the
// column name ends in _mm), fractions in [0, 1].
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/session/metrics.h"

namespace fhc::session {

/// One row of summary.csv, SI (lengths in m). A value the file leaves empty or states as
/// "nan" is NaN (a number the figures draw as a gap).
struct SummaryRow {
  std::string session;      ///< the replayed session's name
  std::string mode;         ///< signal | closed
  std::string coordinator;  ///< none | crisp | fuzzy
  double epsilon_m = 0;
  double rms_e[2][2] = {};  ///< [robot][axis] RMS tracking error (m)
  double max_e[2][2] = {};  ///< [robot][axis] max |tracking error| (m)
  double max_e_a = 0;       ///< max |e_A| over both axes (m)
  double frac_outside = 0;
  double engaged_frac = 0;
  double switches = 0;
  double rms_r = 0;  ///< RMS compensation (m)
  double samples = 0;
  std::string run_dir;  ///< the run's directory, relative to the sweep's
  std::string note;
  /// How the run ended: complete | safety_stop | interrupted | unfinished | io_error; empty
  /// when the file has no status column (a summary written before it existed: unknown).
  std::string status;
  std::string cause;          ///< why a run is not complete (the trip, the I/O error), else ""
  std::string source;         ///< the replayed session's path (absolute)
  std::string source_status;  ///< that session's own status (complete, safety_stop, ...)
  std::string subject_id;     ///< the session's subject.id (its config), else ""
  std::string subject_group;  ///< the session's subject.group, else ""

  /// The run and the session it replayed both ran to their end.
  bool Complete() const { return status == "complete" && source_status == "complete"; }
};

/// A row with the metrics of one run (RunMetrics, the one implementation).
SummaryRow SummaryRowOf(const RunMetrics& m);

/// The columns, in the order FormatSummaryCsv writes them: session, mode, coordinator,
/// epsilon_mm, rms_e{1,2}_{x,y}_mm, max_e{1,2}_{x,y}_mm, max_eA_mm, frac_outside,
/// engaged_frac, switches, rms_R_mm, samples, run_dir, note, status, cause, source,
/// source_status, subject_id, subject_group.
std::vector<std::string> SummaryCsvColumns();

/// The whole file: the header and one row per element (numbers in shortest round-trip form;
/// ε in mm rounded to 1 pm, so 2.5e-3 m prints as 2.5).
std::string FormatSummaryCsv(std::span<const SummaryRow> rows);

/// Reads summary.csv by header name (any column order; unknown columns are ignored).
/// Required: epsilon_mm, coordinator, rms_e{1,2}_{x,y}, max_e{1,2}_{x,y}, max_eA, rms_R
/// (in mm with the "_mm" suffix, or in m under the bare name), frac_outside, engaged_frac,
/// switches; optional: session, mode, samples, run_dir, note, status, cause, source,
/// source_status, subject_id, subject_group. Unquoted fields are trimmed.
/// Errors: missing file kNoInput; missing columns (all named), a row with a different
/// number of fields, an unterminated or misplaced quote, a cell that is not a number, an
/// infinite number, a non-finite ε — kDataError naming FILE:LINE and the column.
std::vector<SummaryRow> ReadSummaryCsv(const std::filesystem::path& file);

/// RFC 4180 records of `text` (fields unquoted, unquoted ones trimmed), each with the line it
/// starts on; blank lines are skipped. Errors (kDataError) are prefixed with `source`.
struct CsvRecord {
  int line = 0;
  std::vector<std::string> fields;
};
std::vector<CsvRecord> ParseCsv(std::string_view text, const std::string& source);
/// One field as RFC 4180 writes it: quoted when it holds , " CR LF or edge blanks.
std::string CsvField(std::string_view value);

}  // namespace fhc::session
