// fhc-plot report OUT: the reproduction's one page (OUT/report.html, self-contained) and
// OUT/report.md, from the files scripts/reproduce-paper.sh leaves in OUT. lib/plot renders
// (report_page.h); this file reads OUT.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include "common.h"
#include "fhc/commands/commands.h"
#include "fhc/config/binder.h"
#include "fhc/core/atomic_file.h"
#include "fhc/core/number_format.h"
#include "fhc/experiment/session_config.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/plot/figure_files.h"
#include "fhc/plot/report_page.h"
#include "fhc/session/summary_csv.h"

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
void ReadProvenance(const fs::path& file, plot::ReportPage& page) {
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
  if (!version || !commit || page.commands.empty() || page.configs.empty()) {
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

ExitCode RunPlotReport(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const cli::OptionTable& table = PlotReportOptions();
  const std::optional<cli::ParsedArgs> parsed = detail::ParseOrAnswer(table, argc, argv, out);
  if (!parsed) return ExitCode::kOk;
  const cli::ParsedArgs& args = *parsed;
  detail::Verbose verbose(table, args, err);
  if (args.positionals().empty()) throw UsageError("missing OUT; see --help");
  if (args.positionals().size() > 1) {
    throw UsageError("unexpected argument '" + args.positionals()[1] + "'");
  }
  const fs::path dir = args.positionals()[0];
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(ExitCode::kNoInput, dir.string() + ": no such directory");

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

}  // namespace fhc::commands
