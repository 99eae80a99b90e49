// Capture benchmarks (numbers in the README):
//   BM_LoggingPerTick      the logging share of one tick: the sim truth into the record plus
//                          SessionWriter::Push, while the writer thread formats and writes
//                          samples.csv behind it at one record per 20 us (50x the 1 kHz
//                          rate; bar: <= 2 us median)
//   BM_FreeRunningCapture  a whole free-running sim capture of a 5 s exercise, samples.csv
//                          included; counter realtime_factor = simulated s per wall s
//                          (bar: >= 100)
// The realtime 1 kHz wake-latency benchmark is a CLI run: bench/capture_realtime.sh.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "fhc/rig/capture.h"
#include "fhc/rig/pacing.h"
#include "fhc/rig/sim_run.h"
#include "fhc/session/writer.h"

namespace {

namespace fs = std::filesystem;
using namespace fhc;

fs::path BenchDir(const char* name) {
  return fs::temp_directory_path() / (std::string("fhc_capture_bench_") + name);
}

void BM_LoggingPerTick(benchmark::State& state) {
  rig::SimDaq sim(model::DefaultRigParams());
  sim.plant().Reset();
  session::SessionMetadata meta;
  meta.tool = "capture_bench";
  meta.sim_truth = true;
  meta.config = YAML::Load("{}");
  auto writer = session::SessionWriter::Open(BenchDir("logging"), meta, true);
  session::TickRecord record{};
  long tick = 0;
  std::vector<double> ns;
  ns.reserve(static_cast<std::size_t>(state.max_iterations));
  std::int64_t next = rig::MonotonicNs();
  for (auto _ : state) {
    // Untimed: keep the writer thread ahead, as at the loop's real rate.
    next += 20'000;
    while (rig::MonotonicNs() < next) {
    }
    const std::int64_t begin = rig::MonotonicNs();
    record.tick = tick;
    record.t = static_cast<double>(tick) * 1e-3;
    rig::FillTruth(sim.plant().truth(), record);
    writer->Push(record);
    const std::int64_t end = rig::MonotonicNs();
    state.SetIterationTime(static_cast<double>(end - begin) * 1e-9);
    ns.push_back(static_cast<double>(end - begin));
    ++tick;
  }
  std::sort(ns.begin(), ns.end());
  state.counters["p50_ns"] = ns[ns.size() / 2];
  state.counters["p99_ns"] = ns[ns.size() * 99 / 100];
  state.counters["max_ns"] = ns.back();
  state.counters["dropped"] = static_cast<double>(writer->dropped());
  writer->Close(session::SessionStatus::kComplete);
  fs::remove_all(BenchDir("logging"));
}
BENCHMARK(BM_LoggingPerTick)->UseManualTime()->Iterations(200000);

void BM_FreeRunningCapture(benchmark::State& state) {
  const experiment::ResolvedConfig resolved = experiment::ResolveConfig(
      {{}, {}, "combined_reach", {"exercise.duration=5 s", "loop.pace=free"}});
  double simulated = 0;
  double wall = 0;
  for (auto _ : state) {
    rig::SimDaq sim(experiment::SimRigFor(resolved.config));
    const std::int64_t begin = rig::MonotonicNs();
    const rig::CaptureResult r =
        rig::CaptureWith(resolved, sim, &sim, BenchDir("free"), true, false);
    wall += static_cast<double>(rig::MonotonicNs() - begin) * 1e-9;
    simulated += static_cast<double>(r.samples - 1) * 1e-3;
    benchmark::DoNotOptimize(r.samples);
  }
  state.counters["realtime_factor"] = simulated / wall;
  state.counters["us_per_tick"] = wall / simulated * 1e3;
  fs::remove_all(BenchDir("free"));
}
BENCHMARK(BM_FreeRunningCapture)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
