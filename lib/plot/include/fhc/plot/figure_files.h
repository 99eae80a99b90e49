// Figure sets onto disk, and the sessions fhc-plot's figure sets are made from. fhc-plot's
// command line is in lib/commands (plot.cpp); it decodes the sessions' configs
// (RunConfig), builds the configured coordinator (membership figures) and passes
// simulated traces (fit figures) in as sessions.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/core/status.h"
#include "fhc/plot/figure.h"
#include "fhc/plot/figure_sets.h"
#include "fhc/session/session.h"

namespace fhc::plot {

inline constexpr const char* kPlotTool = "fhc-plot";

struct OutputOptions {
  RenderOptions render;
  bool png = true;
  bool svg = true;
  bool pdf = false;
  bool no_title = false;  ///< leave out the figures' titles (a journal sets its own caption)
  /// Figures rendered concurrently (each figure is independent; 2 = the lab PC's cores).
  int threads = 2;
};

/// Renders every figure of `set` into `dir` (created with its parents) as stem.png/.svg.
/// Returns the files written, in the set's order; renderer warnings (e.g. the Hershey
/// fallback) are appended to *warnings once each. Errors: kUsage (no format selected),
/// kCantCreate (directory or file), kIoError.
std::vector<std::filesystem::path> WriteFigureSet(const FigureSet& set,
                                                  const std::filesystem::path& dir,
                                                  const OutputOptions& options,
                                                  std::vector<std::string>* warnings);

/// session::ReadSession(dir), its error messages prefixed with "role: " (e.g. "--with: ")
/// when `role` is not empty.
session::Session LoadSession(const std::string& dir, const std::string& role);

/// StreamedSession::Read(dir), its errors prefixed as LoadSession's: what fhc-plot session
/// and paper read, so their memory does not grow with the session.
StreamedSession LoadStreamedSession(const std::string& dir, const std::string& role);

}  // namespace fhc::plot
