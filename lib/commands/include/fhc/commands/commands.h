// The five fhc commands (DESIGN §2, §10), COLMAP-style: every command is a Run… function
// with one signature, reading argv and writing its results on `out` and its notes,
// progress and -v detail on `err`; apps/*.cpp only call Main. The domain work is done by
// the domain libraries (rig, replay, ident, tune, plot) through typed requests; this
// library holds what is command line: option tables, parsing, help and version, printing.
//
// Every Run… throws fhc::Error (usage 64, bad data 65, missing input 66, cannot create 73,
// I/O 74, config 78) for cli::RunTool (called by Main) to report as "tool: error: …".
#pragma once

#include <iosfwd>
#include <span>
#include <string_view>
#include <vector>

#include "fhc/cli/options.h"
#include "fhc/core/status.h"

namespace fhc::commands {

using CommandFunction = ExitCode (*)(int argc, char** argv, std::ostream& out, std::ostream& err);

ExitCode RunCapture(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunReplay(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunFit(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunTune(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlot(int argc, char** argv, std::ostream& out, std::ostream& err);

// Subcommands (argv[0] is "fhc-plot paper" etc.); RunFit and RunPlot dispatch to them.
ExitCode RunFitExcitation(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunFitArm(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotPaper(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotSession(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotMembership(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotSweep(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotCohort(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotFit(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotArm(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotExport(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotReport(int argc, char** argv, std::ostream& out, std::ostream& err);
ExitCode RunPlotCohortReport(int argc, char** argv, std::ostream& out, std::ostream& err);

enum class Tool { kCapture, kReplay, kFit, kTune, kPlot };

/// A subcommand as the docs show it: its name and its option table (nullptr when it
/// shares the tool's table, as `fhc-tune export` does).
struct Subcommand {
  std::string_view name;
  const cli::OptionTable* table;
};

struct ToolInfo {
  Tool tool;
  std::string_view name;     ///< "fhc-replay"
  std::string_view summary;  ///< one line, the man page's NAME
  CommandFunction run;
  const cli::OptionTable* table;  ///< the tool's own table (fhc-plot: the top level)
  std::vector<Subcommand> subcommands;
};

/// The five tools, in the order of the data flow (capture, replay, fit, tune, plot).
std::span<const ToolInfo> Tools();
const ToolInfo& Info(Tool tool);

/// The whole program: runs the tool on std::cout/std::cerr through cli::RunTool and
/// returns the process exit code (through the registry, for tests and tools that hold a
/// Tool).
int Main(Tool tool, int argc, char** argv);
/// The same for one command named `name` ("fhc-replay"). Every apps/*.cpp main is this one
/// call with its own Run…: it does not reference the registry, so a tool links only its own
/// command and the libraries that command uses (fhc-replay, fhc-capture, fhc-fit and
/// fhc-tune load no OpenCV, cairo or matio; apps link with --as-needed).
int Main(std::string_view name, CommandFunction run, int argc, char** argv);

}  // namespace fhc::commands
