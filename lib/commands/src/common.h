// What every command shares: its option table checked against the short-flag table,
// the one --help/--version answer, and the -v/--verbose report on stderr.
#pragma once

#include <chrono>
#include <initializer_list>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>

#include "fhc/cli/options.h"

namespace fhc::commands::detail {

/// `table` after checking its letters against cli::kShortFlags; a disagreement is a
/// programming error (std::logic_error, exit 70), caught by the tests.
cli::OptionTable Checked(cli::OptionTable table);

/// Parses argv with `table`. Answers --help (the help text) and --version on `out` and
/// returns nullopt then; otherwise the parsed arguments.
std::optional<cli::ParsedArgs> ParseOrAnswer(const cli::OptionTable& table, int argc, char** argv,
                                             std::ostream& out);

/// A usage error for any option of `table` that `args` gives and the mode (a subcommand such
/// as "export" or "merge") does not take; --help, --version, -q and -v always pass.
void RefuseOptions(const cli::ParsedArgs& args, const cli::OptionTable& table,
                   std::initializer_list<std::string_view> allowed, const std::string& mode);

/// "unexpected argument 'X'" unless there are no positionals.
void RejectPositionals(const cli::ParsedArgs& args);

/// -v/--verbose: the resolved inputs (every option of the table with its value or its
/// default, and the positionals) and the time of each step, as "tool: …" lines on `err`.
/// Silent without -v.
class Verbose {
 public:
  Verbose(const cli::OptionTable& table, const cli::ParsedArgs& args, std::ostream& err);
  ~Verbose();
  Verbose(const Verbose&) = delete;
  Verbose& operator=(const Verbose&) = delete;

  bool enabled() const { return enabled_; }
  /// One "tool: name: value" line (e.g. a path the command resolved itself).
  void Input(std::string_view name, std::string_view value);
  /// Runs `step` and reports its wall time: "tool: step NAME: 1.234 s".
  template <typename F>
  decltype(auto) Step(std::string_view name, F&& step) {
    const auto start = std::chrono::steady_clock::now();
    struct Report {
      Verbose* self;
      std::string_view name;
      std::chrono::steady_clock::time_point start;
      ~Report() { self->Timing(name, start); }
    } report{this, name, start};
    return std::forward<F>(step)();
  }

 private:
  void Timing(std::string_view name, std::chrono::steady_clock::time_point start);
  std::string tool_;
  std::ostream& err_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace fhc::commands::detail

namespace fhc::commands {

// Each command's option tables (built once, checked by detail::Checked), for the docs.
const cli::OptionTable& CaptureOptions();
const cli::OptionTable& ReplayOptions();
const cli::OptionTable& FitOptions();
const cli::OptionTable& FitExcitationOptions();
const cli::OptionTable& FitArmOptions();
const cli::OptionTable& TuneOptions();
const cli::OptionTable& PlotOptions();
const cli::OptionTable& PlotPaperOptions();
const cli::OptionTable& PlotSessionOptions();
const cli::OptionTable& PlotMembershipOptions();
const cli::OptionTable& PlotSweepOptions();
const cli::OptionTable& PlotExportOptions();
const cli::OptionTable& PlotReportOptions();
const cli::OptionTable& PlotCohortOptions();
const cli::OptionTable& PlotCohortReportOptions();
const cli::OptionTable& PlotFitOptions();
const cli::OptionTable& PlotArmOptions();

}  // namespace fhc::commands
