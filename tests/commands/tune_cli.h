// fhc-tune's command line in-process, for the tests of tests/commands (its subcommands
// bound, export, eval and import are its first argument).
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fhc/commands/commands.h"
#include "run_command.h"

namespace fhc::commands {

using Outcome = testing::CliOutcome;
using testing::ReadAll;

/// fhc-tune ARGS...: its exit code (or its fhc::Error's code and text), stdout and stderr.
inline Outcome RunCli(std::vector<std::string> args) {
  return testing::RunCommand(RunTune, "fhc-tune", std::move(args));
}

/// `a` followed by `b` (an argument list with more arguments).
inline std::vector<std::string> With(std::vector<std::string> a,
                                     const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// An 11 s session of `exercise` (around the load change at t = 10 s) captured in-process by
/// fhc-capture --pace free into `dir`, with `extra` arguments; a failed capture fails the test.
inline std::filesystem::path CaptureSession(const std::filesystem::path& dir,
                                            const std::string& exercise,
                                            const std::vector<std::string>& extra = {}) {
  const Outcome o = testing::RunCommand(
      RunCapture, "fhc-capture",
      With({"--exercise", exercise, "-d", "11", "--pace", "free", "-q", "--out", dir.string()},
           extra));
  EXPECT_EQ(o.code, ExitCode::kOk) << o.message << o.err;
  return dir;
}

/// The "before → after" cells of the report's first row "| LABEL | … |" at or after `from`,
/// each {before, after} as printed; empty when there is no such row.
inline std::vector<std::pair<std::string, std::string>> ArrowCells(const std::string& report,
                                                                   const std::string& label,
                                                                   std::size_t from = 0) {
  std::vector<std::pair<std::string, std::string>> cells;
  const std::size_t at = report.find("| " + label + " | ", from);
  if (at == std::string::npos) return cells;
  const std::size_t begin = at + label.size() + 4;
  std::stringstream row(report.substr(begin, report.find('\n', at) - begin));
  auto trim = [](std::string s) {
    s.erase(0, s.find_first_not_of(' '));
    s.erase(s.find_last_not_of(' ') + 1);
    return s;
  };
  for (std::string cell; std::getline(row, cell, '|');) {
    const std::size_t arrow = cell.find(" → ");
    if (arrow == std::string::npos) continue;
    cells.emplace_back(trim(cell.substr(0, arrow)), trim(cell.substr(arrow + 5)));
  }
  return cells;
}

}  // namespace fhc::commands
