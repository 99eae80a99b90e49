// Crash safety: a child process records at 1 kHz with the
// real SessionWriter and is SIGKILLed at random times; every session it leaves must open,
// be reported unfinished, contain only intact rows in order, and miss at most the last
// 200 ms of what the child had pushed.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <random>
#include <thread>

#include "fhc/session/session.h"
#include "fhc/session/writer.h"

namespace fhc::session {
namespace {

namespace fs = std::filesystem;

// Content of tick k, so the parent can check every recovered row exactly.
TickRecord RecordForTick(std::int64_t k) {
  TickRecord r{};
  r.t = static_cast<double>(k) * 1e-3;
  r.tick = k;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      r.robot[i].q[j] = std::sin(0.001 * static_cast<double>(k) + i + 0.5 * j);
      r.robot[i].counts[j] = (k * (3 + i + j)) % 16384;
      r.robot[i].u[j] = std::cos(0.002 * static_cast<double>(k) * (1 + j)) * 10;
      r.robot[i].x[j] = r.robot[i].q[j] / 7.0;
      r.truth.tau[i][j] = 1.0 / (1.0 + static_cast<double>(k) + i + j);
    }
  }
  r.coord.e_a[0] = 1e-3 * std::sin(static_cast<double>(k));
  r.coord.engaged[0] = k % 2;
  r.loop.latency_us = static_cast<double>(k % 97) * 0.37;
  return r;
}

struct Shared {
  std::atomic<std::int64_t> last_pushed{-1};  // tick index of the last Push by the child
  std::atomic<int> started{0};
};

// The child: a 1 kHz absolute-deadline loop pushing records, as fhc-capture does.
[[noreturn]] void RecordUntilKilled(const fs::path& dir, Shared* shared) {
  try {
    SessionMetadata m;
    m.tool = "fhc-crash-test";
    m.sim_truth = true;
    m.config = YAML::Load("rig: {rate_hz: 1000}");
    auto writer = SessionWriter::Open(dir, m, false);
    shared->started.store(1);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (std::int64_t k = 0; k < 20000; ++k) {  // 20 s cap in case the parent dies
      next.tv_nsec += 1'000'000;
      if (next.tv_nsec >= 1'000'000'000) {
        next.tv_nsec -= 1'000'000'000;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      writer->Push(RecordForTick(k));
      shared->last_pushed.store(k);
    }
    writer->Close(SessionStatus::kComplete);
  } catch (...) {
    _exit(2);
  }
  _exit(0);
}

TEST(CrashSafety, SigkillAtRandomTimesLosesAtMostTheLast200ms) {
  auto* shared = static_cast<Shared*>(
      mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  ASSERT_NE(shared, MAP_FAILED);
  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  // Kill between 0.15 s and 1.2 s into the run: early kills catch the first flush, late
  // ones several flushes and at least one fdatasync-free stretch.
  std::uniform_int_distribution<int> kill_ms(150, 1200);
  constexpr int kTrials = 6;
  for (int trial = 0; trial < kTrials; ++trial) {
    const int after = kill_ms(rng);
    SCOPED_TRACE("trial " + std::to_string(trial) + ", kill after " + std::to_string(after) +
                 " ms, seed " + std::to_string(seed));
    const fs::path dir = fs::path(::testing::TempDir()) /
                         ("fhc_crash_" + std::to_string(::getpid()) + "_" + std::to_string(trial));
    fs::remove_all(dir);
    new (shared) Shared();
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) RecordUntilKilled(dir, shared);

    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (shared->started.load() == 0 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_EQ(shared->started.load(), 1) << "child did not start recording";
    std::this_thread::sleep_for(std::chrono::milliseconds(after));
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child ended on its own";
    const std::int64_t last_pushed = shared->last_pushed.load();
    ASSERT_GE(last_pushed, 0);

    const Session s = ReadSession(dir);  // must not throw: no corrupt row anywhere
    EXPECT_TRUE(s.unfinished());
    for (std::size_t i = 0; i < s.records.size(); ++i) {
      const TickRecord expected = RecordForTick(static_cast<std::int64_t>(i));
      ASSERT_EQ(std::memcmp(&s.records[i], &expected, sizeof expected), 0)
          << "row " << i << " is not the record pushed at tick " << i;
    }
    const std::int64_t last_on_disk = s.records.empty() ? -1 : s.records.back().tick;
    // 1 kHz: 200 ticks = 200 ms. The writer flushes every 50 ms, so the expected loss is
    // ~50 ticks; 200 is the required bound.
    EXPECT_LE(last_pushed - last_on_disk, 200)
        << "pushed up to tick " << last_pushed << ", on disk up to " << last_on_disk;
    RecordProperty("lost_ticks_trial_" + std::to_string(trial),
                   static_cast<int>(last_pushed - last_on_disk));
    fs::remove_all(dir);
  }
  munmap(shared, sizeof(Shared));
}

}  // namespace
}  // namespace fhc::session
