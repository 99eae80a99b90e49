// fhc-plot, the command (DESIGN §9–10): one Run… function per subcommand, each with its own
// option table, so apps/fhc-plot.cpp only dispatches through cli::RunTool.
//
//   fhc-plot paper --without S0 --with S1 --out DIR   Figs. 8–15, overlays, e_A, R
//   fhc-plot session S --out DIR                      the standard set of one session
//   fhc-plot mf [CONFIG] --out DIR                    Figs. 5–6 of the configured coordinator
//   fhc-plot sweep summary.csv --out DIR              metrics vs ε (fhc-replay)
//   fhc-plot fit PLANT.yaml SESSION | MEASURED SIMULATED --out DIR   measured vs simulated
//
// Every subcommand takes --format png,svg, --size WxH, --dpi, -q, -v, --help. The library
// does not touch stdout/stderr itself: the list of files goes to `out`, warnings to `err`.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "fhc/core/status.h"
#include "fhc/plot/figure.h"
#include "fhc/plot/figure_sets.h"

namespace fhc::plot {

inline constexpr const char* kPlotTool = "fhc-plot";

struct OutputOptions {
  RenderOptions render;
  bool png = true;
  bool svg = true;
  /// Figures rendered concurrently (each figure is independent; 2 = the lab PC's cores).
  int threads = 2;
};

/// Renders every figure of `set` into `dir` (created with its parents) as stem.png/.svg.
/// Returns the files written, in the set's order; renderer warnings (e.g. the Hershey
/// fallback) are appended to *warnings once each. Errors: kCantCreate (directory or file),
/// kIoError.
std::vector<std::filesystem::path> WriteFigureSet(const FigureSet& set,
                                                  const std::filesystem::path& dir,
                                                  const OutputOptions& options,
                                                  std::vector<std::string>* warnings);

/// The whole command line: argv[1] is the subcommand (or --help/--version). Throws
/// fhc::Error; cli::UsageError for command-line mistakes.
ExitCode RunPlot(int argc, char** argv, std::ostream& out, std::ostream& err);

ExitCode RunPlotPaper(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotSession(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotMembership(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotSweep(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotFit(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace fhc::plot
