#include "fhc/session/writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>
#include <system_error>

#include "fhc/core/atomic_file.h"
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
// Rows per buffer at most (a flush when full): a row is at least ~150 bytes, so 1 MiB holds
// fewer than 8192 rows and the byte limit usually comes first.
constexpr std::size_t kMaxBufferedRows = 8192;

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

// Empty an old session directory for --force, keeping the directory itself: the lock held
// on it stays valid, so a run that comes later finds it locked, not replaced.
void RemoveContents(const fs::path& dir) {
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    fs::remove_all(entry.path(), ec);  // a symlink inside: only the link goes
    if (ec) break;
  }
  if (ec) CantCreate(dir, "cannot remove the old session: " + ec.message());
}

// The session directory, locked for this run and empty: created if missing; with `force`
// an old session (or an empty directory) there is emptied, and a symlink there is removed
// (the link only: the session it points to stays) and replaced by a new directory. A
// directory another run holds is refused before anything is removed. *created: what a
// failed Open removes again.
DirectoryLock PrepareSessionDir(const fs::path& dir, bool force, fs::path* created) {
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(dir, ec);
  if (fs::exists(link)) {
    if (!force) CantCreate(dir, "a session already exists here (use --force to replace it)");
    if (!fs::is_directory(dir, ec)) CantCreate(dir, "exists and is not a directory");
    std::optional<DirectoryLock> lock;
    if (!fs::is_symlink(link)) lock.emplace(dir);
    if (!fs::is_empty(dir, ec) && !fs::exists(dir / kSessionYaml, ec)) {
      CantCreate(dir,
                 "exists and is not a session (no session.yaml): not deleting it, even "
                 "with --force");
    }
    if (lock) {
      RemoveContents(dir);
      *created = dir;
      return std::move(*lock);
    }
    fs::remove(dir, ec);
    if (ec) CantCreate(dir, "cannot remove the symlink: " + ec.message());
  }
  *created = FirstMissingAncestor(dir);
  ec.clear();  // symlink_status of a missing path set it
  if (dir.has_parent_path()) fs::create_directories(dir.parent_path(), ec);
  if (!ec && !fs::create_directory(dir, ec) && !ec) {
    created->clear();  // another run made it meanwhile: it is that run's
    CantCreate(dir, "another run created this session directory meanwhile");
  }
  if (ec) {
    const std::string why = ec.message();
    if (!created->empty()) fs::remove_all(*created, ec);
    CantCreate(dir, "cannot create the session directory: " + why);
  }
  return DirectoryLock(dir);
}

}  // namespace

std::unique_ptr<SessionWriter> SessionWriter::Open(const fs::path& dir, SessionMetadata metadata,
                                                   bool force, WriterOptions options) {
  fs::path created;
  DirectoryLock lock = PrepareSessionDir(dir, force, &created);
  std::error_code ec;
  int fd = -1;
  try {
    if (metadata.start_time_utc.empty()) metadata.start_time_utc = UtcNowIso8601();
    metadata.status = SessionStatus::kRecording;
    metadata.samples = 0;
    metadata.end_time_utc.clear();
    const fs::path csv = dir / kSamplesCsv;
    std::string header;  // none without samples.csv
    if (options.samples) {
      fd = ::open(csv.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
      if (fd < 0) CantCreate(csv, std::string("cannot create: ") + std::strerror(errno));
      header = CsvHeader(Columns(metadata.sim_truth));
      if (::write(fd, header.data(), header.size()) != static_cast<ssize_t>(header.size())) {
        CantCreate(csv, std::string("cannot write the header: ") + std::strerror(errno));
      }
    }
    if (options.announce) {
      WriteFileAtomically(dir / kSessionYaml,
                          internal::SessionYamlText(metadata, Columns(metadata.sim_truth)));
    }
    return std::unique_ptr<SessionWriter>(
        new SessionWriter(dir, std::move(metadata), options, fd, header.size(), std::move(lock)));
  } catch (const Error& e) {
    if (fd >= 0) ::close(fd);
    fs::remove_all(created, ec);
    if (e.code() == ExitCode::kIoError) throw Error(ExitCode::kCantCreate, e.what());
    throw;
  }
}

SessionWriter::SessionWriter(fs::path dir, SessionMetadata metadata, WriterOptions options, int fd,
                             std::uint64_t header_bytes, DirectoryLock lock)
    : lock_(std::move(lock)),
      dir_(std::move(dir)),
      metadata_(std::move(metadata)),
      options_(options),
      fd_(fd),
      columns_(Columns(metadata_.sim_truth)),
      buffer_(options_.samples ? kBufferBytes + MaxRowChars(columns_.size()) : 0),
      file_bytes_(header_bytes),
      last_sync_(Clock::now()) {
  if (options_.samples) marks_.reserve(kMaxBufferedRows);
  if (options_.writer_thread && options_.samples) {
    ring_ = std::make_unique<Ring>();
    async_sync_ = options_.sync_interval.count() > 0;
    thread_ = std::thread([this] { Run(); });
    if (async_sync_) sync_thread_ = std::thread([this] { SyncLoop(); });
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

void SessionWriter::MarkLoopStart() {
  // metadata_ is the producer's until the release below hands it, read-only, to the writer
  // thread; the producer touches it again only in Close, after joining that thread.
  metadata_.start_time_utc = UtcNowIso8601();
  if (ring_) restamp_.store(true, std::memory_order_release);
}

void SessionWriter::RewriteRecordingYaml() noexcept {
  try {
    WriteFileAtomically(dir_ / kSessionYaml, internal::SessionYamlText(metadata_, columns_));
  } catch (const std::exception& e) {
    // session.yaml from Open stays (its start time a little early); the failure is the
    // session's I/O error like any other write's.
    if (!error_claimed_.exchange(true, std::memory_order_acq_rel)) {
      try {
        io_error_ = std::string("session.yaml: ") + e.what();
      } catch (...) {
        io_error_.clear();
      }
      failed_.store(true, std::memory_order_release);
    }
  } catch (...) {
    SetIoError("session.yaml", EIO);
  }
}

void SessionWriter::PushWait(const TickRecord& record) {
  if (!ring_) {
    AppendRow(record);
    return;
  }
  while (!ring_->TryPush(record)) std::this_thread::sleep_for(std::chrono::microseconds(50));
}

void SessionWriter::SetIoError(const char* step, int error) noexcept {
  if (error_claimed_.exchange(true, std::memory_order_acq_rel)) return;
  try {
    io_error_ = std::string(step) + ": " + std::strerror(error);
  } catch (...) {
    io_error_.clear();  // out of memory: the status still says io_error
  }
  failed_.store(true, std::memory_order_release);
}

std::size_t SessionWriter::WriteOut(const char* data, std::size_t size) noexcept {
  if (failed_.load(std::memory_order_relaxed)) return 0;
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd_, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // A write that returns 0 for a non-empty buffer makes no progress: treat it as full.
      SetIoError("write", n < 0 ? errno : ENOSPC);
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  return done;
}

void SessionWriter::Flush() noexcept {
  if (used_ == 0) return;
  const std::size_t done = WriteOut(buffer_.data(), used_);
  // The rows that reached the file whole; after a short write the partial row is cut off
  // (if ftruncate fails too, the reader drops a last row without its newline).
  std::size_t rows = marks_.size();
  if (done < used_) {
    rows = static_cast<std::size_t>(
        std::upper_bound(marks_.begin(), marks_.end(), done,
                         [](std::size_t d, const RowMark& m) { return d < m.end; }) -
        marks_.begin());
    const std::size_t kept = rows > 0 ? marks_[rows - 1].end : 0;
    if (done > kept) {
      [[maybe_unused]] const int ignored = ::ftruncate(fd_, static_cast<off_t>(file_bytes_ + kept));
    }
  }
  if (rows > 0) {
    file_bytes_ += marks_[rows - 1].end;
    last_tick_ = marks_[rows - 1].tick;
    last_t_ = marks_[rows - 1].t;
    rows_written_.fetch_add(rows, std::memory_order_relaxed);
  }
  used_ = 0;
  marks_.clear();
  unsynced_.store(true, std::memory_order_release);
}

void SessionWriter::AppendRow(const TickRecord& record) noexcept {
  if (!options_.samples) {
    rows_written_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (used_ == 0) first_pending_ = Clock::now();
  used_ = static_cast<std::size_t>(FormatCsvRow(record, columns_, buffer_.data() + used_) -
                                   buffer_.data());
  marks_.push_back({used_, record.tick, record.t});  // capacity reserved: no allocation
  const std::size_t pending = marks_.size();
  if (used_ >= kBufferBytes || pending == marks_.capacity() ||
      ((pending & 63) == 0 && Clock::now() - first_pending_ >= options_.flush_interval)) {
    Flush();
    if (!options_.writer_thread) SyncIfDue(Clock::now());
  }
}

void SessionWriter::SyncIfDue(Clock::time_point now) noexcept {
  if (async_sync_) return;  // the sync thread's job
  if (unsynced_.load(std::memory_order_acquire) && options_.sync_interval.count() > 0 &&
      now - last_sync_ >= options_.sync_interval) {
    if (!failed_.load(std::memory_order_relaxed) && ::fdatasync(fd_) != 0) {
      SetIoError("fdatasync", errno);
    }
    last_sync_ = now;
    unsynced_.store(false, std::memory_order_release);
  }
}

void SessionWriter::SyncLoop() noexcept {
  std::unique_lock<std::mutex> lock(sync_mutex_);
  for (;;) {
    sync_wake_.wait_for(lock, options_.sync_interval, [this] { return sync_stop_; });
    if (sync_stop_) return;  // Close syncs once more itself, after the last flush
    if (!unsynced_.exchange(false, std::memory_order_acq_rel)) continue;
    lock.unlock();
    if (!failed_.load(std::memory_order_relaxed) && ::fdatasync(fd_) != 0) {
      SetIoError("fdatasync", errno);
    }
    lock.lock();
  }
}

void SessionWriter::Run() {
  TickRecord record;
  for (;;) {
    // Read before draining: once stop is seen, the producer has pushed its last record.
    const bool stopping = stop_.load(std::memory_order_acquire);
    if (restamp_.exchange(false, std::memory_order_acq_rel)) RewriteRecordingYaml();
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
  if (sync_thread_.joinable()) {
    {
      const std::lock_guard<std::mutex> guard(sync_mutex_);
      sync_stop_ = true;
    }
    sync_wake_.notify_one();
    sync_thread_.join();
  }
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  thread_.join();
}

// The failure as session.yaml states it: the event, and the summary's counts made those of
// the rows on disk (the caller counted every tick it ran).
void SessionWriter::RecordIoError(std::map<std::string, double>& summary) {
  const std::uint64_t rows = rows_written();
  metadata_.events.push_back(
      {last_t_,
       "io_error",
       {{"file", std::string(kSamplesCsv)},
        {"message", io_error_.empty() ? std::string("unknown I/O error") : io_error_},
        {"rows", std::to_string(rows)},
        {"last_tick", std::to_string(last_tick_)},
        {"last_t", FormatYamlNumber(rows > 0 ? last_t_ : 0.0)}}});
  if (summary.count("samples")) summary["samples"] = static_cast<double>(rows);
  if (summary.count("duration_s")) summary["duration_s"] = rows > 0 ? last_t_ : 0.0;
}

void SessionWriter::Close(SessionStatus status, std::vector<SessionEvent> events,
                          std::map<std::string, double> summary) {
  if (closed_) throw Error(ExitCode::kSoftware, dir_.string() + ": session closed twice");
  StopThread();
  Flush();
  if (fd_ >= 0 && !failed() && ::fdatasync(fd_) != 0) SetIoError("fdatasync", errno);
  closed_ = true;
  if (fd_ >= 0 && ::close(fd_) != 0) SetIoError("close", errno);
  fd_ = -1;

  const bool io_error = failed();
  metadata_.status = io_error ? SessionStatus::kIoError : status;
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
  if (io_error) RecordIoError(summary);
  metadata_.summary = std::move(summary);
  metadata_.summary["dropped_records"] = static_cast<double>(drops);
  const fs::path csv = dir_ / kSamplesCsv;
  try {
    WriteFileAtomically(dir_ / kSessionYaml,
                        internal::SessionYamlText(metadata_, Columns(metadata_.sim_truth)));
  } catch (const Error& e) {
    if (!io_error) throw;
    throw Error(ExitCode::kIoError, csv.string() + ": " + io_error_ + "; and " + e.what() +
                                        " (session.yaml still says 'recording')");
  }
  if (io_error) {
    throw Error(ExitCode::kIoError, csv.string() + ": " + io_error_ +
                                        ": the session is closed with status io_error, " +
                                        std::to_string(rows_written()) + " rows kept (up to t = " +
                                        FormatYamlNumber(rows_written() > 0 ? last_t_ : 0.0) +
                                        " s); the rest of the run was not recorded");
  }
}

}  // namespace fhc::session
