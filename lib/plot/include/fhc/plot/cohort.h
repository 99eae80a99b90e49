// Cohort views of an ε sweep's summary.csv (fhc-replay, merged shards): sweep figures grouped
// by session, by subject or across the cohort, and the per-subject cohort table.
//
// Rows are first gathered into session lines — one session (by its `source` path where the
// summary states it, else its name), mode and coordinator — exactly as the per-session sweep
// figures draw them; a session line with two rows at one ε cannot be drawn and is refused.
// The subject and cohort views average session lines point by point (mean and sample SD,
// n − 1, over sessions), which is only meaningful when every averaged session was swept at the
// same ε list and ran to its end: anything else is refused (kDataError naming the sessions),
// never drawn as a plausible-looking mean.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fhc/plot/figure_sets.h"
#include "fhc/session/summary_csv.h"

namespace fhc::plot {

/// What one line of a sweep figure stands for.
enum class SweepGrouping {
  kSession,  ///< one line per session, mode and coordinator (the rows themselves)
  kSubject,  ///< mean ± SD across the sessions of each subject (subject_id), per coordinator
  kCohort,   ///< mean ± SD across all sessions, per mode and coordinator
};

struct SweepOptions {
  SweepGrouping grouping = SweepGrouping::kSession;
  /// kSession only: draw runs that are not complete as dotted lines marked [not complete]
  /// instead of refusing the summary. Means never include them.
  bool include_incomplete = false;
};

/// sweep_tracking and sweep_coordination (see SweepFigures in figure_sets.h) with lines per
/// `options.grouping`; means are drawn with ±SD bars at every ε (none for a single session).
/// Errors (kDataError): no rows; runs not complete (unless include_incomplete, kSession);
/// two rows of one session, mode and coordinator at one ε; for kSubject, sessions without a
/// subject_id; for kSubject/kCohort, sessions of one group swept at different ε lists.
FigureSet SweepFigures(const std::vector<session::SummaryRow>& rows, const std::string& source,
                       const SweepOptions& options);

/// One row of the cohort table: one subject (or the whole cohort, subject "(all)"), mode and
/// coordinator.
struct CohortTableRow {
  std::string subject;        ///< subject_id, or "(all)" for the cohort row
  std::string subject_group;  ///< subject_group of its sessions (";"-joined when they differ)
  std::string mode, coordinator;
  int sessions = 0;
  std::vector<double> epsilon_m;  ///< the ε list every one of its sessions was swept at
  /// The smallest swept ε from which on (at it and at every larger swept ε) every session
  /// spends less than the threshold of its time with |e_A| > ε; absent ("none") when no ε does.
  std::optional<double> epsilon_below_m;
  double at_epsilon_m = 0;       ///< ε the next three refer to: epsilon_below, else the largest
  double max_e_a_m = 0;          ///< max |e_A| over its sessions at at_epsilon
  double engaged_frac_mean = 0;  ///< engaged fraction, mean over its sessions at at_epsilon
  double outside_frac_max = 0;   ///< fraction with |e_A| > ε, worst session at at_epsilon
};

struct CohortTable {
  std::string source;  ///< the summary it was made from (titles, provenance)
  double threshold_frac = 0.01;
  std::vector<CohortTableRow> rows;  ///< by subject (first appearance), mode, coordinator
  std::vector<std::string> warnings;
};

/// The cohort table of a summary: a row per subject, mode and coordinator, then a "(all)" row
/// per mode and coordinator when every session of it shares one ε list (else a warning).
/// threshold_frac in (0, 1] (kUsage otherwise). Refused (kDataError) like the kSubject
/// figures: runs not complete, rows that cannot be grouped, sessions without a subject_id,
/// sessions of one subject at different ε lists.
CohortTable MakeCohortTable(const std::vector<session::SummaryRow>& rows, const std::string& source,
                            double threshold_frac);

/// cohort.csv: a header and one row per table row; ε and |e_A| in mm, fractions in %,
/// "none" for a missing epsilon_below; the last column names the summary it was made from.
std::string FormatCohortCsv(const CohortTable& table);

/// cohort.md: a title naming the summary and threshold, and the same table as GitHub markdown.
std::string FormatCohortMarkdown(const CohortTable& table);

}  // namespace fhc::plot
