// A safe stop on every catchable fatal signal (DESIGN §7). A signal whose default action
// would kill the process — a closed terminal or ssh session (SIGHUP), Ctrl-C (SIGINT),
// SIGTERM, SIGQUIT, a file-size or CPU-time limit sent from outside (SIGXFSZ, SIGXCPU),
// SIGUSR1/2, SIGALRM, … — must not leave the drives powered and the session "recording".
//
// StopSignalScope blocks those signals in the calling thread (every thread created after it
// inherits the mask) and receives them on a thread of its own with sigtimedwait: no work
// in an asynchronous handler. The first signal is kept in an atomic that the control loop's
// supervisor reads every tick (PendingStopSignal). SIGPIPE is ignored meanwhile, so a
// write to a closed pipe fails with EPIPE and is reported like any I/O error. A
// thread-directed SIGXFSZ (this process's own write past RLIMIT_FSIZE) stays blocked and the
// write fails with EFBIG, which the session writer turns into status io_error.
// A signal the parent set to SIG_IGN (nohup) stays ignored.
#pragma once

#include <atomic>
#include <csignal>
#include <span>
#include <string>
#include <thread>

namespace fhc::rig {

/// The signals StopSignalScope turns into a safe stop, in the README's order.
std::span<const int> StopSignalNumbers() noexcept;

/// "SIGHUP", "SIGINT", …; "signal N" for others.
std::string StopSignalName(int signal);

/// The first stop signal received since the current scope began (0: none). Lock-free.
int PendingStopSignal() noexcept;

class StopSignalScope {
 public:
  /// Block the stop signals, ignore SIGPIPE and start the receiving thread. Call it before
  /// any other thread of the run exists. Not nestable (one per process at a time).
  StopSignalScope();
  /// Stop the thread, discard signals still pending (the run has ended) and restore the
  /// signal mask and SIGPIPE's disposition.
  ~StopSignalScope();
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;

 private:
  sigset_t set_{};
  sigset_t old_mask_{};
  struct sigaction old_pipe_ {};
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

}  // namespace fhc::rig
