// fhc-plot (DESIGN §9–10): one Run… function per subcommand, each with its own option
// table; lib/plot builds and writes the figures.
//
//   fhc-plot paper --without S0 --with S1 --out DIR   Figs. 8–15, overlays, e_A, R
//   fhc-plot session S --out DIR                      the standard set of one session
//   fhc-plot mf [CONFIG] --out DIR                    Figs. 5–6 of the configured coordinator
//   fhc-plot sweep summary.csv --out DIR              metrics vs ε (fhc-replay)
//   fhc-plot cohort summary.csv --out DIR             the cohort table (plot_cohort.cpp)
//   fhc-plot fit PLANT.yaml SESSION | MEASURED SIMULATED --out DIR   measured vs simulated
//   fhc-plot export SESSION --out FILE.mat            the session as MATLAB v7.3 (plot_export.cpp)
//   fhc-plot report OUT                               the reproduction's page (plot_report.cpp)
//   fhc-plot cohort-report OUT                        the cohort workflow's page (plot_report.cpp)
//
// Every figure subcommand takes --format png,svg,pdf, --size WxH[px|mm|in], --dpi,
// --font-size, --no-title, -q, -v, --help. The list of
// files goes to `out`, warnings to `err`. The sessions' configs are decoded here by the one
// session-config reader (experiment::ReadSessionConfig) and reach lib/plot as plain inputs
// (plot::RunConfig, coordinator parameters); the PLANT form of `fit` runs lib/ident's free
// run here and hands the simulated session to plot::FitFigures.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <ostream>
#include <set>
#include <sstream>

#include "common.h"
#include "fhc/commands/commands.h"
#include "fhc/config/binder.h"
#include "fhc/coord/params.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/number_format.h"
#include "fhc/core/paths.h"
#include "fhc/core/units.h"
#include "fhc/experiment/manifest.h"
#include "fhc/experiment/resolve.h"
#include "fhc/experiment/session_config.h"
#include "fhc/ident/data.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/run_fit.h"
#include "fhc/ident/validation.h"
#include "fhc/plot/cohort.h"
#include "fhc/plot/figure_files.h"
#include "fhc/plot/figure_sets.h"
#include "fhc/replay/sweep.h"
#include "fhc/session/session.h"
#include "plot_manifest.h"

namespace fhc::commands {
namespace {

using cli::Arg;
using cli::OptionSpec;
using cli::UsageError;
using plot::FigureSet;
using plot::kPlotTool;
using plot::OutputOptions;

constexpr OptionSpec kOutputOptions[] = {
    {"out", 'o', Arg::kRequired, "DIR", "directory for the figures (created if missing)"},
    {"format", 0, Arg::kRequired, "LIST",
     "comma-separated output formats: png, svg, pdf (vector, the figure's physical size)",
     "png,svg"},
    {"size", 0, Arg::kRequired, "WxH[UNIT]",
     "figure size: pixels (1600x1000, 1600x1000px) or physical at --dpi (85x60mm, 3.5x2.5in)",
     "1600x1000"},
    {"dpi", 0, Arg::kRequired, "DPI",
     "resolution for text and line widths (1 pt = DPI/72 px): larger = bigger text", "150"},
    {"font-size", 0, Arg::kRequired, "PT",
     "text size in points (tick labels, axis labels, legends; titles 1.2×)", "10-11 pt"},
    {"figures", 0, Arg::kRequired, "LIST",
     "comma-separated figure names (file stems, e.g. fig08_robot1_x_without) to render; the "
     "others are left out",
     "all"},
    {"no-title", 0, Arg::kNone, "",
     "leave out the figure titles (\"Fig. N. ...\"; a single panel's title is its figure's)"},
};

constexpr const char* kEpilog =
    "Exit codes: 0 ok, 64 bad command line, 65 unusable or mismatched data, 66 missing input, "
    "73 cannot create an output, 74 I/O error, 78 bad config.";

std::vector<OptionSpec> WithOutputOptions(std::initializer_list<OptionSpec> own) {
  std::vector<OptionSpec> specs(own);
  specs.insert(specs.end(), std::begin(kOutputOptions), std::end(kOutputOptions));
  return specs;
}

// --size: "WxH" or "WxHpx" in pixels, "WxHmm" / "WxHin" converted at the render's dpi.
void ParseSize(const std::string& size, plot::RenderOptions& render) {
  double w = 0.0, h = 0.0;
  char x = 0;
  char unit[8] = {0};
  const int n = std::sscanf(size.c_str(), "%lf%c%lf%7s", &w, &x, &h, unit);
  const std::string u = n == 4 ? unit : "";
  double px_per_unit = 0.0;
  if (u.empty() || u == "px") {
    px_per_unit = 1.0;
  } else if (u == "mm") {
    px_per_unit = render.dpi / 25.4;
  } else if (u == "in") {
    px_per_unit = render.dpi;
  }
  if (n < 3 || (x != 'x' && x != 'X') || px_per_unit == 0.0 || !(w > 0.0) || !(h > 0.0) ||
      !std::isfinite(w) || !std::isfinite(h) ||
      (px_per_unit == 1.0 && (w != std::floor(w) || h != std::floor(h)))) {
    throw UsageError(
        "--size: expected WxH in pixels (1600x1000) or with a unit mm, in or px "
        "(85x60mm, 3.5x2.5in), got '" +
        size + "'");
  }
  if (w * px_per_unit > 1e6 || h * px_per_unit > 1e6) {
    throw UsageError("--size: '" + size + "' is too large");
  }
  render.width_px = static_cast<int>(std::lround(w * px_per_unit));
  render.height_px = static_cast<int>(std::lround(h * px_per_unit));
}

struct Command {
  cli::ParsedArgs args;
  OutputOptions output;
  std::filesystem::path dir;
  std::unique_ptr<detail::Verbose> verbose;
};

// Parses argv with `table`; returns false when --help/--version answered the call.
bool ParseCommand(const cli::OptionTable& table, int argc, char** argv, std::size_t positionals_min,
                  std::size_t positionals_max, std::ostream& out, std::ostream& err, Command& cmd) {
  std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return false;
  cmd.args = std::move(*parsed);
  cmd.verbose = std::make_unique<detail::Verbose>(table, cmd.args, err);
  const std::size_t n = cmd.args.positionals().size();
  if (n < positionals_min) throw UsageError("missing argument(s); see --help");
  if (n > positionals_max) {
    throw UsageError("unexpected argument '" + cmd.args.positionals()[positionals_max] + "'");
  }
  const std::optional<std::string> dir = cmd.args.Get("out");
  if (!dir || dir->empty()) throw UsageError("--out DIR is required");
  cmd.dir = *dir;
  if (const auto format = cmd.args.Get("format")) {
    cmd.output.png = cmd.output.svg = false;
    for (const std::string& f : cli::SplitList(*format, "--format")) {
      if (f == "png") {
        cmd.output.png = true;
      } else if (f == "svg") {
        cmd.output.svg = true;
      } else if (f == "pdf") {
        cmd.output.pdf = true;
      } else {
        throw UsageError("--format: unknown format '" + f + "' (png, svg, pdf)");
      }
    }
  }
  if (const auto dpi = cmd.args.GetDouble("dpi")) cmd.output.render.dpi = *dpi;
  if (const auto size = cmd.args.Get("size")) ParseSize(*size, cmd.output.render);
  if (const auto pt = cmd.args.GetDouble("font-size")) {
    cmd.output.render.label_pt = cmd.output.render.tick_pt = cmd.output.render.legend_pt = *pt;
    cmd.output.render.title_pt = 1.2 * *pt;
  }
  cmd.output.no_title = cmd.args.Has("no-title");
  // Text that would overlap other text or leave the image is refused, never drawn.
  cmd.output.render.refuse_overlapping_text = true;
  try {
    cmd.output.render.Validate();
  } catch (const Error& e) {
    throw UsageError(std::string("--size/--dpi/--font-size: ") + e.what());
  }
  return true;
}

std::optional<double> EpsilonOption(const cli::ParsedArgs& args) {
  return args.GetQuantity("epsilon", coord::kEpsilonQuantity);
}

// What a session's config says that its figures use, read by the one session-config
// reader; errors are prefixed with "role: " (e.g. "--with: ") when `role` is not empty.
plot::RunConfig ReadRunConfig(const session::Session& s, const std::string& role) {
  experiment::SessionConfig read;
  try {
    read = experiment::ReadSessionConfig(s);
  } catch (const Error& e) {
    throw Error(e.code(), (role.empty() ? "" : role + ": ") + e.what());
  }
  plot::RunConfig run;
  run.load_changes_s = experiment::LoadChangeTimes(s, read);
  if (read.has_config) {
    run.epsilon_m = read.config.control.coordinator_params.epsilon;
    run.coordinator = std::string(config::EnumName(read.config.control.coordinator));
    run.exercise = config::WriteConfig(read.config.exercise);
  }
  return run;
}

// The figures --figures names, in the set's order; a name the set does not have is a usage
// error listing the names it has.
FigureSet SelectFigures(const FigureSet& all, const cli::ParsedArgs& args) {
  const std::optional<std::string> list = args.Get("figures");
  if (!list) return all;
  const std::vector<std::string> names = cli::SplitList(*list, "--figures");
  FigureSet set;
  set.warnings = all.warnings;
  for (const std::string& name : names) {
    const bool known = std::any_of(all.figures.begin(), all.figures.end(),
                                   [&](const auto& f) { return f.stem == name; });
    if (!known) {
      std::string have;
      for (const auto& f : all.figures) have += (have.empty() ? "" : ", ") + f.stem;
      throw UsageError("--figures: no figure '" + name + "' here (" + have + ")");
    }
  }
  for (const auto& f : all.figures) {
    if (std::find(names.begin(), names.end(), f.stem) != names.end()) set.figures.push_back(f);
  }
  return set;
}

ExitCode Finish(const FigureSet& all, const Command& cmd, std::ostream& out, std::ostream& err) {
  const FigureSet set = SelectFigures(all, cmd.args);
  std::vector<std::string> warnings = set.warnings;
  const std::vector<std::filesystem::path> files = cmd.verbose->Step(
      "render", [&] { return plot::WriteFigureSet(set, cmd.dir, cmd.output, &warnings); });
  for (const std::string& w : warnings) err << kPlotTool << ": warning: " << w << "\n";
  if (!cmd.args.quiet()) {
    for (const auto& f : files) out << f.string() << "\n";
  }
  return ExitCode::kOk;
}

}  // namespace

const cli::OptionTable& PlotPaperOptions() {
  static const std::vector<OptionSpec> specs = WithOutputOptions({
      {"without", 0, Arg::kRequired, "SESSION", "session recorded without coordination"},
      {"with", 0, Arg::kRequired, "SESSION", "session recorded with the coordinator"},
      {"epsilon", 'E', Arg::kRequired, "MM",
       "tolerance ε for the ±ε band, a bare number in mm (or 3mm, 0.003m)",
       "from the --with session's config"},
      {"allow-mismatch", 0, Arg::kNone, "",
       "plot sessions of different exercises or load changes (a warning instead of an error)"},
  });
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-plot paper", "--without SESSION --with SESSION --out DIR [options]",
      "The paper's Figs. 8–15: tracking errors e_i = x_i − x_i^d (mm) of robot 1 and 2 along X "
      "and Y, without and with coordination, each pair on a shared y scale "
      "(fig08_robot1_x_without … fig15_robot2_y_with), an overlay of each pair "
      "(overlay_robot*_*), the connection error e_A with the ±ε band of both runs "
      "(connection_error_*), and R_1/R_2 with the engaged intervals shaded (compensation_with). "
      "The load-change instant (session events and the exercise's load events) is marked on "
      "every time plot. The two sessions must be the same exercise at the same rate. Each "
      "session is read once; past 65,536 rows its drawn columns go to unnamed temporary files "
      "in $TMPDIR (216 bytes per row, removed however fhc-plot ends); an unusable $TMPDIR "
      "exits 74.",
      specs, kEpilog));
  return table;
}

ExitCode RunPlotPaper(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotPaperOptions();
  Command cmd;
  if (!ParseCommand(table, argc, argv, 0, 0, out, err, cmd)) return ExitCode::kOk;
  const std::optional<std::string> without = cmd.args.Get("without");
  const std::optional<std::string> with = cmd.args.Get("with");
  if (!without || !with) throw UsageError("both --without SESSION and --with SESSION are needed");
  std::error_code ec;
  if (std::filesystem::equivalent(*without, *with, ec)) {
    throw UsageError("--without and --with name the same session '" + *with + "'");
  }
  plot::PaperOptions options;
  options.epsilon_m = EpsilonOption(cmd.args);  // a usage error before any session is read
  // Each session is read once, a chunk at a time: memory does not grow with its length.
  const plot::StreamedSession s0 = plot::LoadStreamedSession(*without, "--without");
  const plot::StreamedSession s1 = plot::LoadStreamedSession(*with, "--with");
  options.allow_mismatch = cmd.args.Has("allow-mismatch");
  const plot::RunConfig c0 = ReadRunConfig(s0.info(), "--without");
  const plot::RunConfig c1 = ReadRunConfig(s1.info(), "--with");
  return Finish(plot::PaperFigures(s0, c0, s1, c1, options), cmd, out, err);
}

const cli::OptionTable& PlotSessionOptions() {
  static const std::vector<OptionSpec> specs = WithOutputOptions({
      {"epsilon", 'E', Arg::kRequired, "MM",
       "tolerance ε for the ±ε band, a bare number in mm (or 3mm, 0.003m)",
       "from the session's config"},
      {"manifest", 0, Arg::kRequired, "FILE",
       "every session of a cohort manifest (CSV: session, subject, plant, tags) instead of "
       "SESSION, each into DIR/<id>/ (id as fhc-replay's run names: the directory name, with "
       "parents where names repeat), and DIR/index.csv + DIR/index.md listing them"},
  });
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-plot session", "(SESSION | --manifest FILE) --out DIR [options]",
      "The standard figures of one session: tracking_errors (e_i of both robots along X and "
      "Y), connection_error (e_A with the ±ε band), compensation (R_1, R_2, engaged intervals "
      "shaded), joint_angles (q vs q_ref) and voltages (u), the load change marked. The "
      "session is read once; past 65,536 rows its drawn columns go to unnamed temporary files "
      "in $TMPDIR (216 bytes per row, removed however fhc-plot ends); an unusable $TMPDIR "
      "exits 74.",
      specs, kEpilog));
  return table;
}

namespace {

// The standard set of one session into cmd.dir.
ExitCode PlotOneSession(const std::string& dir, const Command& cmd,
                        const std::optional<double>& epsilon, std::ostream& out,
                        std::ostream& err) {
  const plot::StreamedSession s = plot::LoadStreamedSession(dir, "");
  return Finish(plot::SessionFigures(s, ReadRunConfig(s.info(), ""), epsilon), cmd, out, err);
}

// fhc-plot session --manifest FILE: each row's session through PlotOneSession into
// DIR/<id>/ (replay::SessionIds: never two sessions into one directory), then the index of
// what was drawn (written last, each file whole: no index means the loop did not finish).
ExitCode PlotManifestSessions(Command& cmd, const std::optional<double>& epsilon, std::ostream& out,
                              std::ostream& err) {
  if (!cmd.args.positionals().empty()) {
    throw UsageError("give SESSION or --manifest FILE, not both");
  }
  const std::filesystem::path manifest = *cmd.args.Get("manifest");
  const std::vector<experiment::ManifestEntry> rows =
      experiment::ReadManifest(manifest, experiment::ManifestPlants::kOutputs);
  std::vector<std::filesystem::path> sessions;
  for (const auto& row : rows) sessions.push_back(row.session);
  const std::vector<std::string> ids = replay::SessionIds(sessions);
  const std::filesystem::path root = cmd.dir;
  std::string csv = "id,session,subject,tags,figures\n";
  std::string md = "# Session figures of " + manifest.string() +
                   "\n\nOne directory per session of the manifest (`fhc-plot session "
                   "--manifest`); subject and tags as the manifest lists them.\n\n"
                   "| id | subject | tags | session | figures |\n|---|---|---|---|---|\n";
  auto cell = [](std::string text) {
    for (std::size_t p = 0; (p = text.find('|', p)) != std::string::npos; p += 2)
      text.replace(p, 1, "\\|");
    return text;
  };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    cmd.dir = root / ids[i];
    try {
      PlotOneSession(rows[i].session.string(), cmd, epsilon, out, err);
    } catch (const Error& e) {
      throw Error(e.code(),
                  manifest.string() + ":" + std::to_string(rows[i].line) + ": " + e.what());
    }
    std::set<std::string> stems;
    std::error_code ec;
    for (const auto& f : std::filesystem::directory_iterator(cmd.dir, ec)) {
      if (f.is_regular_file()) stems.insert(f.path().stem().string());
    }
    std::string tags, figures, links;
    for (const std::string& t : rows[i].tags) tags += (tags.empty() ? "" : ";") + t;
    for (const std::string& f : stems) {
      figures += (figures.empty() ? "" : ";") + f;
      const std::string file = ids[i] + "/" + f +
                               (cmd.output.png   ? ".png"
                                : cmd.output.svg ? ".svg"
                                                 : ".pdf");
      links += (links.empty() ? "" : ", ") + std::string("[") + f + "](" + file + ")";
    }
    csv += session::CsvField(ids[i]) + "," + session::CsvField(rows[i].session.string()) + "," +
           session::CsvField(rows[i].subject) + "," + session::CsvField(tags) + "," +
           session::CsvField(figures) + "\n";
    md += "| " + cell(ids[i]) + " | " + cell(rows[i].subject) + " | " + cell(tags) + " | " +
          cell(rows[i].session.string()) + " | " + cell(links) + " |\n";
  }
  cmd.dir = root;
  WriteFileAtomically(root / "index.csv", csv, ExitCode::kCantCreate);
  WriteFileAtomically(root / "index.md", md, ExitCode::kCantCreate);
  if (!cmd.args.quiet()) {
    out << (root / "index.csv").string() << "\n" << (root / "index.md").string() << "\n";
  }
  return ExitCode::kOk;
}

}  // namespace

ExitCode RunPlotSession(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotSessionOptions();
  Command cmd;
  if (!ParseCommand(table, argc, argv, 0, 1, out, err, cmd)) return ExitCode::kOk;
  const std::optional<double> epsilon = EpsilonOption(cmd.args);  // before the session is read
  if (cmd.args.Has("manifest")) return PlotManifestSessions(cmd, epsilon, out, err);
  if (cmd.args.positionals().empty()) throw UsageError("missing SESSION (or --manifest FILE)");
  return PlotOneSession(cmd.args.positionals()[0], cmd, epsilon, out, err);
}

const cli::OptionTable& PlotMembershipOptions() {
  static const std::vector<OptionSpec> specs = WithOutputOptions({});
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-plot mf", "[CONFIG] --out DIR [options]",
      "The fuzzy coordinator's membership functions (Figs. 5–6) for both switch states: "
      "fig05_input_membership (e_A with its band ε when disengaged and h·ε when engaged, e_i) "
      "and fig06_output_membership (R_i). CONFIG is a control YAML or a session directory "
      "(its resolved config), read as fhc-capture reads them: the coordinator is the control "
      "file's `coordinator` section (control.coordinator of a session; keys type, epsilon, "
      "release_ratio, zero_band, error_slope, band_slope, r_max, output_width; SI or with "
      "units, e.g. \"3 mm\"). Without CONFIG the shipped configs/control.yaml is used when it "
      "exists, otherwise the coordinator's built-in defaults (ε = 3 mm as in the paper).",
      specs, kEpilog));
  return table;
}

namespace {

// The coordinator a control file (as fhc-capture --control reads it) or a session's config
// configures; `notes` gets what was not found.
struct ConfiguredCoordinator {
  coord::CoordinatorParams<double> params;
  coord::CoordinatorType type = coord::CoordinatorType::kFuzzy;
  std::string source;  ///< empty: the defaults
};

ConfiguredCoordinator ReadConfiguredCoordinator(const std::filesystem::path& file,
                                                std::vector<std::string>& notes) {
  ConfiguredCoordinator c;
  if (std::filesystem::is_directory(file)) {
    const session::Session s = plot::LoadSession(file.string(), "");
    const experiment::SessionConfig read = experiment::ReadSessionConfig(s);
    if (!read.has_config) {
      notes.push_back(file.string() +
                      ": the session has no config: showing the coordinator "
                      "defaults");
      return c;
    }
    c.params = read.config.control.coordinator_params;
    c.type = read.config.control.coordinator;
    c.source = "session " + file.filename().string();
    return c;
  }
  if (!std::filesystem::exists(file))
    throw Error(ExitCode::kNoInput, file.string() + ": no such config file or session");
  experiment::ConfigSources sources;
  sources.control_file = file;
  const experiment::ResolvedConfig resolved = experiment::ResolveConfig(sources);
  const YAML::Node control = resolved.document.root()["control"];
  if (!control.IsMap() || !control["coordinator"].IsDefined()) {
    notes.push_back(file.string() + ": no coordinator section: showing the coordinator defaults");
    return c;
  }
  c.params = resolved.config.control.coordinator_params;
  c.type = resolved.config.control.coordinator;
  c.source = file.filename().string();
  return c;
}

// Figs. 5–6 of the coordinator configured in `config_file`; nullopt: the shipped
// configs/control.yaml when it exists, otherwise the coordinator's defaults. What was not
// found, or a non-fuzzy coordinator, is in the set's warnings.
FigureSet ConfiguredMembershipFigures(const std::optional<std::filesystem::path>& config_file) {
  std::vector<std::string> notes;
  std::filesystem::path file;
  if (config_file) {
    file = *config_file;
  } else {
    try {
      file = ResolveShipped("control", "configs", ".yaml");
    } catch (const Error&) {
      notes.push_back("no shipped configs/control.yaml found: showing the coordinator defaults");
    }
  }
  ConfiguredCoordinator c;
  if (!file.empty()) c = ReadConfiguredCoordinator(file, notes);
  const std::string source = c.source.empty() ? "coordinator defaults" : c.source;
  if (c.type != coord::CoordinatorType::kFuzzy) {
    notes.push_back(source + " configures the '" + std::string(config::EnumName(c.type)) +
                    "' coordinator; these are the sets the fuzzy coordinator would use with "
                    "its parameters");
  }
  FigureSet set = plot::MembershipFigures(c.params, source);
  set.warnings.insert(set.warnings.begin(), notes.begin(), notes.end());
  return set;
}

}  // namespace

ExitCode RunPlotMembership(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotMembershipOptions();
  Command cmd;
  if (!ParseCommand(table, argc, argv, 0, 1, out, err, cmd)) return ExitCode::kOk;
  std::optional<std::filesystem::path> config;
  if (!cmd.args.positionals().empty()) config = cmd.args.positionals()[0];
  const FigureSet set = ConfiguredMembershipFigures(config);
  return Finish(set, cmd, out, err);
}

const cli::OptionTable& PlotSweepOptions() {
  static const std::vector<OptionSpec> specs = WithOutputOptions({
      {"include-incomplete", 0, Arg::kNone, "",
       "draw runs that are not complete (status or source_status in summary.csv other than "
       "complete) as lines of their own, dotted and marked [not complete], instead of refusing "
       "the summary (--group session only: a mean takes complete runs only)"},
      {"group", 0, Arg::kRequired, "session|subject|cohort",
       "what a line stands for: one session (by its source path), mode and coordinator; "
       "subject: the mean ± SD (bars) over the sessions of each subject_id, per mode and "
       "coordinator; cohort: the mean ± SD over all sessions, per mode and coordinator. A mean "
       "needs every session of it swept at one ε list (else exit 65)",
       "session"},
      {"manifest", 0, Arg::kRequired, "FILE",
       "the cohort manifest the sweep was made from: the summary must hold runs of exactly its "
       "sessions (by source path; a session missing or extra is exit 65), and a row's subject "
       "is its manifest row's"},
  });
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-plot sweep", "SUMMARY.csv [--manifest FILE] --out DIR [options]",
      "Metrics of an ε sweep (fhc-replay's summary.csv) against ε, one line per metric and per "
      "session, mode and coordinator (the legend names them): sweep_tracking (RMS and max "
      "tracking error per robot and axis) and sweep_coordination (max |e_A|, time with |e_A| > "
      "ε, engaged time, switch count, RMS compensation). Columns are found by header name: "
      "epsilon_mm, coordinator, rms_e{1,2}_{x,y}_mm, max_e{1,2}_{x,y}_mm, max_eA_mm, "
      "frac_outside, engaged_frac, switches, rms_R_mm (a length column without _mm is read in "
      "m); session, source, mode, status and source_status when present. A summary with runs "
      "that are not complete is refused (exit 65) unless --include-incomplete; so is one whose "
      "rows cannot be grouped into lines (two rows of one session and coordinator at one ε), "
      "and, for --group subject or cohort, one whose sessions of a group were swept at "
      "different ε lists or (subject) name no subject.",
      specs, kEpilog));
  return table;
}

ExitCode RunPlotSweep(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotSweepOptions();
  Command cmd;
  if (!ParseCommand(table, argc, argv, 1, 1, out, err, cmd)) return ExitCode::kOk;
  const std::filesystem::path csv = cmd.args.positionals()[0];
  plot::SweepOptions options;
  options.include_incomplete = cmd.args.Has("include-incomplete");
  const std::string group = cmd.args.Get("group").value_or("session");
  if (group == "session") {
    options.grouping = plot::SweepGrouping::kSession;
  } else if (group == "subject") {
    options.grouping = plot::SweepGrouping::kSubject;
  } else if (group == "cohort") {
    options.grouping = plot::SweepGrouping::kCohort;
  } else {
    throw UsageError("--group: unknown grouping '" + group + "' (session, subject, cohort)");
  }
  if (options.include_incomplete && options.grouping != plot::SweepGrouping::kSession) {
    throw UsageError(
        "--include-incomplete draws runs as lines of their own: --group session "
        "only (a mean takes complete runs only)");
  }
  std::vector<session::SummaryRow> rows = session::ReadSummaryCsv(csv);
  std::string source = csv.filename().string();
  if (const auto manifest = cmd.args.Get("manifest")) {
    rows = detail::RowsOfManifest(std::move(rows), csv, *manifest);
    source += ", manifest " + std::filesystem::path(*manifest).filename().string();
  }
  return Finish(plot::SweepFigures(rows, source, options), cmd, out, err);
}

namespace {

// The session `measured` as the fitted plant would have run it: each robot's joint angles
// replaced by lib/ident's windowed free run of its fitted model on the logged commands
// (validation.h FreeRun: each window starts from its estimated state, so a back-EMF-driven
// joint's slow drift does not hide the dynamics), on the samples its whole windows cover.
session::Session SimulateFittedPlant(const std::filesystem::path& plant,
                                     const session::Session& measured, double window) {
  const ident::SessionRig session_rig = ident::ReadSessionRig(measured);
  session::Session simulated = measured;
  std::size_t n = measured.records.size();
  for (int r = 0; r < 2; ++r) {
    const model::RigParams& rig = session_rig.rig;
    const model::RobotModel m = ident::LoadPlantModel(plant, rig, r);
    const ident::RobotSeries series =
        ident::ToDaqVolts(ident::ExtractRobotSeries(measured.records, r, false), rig.robot[r]);
    const std::vector<model::Vector2> q =
        ident::FreeRun(series, ident::ParamsOf(m), ident::StructureOf(rig.robot[r]),
                       ident::NoiseSigma(rig, r), window);
    n = std::min(n, q.size());
    for (std::size_t k = 0; k < q.size(); ++k) {
      simulated.records[k].robot[r].q = {q[k](0), q[k](1)};
    }
  }
  simulated.records.resize(n);
  simulated.dir = measured.dir.string() + " on " + plant.filename().string();
  return simulated;
}

}  // namespace

const cli::OptionTable& PlotFitOptions() {
  static const std::vector<OptionSpec> specs = WithOutputOptions(
      {{"window", 0, cli::Arg::kRequired, "S",
        "PLANT form: free-run window in seconds (each starts from its estimated state)", "1"}});
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-plot fit", "(PLANT.yaml SESSION | MEASURED SIMULATED) --out DIR [options]",
      "Measured vs simulated joint angles on validation data (fit_joint_angles) and their "
      "difference (fit_residual). PLANT.yaml SESSION: the robots fitted by fhc-fit are run "
      "free on SESSION's logged commands (windowed free run, as fhc-fit validates; the rig "
      "structure comes from SESSION's config). MEASURED SIMULATED: two sessions of the same "
      "input, the second run on the fitted plant (samples matched by tick).",
      specs, kEpilog));
  return table;
}

ExitCode RunPlotFit(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotFitOptions();
  Command cmd;
  if (!ParseCommand(table, argc, argv, 2, 2, out, err, cmd)) return ExitCode::kOk;
  const std::string a = cmd.args.positionals()[0], b = cmd.args.positionals()[1];
  if (std::filesystem::is_regular_file(b)) {
    throw UsageError("'" + b + "' is a file: the second argument is a session directory");
  }
  if (std::filesystem::is_regular_file(a)) {
    constexpr QuantitySpec kWindow{"the free-run window", "s", "s", 1e-3, 1e5};
    const double window = cmd.args.GetQuantity("window", kWindow).value_or(1.0);
    session::Session measured = plot::LoadSession(b, "measured");
    const session::Session simulated =
        cmd.verbose->Step("free run", [&] { return SimulateFittedPlant(a, measured, window); });
    // The free run covers whole windows only: compare on the span it covers (the figures'
    // time axis shows it), and say so where more than the last partial window is missing.
    const std::size_t recorded = measured.records.size();
    measured.records.resize(simulated.records.size());
    plot::FigureSet set = plot::FitFigures(measured, simulated);
    if (recorded > 0 && simulated.records.size() + 1 < recorded &&
        recorded - simulated.records.size() > recorded / 100) {
      set.warnings.push_back("the free run covers whole " + FormatShortest(window) +
                             " s windows: comparing the first " +
                             std::to_string(simulated.records.size()) + " of " +
                             std::to_string(recorded) + " samples");
    }
    return Finish(set, cmd, out, err);
  }
  const session::Session measured = plot::LoadSession(a, "measured");
  const session::Session simulated = plot::LoadSession(b, "simulated");
  return Finish(plot::FitFigures(measured, simulated), cmd, out, err);
}

const cli::OptionTable& PlotArmOptions() {
  static const std::vector<OptionSpec> specs = WithOutputOptions({});
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-plot arm", "ARM_DIR --out DIR [options]",
      "The identified arm of 'fhc-fit arm' (ARM_DIR/arm_fit.csv, or the CSV itself): figure "
      "arm_fit, the free run of the fitted arm model against the cuff forces estimated from "
      "the robots' load torques, per robot (1: forearm cuff, 2: upper-arm cuff) and axis, the "
      "held-out part and the load events marked; the title names the exercise, the plant and "
      "the fit's verdict. Write it beside arm_report.md with --out ARM_DIR.",
      specs, kEpilog));
  return table;
}

namespace {

// fhc-fit arm's arm_fit.csv as the figure reads it.
struct ArmFitCsv {
  std::map<std::string, std::string> meta;  ///< the "# key: value" lines but load_event
  std::vector<double> events;               ///< [s] the load_event lines
  /// t, F est (1x, 1y, 2x, 2y), F pred (the same), θs, θe, θs true, θe true, held_out.
  std::vector<std::vector<double>> cols = std::vector<std::vector<double>>(14);

  /// meta[key], or `absent` where the file has no such line.
  std::string Meta(const std::string& key, const std::string& absent) const {
    const auto it = meta.find(key);
    return it == meta.end() ? absent : it->second;
  }
};

// Throws kNoInput when `csv` cannot be opened, kDataError (naming the line) when it is not
// an fhc-fit arm CSV, a row is short or a force or angle is not a finite number, or it has
// no samples.
ArmFitCsv ReadArmFitCsv(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  if (!in) throw Error(ExitCode::kNoInput, csv.string() + ": cannot open (run fhc-fit arm first)");
  ArmFitCsv data;
  std::vector<std::vector<double>>& cols = data.cols;
  std::string line;
  int number = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("# ", 0) == 0) {
      const auto colon = line.find(": ");
      if (colon == std::string::npos) continue;
      const std::string key = line.substr(2, colon - 2), value = line.substr(colon + 2);
      if (key == "load_event") {
        data.events.push_back(std::strtod(value.c_str(), nullptr));
      } else {
        data.meta[key] = value;
      }
      continue;
    }
    if (!header) {
      if (line.rfind("t,F1x_est", 0) != 0) {
        throw Error(ExitCode::kDataError,
                    csv.string() + ":" + std::to_string(number) + ": not an fhc-fit arm CSV");
      }
      header = true;
      continue;
    }
    std::stringstream fields(line);
    std::string cell;
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (!std::getline(fields, cell, ',')) {
        throw Error(ExitCode::kDataError,
                    csv.string() + ":" + std::to_string(number) + ": expected 14 fields");
      }
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || (!std::isfinite(v) && c < 11)) {
        throw Error(ExitCode::kDataError, csv.string() + ":" + std::to_string(number) + ": field " +
                                              std::to_string(c + 1) + " '" + cell +
                                              "' is not a finite number");
      }
      cols[c].push_back(v);
    }
  }
  if (!header || cols[0].empty()) {
    throw Error(ExitCode::kDataError, csv.string() + ": no samples");
  }
  return data;
}

// Figure arm_fit: per robot and axis the estimated cuff force and the fitted arm's free run,
// the held-out part shaded and the load events marked; the title names the exercise, the
// verdict and the held-out NRMSE.
plot::Figure ArmFitFigure(const ArmFitCsv& data) {
  const std::vector<std::vector<double>>& cols = data.cols;
  const double held = data.meta.count("held_out_from")
                          ? std::strtod(data.meta.at("held_out_from").c_str(), nullptr)
                          : cols[0].back();
  plot::Figure fig;
  const std::string verdict = data.Meta("verdict", "unknown");
  fig.title = "arm fit: " + data.Meta("exercise", "?") + " — verdict " +
              (verdict == "accepted"   ? verdict
               : verdict == "rejected" ? std::string("REJECTED")
                                       : "REJECTED (" + verdict + ")") +
              (data.meta.count("free_run_diverged_at")
                   ? "; free run DIVERGED at " + data.meta.at("free_run_diverged_at") + " s"
                   : "; held-out NRMSE " + data.Meta("nrmse_percent", "?") + " %");
  fig.cols = 2;
  const char* names[4] = {"robot 1 (forearm cuff), x", "robot 1 (forearm cuff), y",
                          "robot 2 (upper-arm cuff), x", "robot 2 (upper-arm cuff), y"};
  for (int c = 0; c < 4; ++c) {
    plot::Panel panel;
    panel.title = names[c];
    panel.x.label = "time";
    panel.x.unit = "s";
    panel.y.label = "cuff force F";
    panel.y.unit = "N";
    plot::Series est;
    est.x = cols[0];
    est.y = cols[1 + c];
    est.label = "estimated from the robots' torques";
    plot::Series pred;
    pred.x = cols[0];
    pred.y = cols[5 + c];
    pred.label = "identified arm model (free run)";
    pred.style = plot::LineStyle::kDashed;
    panel.series = {est, pred};
    plot::XSpan span;
    span.x_begin = held;
    span.x_end = cols[0].back();
    span.label = "held out";
    // A diverged free run (fhc-fit arm ends its trace there) may stop before the held-out
    // part: nothing to shade.
    if (held < cols[0].back()) panel.spans.push_back(span);
    for (double t : data.events) {
      plot::VerticalMarker marker;
      marker.x = t;
      marker.label = "load change";
      panel.markers.push_back(marker);
    }
    fig.panels.push_back(std::move(panel));
  }
  return fig;
}

}  // namespace

ExitCode RunPlotArm(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotArmOptions();
  Command cmd;
  if (!ParseCommand(table, argc, argv, 1, 1, out, err, cmd)) return ExitCode::kOk;
  std::filesystem::path csv = cmd.args.positionals()[0];
  if (std::filesystem::is_directory(csv)) csv /= "arm_fit.csv";
  const ArmFitCsv data = ReadArmFitCsv(csv);
  plot::FigureSet set;
  set.figures.push_back({"arm_fit", ArmFitFigure(data)});
  if (data.meta.count("plant") && data.Meta("verdict", "unknown") != "accepted") {
    set.warnings.push_back("the arm fit was rejected: see arm.yaml");
  }
  return Finish(set, cmd, out, err);
}

const cli::OptionTable& PlotOptions() {
  static const cli::OptionTable top = detail::Checked(cli::OptionTable(
      kPlotTool, "COMMAND [ARGS] --out DIR [options]",
      "Figures (PNG, SVG, PDF) from fhc sessions, sweeps and configs. Commands:\n"
      "  paper --without S0 --with S1   the paper's Figs. 8–15, overlays, e_A, R\n"
      "  session SESSION | --manifest M the standard set of one session (or of each)\n"
      "  mf [CONFIG]                    membership functions, Figs. 5–6\n"
      "  sweep SUMMARY.csv              metrics vs ε from fhc-replay (per session, subject, "
      "cohort)\n"
      "  cohort SUMMARY.csv             per-subject table: ε for |e_A| > ε under a threshold\n"
      "  fit PLANT.yaml SESSION | MEASURED SIMULATED   measured vs simulated joint angles\n"
      "  arm ARM_DIR                    the identified arm's forces (fhc-fit arm)\n"
      "  export SESSION --out FILE.mat  the session for MATLAB/Octave (v7.3 .mat)\n"
      "  report OUT                     OUT/report.html + report.md of scripts/reproduce-paper.sh\n"
      "  cohort-report OUT              OUT/report.html + report.md of the cohort workflow\n"
      "`fhc-plot COMMAND --help` lists a command's options.",
      {}, kEpilog));
  return top;
}

ExitCode RunPlot(int argc, char** argv, std::ostream& out, std::ostream& err) {
  struct Sub {
    std::string_view name;
    CommandFunction run;
  };
  static constexpr Sub kSubs[] = {
      {"paper", RunPlotPaper},   {"session", RunPlotSession},
      {"mf", RunPlotMembership}, {"sweep", RunPlotSweep},
      {"cohort", RunPlotCohort}, {"fit", RunPlotFit},
      {"arm", RunPlotArm},       {"export", RunPlotExport},
      {"report", RunPlotReport}, {"cohort-report", RunPlotCohortReport}};
  if (argc < 2 || argv[1][0] == '-') {
    if (!detail::ParseOrAnswer(PlotOptions(), argc, argv, out)) return ExitCode::kOk;
    throw UsageError(
        "missing command (paper, session, mf, sweep, cohort, fit, arm, export, report or "
        "cohort-report)");
  }
  const std::string_view name = argv[1];
  for (const Sub& s : kSubs) {
    if (s.name == name) return s.run(argc - 1, argv + 1, out, err);
  }
  throw UsageError(
      "unknown command '" + std::string(name) + "'" +
      " (paper, session, mf, sweep, cohort, fit, arm, export, report or cohort-report)");
}

}  // namespace fhc::commands
