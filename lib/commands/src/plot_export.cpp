// fhc-plot export: a session as a MATLAB v7.3 .mat file (lib/matfile has the layout).
#include <filesystem>
#include <ostream>

#include "common.h"
#include "fhc/commands/commands.h"
#include "fhc/matfile/session_mat.h"
#include "fhc/plot/figure_files.h"

namespace fhc::commands {

using cli::Arg;
using cli::OptionSpec;
using cli::UsageError;

const cli::OptionTable& PlotExportOptions() {
  static const std::vector<OptionSpec> specs = {
      {"out", 'o', Arg::kRequired, "FILE", "the file to write (FILE.mat)"},
      {"format", 0, Arg::kRequired, "FORMAT", "output format: mat (MATLAB v7.3, HDF5-based)",
       "mat"},
      {"force", 'f', Arg::kNone, "", "replace an existing FILE"},
  };
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-plot export", "SESSION --out FILE.mat [options]",
      "A session for MATLAB and Octave: one MATLAB v7.3 (HDF5-based) file, S = load(FILE): "
      "every samples.csv column as an N×1 variable of its name (double; int64 for tick, "
      "counts, engaged_*, overruns, fault), units.<column> and meaning.<column>, events "
      "(count, t, kind as a char matrix, detail.e1…), config (the resolved config as a "
      "struct) and metadata (tool, version, times, backend, rate_hz, status, samples, "
      "summary, config_yaml: the config as YAML text). The file is written under a "
      "temporary name beside FILE and renamed when complete. A session that is not complete "
      "is exported with its status in metadata.status and a warning.",
      specs,
      "Exit codes: 0 ok, 64 bad command line, 65 unusable session, 66 missing session, "
      "73 FILE exists (without --force) or cannot be created, 74 I/O error."));
  return table;
}

ExitCode RunPlotExport(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotExportOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  detail::Verbose verbose(table, args, err);
  if (args.positionals().empty()) throw UsageError("missing SESSION; see --help");
  if (args.positionals().size() > 1) {
    throw UsageError("unexpected argument '" + args.positionals()[1] + "'");
  }
  const std::string format = args.Get("format").value_or("mat");
  if (format != "mat") throw UsageError("--format: unknown format '" + format + "' (mat)");
  const std::optional<std::string> file = args.Get("out");
  if (!file || file->empty()) throw UsageError("--out FILE.mat is required");
  const std::filesystem::path target = *file;
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::symlink_status(target, ec)) && !args.Has("force")) {
    throw Error(ExitCode::kCantCreate, target.string() + ": exists (--force replaces it)");
  }
  // Streamed: the session is read a chunk of rows at a time as the columns are written, so
  // memory does not grow with its length.
  const matfile::MatExportStats stats = verbose.Step(
      "export", [&] { return matfile::ExportSessionMat(args.positionals()[0], target); });
  for (const std::string& w : stats.warnings) {
    err << plot::kPlotTool << ": warning: " << w << "\n";
  }
  if (args.verbose()) {
    err << plot::kPlotTool << ": " << stats.columns << " columns × " << stats.rows << " rows, "
        << stats.events << " events\n";
  }
  if (!args.quiet()) out << target.string() << "\n";
  return ExitCode::kOk;
}

}  // namespace fhc::commands
