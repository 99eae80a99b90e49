// Session logging costs: the real-time side's Push per tick (bar:
// ≤ 2 µs median) and the writer thread's throughput in rows/s (free-running capture must
// log ≥ 100 kHz to run 100× faster than real time at 1 kHz).
//
//   build-*/bench/session_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fhc/session/record.h"
#include "fhc/session/session.h"
#include "fhc/session/writer.h"

namespace fhc::session {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Rig-like values: many significant digits, as a controller produces.
TickRecord RigLikeRecord(std::int64_t k) {
  TickRecord r{};
  const double t = static_cast<double>(k) * 1e-3;
  r.t = t;
  r.tick = k;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      r.robot[i].q[j] = 0.7 * std::sin(0.9 * t + i + 0.3 * j);
      r.robot[i].counts[j] = 8192 + static_cast<std::int64_t>(4000 * r.robot[i].q[j]);
      r.robot[i].qref[j] = r.robot[i].q[j] + 1e-4 * std::cos(7 * t);
      r.robot[i].u[j] = 3.1 * std::cos(2.3 * t + j);
      r.robot[i].x[j] = 0.3 + 0.1 * std::sin(t + j);
      r.robot[i].xd[j] = r.robot[i].x[j] + 2e-4 * std::sin(11 * t);
      r.robot[i].xref[j] = r.robot[i].xd[j] - 1e-4;
      r.truth.q[i][j] = r.robot[i].q[j] + 1e-5;
      r.truth.tau[i][j] = 0.8 * std::sin(3 * t + j);
    }
    r.coord.e_a[i] = 1e-3 * std::sin(5 * t + i);
    r.coord.r1[i] = 5e-4 * std::cos(5 * t);
    r.coord.r2[i] = -r.coord.r1[i];
    r.coord.engaged[i] = (k / 100) % 2;
    r.truth.arm_q[i] = 0.4 * std::sin(0.5 * t + i);
  }
  r.loop.latency_us = 12.5 + (k % 17);
  r.loop.busy_us = 41.25 + (k % 5);
  return r;
}

fs::path BenchDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("fhc_session_bench_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  return dir;
}

SessionMetadata Metadata() {
  SessionMetadata m;
  m.tool = "session_bench";
  m.sim_truth = true;
  m.config = YAML::Load("rig: {rate_hz: 1000}");
  return m;
}

// One Push per 1 ms, as in the 1 kHz loop: each Push meets a cold ring slot and a writer
// thread that has just drained. Manual timing of the call alone (steady_clock read
// overhead, ~20–40 ns, included).
void BM_PushPaced1kHz(benchmark::State& state) {
  const fs::path dir = BenchDir("paced");
  auto writer = SessionWriter::Open(dir, Metadata(), false);
  std::int64_t k = 0;
  for (auto _ : state) {
    const TickRecord r = RigLikeRecord(k++);
    const Clock::time_point start = Clock::now();
    const bool ok = writer->Push(r);
    const Clock::time_point end = Clock::now();
    benchmark::DoNotOptimize(ok);
    state.SetIterationTime(std::chrono::duration<double>(end - start).count());
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  writer->Close(SessionStatus::kComplete);
  state.counters["dropped"] = static_cast<double>(writer->dropped());
  fs::remove_all(dir);
}
BENCHMARK(BM_PushPaced1kHz)->UseManualTime()->Iterations(2000)->Unit(benchmark::kNanosecond);

// Back-to-back pushes of half a ring, then an untimed wait for the writer to drain: the
// cost of Push itself when hot (free-running producers).
void BM_PushBurst(benchmark::State& state) {
  const fs::path dir = BenchDir("burst");
  auto writer = SessionWriter::Open(dir, Metadata(), false);
  constexpr std::int64_t kBurst = SessionWriter::kRingCapacity / 2;
  std::vector<TickRecord> records;
  for (std::int64_t k = 0; k < kBurst; ++k) records.push_back(RigLikeRecord(k));
  std::uint64_t pushed = 0;
  for (auto _ : state) {
    const Clock::time_point start = Clock::now();
    for (const TickRecord& r : records) benchmark::DoNotOptimize(writer->Push(r));
    const Clock::time_point end = Clock::now();
    state.SetIterationTime(std::chrono::duration<double>(end - start).count());
    pushed += kBurst;
    while (writer->rows_written() + writer->dropped() < pushed) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(pushed));
  state.counters["ns_per_push"] =
      benchmark::Counter(static_cast<double>(pushed) * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  writer->Close(SessionStatus::kComplete);
  state.counters["dropped"] = static_cast<double>(writer->dropped());
  fs::remove_all(dir);
}
BENCHMARK(BM_PushBurst)->UseManualTime()->Iterations(50)->Unit(benchmark::kMicrosecond);

// End to end: Open, 100k rows through PushWait and the writer thread to disk, Close.
// items/s = rows/s the writer sustains (its thread is the bottleneck).
void BM_WriterThroughput(benchmark::State& state) {
  constexpr std::int64_t kRows = 100000;
  std::vector<TickRecord> records;
  for (std::int64_t k = 0; k < kRows; ++k) records.push_back(RigLikeRecord(k));
  for (auto _ : state) {
    const fs::path dir = BenchDir("throughput");
    auto writer = SessionWriter::Open(dir, Metadata(), false);
    for (const TickRecord& r : records) writer->PushWait(r);
    writer->Close(SessionStatus::kComplete);
    state.PauseTiming();
    fs::remove_all(dir);
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * kRows);
}
BENCHMARK(BM_WriterThroughput)->Unit(benchmark::kMillisecond)->UseRealTime();

// The formatting step alone (what the writer thread spends per row).
void BM_FormatRow(benchmark::State& state) {
  const TickRecord r = RigLikeRecord(12345);
  std::vector<char> buffer(MaxRowChars(ColumnCount(true)));
  for (auto _ : state) {
    char* end = FormatCsvRow(r, Columns(true), buffer.data());
    benchmark::DoNotOptimize(end);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FormatRow);

// The parsing step alone (what ReadSession spends per row).
void BM_ParseRow(benchmark::State& state) {
  const TickRecord r = RigLikeRecord(12345);
  std::vector<char> buffer(MaxRowChars(ColumnCount(true)));
  char* end = FormatCsvRow(r, Columns(true), buffer.data());
  const std::string_view line(buffer.data(), static_cast<std::size_t>(end - buffer.data() - 1));
  std::vector<const Column*> order;
  for (const Column& c : Columns(true)) order.push_back(&c);
  TickRecord out{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(ParseCsvRow(line, order, out));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ParseRow);

// Loading a 60 s, 1 kHz session (60k rows) as every tool does.
void BM_ReadSession(benchmark::State& state) {
  const fs::path dir = BenchDir("read");
  {
    auto writer = SessionWriter::Open(dir, Metadata(), false);
    for (std::int64_t k = 0; k < 60000; ++k) writer->PushWait(RigLikeRecord(k));
    writer->Close(SessionStatus::kComplete);
  }
  for (auto _ : state) {
    const Session s = ReadSession(dir);
    benchmark::DoNotOptimize(s.records.data());
  }
  state.SetItemsProcessed(state.iterations() * 60000);
  fs::remove_all(dir);
}
BENCHMARK(BM_ReadSession)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fhc::session

BENCHMARK_MAIN();
