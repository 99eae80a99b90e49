// Records a session while the control loop runs (DESIGN §7–8).
//
// The control tick calls Push() — a copy into a lock-free SPSC ring, nothing else — and a
// writer thread turns records into CSV rows and hands them to the kernel with write(2) at
// least every flush_interval (50 ms by default; DESIGN asks ≤ 100 ms). Data handed to the
// kernel survives SIGKILL of the process, so a killed capture loses at most the last
// flush interval plus what was still in the ring. fdatasync every sync_interval protects
// against power loss as well. session.yaml is written at Open (status: recording) and
// replaced atomically (write tmp, fsync, rename, fsync dir) by Close.
//
// The first failed write, short write or fdatasync (ENOSPC, EFBIG, EIO) latches: failed()
// turns true (the capture's supervisor reads it every tick and stops the run), no further
// row is written, a partly written row is cut off, and Close records status io_error with
// the error and the last row kept. samples in session.yaml is always the number of complete
// rows in samples.csv.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "fhc/core/dir_lock.h"
#include "fhc/core/spsc_ring.h"
#include "fhc/session/record.h"
#include "fhc/session/session.h"

namespace fhc::session {

struct WriterOptions {
  /// Longest time a formatted row waits in user space before write(2).
  std::chrono::milliseconds flush_interval{50};
  /// fdatasync period (0: only at Close).
  std::chrono::milliseconds sync_interval{1000};
  /// false: no writer thread and no ring. Each PushWait formats its row on the caller's
  /// thread and write(2)s the buffer when it fills (1 MiB) or the flush interval has
  /// passed. For batch jobs that are not real-time and already keep every core busy (a
  /// replay sweep runs one job per core): a second thread per job would only compete with
  /// the next job and copy each record twice.
  bool writer_thread = true;
  /// false: no samples.csv at all. Rows are counted (session.yaml's samples), not
  /// formatted or written, and there is no writer thread: for batch runs whose samples are
  /// not kept (a replay sweep's --keep summary), where the CSV would be most of the work.
  bool samples = true;
  /// false: Open writes no session.yaml; the first one is Close's, with the final status.
  /// For short batch runs computed in a directory that is discarded if the process dies
  /// (a replay sweep's .partial-RUN), where a "recording" session.yaml that nobody reads
  /// would cost a YAML emission and two fsyncs per run. A run that fails still gets its
  /// session.yaml (io_error) from Close.
  bool announce = true;
};

class SessionWriter {
 public:
  /// Ring slots: 8.192 s of records at 1 kHz. The writer thread drains it every
  /// millisecond, so it fills only if the disk stalls for seconds; then Push counts drops.
  static constexpr std::size_t kRingCapacity = 8192;

  /// Create `dir` (and its parents) with session.yaml (status recording) and the CSV header,
  /// and start the writer thread. `dir` is locked (DirectoryLock) until the writer is
  /// destroyed: a second writer into it, in this process or another, is refused. An
  /// existing `dir` is refused unless `force`; with `force` it is emptied first, but only
  /// if it is empty or holds a session.yaml (never an arbitrary directory) and no other run
  /// holds it; a symlink at `dir` is removed (the link only) and replaced by a directory.
  /// Errors: kCantCreate (exists, not a session, locked, unwritable). On error nothing is
  /// left behind that Open created.
  static std::unique_ptr<SessionWriter> Open(const std::filesystem::path& dir,
                                             SessionMetadata metadata, bool force,
                                             WriterOptions options = {});

  /// Leaves status "recording" unless Close was called; still drains and writes the rows.
  ~SessionWriter();
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  /// Real-time side, one producer thread: copy the record into the ring. No allocation,
  /// lock, system call or exception. Returns false (and counts a drop) when the ring is full.
  /// Without a writer thread (WriterOptions::writer_thread false) it formats inline like
  /// PushWait and is not real-time.
  bool Push(const TickRecord& record) noexcept {
    if (!ring_) {
      AppendRow(record);
      return true;
    }
    if (ring_->TryPush(record)) return true;
    if (dropped_.fetch_add(1, std::memory_order_relaxed) == 0) {
      first_drop_t_.store(record.t, std::memory_order_relaxed);
    }
    return false;
  }
  /// Non-real-time producers (free-running simulation, replay): wait for room instead of
  /// dropping. Same single producer as Push.
  void PushWait(const TickRecord& record);

  /// Drain the ring, flush and sync samples.csv, and atomically replace session.yaml with
  /// `status`, the events (plus a "dropped_records" event if any were dropped), the summary
  /// and the sample count. After an I/O error the status is io_error whatever `status`
  /// says, an "io_error" event names the error and the last row kept (tick, t), and the
  /// summary's "samples" and "duration_s" (when given) are those of the rows on disk; then
  /// Close throws fhc::Error(kIoError) saying so.
  void Close(SessionStatus status, std::vector<SessionEvent> events = {},
             std::map<std::string, double> summary = {});

  /// The loop is about to run its first tick: the session's start time becomes now. Open
  /// stamped it before writing session.yaml, which takes tens of milliseconds on a busy disk
  /// (fsync, rename, fsync of the directory), so without this the start time runs ahead of
  /// tick 0. The writer thread rewrites session.yaml (still `recording`) with it off the loop;
  /// without a writer thread, Close writes it. Call before the loop (it allocates), at most
  /// once.
  void MarkLoopStart();

  const std::filesystem::path& dir() const { return dir_; }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  /// Rows handed to the kernel so far.
  std::uint64_t rows_written() const noexcept {
    return rows_written_.load(std::memory_order_relaxed);
  }
  /// Writing samples.csv has failed; nothing more will be written. Real-time safe.
  bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }

 private:
  SessionWriter(std::filesystem::path dir, SessionMetadata metadata, WriterOptions options, int fd,
                std::uint64_t header_bytes, DirectoryLock lock);
  void Run();
  void StopThread();
  std::size_t WriteOut(const char* data, std::size_t size) noexcept;
  void SetIoError(const char* step, int error) noexcept;
  void RecordIoError(std::map<std::string, double>& summary);
  // Formatting state, owned by the writer thread or (without one) by the producer.
  void AppendRow(const TickRecord& record) noexcept;
  void Flush() noexcept;
  void SyncIfDue(std::chrono::steady_clock::time_point now) noexcept;
  void SyncLoop() noexcept;
  void RewriteRecordingYaml() noexcept;

  using Ring = SpscRing<TickRecord, kRingCapacity>;
  DirectoryLock lock_;  // first member: released last, after the files are closed
  std::unique_ptr<Ring> ring_;
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<double> first_drop_t_{0};
  std::atomic<std::uint64_t> rows_written_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> failed_{false};
  std::atomic<bool> error_claimed_{false};  // the first SetIoError, of either thread, wins
  std::atomic<bool> restamp_{false};        // MarkLoopStart: rewrite session.yaml

  std::filesystem::path dir_;
  SessionMetadata metadata_;
  WriterOptions options_;
  int fd_ = -1;
  std::string io_error_;  // set by the writer thread, read after join
  std::span<const Column> columns_;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  // Where each buffered row ends, so a short write can tell which rows made it whole.
  struct RowMark {
    std::size_t end;
    std::int64_t tick;
    double t;
  };
  std::vector<RowMark> marks_;
  std::uint64_t file_bytes_ = 0;  // complete rows (and the header) in samples.csv
  std::int64_t last_tick_ = -1;   // of the last complete row written
  double last_t_ = 0;
  std::chrono::steady_clock::time_point first_pending_{};
  std::chrono::steady_clock::time_point last_sync_{};
  std::atomic<bool> unsynced_{false};
  bool closed_ = false;
  std::thread thread_;
  // With a writer thread and a sync_interval, fdatasync runs on a thread of its own: a sync
  // that takes hundreds of milliseconds on a busy disk must not hold back the write(2)s
  // that make the rows survive SIGKILL.
  std::thread sync_thread_;
  std::mutex sync_mutex_;
  std::condition_variable sync_wake_;
  bool sync_stop_ = false;   // guarded by sync_mutex_
  bool async_sync_ = false;  // set before either thread starts, then only read
};

}  // namespace fhc::session
