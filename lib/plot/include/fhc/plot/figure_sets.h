// Figure sets: the figures fhc-plot writes, assembled from sessions (DESIGN §8), replay
// sweep summaries (summary.csv rows) and the configured coordinator (DESIGN §9).
//
// Every set is a list of named figures plus warnings for the reader. Sets validate their
// inputs loudly (fhc::Error with an ExitCode) where a figure would mislead — two sessions
// of different exercises or rates compared as "without vs with" — and warn where a figure
// is merely poorer (no load event, an unfinished session, differing durations). Empty or
// NaN-only series are left to the renderer, which draws "no data".
//
// What a session's resolved config says (ε, coordinator, load changes, exercise) reaches
// the sets as a RunConfig: fhc-plot's command decodes session.yaml's config with the one
// session-config reader (experiment::ReadSessionConfig), and lib/plot decodes none itself.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fhc/coord/params.h"
#include "fhc/plot/figure.h"
#include "fhc/session/session.h"
#include "fhc/session/summary_csv.h"

namespace fhc::plot {

/// One figure to be written as `stem`.png / `stem`.svg.
struct NamedFigure {
  std::string stem;
  Figure figure;
};

struct FigureSet {
  std::vector<NamedFigure> figures;
  std::vector<std::string> warnings;  ///< for the reader; the library never prints
};

// ---- What the run's resolved config says.

/// The facts of one session's config that the figures use, decoded outside lib/plot.
struct RunConfig {
  /// ε (m) the run's coordinator used; empty when unknown (the session carries no config).
  std::optional<double> epsilon_m;
  /// "none" | "crisp" | "fuzzy" as the run was configured, or empty when unknown.
  std::string coordinator;
  /// Load-change instants (s), sorted: logged events and configured load events merged.
  std::vector<double> load_changes_s;
  /// The exercise as the run resolved it (a YAML tree, compared key by key between two
  /// runs), or an undefined or null node when unknown.
  YAML::Node exercise{YAML::NodeType::Undefined};
};

// ---- Sessions read once, a chunk at a time.

/// A session read once through session::SampleReader a chunk at a time, keeping only what
/// the session and paper figure sets draw: each drawn quantity as a sample column
/// (sample_columns.h: in memory while short, beyond that in an unnamed temporary file), the
/// largest |e_A| and the engaged spans. The figures made from it are the ones the same
/// session read whole (ReadSession) gives, and fhc-plot's memory does not grow with the
/// session. Copies share the columns.
class StreamedSession {
 public:
  /// Reads session `dir` to its end. Errors as ReadSession's (the same messages), and
  /// kIoError when a temporary file cannot be written.
  static StreamedSession Read(const std::filesystem::path& dir);
  /// dir, metadata, warnings and truncated_last_row as ReadSession gives them; no records.
  const session::Session& info() const;
  /// Rows read.
  std::size_t rows() const;

  struct Data;
  std::shared_ptr<const Data> data_;
};

// ---- Figure sets.

struct PaperOptions {
  /// ε (m) for the ±ε band; empty = the one the --with session's config states.
  std::optional<double> epsilon_m;
  /// Turn exercise/load mismatches between the two sessions into warnings.
  bool allow_mismatch = false;
};

/// Figs. 8–15 (tracking error e_i = x_i − x_i^d, eq. 1, in mm vs s; robot 1 X, Y and robot 2
/// X, Y, each without and with coordination, every pair on a shared y scale), the overlay
/// of each pair, e_A (eq. 6) of both runs with the ±ε band, and R_1/R_2 with the engaged
/// intervals shaded; `*_config` are the runs' configs. Errors: sessions at different rates
/// (kDataError); different exercises (RunConfig::exercise or taught trajectories x^d that
/// differ, or different load changes) kDataError unless allow_mismatch; no ε anywhere
/// (kDataError, asks for --epsilon).
FigureSet PaperFigures(const session::Session& without, const RunConfig& without_config,
                       const session::Session& with, const RunConfig& with_config,
                       const PaperOptions& options);

/// PaperFigures of streamed sessions: the same figures, warnings and errors.
FigureSet PaperFigures(const StreamedSession& without, const RunConfig& without_config,
                       const StreamedSession& with, const RunConfig& with_config,
                       const PaperOptions& options);

/// The standard set for one session: tracking errors, e_A with the ±ε band (no band, with a
/// warning, when no ε is known: neither `epsilon_m` nor the run's config), R with
/// engagement, joint angles vs their references, drive voltages.
FigureSet SessionFigures(const session::Session& s, const RunConfig& config,
                         std::optional<double> epsilon_m);

/// SessionFigures of a streamed session: the same figures and warnings.
FigureSet SessionFigures(const StreamedSession& s, const RunConfig& config,
                         std::optional<double> epsilon_m);

/// Figs. 5–6 from the fuzzy coordinator these parameters build (coord::FuzzyCoordinator's
/// engines, so the curves are the sets the coordinator evaluates): inputs e_A and e_i, and
/// outputs R_i, for both switch states. Variables with identical sets (e_1 ≡ e_2, R_1 ≡ R_2)
/// share a panel. The output sets are the same in both states; each state's Fig. 6 panel
/// also draws that state's e_A Z set (dashed, series "e_A Z (STATE)"; NaN outside R's range
/// for the R curves) and marks its band (ε or hε), so the two panels show what differs.
/// `source` names where the parameters came from (figure title).
FigureSet MembershipFigures(const coord::CoordinatorParams<double>& params,
                            const std::string& source);

/// Metrics vs ε of an ε sweep's summary.csv (session::ReadSummaryCsv): sweep_tracking (RMS and
/// max tracking errors) and sweep_coordination (max |e_A|, time fractions, switches, RMS R),
/// one line per metric and group (session, mode, coordinator), the legend naming the group.
/// Runs that are not complete (status or source_status other than complete) are refused
/// (kDataError listing them) unless include_incomplete, which draws them as lines of their
/// own marked "[not complete]" (dotted). Two rows of one group at one ε (summaries of
/// equally named sessions without a source path, concatenated) cannot be grouped:
/// kDataError. A summary without a status column is drawn with a warning.
FigureSet SweepFigures(const std::vector<session::SummaryRow>& rows, const std::string& source,
                       bool include_incomplete = false);

/// Measured vs simulated joint angles (both robots, both joints) and their difference, on
/// the samples the two sessions share (matched by tick). Different rates: kDataError.
FigureSet FitFigures(const session::Session& measured, const session::Session& simulated);

}  // namespace fhc::plot
