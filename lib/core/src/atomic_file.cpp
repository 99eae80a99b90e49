#include "fhc/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace fhc {

namespace fs = std::filesystem;

namespace {

// The temporary, created new: never through a symlink, never an existing file. A stale or
// planted entry at its name is unlinked first (unlink removes a symlink, not its target).
int CreateTemporary(const fs::path& tmp) {
  constexpr int kFlags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
  int fd = ::open(tmp.c_str(), kFlags, 0644);
  if (fd < 0 && errno == EEXIST && ::unlink(tmp.c_str()) == 0)
    fd = ::open(tmp.c_str(), kFlags, 0644);
  return fd;
}

bool WriteAll(int fd, std::string_view text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

void WriteFileAtomically(const fs::path& target, std::string_view text, ExitCode code) {
  const fs::path tmp = fs::path(target.string() + ".tmp");
  int fd = -1;
  const auto fail = [&](const fs::path& what, const char* step) {
    const int saved = errno;
    if (fd >= 0) ::close(fd);
    const bool create = std::string_view(step) == "create";
    if (!create) ::unlink(tmp.c_str());
    // A file that cannot be created at all is sysexits' "can't create" whatever the caller's
    // code for a failed write.
    throw Error(create ? ExitCode::kCantCreate : code,
                what.string() + ": cannot " + step + ": " + std::strerror(saved));
  };
  fd = CreateTemporary(tmp);
  if (fd < 0) fail(tmp, "create");
  if (!WriteAll(fd, text)) fail(tmp, "write");
  if (::fsync(fd) != 0) fail(tmp, "fsync");
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) fail(tmp, "close");
  if (::rename(tmp.c_str(), target.c_str()) != 0) fail(target, "rename into place");
  // The rename is durable only once the directory entry is on disk.
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

}  // namespace fhc
