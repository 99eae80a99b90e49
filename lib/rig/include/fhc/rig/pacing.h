// Pacing of the capture loop (DESIGN §7): absolute deadlines d_k = d_0 + k·T on
// CLOCK_MONOTONIC, slept to with clock_nanosleep(TIMER_ABSTIME), so a late tick never
// shifts the ones after it (a relative sleep would accumulate every wake-up latency).
// A tick that starts a whole period or more after its deadline is an overrun: its
// successor's deadline had already passed. Late ticks run at once, back to back, until the
// loop is on its grid again (the tick index stays the time base of the exercise).
//
// RealtimeScope applies the scheduling wishes (SCHED_FIFO, mlockall, CPU pinning) to the
// calling thread for its lifetime, says which were not permitted, and restores the thread's
// previous policy, affinity and memory locking when it ends.
#pragma once

#include <sched.h>

#include <cstdint>
#include <string>
#include <vector>

#include "fhc/experiment/capture_config.h"

namespace fhc::rig {

/// CLOCK_MONOTONIC now [ns]. Real-time safe.
std::int64_t MonotonicNs() noexcept;

class DeadlinePacer {
 public:
  /// period [s]; free pace never waits and reports zero latency and no overruns.
  DeadlinePacer(double period, experiment::Pace pace) noexcept;

  /// The first deadline is now.
  void Start() noexcept;

  struct Wake {
    std::int64_t latency_ns = 0;  ///< wake-up time minus the tick's deadline
    bool overrun = false;         ///< started ≥ one period after its deadline
  };
  /// Sleep until the next tick's deadline (realtime) and account for it. noexcept, no
  /// allocation.
  Wake WaitForTick() noexcept;

  std::int64_t period_ns() const noexcept { return period_ns_; }
  long overruns() const noexcept { return overruns_; }
  int consecutive_overruns() const noexcept { return consecutive_; }

 private:
  std::int64_t period_ns_;
  experiment::Pace pace_;
  std::int64_t next_deadline_ns_ = 0;
  long overruns_ = 0;
  int consecutive_ = 0;
};

class RealtimeScope {
 public:
  /// Locks memory (process-wide) now; the thread's policy and affinity change only in
  /// ApplyToThisThread, so threads started in between (the session writer) keep normal
  /// scheduling.
  explicit RealtimeScope(const experiment::LoopSettings& loop);
  /// SCHED_FIFO and CPU pinning for the calling thread (the loop).
  void ApplyToThisThread();
  ~RealtimeScope();
  RealtimeScope(const RealtimeScope&) = delete;
  RealtimeScope& operator=(const RealtimeScope&) = delete;

  bool fifo() const noexcept { return fifo_; }
  bool memory_locked() const noexcept { return locked_; }
  bool pinned() const noexcept { return pinned_; }
  /// One line per wish that could not be granted ("SCHED_FIFO not permitted (…); running
  /// with normal scheduling").
  const std::vector<std::string>& notes() const noexcept { return notes_; }

 private:
  bool fifo_ = false;
  bool locked_ = false;
  bool pinned_ = false;
  experiment::LoopSettings loop_;
  int old_policy_ = SCHED_OTHER;
  sched_param old_param_{};
  cpu_set_t old_affinity_{};
  std::vector<std::string> notes_;
};

}  // namespace fhc::rig
