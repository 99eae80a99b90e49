#include "fhc/session/writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <system_error>

#include "fhc/core/number_format.h"
#include "fhc/core/status.h"
#include "session_file.h"

namespace fhc::session {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// 1 MiB of rows (~1700 ticks) per write(2) when the producer outruns the flush interval
// (free-running simulation); at 1 kHz the flush interval triggers first.
constexpr std::size_t kBufferBytes = std::size_t{1} << 20;

// The topmost directory that create_directories(dir) will create, so a failed Open can
// remove exactly what it made.
fs::path FirstMissingAncestor(const fs::path& dir) {
  std::error_code ec;
  fs::path missing;
  for (fs::path p = fs::absolute(dir, ec); !p.empty(); p = p.parent_path()) {
    if (fs::exists(p, ec)) break;
    missing = p;
    if (p == p.parent_path()) break;
  }
  return missing;
}

[[noreturn]] void CantCreate(const fs::path& what, const std::string& why) {
  throw Error(ExitCode::kCantCreate, what.string() + ": " + why);
}

}  // namespace

std::unique_ptr<SessionWriter> SessionWriter::Open(const fs::path& dir, SessionMetadata metadata,
                                                   bool force, WriterOptions options) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir, ec))) {
    if (!force) CantCreate(dir, "a session already exists here (use --force to replace it)");
    if (!fs::is_directory(dir, ec)) CantCreate(dir, "exists and is not a directory");
    const bool empty = fs::is_empty(dir, ec);
    if (!empty && !fs::exists(dir / kSessionYaml, ec)) {
      CantCreate(dir,
                 "exists and is not a session (no session.yaml): not deleting it, even "
                 "with --force");
    }
    fs::remove_all(dir, ec);
    if (ec) CantCreate(dir, "cannot remove the old session: " + ec.message());
  }
  const fs::path created = FirstMissingAncestor(dir);
  fs::create_directories(dir, ec);
  if (ec) CantCreate(dir, "cannot create the session directory: " + ec.message());

  int fd = -1;
  try {
    if (metadata.start_time_utc.empty()) metadata.start_time_utc = UtcNowIso8601();
    metadata.status = SessionStatus::kRecording;
    metadata.samples = 0;
    metadata.end_time_utc.clear();
    const fs::path csv = dir / kSamplesCsv;
    if (options.samples) {
      fd = ::open(csv.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
      if (fd < 0) CantCreate(csv, std::string("cannot create: ") + std::strerror(errno));
      const std::string header = CsvHeader(Columns(metadata.sim_truth));
      if (::write(fd, header.data(), header.size()) != static_cast<ssize_t>(header.size())) {
        CantCreate(csv, std::string("cannot write the header: ") + std::strerror(errno));
      }
    }
    internal::WriteFileAtomically(dir / kSessionYaml,
                                  internal::SessionYamlText(metadata, Columns(metadata.sim_truth)));
    return std::unique_ptr<SessionWriter>(new SessionWriter(dir, std::move(metadata), options, fd));
  } catch (const Error& e) {
    if (fd >= 0) ::close(fd);
    fs::remove_all(created.empty() ? dir : created, ec);
    if (e.code() == ExitCode::kIoError) throw Error(ExitCode::kCantCreate, e.what());
    throw;
  }
}

SessionWriter::SessionWriter(fs::path dir, SessionMetadata metadata, WriterOptions options, int fd)
    : dir_(std::move(dir)),
      metadata_(std::move(metadata)),
      options_(options),
      fd_(fd),
      columns_(Columns(metadata_.sim_truth)),
      buffer_(options_.samples ? kBufferBytes + MaxRowChars(columns_.size()) : 0),
      last_sync_(Clock::now()) {
  if (options_.writer_thread && options_.samples) {
    ring_ = std::make_unique<Ring>();
    thread_ = std::thread([this] { Run(); });
  }
}

SessionWriter::~SessionWriter() {
  if (!closed_) {
    StopThread();
    Flush();
    if (fd_ >= 0) {
      ::fdatasync(fd_);
      ::close(fd_);
    }
  }
}

void SessionWriter::PushWait(const TickRecord& record) {
  if (!ring_) {
    AppendRow(record);
    return;
  }
  while (!ring_->TryPush(record)) std::this_thread::sleep_for(std::chrono::microseconds(50));
}

bool SessionWriter::WriteOut(const char* data, std::size_t size) {
  if (!io_error_.empty()) return false;
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      io_error_ = std::strerror(errno);
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

void SessionWriter::Flush() noexcept {
  if (used_ == 0) return;
  if (WriteOut(buffer_.data(), used_)) {
    rows_written_.fetch_add(pending_rows_, std::memory_order_relaxed);
  }
  used_ = 0;
  pending_rows_ = 0;
  unsynced_ = true;
}

void SessionWriter::AppendRow(const TickRecord& record) noexcept {
  if (!options_.samples) {
    rows_written_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (used_ == 0) first_pending_ = Clock::now();
  used_ = static_cast<std::size_t>(FormatCsvRow(record, columns_, buffer_.data() + used_) -
                                   buffer_.data());
  ++pending_rows_;
  if (used_ >= kBufferBytes ||
      ((pending_rows_ & 63) == 0 && Clock::now() - first_pending_ >= options_.flush_interval)) {
    Flush();
    if (!options_.writer_thread) SyncIfDue(Clock::now());
  }
}

void SessionWriter::SyncIfDue(Clock::time_point now) noexcept {
  if (unsynced_ && options_.sync_interval.count() > 0 &&
      now - last_sync_ >= options_.sync_interval) {
    ::fdatasync(fd_);
    last_sync_ = now;
    unsynced_ = false;
  }
}

void SessionWriter::Run() {
  TickRecord record;
  for (;;) {
    // Read before draining: once stop is seen, the producer has pushed its last record.
    const bool stopping = stop_.load(std::memory_order_acquire);
    bool any = false;
    while (ring_->TryPop(record)) {
      AppendRow(record);
      any = true;
    }
    const Clock::time_point now = Clock::now();
    if (used_ > 0 && (stopping || now - first_pending_ >= options_.flush_interval)) Flush();
    SyncIfDue(now);
    if (stopping && !any) break;
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void SessionWriter::StopThread() {
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  thread_.join();
}

void SessionWriter::Close(SessionStatus status, std::vector<SessionEvent> events,
                          std::map<std::string, double> summary) {
  if (closed_) throw Error(ExitCode::kSoftware, dir_.string() + ": session closed twice");
  StopThread();
  Flush();
  closed_ = true;
  if (fd_ >= 0) {
    if (::fdatasync(fd_) != 0 && io_error_.empty()) io_error_ = std::strerror(errno);
    if (::close(fd_) != 0 && io_error_.empty()) io_error_ = std::strerror(errno);
    fd_ = -1;
  }

  metadata_.status = status;
  metadata_.end_time_utc = UtcNowIso8601();
  metadata_.samples = static_cast<std::int64_t>(rows_written());
  metadata_.events = std::move(events);
  const std::uint64_t drops = dropped();
  if (drops > 0) {
    metadata_.events.push_back({first_drop_t_.load(std::memory_order_relaxed),
                                "dropped_records",
                                {{"count", std::to_string(drops)},
                                 {"reason", "record ring full: the writer thread fell behind"}}});
  }
  if (!io_error_.empty()) {
    metadata_.events.push_back(
        {0.0, "io_error", {{"file", std::string(kSamplesCsv)}, {"message", io_error_}}});
  }
  metadata_.summary = std::move(summary);
  metadata_.summary["dropped_records"] = static_cast<double>(drops);
  internal::WriteFileAtomically(dir_ / kSessionYaml,
                                internal::SessionYamlText(metadata_, Columns(metadata_.sim_truth)));
  if (!io_error_.empty()) {
    throw Error(ExitCode::kIoError, (dir_ / kSamplesCsv).string() + ": " + io_error_ +
                                        " (rows after the failure are lost)");
  }
}

}  // namespace fhc::session
