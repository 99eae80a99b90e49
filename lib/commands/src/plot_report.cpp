// fhc-plot report OUT: the reproduction's one page (OUT/report.html, self-contained) and
// OUT/report.md, from the files scripts/reproduce-paper.sh leaves in OUT. lib/plot renders
// (report_page.h); this file reads OUT.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <set>
#include <sstream>

#include "common.h"
#include "fhc/commands/commands.h"
#include "fhc/config/binder.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/number_format.h"
#include "fhc/core/version.h"
#include "fhc/experiment/session_config.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/plot/figure_files.h"
#include "fhc/plot/report_page.h"
#include "fhc/session/summary_csv.h"
#include "plot_manifest.h"

namespace fhc::commands {

using cli::Arg;
using cli::OptionSpec;
using cli::UsageError;
namespace fs = std::filesystem;

namespace {

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Sci(double v) {
  if (!std::isfinite(v)) return "unavailable";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string ReadText(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    throw Error(ExitCode::kNoInput, file.string() + ": missing (run scripts/reproduce-paper.sh)");
  }
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) throw Error(ExitCode::kIoError, file.string() + ": cannot read");
  return text.str();
}

std::string Mm(double m, int digits) { return Fixed(m * 1e3, digits); }

std::string Status(const session::SummaryRow& r) {
  if (r.status.empty()) return "unknown";
  if (r.Complete()) return "complete";
  return r.status + (r.source_status.empty() || r.source_status == "complete"
                         ? ""
                         : " (session " + r.source_status + ")");
}

// The coordinator and ε a captured session ran with, from its own resolved config.
std::string CapturedWith(const session::SummaryRow& r, std::string& exercise,
                         std::vector<std::string>& warnings) {
  if (r.source.empty()) {
    warnings.push_back("metrics row '" + r.session + "' does not name its session");
    return "unknown";
  }
  try {
    const session::Session s = plot::LoadSession(r.source, "");
    const experiment::SessionConfig c = experiment::ReadSessionConfig(s);
    if (!c.has_config) {
      warnings.push_back(r.source + ": the session has no config");
      return "unknown";
    }
    exercise = c.config.exercise.name;
    return std::string(config::EnumName(c.config.control.coordinator)) + ", ε = " +
           FormatShortest(std::round(c.config.control.coordinator_params.epsilon * 1e9) / 1e6) +
           " mm";
  } catch (const Error& e) {
    warnings.push_back(std::string("the captured session of row '") + r.session + "': " + e.what());
    return "unknown";
  }
}

plot::ReportTable ClaimTable(const fs::path& csv, std::vector<std::string>& warnings,
                             std::vector<std::string>& summary) {
  plot::ReportTable t;
  t.title = "Tracking and coordination (captured sessions)";
  t.note = "Each captured session's metrics (fhc-replay --mode signal on the logged errors, " +
           csv.filename().string() +
           "): the coordinator and ε it was captured with (its session.yaml), RMS and max tracking "
           "error per robot and axis, max |e_A|, and the fraction of time with |e_A| > ε. Lengths "
           "in mm.";
  t.header = {"session",       "captured with", "RMS e_1 x / y", "RMS e_2 x / y", "max e_1 x / y",
              "max e_2 x / y", "max |e_A|",     "frac outside",  "status"};
  const std::vector<session::SummaryRow> rows = session::ReadSummaryCsv(csv);
  if (rows.empty()) throw Error(ExitCode::kDataError, csv.string() + ": no rows");
  std::string exercise;
  for (const session::SummaryRow& r : rows) {
    const std::string with = CapturedWith(r, exercise, warnings);
    if (!r.Complete()) warnings.push_back("session '" + r.session + "' is " + Status(r));
    t.rows.push_back({r.session, with, Mm(r.rms_e[0][0], 3) + " / " + Mm(r.rms_e[0][1], 3),
                      Mm(r.rms_e[1][0], 3) + " / " + Mm(r.rms_e[1][1], 3),
                      Mm(r.max_e[0][0], 2) + " / " + Mm(r.max_e[0][1], 2),
                      Mm(r.max_e[1][0], 2) + " / " + Mm(r.max_e[1][1], 2), Mm(r.max_e_a, 2),
                      Fixed(r.frac_outside, 4), Status(r)});
    summary.push_back("Captured session " + r.session + ": " + with +
                      (exercise.empty() ? "" : ", exercise " + exercise) + ", " +
                      FormatShortest(r.samples) + " samples.");
  }
  return t;
}

plot::ReportTable SweepTable(const fs::path& csv, std::vector<std::string>& warnings) {
  plot::ReportTable t;
  t.title = "ε sweep";
  t.note = "fhc-replay over a range of ε (" + csv.filename().string() +
           "), one row per session, mode, coordinator and ε. Lengths in mm.";
  t.header = {"session",      "mode",         "coordinator", "ε",     "max |e_A|",
              "frac outside", "engaged frac", "switches",    "RMS R", "status"};
  const std::vector<session::SummaryRow> rows = session::ReadSummaryCsv(csv);
  if (rows.empty()) throw Error(ExitCode::kDataError, csv.string() + ": no rows");
  std::size_t incomplete = 0;
  for (const session::SummaryRow& r : rows) {
    if (!r.Complete()) ++incomplete;
    t.rows.push_back({r.session, r.mode, r.coordinator, Mm(r.epsilon_m, 2), Mm(r.max_e_a, 2),
                      Fixed(r.frac_outside, 4), Fixed(r.engaged_frac, 4),
                      FormatShortest(r.switches), Mm(r.rms_r, 3), Status(r)});
  }
  if (incomplete > 0) {
    warnings.push_back(std::to_string(incomplete) + " of " + std::to_string(rows.size()) +
                       " sweep runs are not complete (status column)");
  }
  return t;
}

std::vector<plot::ReportTable> IdentificationTables(const fs::path& file,
                                                    std::vector<std::string>& warnings) {
  const ident::PlantFile plant = ident::ReadPlantFile(file);
  if (plant.verdict == "rejected") {
    std::string why;
    for (const std::string& r : plant.reasons) why += "; " + r;
    warnings.push_back(file.filename().string() + ": fhc-fit rejected this plant" + why);
  }
  plot::ReportTable p;
  p.title = "Identification: parameters";
  p.note = "fhc-fit (" + file.filename().string() + ", method " + plant.method + ", verdict " +
           (plant.verdict.empty() ? "none recorded" : plant.verdict) + ") on session " +
           plant.source_session +
           ": every parameter's estimate and 1σ (SI units), the simulation's truth where the "
           "session knows it, fixed parameters (from the rig config) and those on a bound.";
  p.header = {"robot", "parameter", "estimate", "σ", "truth", "unit", "fixed", "at bound"};
  plot::ReportTable v;
  v.title = "Identification: validation";
  v.note = "Windowed free run of the fitted model on the validation data (" +
           plant.validation_session +
           "): RMS joint-angle error at the cuff, the sensor noise floor, and their ratio (1 = "
           "as good as the sensors allow; fhc-fit rejects above 3).";
  v.header = {"robot", "free-run RMS (mm)", "noise floor (mm)", "ratio"};
  for (const ident::RobotFit& f : plant.robots) {
    const std::string robot = "robot " + std::to_string(f.robot + 1);
    for (int k = 0; k < ident::kNumParams; ++k) {
      const ident::ParamInfo& info = ident::ParamTable()[static_cast<std::size_t>(k)];
      const bool fixed = f.fixed[static_cast<std::size_t>(k)];
      const bool at_bound = f.at_bound[static_cast<std::size_t>(k)];
      if (at_bound && !fixed) {
        warnings.push_back(robot + " parameter " + std::string(info.name) + " is on its bound");
      }
      p.rows.push_back({robot, std::string(info.name), Sci(f.estimate[static_cast<std::size_t>(k)]),
                        fixed ? "fixed" : Sci(f.sigma[static_cast<std::size_t>(k)]),
                        f.truth ? Sci((*f.truth)[static_cast<std::size_t>(k)]) : "not known",
                        std::string(info.unit), fixed ? "yes" : "no", at_bound ? "YES" : "no"});
    }
    const ident::ValidationReport& r = f.validation;
    if (!(r.noise_floor > 0.0)) {
      throw Error(ExitCode::kDataError, file.string() + ": " + robot + " has no noise floor");
    }
    v.rows.push_back(
        {robot, Fixed(r.free_run_rms_mm, 4), Fixed(r.noise_floor_mm, 4), Fixed(r.ratio(), 3)});
  }
  return {p, v};
}

// provenance.tsv: one "key<TAB>value" a line; "config<TAB>SHA-256<TAB>path" and
// "command<TAB>command line" repeat, in order.
void ReadProvenance(const fs::path& file, plot::ReportPage& page, bool reproduction = true) {
  std::istringstream in(ReadText(file));
  int line_no = 0;
  bool version = false, commit = false;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty()) continue;
    const std::size_t tab = line.find('\t');
    if (tab == std::string::npos || tab == 0) {
      throw Error(ExitCode::kDataError,
                  file.string() + ":" + std::to_string(line_no) + ": expected KEY<TAB>VALUE");
    }
    const std::string key = line.substr(0, tab), value = line.substr(tab + 1);
    if (key == "command") {
      page.commands.push_back(value);
    } else if (key == "config") {
      const std::size_t t2 = value.find('\t');
      const std::string sha = value.substr(0, t2);
      if (t2 == std::string::npos || sha.size() != 64 ||
          sha.find_first_not_of("0123456789abcdef") != std::string::npos) {
        throw Error(ExitCode::kDataError, file.string() + ":" + std::to_string(line_no) +
                                              ": expected config<TAB>SHA-256 (64 hex)<TAB>path");
      }
      page.configs.emplace_back(sha, value.substr(t2 + 1));
    } else {
      version = version || key == "fhc version";
      commit = commit || key == "git commit";
      page.provenance.emplace_back(key, value);
    }
  }
  if (reproduction && (!version || !commit || page.commands.empty() || page.configs.empty())) {
    throw Error(ExitCode::kDataError, file.string() +
                                          ": needs 'fhc version', 'git commit', at least one "
                                          "'config' and one 'command' line");
  }
}

}  // namespace

const cli::OptionTable& PlotReportOptions() {
  static const std::vector<OptionSpec> specs = {};
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-plot report", "OUT [options]",
      "The reproduction's report from the directory scripts/reproduce-paper.sh fills: "
      "OUT/report.html, one self-contained page (every figure of OUT/figures/*.svg inline as "
      "a data: URI, no network and no other file), and OUT/report.md (the figures as links to "
      "their PNGs). Both hold the claim table (OUT/metrics/summary.csv, each session's "
      "coordinator and ε read from its session.yaml), the ε sweep (OUT/sweep/summary.csv), "
      "the identification (OUT/plant.yaml: every parameter's estimate, σ, truth, fixed and "
      "at-bound flags; free-run validation ratio), the tuning report (OUT/tune/report.md), "
      "every figure and the provenance (OUT/provenance.tsv: fhc version, git commit, SHA-256 "
      "of every config file, the commands in order). Runs, plants or parameters that are not "
      "trustworthy (incomplete, rejected, on a bound) are listed in a marked box at the top. "
      "Both files are written under temporary names and renamed when complete; existing "
      "ones are replaced.",
      specs,
      "Exit codes: 0 ok, 64 bad command line, 65 unusable input, 66 missing input, 73 cannot "
      "create an output, 74 I/O error."));
  return table;
}

namespace {

// A report command's one positional: the directory OUT it reads and writes into.
fs::path ReportDirectory(const cli::ParsedArgs& args) {
  if (args.positionals().empty()) throw UsageError("missing OUT; see --help");
  if (args.positionals().size() > 1) {
    throw UsageError("unexpected argument '" + args.positionals()[1] + "'");
  }
  const fs::path dir = args.positionals()[0];
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw Error(ExitCode::kNoInput, dir.string() + ": no such directory");
  }
  return dir;
}

// OUT/report.md and OUT/report.html, each whole (temporary name, renamed), the warnings on
// stderr as well as in the page's box.
ExitCode WriteReport(plot::ReportPage& page, const std::vector<std::string>& warnings,
                     const fs::path& dir, const cli::ParsedArgs& args, std::ostream& out,
                     std::ostream& err) {
  page.warnings = warnings;
  const std::string html = plot::RenderReportHtml(page);
  const std::string md = plot::RenderReportMarkdown(page);
  WriteFileAtomically(dir / "report.md", md, ExitCode::kCantCreate);
  WriteFileAtomically(dir / "report.html", html, ExitCode::kCantCreate);
  for (const std::string& w : warnings) err << plot::kPlotTool << ": warning: " << w << "\n";
  if (!args.quiet()) {
    out << (dir / "report.html").string() << "\n" << (dir / "report.md").string() << "\n";
  }
  return ExitCode::kOk;
}

}  // namespace

ExitCode RunPlotReport(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotReportOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  detail::Verbose verbose(table, args, err);
  const fs::path dir = ReportDirectory(args);
  std::error_code ec;

  plot::ReportPage page;
  page.title = "fhc: the paper's experiment on the simulated rig";
  std::vector<std::string> warnings;
  ReadProvenance(dir / "provenance.tsv", page);
  page.tables.push_back(ClaimTable(dir / "metrics" / "summary.csv", warnings, page.summary));
  page.tables.push_back(SweepTable(dir / "sweep" / "summary.csv", warnings));
  for (plot::ReportTable& t : IdentificationTables(dir / "plant.yaml", warnings)) {
    page.tables.push_back(std::move(t));
  }
  page.tuning_title = "Tuning";
  page.tuning_markdown = ReadText(dir / "tune" / "report.md");
  // What fhc-tune's report says about itself (tuner.cpp FormatReport's fixed sentences).
  if (page.tuning_markdown.find("Held-out objective: NOT improved") != std::string::npos) {
    warnings.push_back("tuning: the held-out objective was NOT improved");
  }
  if (page.tuning_markdown.find("(the optimum was not reached)") != std::string::npos) {
    warnings.push_back("tuning: the solver did not converge (the optimum was not reached)");
  }
  if (const std::size_t at = page.tuning_markdown.find("Parameters on their bounds: ");
      at != std::string::npos) {
    const std::size_t from = at + std::string_view("Parameters on their bounds: ").size();
    const std::string list =
        page.tuning_markdown.substr(from, page.tuning_markdown.find('\n', from) - from);
    if (list != "none.") warnings.push_back("tuning: parameters on their bounds: " + list);
  }
  std::vector<fs::path> svgs;
  for (const fs::directory_entry& e : fs::directory_iterator(dir / "figures", ec)) {
    if (e.path().extension() == ".svg") svgs.push_back(e.path());
  }
  if (ec || svgs.empty()) {
    throw Error(ExitCode::kNoInput, (dir / "figures").string() + ": no SVG figures");
  }
  std::sort(svgs.begin(), svgs.end());
  for (const fs::path& svg : svgs) {
    plot::ReportFigure f;
    f.stem = svg.stem().string();
    f.svg = ReadText(svg);
    const fs::path png = fs::path(svg).replace_extension(".png");
    f.png_link = "figures/" + (fs::exists(png, ec) ? png : svg).filename().string();
    page.figures.push_back(std::move(f));
  }
  return WriteReport(page, warnings, dir, args, out, err);
}

}  // namespace fhc::commands

// ---------------------------------------------------------------------------------------
// fhc-plot cohort-report OUT: the cohort workflow's page (scripts/cohort/Snakefile).

namespace fhc::commands {

namespace {

// What fhc-tune's report.md says about itself (tuner.cpp FormatReport's fixed sentences).
struct TuneVerdict {
  std::string held_out = "not evaluated", solver = "converged", bounds = "none";
};

TuneVerdict ReadTuneVerdict(const std::string& md, const std::string& who,
                            std::vector<std::string>& warnings) {
  TuneVerdict v;
  auto sentence = [&](std::string_view prefix) -> std::optional<std::string> {
    const std::size_t at = md.find(prefix);
    if (at == std::string::npos) return std::nullopt;
    const std::size_t from = at + prefix.size();
    std::string text = md.substr(from, md.find('\n', from) - from);
    if (!text.empty() && text.back() == '.') text.pop_back();
    return text;
  };
  const auto held_out = sentence("Held-out objective: ");
  // The tune's verdict (fhc-tune's "**Verdict: …**" line), or the Ceres termination line of
  // reports written before the convergence diagnosis.
  std::optional<std::string> verdict = sentence("**Verdict: ");
  if (verdict && verdict->ends_with(".**")) verdict->resize(verdict->size() - 3);
  const auto termination = sentence("Ceres termination: ");
  const auto bounds = sentence("Parameters on their bounds: ");
  if (!held_out || (!verdict && !termination) || !bounds) {
    throw Error(ExitCode::kDataError,
                who +
                    ": not an fhc-tune report (no 'Held-out objective', 'Verdict' (or 'Ceres "
                    "termination') or 'Parameters on their bounds' line)");
  }
  v.held_out = *held_out;
  if (held_out->starts_with("NOT improved")) {
    warnings.push_back(who + ": the held-out objective was NOT improved (" +
                       held_out->substr(std::string_view("NOT improved (").size()));
  } else if (held_out->starts_with("not evaluated")) {
    warnings.push_back(who +
                       ": no held-out session (tag one 'validate'): the tune is not "
                       "validated");
  }
  if (verdict) {
    v.solver = *verdict;
    if (verdict->starts_with("NOT converged")) {
      warnings.push_back(who + ": the tune did not converge (" + *verdict + ")");
    }
  } else if (termination->find("(the optimum was not reached)") != std::string::npos) {
    v.solver = *termination;
    warnings.push_back(who + ": the solver did not converge (" + *termination + ")");
  }
  v.bounds = *bounds;
  if (*bounds != "none") warnings.push_back(who + ": parameters on their bounds: " + *bounds);
  return v;
}

// A CSV file as a report table (header and rows verbatim).
plot::ReportTable CsvTable(const fs::path& file, std::string title, std::string note) {
  plot::ReportTable t;
  t.title = std::move(title);
  t.note = std::move(note);
  const std::vector<session::CsvRecord> records = session::ParseCsv(ReadText(file), file.string());
  if (records.size() < 2) throw Error(ExitCode::kDataError, file.string() + ": no rows");
  t.header = records[0].fields;
  for (std::size_t i = 1; i < records.size(); ++i) {
    if (records[i].fields.size() != t.header.size()) {
      throw Error(ExitCode::kDataError, file.string() + ": row " + std::to_string(i + 1) +
                                            " has another number of fields than the header");
    }
    t.rows.push_back(records[i].fields);
  }
  return t;
}

}  // namespace

const cli::OptionTable& PlotCohortReportOptions() {
  static const std::vector<OptionSpec> specs = {
      {"manifest", 0, Arg::kRequired, "FILE",
       "the cohort manifest: the summary must cover exactly its sessions (as fhc-plot sweep "
       "--manifest checks)"},
      {"plant",
       0,
       Arg::kRequired,
       "FILE",
       "a plant.yaml the cohort ran on (fhc-fit): its verdict and free-run validation in the "
       "report; rejected plants and parameters on a bound are marked",
       {},
       true},
      {"tune",
       0,
       Arg::kRequired,
       "DIR",
       "a per-subject fhc-tune output directory (report.md, coordinator.yaml): its held-out "
       "result, convergence and bounds in the report, and its report.md in full",
       {},
       true},
      {"provenance", 0, Arg::kRequired, "FILE",
       "provenance.tsv (KEY<TAB>VALUE lines; 'config<TAB>SHA-256<TAB>path' and "
       "'command<TAB>line' repeat), as the workflow writes it"},
  };
  static const cli::OptionTable table = detail::Checked(cli::OptionTable(
      "fhc-plot cohort-report",
      "OUT [--manifest FILE] [--plant FILE]... [--tune DIR]... "
      "[--provenance FILE]",
      "The cohort workflow's report from its output directory OUT: OUT/report.html, one "
      "self-contained page (every figure of OUT/figures/*/*.svg inline as a data: URI, no "
      "network and no other file), and OUT/report.md (the figures as links to their PNGs). Both "
      "hold what ran (sessions, subjects, modes, coordinators, ε of OUT/cohort/summary.csv), the "
      "cohort table (OUT/table/cohort.csv), each --plant's fit verdict and validation, each "
      "--tune's held-out result with its report, an index of the figures and the provenance. "
      "Anything not trustworthy — runs not complete, a plant fhc-fit rejected or with a "
      "parameter on its bound, a tune whose held-out objective was not improved, not "
      "validated, not converged or on its bounds — is listed in a marked box at the top. Both "
      "files are written under temporary names and renamed when complete.",
      specs,
      "Exit codes: 0 ok, 64 bad command line, 65 unusable input, 66 missing input, 73 cannot "
      "create an output, 74 I/O error."));
  return table;
}

namespace {

// What ran: the merged summary's runs, sessions, subjects, modes, coordinators and ε, as the
// page's summary paragraph; runs not complete are a warning.
void DescribeCohortRuns(const fs::path& summary, const cli::ParsedArgs& args,
                        plot::ReportPage& page, std::vector<std::string>& warnings) {
  std::error_code ec;
  if (!fs::is_regular_file(summary, ec)) {
    throw Error(ExitCode::kNoInput, summary.string() + ": missing (run the cohort workflow)");
  }
  std::vector<session::SummaryRow> rows = session::ReadSummaryCsv(summary);
  if (rows.empty()) throw Error(ExitCode::kDataError, summary.string() + ": no rows");
  if (const auto manifest = args.Get("manifest")) {
    rows = detail::RowsOfManifest(std::move(rows), summary, *manifest);
  }
  std::set<std::string> sessions, subjects, modes, coordinators;
  std::set<double> epsilons;
  std::size_t incomplete = 0;
  for (const session::SummaryRow& r : rows) {
    sessions.insert(r.source.empty() ? r.session : r.source);
    if (!r.subject_id.empty()) subjects.insert(r.subject_id);
    modes.insert(r.mode);
    coordinators.insert(r.coordinator);
    epsilons.insert(r.epsilon_m);
    if (!r.Complete()) ++incomplete;
  }
  auto joined = [](const std::set<std::string>& set) {
    std::string s;
    for (const std::string& x : set) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  std::string eps;
  for (double e : epsilons) eps += (eps.empty() ? "" : ", ") + FormatShortest(e * 1e3);
  page.summary.push_back(
      "Summary " + summary.string() + ": " + std::to_string(rows.size()) + " runs of " +
      std::to_string(sessions.size()) + " sessions of " + std::to_string(subjects.size()) +
      " subjects (" + joined(subjects) + "); mode " + joined(modes) + "; coordinators " +
      joined(coordinators) + "; ε = " + eps + " mm" +
      (args.Has("manifest") ? "; the sessions of manifest " + *args.Get("manifest") : "") + ".");
  if (incomplete > 0) {
    warnings.push_back(std::to_string(incomplete) + " of " + std::to_string(rows.size()) +
                       " runs are not complete (status column of " + summary.string() + ")");
  }
}

// The plants the cohort ran on: each one's verdict and, per robot, its free-run validation.
plot::ReportTable PlantsTable(const std::vector<std::string>& plants,
                              std::vector<std::string>& warnings) {
  plot::ReportTable t;
  t.title = "Identification: fitted plants";
  t.note =
      "Each plant.yaml (fhc-fit) the cohort ran on: its verdict and, per robot, the "
      "windowed free-run RMS on the validation data, the sensor noise floor and their "
      "ratio (fhc-fit rejects above 3).";
  t.header = {"plant", "fitted on", "verdict", "robot", "free-run RMS (mm)", "noise floor (mm)",
              "ratio"};
  std::error_code ec;
  for (const std::string& file : plants) {
    if (!fs::is_regular_file(file, ec)) {
      throw Error(ExitCode::kNoInput, file + ": no such plant file");
    }
    std::vector<std::string> plant_warnings;
    const std::vector<plot::ReportTable> id = IdentificationTables(file, plant_warnings);
    for (const std::string& w : plant_warnings) warnings.push_back(file + ": " + w);
    const ident::PlantFile plant = ident::ReadPlantFile(file);
    for (const auto& v : id[1].rows) {
      t.rows.push_back({file, plant.source_session,
                        plant.verdict.empty() ? "none recorded" : plant.verdict, v[0], v[1], v[2],
                        v[3]});
    }
  }
  return t;
}

// Each subject's tune: its held-out result, termination and bounds in a table, and its
// report.md in full under the page's tuning section.
plot::ReportTable TunesTable(const std::vector<std::string>& tunes, plot::ReportPage& page,
                             std::vector<std::string>& warnings) {
  plot::ReportTable t;
  t.title = "Tuning per subject";
  t.note =
      "fhc-tune --manifest --subject for each subject (held-out sessions: the rows "
      "tagged validate): the held-out objective, the solver's termination and the "
      "parameters on their bounds; each report follows in full.";
  t.header = {"tune", "held-out objective", "solver", "on bounds", "coordinator"};
  page.tuning_title = "Tune reports";
  std::error_code ec;
  for (const std::string& tune : tunes) {
    const fs::path tdir = tune;
    const std::string who = "tune " + tdir.filename().string();
    const std::string md = ReadText(tdir / "report.md");
    const fs::path coordinator = tdir / "coordinator.yaml";
    if (!fs::is_regular_file(coordinator, ec)) {
      throw Error(ExitCode::kNoInput, coordinator.string() + ": missing");
    }
    const TuneVerdict v = ReadTuneVerdict(md, who, warnings);
    t.rows.push_back({tdir.string(), v.held_out, v.solver, v.bounds, coordinator.string()});
    page.tuning_markdown += "# " + who + " (" + tdir.string() + ")\n\n" + md + "\n";
  }
  return t;
}

// Every figure of OUT/figures/GROUP/*.svg inline on the page, and their index table.
plot::ReportTable CohortFigures(const fs::path& dir, plot::ReportPage& page) {
  std::error_code ec;
  std::vector<fs::path> svgs;
  for (const fs::directory_entry& group : fs::directory_iterator(dir / "figures", ec)) {
    if (!group.is_directory()) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(group.path(), ec)) {
      if (e.path().extension() == ".svg") svgs.push_back(e.path());
    }
  }
  if (svgs.empty()) {
    throw Error(ExitCode::kNoInput,
                (dir / "figures").string() + ": no SVG figures in its subdirectories");
  }
  std::sort(svgs.begin(), svgs.end());
  plot::ReportTable index;
  index.title = "Figures";
  index.note = "Every figure of " + (dir / "figures").string() + ", by grouping.";
  index.header = {"grouping", "figure", "PNG", "SVG"};
  for (const fs::path& svg : svgs) {
    const std::string group = svg.parent_path().filename().string();
    const fs::path png = fs::path(svg).replace_extension(".png");
    const std::string rel = "figures/" + group + "/";
    plot::ReportFigure f;
    f.stem = group + "/" + svg.stem().string();
    f.svg = ReadText(svg);
    f.png_link = rel + (fs::exists(png, ec) ? png : svg).filename().string();
    index.rows.push_back({group, svg.stem().string(),
                          fs::exists(png, ec) ? rel + png.filename().string() : "none",
                          rel + svg.filename().string()});
    page.figures.push_back(std::move(f));
  }
  return index;
}

}  // namespace

ExitCode RunPlotCohortReport(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotCohortReportOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  detail::Verbose verbose(table, args, err);
  const fs::path dir = ReportDirectory(args);
  plot::ReportPage page;
  page.title = "fhc: cohort report";
  std::vector<std::string> warnings;
  DescribeCohortRuns(dir / "cohort" / "summary.csv", args, page, warnings);

  // The cohort table, verbatim; its own warnings (e.g. no (all) rows) are repeated.
  const fs::path cohort_csv = dir / "table" / "cohort.csv";
  page.tables.push_back(CsvTable(cohort_csv, "Cohort table",
                                 "fhc-plot cohort (" + cohort_csv.string() +
                                     "): per subject, mode and coordinator, the smallest swept ε "
                                     "from which on every session spends less than "
                                     "threshold_percent of its time with |e_A| > ε (none: no "
                                     "swept ε does), and max |e_A|, engaged and outside time at "
                                     "at_epsilon_mm."));
  {
    std::istringstream md(ReadText(dir / "table" / "cohort.md"));
    for (std::string line; std::getline(md, line);) {
      if (line.starts_with("Warning: ")) warnings.push_back("cohort table: " + line.substr(9));
    }
  }
  if (const std::vector<std::string> plants = args.GetAll("plant"); !plants.empty()) {
    page.tables.push_back(PlantsTable(plants, warnings));
  }
  if (const std::vector<std::string> tunes = args.GetAll("tune"); !tunes.empty()) {
    page.tables.push_back(TunesTable(tunes, page, warnings));
  }
  page.tables.push_back(CohortFigures(dir, page));
  page.provenance.emplace_back("fhc version", std::string(kVersion));
  if (const auto provenance = args.Get("provenance")) ReadProvenance(*provenance, page, false);
  return WriteReport(page, warnings, dir, args, out, err);
}

}  // namespace fhc::commands
