#include "fhc/rig/pacing.h"

#include <pthread.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstring>

namespace fhc::rig {
namespace {
constexpr std::int64_t kNsPerS = 1'000'000'000;

timespec ToTimespec(std::int64_t ns) noexcept {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(ns % kNsPerS);
  return ts;
}
}  // namespace

std::int64_t MonotonicNs() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

DeadlinePacer::DeadlinePacer(double period, experiment::Pace pace) noexcept
    : period_ns_(static_cast<std::int64_t>(std::llround(period * 1e9))), pace_(pace) {}

void DeadlinePacer::Start() noexcept {
  next_deadline_ns_ = MonotonicNs();
  overruns_ = 0;
  consecutive_ = 0;
}

DeadlinePacer::Wake DeadlinePacer::WaitForTick() noexcept {
  Wake wake;
  if (pace_ == experiment::Pace::kFree) return wake;
  const std::int64_t deadline = next_deadline_ns_;
  const timespec ts = ToTimespec(deadline);
  // EINTR (a signal arrived): sleep again to the same absolute deadline.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  wake.latency_ns = MonotonicNs() - deadline;
  wake.overrun = wake.latency_ns >= period_ns_;
  if (wake.overrun) {
    ++overruns_;
    ++consecutive_;
  } else {
    consecutive_ = 0;
  }
  next_deadline_ns_ = deadline + period_ns_;
  return wake;
}

RealtimeScope::RealtimeScope(const experiment::LoopSettings& loop) : loop_(loop) {
  if (loop.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      locked_ = true;
    } else {
      notes_.push_back(std::string("mlockall not permitted (") + std::strerror(errno) +
                       "): memory may be paged out during the run");
    }
  }
}

void RealtimeScope::ApplyToThisThread() {
  const experiment::LoopSettings& loop = loop_;
  pthread_t self = pthread_self();
  pthread_getschedparam(self, &old_policy_, &old_param_);
  CPU_ZERO(&old_affinity_);
  pthread_getaffinity_np(self, sizeof old_affinity_, &old_affinity_);
  if (loop.sched_fifo) {
    sched_param p{};
    p.sched_priority = loop.fifo_priority;
    const int rc = pthread_setschedparam(self, SCHED_FIFO, &p);
    if (rc == 0) {
      fifo_ = true;
    } else {
      notes_.push_back(std::string("SCHED_FIFO not permitted (") + std::strerror(rc) +
                       "): running with normal scheduling");
    }
  }
  if (loop.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(loop.cpu), &set);
    const int rc = pthread_setaffinity_np(self, sizeof set, &set);
    if (rc == 0) {
      pinned_ = true;
    } else {
      notes_.push_back("cannot pin the loop to CPU " + std::to_string(loop.cpu) + " (" +
                       std::strerror(rc) + "): running unpinned");
    }
  }
}

RealtimeScope::~RealtimeScope() {
  pthread_t self = pthread_self();
  if (pinned_) pthread_setaffinity_np(self, sizeof old_affinity_, &old_affinity_);
  if (fifo_) pthread_setschedparam(self, old_policy_, &old_param_);
  if (locked_) munlockall();
}

}  // namespace fhc::rig
