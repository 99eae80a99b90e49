// An exclusive lock on an output directory for the whole run, so two runs never write into
// the same directory (a second one refuses instead of silently replacing the first's
// files). flock(2) on the directory itself: no lock file to leave behind, and the kernel
// releases the lock when the process ends, however it ends (SIGKILL included).
#pragma once

#include <filesystem>

namespace fhc {

class DirectoryLock {
 public:
  /// Lock `dir`, an existing directory (a symlink to one is followed). Throws
  /// fhc::Error(kCantCreate) when another process holds the lock, or when `dir` cannot be
  /// opened or locked (e.g. a file system without flock).
  explicit DirectoryLock(const std::filesystem::path& dir);
  ~DirectoryLock();
  DirectoryLock(DirectoryLock&& other) noexcept;
  DirectoryLock& operator=(DirectoryLock&& other) noexcept;
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace fhc
