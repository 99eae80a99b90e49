// The registry of the five tools (for Main, the docs generator and the tests) and the one
// main every apps/*.cpp calls.
#include <iostream>

#include "common.h"
#include "fhc/cli/run.h"
#include "fhc/commands/commands.h"

namespace fhc::commands {

std::span<const ToolInfo> Tools() {
  static const ToolInfo kTools[] = {
      {Tool::kCapture,
       "fhc-capture",
       "run an exercise on the two-robot rig and record a session",
       RunCapture,
       &CaptureOptions(),
       {}},
      {Tool::kReplay,
       "fhc-replay",
       "replay recorded sessions with other tolerances ε",
       RunReplay,
       &ReplayOptions(),
       {}},
      {Tool::kFit,
       "fhc-fit",
       "identify each robot's dynamics from an excitation session",
       RunFit,
       &FitOptions(),
       {{"excitation", &FitExcitationOptions()}, {"arm", &FitArmOptions()}}},
      {Tool::kTune,
       "fhc-tune",
       "tune the fuzzy coordinator's membership functions",
       RunTune,
       &TuneOptions(),
       {{"export", nullptr}, {"eval", nullptr}, {"import", nullptr}, {"bound", nullptr}}},
      {Tool::kPlot,
       "fhc-plot",
       "figures from fhc sessions, sweeps and configs",
       RunPlot,
       &PlotOptions(),
       {{"paper", &PlotPaperOptions()},
        {"session", &PlotSessionOptions()},
        {"mf", &PlotMembershipOptions()},
        {"sweep", &PlotSweepOptions()},
        {"cohort", &PlotCohortOptions()},
        {"fit", &PlotFitOptions()},
        {"arm", &PlotArmOptions()},
        {"export", &PlotExportOptions()},
        {"report", &PlotReportOptions()},
        {"cohort-report", &PlotCohortReportOptions()}}},
  };
  return kTools;
}

const ToolInfo& Info(Tool tool) {
  for (const ToolInfo& t : Tools()) {
    if (t.tool == tool) return t;
  }
  return Tools().front();  // unreachable: every Tool is registered
}

int Main(Tool tool, int argc, char** argv) {
  const ToolInfo& info = Info(tool);
  return Main(info.name, info.run, argc, argv);
}

}  // namespace fhc::commands
