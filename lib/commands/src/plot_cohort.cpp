// fhc-plot cohort: the per-subject cohort table of a sweep's summary.csv (lib/plot cohort.h).
#include <cmath>
#include <exception>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

#include "common.h"
#include "fhc/commands/commands.h"
#include "fhc/core/atomic_file.h"
#include "fhc/plot/cohort.h"
#include "fhc/plot/figure_files.h"
#include "fhc/session/summary_csv.h"
#include "plot_manifest.h"

namespace fhc::commands {

using cli::Arg;
using cli::OptionSpec;
using cli::UsageError;

const cli::OptionTable& PlotCohortOptions() {
  static const std::vector<OptionSpec> specs = {
      {"out", 'o', Arg::kRequired, "DIR", "directory for cohort.csv and cohort.md (created)"},
      {"threshold", 0, Arg::kRequired, "PCT",
       "percent of a run's time with |e_A| > ε that counts as within tolerance (0 < PCT ≤ "
       "100; 1 or 1%)",
       "1"},
      {"manifest", 0, Arg::kRequired, "FILE",
       "the cohort manifest the sweep was made from: the summary must hold runs of exactly its "
       "sessions (by source path; a session missing or extra is exit 65), and a row's subject "
       "is its manifest row's"},
  };
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-plot cohort", "SUMMARY.csv [--manifest FILE] --out DIR [options]",
      "The cohort table of an ε sweep (fhc-replay's summary.csv, or a merged one): one row per "
      "subject (subject_id), mode and coordinator, then one '(all)' row per mode and "
      "coordinator over every session. Columns: sessions, the ε list (count, min, max), "
      "epsilon_below_mm — the smallest swept ε from which on (at it and every larger swept ε) "
      "every session of the subject spends less than --threshold of its time with |e_A| > ε, "
      "or 'none' — and at at_epsilon_mm (that ε, or the largest swept ε when none) max |e_A| "
      "(max over sessions), the engaged time (mean) and the time outside ε (worst session). "
      "Written to DIR/cohort.csv and DIR/cohort.md (each under a temporary name, renamed when "
      "complete); the markdown also goes to stdout unless -q. Refused (exit 65): runs that are "
      "not complete, rows that cannot be grouped (two rows of one session and coordinator at "
      "one ε), sessions without a subject_id, sessions of one subject swept at different ε "
      "lists.",
      specs,
      "Exit codes: 0 ok, 64 bad command line, 65 unusable or mismatched data, 66 missing "
      "summary, 73 cannot create DIR, 74 I/O error."));
  return table;
}

namespace {

// --threshold PCT: a percentage, with or without a trailing '%'.
double ThresholdFraction(const std::string& text) {
  std::string number = text;
  if (!number.empty() && number.back() == '%') number.pop_back();
  std::size_t used = 0;
  double pct = std::nan("");
  try {
    pct = std::stod(number, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (number.empty() || used != number.size() || !(pct > 0.0 && pct <= 100.0)) {
    throw UsageError("--threshold: expected a percentage in (0, 100], e.g. 1 or 0.5%, got '" +
                     text + "'");
  }
  return pct / 100.0;
}

}  // namespace

ExitCode RunPlotCohort(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotCohortOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  detail::Verbose verbose(table, args, err);
  if (args.positionals().empty()) throw UsageError("missing SUMMARY.csv; see --help");
  if (args.positionals().size() > 1) {
    throw UsageError("unexpected argument '" + args.positionals()[1] + "'");
  }
  const std::optional<std::string> dir_arg = args.Get("out");
  if (!dir_arg || dir_arg->empty()) throw UsageError("--out DIR is required");
  const double threshold = ThresholdFraction(args.Get("threshold").value_or("1"));
  const std::filesystem::path csv = args.positionals()[0];
  const plot::CohortTable cohort = verbose.Step("table", [&] {
    std::vector<session::SummaryRow> rows = session::ReadSummaryCsv(csv);
    std::string source = csv.string();
    if (const auto manifest = args.Get("manifest")) {
      rows = detail::RowsOfManifest(std::move(rows), csv, *manifest);
      source += " (manifest " + *manifest + ")";
    }
    return plot::MakeCohortTable(rows, source, threshold);
  });
  for (const std::string& w : cohort.warnings) err << plot::kPlotTool << ": warning: " << w << "\n";
  const std::filesystem::path dir = *dir_arg;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw Error(ExitCode::kCantCreate, dir.string() + ": cannot create: " + ec.message());
  }
  const std::string markdown = plot::FormatCohortMarkdown(cohort);
  WriteFileAtomically(dir / "cohort.csv", plot::FormatCohortCsv(cohort));
  WriteFileAtomically(dir / "cohort.md", markdown);
  if (!args.quiet()) out << markdown;
  return ExitCode::kOk;
}

}  // namespace fhc::commands
