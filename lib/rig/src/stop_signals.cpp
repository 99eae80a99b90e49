#include "fhc/rig/stop_signals.h"

#include <pthread.h>

#include <array>
#include <cerrno>
#include <ctime>
#include <utility>

namespace fhc::rig {

namespace {

std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

// Every signal whose default action terminates the process and that can be caught, except
// the synchronous faults (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGTRAP, SIGSYS: the program
// cannot go on after them) and SIGPIPE (ignored: EPIPE is reported instead).
constexpr std::array<std::pair<int, const char*>, 14> kStopSignals = {{
    {SIGHUP, "SIGHUP"},
    {SIGINT, "SIGINT"},
    {SIGQUIT, "SIGQUIT"},
    {SIGTERM, "SIGTERM"},
    {SIGXFSZ, "SIGXFSZ"},
    {SIGXCPU, "SIGXCPU"},
    {SIGUSR1, "SIGUSR1"},
    {SIGUSR2, "SIGUSR2"},
    {SIGALRM, "SIGALRM"},
    {SIGVTALRM, "SIGVTALRM"},
    {SIGPROF, "SIGPROF"},
    {SIGIO, "SIGIO"},
    {SIGPWR, "SIGPWR"},
    {SIGSTKFLT, "SIGSTKFLT"},
}};

constexpr std::array<int, kStopSignals.size()> SignalNumbers() {
  std::array<int, kStopSignals.size()> numbers{};
  for (std::size_t i = 0; i < kStopSignals.size(); ++i) numbers[i] = kStopSignals[i].first;
  return numbers;
}
constexpr std::array<int, kStopSignals.size()> kNumbers = SignalNumbers();

}  // namespace

std::span<const int> StopSignalNumbers() noexcept { return kNumbers; }

std::string StopSignalName(int signal) {
  for (const auto& [number, name] : kStopSignals) {
    if (number == signal) return name;
  }
  return "signal " + std::to_string(signal);
}

int PendingStopSignal() noexcept { return g_stop_signal.load(std::memory_order_relaxed); }

StopSignalScope::StopSignalScope() {
  g_stop_signal.store(0);
  sigemptyset(&set_);
  for (int s : kNumbers) sigaddset(&set_, s);
  pthread_sigmask(SIG_BLOCK, &set_, &old_mask_);
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, &old_pipe_);
  thread_ = std::thread([this] {
    // Wakes every 50 ms to see whether the scope ends; a signal is taken at once.
    const timespec poll{0, 50'000'000};
    while (!quit_.load(std::memory_order_acquire)) {
      const int s = sigtimedwait(&set_, nullptr, &poll);
      if (s <= 0) continue;  // EAGAIN (timeout) or EINTR
      int none = 0;
      g_stop_signal.compare_exchange_strong(none, s, std::memory_order_relaxed);
    }
  });
}

StopSignalScope::~StopSignalScope() {
  quit_.store(true, std::memory_order_release);
  thread_.join();
  // Signals that came after the run ended: the session is closed, nothing is left to stop.
  const timespec now{0, 0};
  while (sigtimedwait(&set_, nullptr, &now) > 0) {
  }
  sigaction(SIGPIPE, &old_pipe_, nullptr);
  pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
}

}  // namespace fhc::rig
