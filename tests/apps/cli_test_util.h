// Helpers of the command-line tests: run an fhc tool as a subprocess (optionally under a
// file-size limit), wait for it, read what it wrote.
#pragma once

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fhc_cli_test {

namespace fs = std::filesystem;

inline const std::string kTool = std::string(FHC_BINARY_DIR) + "/apps/fhc-capture";

inline fs::path Temp(const std::string& name) {
  return fs::path(::testing::TempDir()) / ("fhc_cli_" + std::to_string(::getpid()) + "_" + name);
}

inline std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Child {
  pid_t pid = -1;
  fs::path out, err;
};

// Limits for the child: a file-size limit (RLIMIT_FSIZE, bytes; 0: none) makes every write
// past it fail with EFBIG, as a full disk fails with ENOSPC; xfsz_ignored as under the
// shell's `trap '' XFSZ`.
struct ChildLimits {
  rlim_t file_size = 0;
  bool xfsz_ignored = true;
};

inline Child Spawn(const std::vector<std::string>& args, const std::string& tag,
                   const ChildLimits& limits = {}, const std::string& tool = kTool) {
  Child c;
  c.out = Temp(tag + ".stdout");
  c.err = Temp(tag + ".stderr");
  c.pid = fork();
  if (c.pid == 0) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(tool.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (!freopen(c.out.c_str(), "w", stdout) || !freopen(c.err.c_str(), "w", stderr)) _exit(99);
    if (limits.file_size > 0) {
      if (limits.xfsz_ignored) std::signal(SIGXFSZ, SIG_IGN);
      const rlimit limit{limits.file_size, limits.file_size};
      if (setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(97);
    }
    execv(tool.c_str(), argv.data());
    _exit(98);
  }
  return c;
}

// Exit code, or 128 + signal for a child killed by a signal.
inline int Wait(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

struct Result {
  int code;
  std::string out, err;
};

inline Result RunTool(const std::vector<std::string>& args, const std::string& tag = "run",
                      const ChildLimits& limits = {}, const std::string& tool = kTool) {
  const Child c = Spawn(args, tag, limits, tool);
  const int code = Wait(c.pid);
  return {code, Slurp(c.out), Slurp(c.err)};
}

inline bool WaitForFile(const fs::path& p, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (fs::exists(p)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

// "2026-12-14T03:32:03.123Z" → ms since the epoch (UTC).
inline double IsoToEpochSeconds(const std::string& iso) {
  std::tm tm{};
  int ms = 0;
  std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%d.%dZ", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
              &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms);
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm)) + ms * 1e-3;
}

inline double NowEpochSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

inline const std::string kReplayTool = std::string(FHC_BINARY_DIR) + "/apps/fhc-replay";
inline const std::string kPlotTool = std::string(FHC_BINARY_DIR) + "/apps/fhc-plot";

}  // namespace fhc_cli_test
