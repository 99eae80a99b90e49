// An fhc command (fhc::commands::Run…) run in-process as the tests of its command line see
// it: the exit code it returned or the code of the fhc::Error it threw, that error's text,
// and what it wrote on stdout and stderr; and the two file helpers those tests share.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fhc/core/status.h"

namespace fhc::testing {

struct CliOutcome {
  ExitCode code = ExitCode::kOk;
  std::string message;  ///< the fhc::Error's text (what the tool prints after "error: ")
  std::string out, err;
};

using CommandEntry = ExitCode (*)(int argc, char** argv, std::ostream& out, std::ostream& err);

/// `command` on argv = {tool, args...}; `tool` is argv[0] ("fhc-tune").
inline CliOutcome RunCommand(CommandEntry command, std::string tool,
                             std::vector<std::string> args) {
  args.insert(args.begin(), std::move(tool));
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::ostringstream out, err;
  CliOutcome o;
  try {
    o.code = command(static_cast<int>(args.size()), argv.data(), out, err);
  } catch (const Error& e) {
    o.code = e.code();
    o.message = e.what();
  }
  o.out = out.str();
  o.err = err.str();
  return o;
}

/// The whole of `file` ("" when it cannot be read).
inline std::string ReadAll(const std::filesystem::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// The temporary directory's entry `name`, removed (with all below it) so that the test
/// starts from nothing there.
inline std::filesystem::path RemovedTempPath(const std::string& name) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(path);
  return path;
}

}  // namespace fhc::testing
