#include "fhc/plot/plot_command.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <ostream>
#include <set>
#include <thread>

#include "fhc/cli/options.h"
#include "fhc/coord/params.h"
#include "fhc/core/paths.h"
#include "fhc/core/units.h"
#include "fhc/ident/data.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/run_fit.h"
#include "fhc/ident/validation.h"
#include "fhc/plot/render.h"
#include "fhc/session/session.h"

namespace fhc::plot {
namespace {

using cli::Arg;
using cli::OptionSpec;
using cli::UsageError;

constexpr OptionSpec kOutputOptions[] = {
    {"out", 'o', Arg::kRequired, "DIR", "directory for the figures (created if missing)"},
    {"format", 'f', Arg::kRequired, "LIST", "comma-separated output formats: png, svg", "png,svg"},
    {"size", 's', Arg::kRequired, "WxH", "image size in pixels", "1600x1000"},
    {"dpi", 0, Arg::kRequired, "DPI",
     "resolution for text and line widths (1 pt = DPI/72 px): larger = bigger text", "150"},
};

constexpr const char* kEpilog =
    "Exit codes: 0 ok, 64 bad command line, 65 unusable or mismatched data, 66 missing input, "
    "73 cannot create an output, 74 I/O error, 78 bad config.";

std::vector<OptionSpec> WithOutputOptions(std::initializer_list<OptionSpec> own) {
  std::vector<OptionSpec> specs(own);
  specs.insert(specs.end(), std::begin(kOutputOptions), std::end(kOutputOptions));
  return specs;
}

struct Command {
  cli::ParsedArgs args;
  OutputOptions output;
  std::filesystem::path dir;
};

// Parses argv with `table`; returns false when --help/--version answered the call.
bool ParseCommand(const cli::OptionTable& table, int argc, char** argv, std::size_t positionals_min,
                  std::size_t positionals_max, std::ostream& out, Command& cmd) {
  cmd.args = table.Parse(argc, argv);
  if (cmd.args.help()) {
    out << table.HelpText();
    return false;
  }
  if (cmd.args.version()) {
    out << cli::VersionText(kPlotTool) << "\n";
    return false;
  }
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
      } else {
        throw UsageError("--format: unknown format '" + f + "' (png, svg)");
      }
    }
  }
  if (const auto size = cmd.args.Get("size")) {
    int w = 0, h = 0;
    char x = 0, rest = 0;
    if (std::sscanf(size->c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X')) {
      throw UsageError("--size: expected WxH in pixels (e.g. 1600x1000), got '" + *size + "'");
    }
    cmd.output.render.width_px = w;
    cmd.output.render.height_px = h;
  }
  if (const auto dpi = cmd.args.GetDouble("dpi")) cmd.output.render.dpi = *dpi;
  try {
    cmd.output.render.Validate();
  } catch (const Error& e) {
    throw UsageError(std::string("--size/--dpi: ") + e.what());
  }
  return true;
}

std::optional<double> EpsilonOption(const cli::ParsedArgs& args) {
  const std::optional<double> mm = args.GetDouble("epsilon");
  if (!mm) return std::nullopt;
  coord::CheckEpsilon(MmToM(*mm), "--epsilon", ExitCode::kUsage);
  return MmToM(*mm);
}

session::Session Load(const std::string& dir, const std::string& role) {
  try {
    return session::ReadSession(dir);
  } catch (const Error& e) {
    throw Error(e.code(), (role.empty() ? "" : role + ": ") + e.what());
  }
}

ExitCode Finish(const FigureSet& set, const Command& cmd, std::ostream& out, std::ostream& err) {
  std::vector<std::string> warnings = set.warnings;
  const std::vector<std::filesystem::path> files =
      WriteFigureSet(set, cmd.dir, cmd.output, &warnings);
  for (const std::string& w : warnings) err << kPlotTool << ": warning: " << w << "\n";
  if (!cmd.args.quiet()) {
    for (const auto& f : files) out << f.string() << "\n";
  }
  return ExitCode::kOk;
}

}  // namespace

std::vector<std::filesystem::path> WriteFigureSet(const FigureSet& set,
                                                  const std::filesystem::path& dir,
                                                  const OutputOptions& options,
                                                  std::vector<std::string>* warnings) {
  if (!options.png && !options.svg) throw UsageError("no output format selected");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw Error(ExitCode::kCantCreate,
                dir.string() + ": cannot create the output directory" +
                    (ec ? ": " + ec.message() : std::string(" (a file is in the way)")));
  }
  const std::size_t n = set.figures.size();
  std::vector<std::vector<std::string>> figure_warnings(n);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        figure_warnings[i] = WriteFigure(set.figures[i].figure, options.render,
                                         dir / set.figures[i].stem, options.png, options.svg);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const int threads = std::clamp(options.threads, 1, static_cast<int>(std::max<std::size_t>(n, 1)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  std::vector<std::filesystem::path> files;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < n; ++i) {
    if (options.png) files.push_back(dir / (set.figures[i].stem + ".png"));
    if (options.svg) files.push_back(dir / (set.figures[i].stem + ".svg"));
    for (const std::string& w : figure_warnings[i]) {
      if (warnings != nullptr && seen.insert(w).second) warnings->push_back(w);
    }
  }
  return files;
}

ExitCode RunPlotPaper(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const std::vector<OptionSpec> specs = WithOutputOptions({
      {"without", 0, Arg::kRequired, "SESSION", "session recorded without coordination"},
      {"with", 0, Arg::kRequired, "SESSION", "session recorded with the coordinator"},
      {"epsilon", 'e', Arg::kRequired, "MM", "tolerance ε for the ±ε band",
       "from the --with session's config"},
      {"allow-mismatch", 0, Arg::kNone, "",
       "plot sessions of different exercises or load changes (a warning instead of an error)"},
  });
  const cli::OptionTable table(
      "fhc-plot paper", "--without SESSION --with SESSION --out DIR [options]",
      "The paper's Figs. 8–15: tracking errors e_i = x_i − x_i^d (mm) of robot 1 and 2 along X "
      "and Y, without and with coordination, each pair on a shared y scale "
      "(fig08_robot1_x_without … fig15_robot2_y_with), an overlay of each pair "
      "(overlay_robot*_*), the connection error e_A with the ±ε band of both runs "
      "(connection_error_*), and R₁/R₂ with the engaged intervals shaded (compensation_with). "
      "The load-change instant (session events and the exercise's load events) is marked on "
      "every time plot. The two sessions must be the same exercise at the same rate.",
      specs, kEpilog);
  Command cmd;
  if (!ParseCommand(table, argc, argv, 0, 0, out, cmd)) return ExitCode::kOk;
  const std::optional<std::string> without = cmd.args.Get("without");
  const std::optional<std::string> with = cmd.args.Get("with");
  if (!without || !with) throw UsageError("both --without SESSION and --with SESSION are needed");
  std::error_code ec;
  if (std::filesystem::equivalent(*without, *with, ec)) {
    throw UsageError("--without and --with name the same session '" + *with + "'");
  }
  const session::Session s0 = Load(*without, "--without");
  const session::Session s1 = Load(*with, "--with");
  PaperOptions options;
  options.epsilon_m = EpsilonOption(cmd.args);
  options.allow_mismatch = cmd.args.Has("allow-mismatch");
  return Finish(PaperFigures(s0, s1, options), cmd, out, err);
}

ExitCode RunPlotSession(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const std::vector<OptionSpec> specs = WithOutputOptions({
      {"epsilon", 'e', Arg::kRequired, "MM", "tolerance ε for the ±ε band",
       "from the session's config"},
  });
  const cli::OptionTable table(
      "fhc-plot session", "SESSION --out DIR [options]",
      "The standard figures of one session: tracking_errors (e_i of both robots along X and "
      "Y), connection_error (e_A with the ±ε band), compensation (R₁, R₂, engaged intervals "
      "shaded), joint_angles (q vs q_ref) and voltages (u), the load change marked.",
      specs, kEpilog);
  Command cmd;
  if (!ParseCommand(table, argc, argv, 1, 1, out, cmd)) return ExitCode::kOk;
  const session::Session s = Load(cmd.args.positionals()[0], "");
  return Finish(SessionFigures(s, EpsilonOption(cmd.args)), cmd, out, err);
}

ExitCode RunPlotMembership(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const std::vector<OptionSpec> specs = WithOutputOptions({});
  const cli::OptionTable table(
      "fhc-plot mf", "[CONFIG] --out DIR [options]",
      "The fuzzy coordinator's membership functions (Figs. 5–6) for both switch states: "
      "fig05_input_membership (e_A with its band ε when disengaged and h·ε when engaged, e_i) "
      "and fig06_output_membership (R_i). CONFIG is a control YAML or a session directory "
      "(its resolved config); the coordinator section is the mapping holding `epsilon` under "
      "a key containing \"coord\" (keys epsilon, release_ratio, zero_band, error_slope, "
      "band_slope, r_max, output_width; SI or with units, e.g. \"3 mm\"). Without CONFIG the "
      "shipped configs/control.yaml is used when it exists, otherwise the coordinator's "
      "built-in defaults (ε = 3 mm as in the paper).",
      specs, kEpilog);
  Command cmd;
  if (!ParseCommand(table, argc, argv, 0, 1, out, cmd)) return ExitCode::kOk;
  std::vector<std::string> notes;
  YAML::Node config;
  std::string source;
  std::filesystem::path file;
  if (!cmd.args.positionals().empty()) {
    file = cmd.args.positionals()[0];
  } else {
    try {
      file = ResolveShipped("control", "configs", ".yaml");
    } catch (const Error&) {
      notes.push_back("no shipped configs/control.yaml found: showing the coordinator defaults");
    }
  }
  if (!file.empty()) {
    if (std::filesystem::is_directory(file)) {
      const session::Session s = Load(file.string(), "");
      config.reset(s.metadata.config);
      source = "session " + file.filename().string();
    } else {
      if (!std::filesystem::exists(file))
        throw Error(ExitCode::kNoInput, file.string() + ": no such config file or session");
      try {
        config.reset(YAML::LoadFile(file.string()));
      } catch (const YAML::Exception& e) {
        throw Error(ExitCode::kConfig,
                    file.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
      }
      source = file.filename().string();
    }
  }
  bool found = false;
  const coord::CoordinatorParams<double> params =
      ConfigCoordinatorParams(config, source.empty() ? "defaults" : source, &found);
  if (!file.empty() && !found) {
    notes.push_back(file.string() +
                    ": no coordinator section (a mapping with `epsilon` under a key "
                    "containing \"coord\"): showing the coordinator defaults");
  }
  if (!found) source = "coordinator defaults";
  const std::string type = ConfigCoordinatorType(config);
  if (!type.empty() && type != "fuzzy") {
    notes.push_back(source + " configures the '" + type +
                    "' coordinator; these are the sets the fuzzy coordinator would use with "
                    "its parameters");
  }
  FigureSet set = MembershipFigures(params, source);
  set.warnings.insert(set.warnings.begin(), notes.begin(), notes.end());
  return Finish(set, cmd, out, err);
}

ExitCode RunPlotSweep(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const std::vector<OptionSpec> specs = WithOutputOptions({});
  const cli::OptionTable table(
      "fhc-plot sweep", "SUMMARY.csv --out DIR [options]",
      "Metrics of an ε sweep (fhc-replay's summary.csv) against ε, one series per metric and "
      "coordinator: sweep_tracking (RMS and max tracking error per robot and axis) and "
      "sweep_coordination (max |e_A|, time with |e_A| > ε, engaged time, switch count, RMS "
      "compensation). Columns are found by header name: epsilon_mm, coordinator, "
      "rms_e{1,2}_{x,y}_mm, max_e{1,2}_{x,y}_mm, max_eA_mm, frac_outside, engaged_frac, "
      "switches, rms_R_mm (a length column without _mm is read in m).",
      specs, kEpilog);
  Command cmd;
  if (!ParseCommand(table, argc, argv, 1, 1, out, cmd)) return ExitCode::kOk;
  const std::filesystem::path csv = cmd.args.positionals()[0];
  return Finish(SweepFigures(ReadSweepCsv(csv), csv.filename().string()), cmd, out, err);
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

ExitCode RunPlotFit(int argc, char** argv, std::ostream& out, std::ostream& err) {
  const std::vector<OptionSpec> specs = WithOutputOptions(
      {{"window", 0, cli::Arg::kRequired, "S",
        "PLANT form: free-run window in seconds (each starts from its estimated state)", "1"}});
  const cli::OptionTable table(
      "fhc-plot fit", "(PLANT.yaml SESSION | MEASURED SIMULATED) --out DIR [options]",
      "Measured vs simulated joint angles on validation data (fit_joint_angles) and their "
      "difference (fit_residual). PLANT.yaml SESSION: the robots fitted by fhc-fit are run "
      "free on SESSION's logged commands (windowed free run, as fhc-fit validates; the rig "
      "structure comes from SESSION's config). MEASURED SIMULATED: two sessions of the same "
      "input, the second run on the fitted plant (samples matched by tick).",
      specs, kEpilog);
  Command cmd;
  if (!ParseCommand(table, argc, argv, 2, 2, out, cmd)) return ExitCode::kOk;
  const std::string a = cmd.args.positionals()[0], b = cmd.args.positionals()[1];
  if (std::filesystem::is_regular_file(b)) {
    throw UsageError("'" + b + "' is a file: the second argument is a session directory");
  }
  if (std::filesystem::is_regular_file(a)) {
    const double window = cmd.args.GetDouble("window").value_or(1.0);
    if (!(window > 0.0)) throw UsageError("--window must be > 0 s");
    const session::Session measured = Load(b, "measured");
    return Finish(FitFigures(measured, SimulateFittedPlant(a, measured, window)), cmd, out, err);
  }
  const session::Session measured = Load(a, "measured");
  const session::Session simulated = Load(b, "simulated");
  return Finish(FitFigures(measured, simulated), cmd, out, err);
}

ExitCode RunPlot(int argc, char** argv, std::ostream& out, std::ostream& err) {
  struct Sub {
    std::string_view name;
    ExitCode (*run)(int, char**, std::ostream&, std::ostream&);
  };
  static constexpr Sub kSubs[] = {{"paper", RunPlotPaper},
                                  {"session", RunPlotSession},
                                  {"mf", RunPlotMembership},
                                  {"sweep", RunPlotSweep},
                                  {"fit", RunPlotFit}};
  const cli::OptionTable top(
      kPlotTool, "COMMAND [ARGS] --out DIR [options]",
      "Figures (PNG and SVG) from fhc sessions, sweeps and configs. Commands:\n"
      "  paper --without S0 --with S1   the paper's Figs. 8–15, overlays, e_A, R\n"
      "  session SESSION                the standard set of one session\n"
      "  mf [CONFIG]                    membership functions, Figs. 5–6\n"
      "  sweep SUMMARY.csv              metrics vs ε from fhc-replay\n"
      "  fit PLANT.yaml SESSION | MEASURED SIMULATED   measured vs simulated joint angles\n"
      "`fhc-plot COMMAND --help` lists a command's options.",
      {}, kEpilog);
  if (argc < 2 || argv[1][0] == '-') {
    const cli::ParsedArgs args = top.Parse(argc, argv);
    if (args.help()) {
      out << top.HelpText();
      return ExitCode::kOk;
    }
    if (args.version()) {
      out << cli::VersionText(kPlotTool) << "\n";
      return ExitCode::kOk;
    }
    throw UsageError("missing command (paper, session, mf, sweep or fit)");
  }
  const std::string_view name = argv[1];
  for (const Sub& s : kSubs) {
    if (s.name == name) return s.run(argc - 1, argv + 1, out, err);
  }
  throw UsageError("unknown command '" + std::string(name) + "'" +
                   " (paper, session, mf, sweep or fit)");
}

}  // namespace fhc::plot
