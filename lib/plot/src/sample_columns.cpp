#include "fhc/plot/sample_columns.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "fhc/core/status.h"

namespace fhc::plot {
namespace {

// $TMPDIR, or /tmp without it; a TMPDIR that is not a usable directory is an error naming
// it, never quietly another place.
std::filesystem::path TempDir() {
  const char* tmp = std::getenv("TMPDIR");
  return std::filesystem::path(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp");
}

[[noreturn]] void Fail(const std::string& what, int err) {
  throw Error(ExitCode::kIoError, "temporary file in " + TempDir().string() +
                                      " for a session's samples: " + what + ": " +
                                      std::strerror(err));
}

int OpenUnnamed() {
  const std::filesystem::path dir = TempDir();
  int fd = ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
  if (fd >= 0) return fd;
  if (errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL) Fail("cannot create it", errno);
  // A file system without O_TMPFILE: a unique name, unlinked at once.
  std::string name = (dir / "fhc-plot-samples.XXXXXX").string();
  fd = ::mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0) Fail("cannot create it", errno);
  ::unlink(name.c_str());
  return fd;
}

}  // namespace

SampleColumn::~SampleColumn() {
  if (fd_ >= 0) ::close(fd_);
}

void SampleColumn::Spill() {
  if (fd_ < 0) {
    fd_ = OpenUnnamed();
    pending_ = std::move(memory_);
    memory_ = {};
  }
  const char* p = reinterpret_cast<const char*>(pending_.data());
  std::size_t left = pending_.size() * sizeof(double);
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) Fail("cannot write it", n < 0 ? errno : ENOSPC);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (pending_.capacity() > 2 * kChunkValues) {
    // The in-memory values are on file now: keep a chunk's worth of room, not their size.
    pending_ = std::vector<double>();
    pending_.reserve(2 * kChunkValues);
  }
  pending_.clear();
}

void SampleColumn::Append(std::span<const double> values) {
  if (fd_ < 0) {
    memory_.insert(memory_.end(), values.begin(), values.end());
    size_ += values.size();
    if (memory_.size() > kInMemoryValues) Spill();
    return;
  }
  pending_.insert(pending_.end(), values.begin(), values.end());
  size_ += values.size();
  if (pending_.size() >= kChunkValues) Spill();
}

void SampleColumn::Read(std::size_t offset, std::span<double> out) const {
  if (offset + out.size() > size_) {
    throw Error(ExitCode::kSoftware, "sample column read past its end");
  }
  if (fd_ < 0) {
    std::copy_n(memory_.begin() + static_cast<std::ptrdiff_t>(offset), out.size(), out.begin());
    return;
  }
  const std::size_t on_file = size_ - pending_.size();
  std::size_t done = 0;
  while (done < out.size() && offset + done < on_file) {
    const std::size_t want = std::min(out.size() - done, on_file - offset - done);
    const ssize_t n = ::pread(fd_, out.data() + done, want * sizeof(double),
                              static_cast<off_t>((offset + done) * sizeof(double)));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0 || n % static_cast<ssize_t>(sizeof(double)) != 0) {
      Fail("cannot read it back", n < 0 ? errno : EIO);
    }
    done += static_cast<std::size_t>(n) / sizeof(double);
  }
  for (; done < out.size(); ++done) out[done] = pending_[offset + done - on_file];
}

void ColumnSeries::ForEachChunk(const ChunkFn& fn) const {
  const std::size_t n = std::min(x_->size(), y_->size());
  std::vector<double> x(std::min(n, SampleColumn::kChunkValues));
  std::vector<double> y(x.size());
  for (std::size_t at = 0; at < n; at += x.size()) {
    const std::size_t k = std::min(x.size(), n - at);
    x_->Read(at, std::span<double>(x.data(), k));
    y_->Read(at, std::span<double>(y.data(), k));
    fn(std::span<const double>(x.data(), k), std::span<const double>(y.data(), k));
  }
}

}  // namespace fhc::plot
