// Running the built command-line tools as subprocesses (fork + execv, stdout and stderr to
// files) for the end-to-end tests: exit code (128 + signal when killed), both outputs.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fhc::testing_cli {

namespace fs = std::filesystem;

/// The built tool, e.g. Tool("fhc-replay").
inline std::string Tool(const std::string& name) {
  return std::string(FHC_BINARY_DIR) + "/apps/" + name;
}

inline std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Child {
  pid_t pid = -1;
  fs::path out, err;
};

/// Starts `argv` (argv[0] is the program's path) with its outputs in `stem`.stdout/.stderr.
/// `prefix` runs first when not empty (e.g. {"taskset", "-c", "0"}), found on PATH.
inline Child Spawn(const std::vector<std::string>& argv, const fs::path& stem,
                   const std::vector<std::string>& prefix = {}) {
  Child c;
  c.out = stem.string() + ".stdout";
  c.err = stem.string() + ".stderr";
  std::vector<std::string> all = prefix;
  all.insert(all.end(), argv.begin(), argv.end());
  c.pid = fork();
  if (c.pid == 0) {
    std::vector<char*> args;
    for (const std::string& a : all) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (!freopen(c.out.c_str(), "w", stdout) || !freopen(c.err.c_str(), "w", stderr)) _exit(99);
    execvp(args[0], args.data());
    _exit(98);
  }
  return c;
}

/// Exit code, or 128 + signal for a child killed by a signal.
inline int Wait(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

struct Result {
  int code = -1;
  std::string out, err;
};

inline Result Run(const std::vector<std::string>& argv, const fs::path& stem,
                  const std::vector<std::string>& prefix = {}) {
  const Child c = Spawn(argv, stem, prefix);
  const int code = Wait(c.pid);
  return {code, Slurp(c.out), Slurp(c.err)};
}

/// The scratch directory of one test binary's process: TempDir()/fhc_NAME_PID.
inline fs::path ScratchRoot(const std::string& name) {
  return fs::path(::testing::TempDir()) / ("fhc_" + name + "_" + std::to_string(::getpid()));
}

/// Runs the built tool `tool` with `args`; its outputs go to root/tag.stdout and .stderr.
inline Result RunTool(const fs::path& root, const std::string& tool, std::vector<std::string> args,
                      const std::string& tag) {
  args.insert(args.begin(), Tool(tool));
  return Run(args, root / tag);
}

}  // namespace fhc::testing_cli
