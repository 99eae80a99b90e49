// Control-loop benchmarks: one controller tick (both robots + coordinator) and a whole 20 s
// exercise in closed loop on the simulated rig, single thread.
//   build/bench/loop_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "fhc/model/rig.h"
#include "fhc/rig/sim_run.h"

namespace fhc::rig {
namespace {

struct Fixture {
  experiment::Exercise exercise = experiment::BuiltinExercise("elbow_flexion");
  model::RigParams rig = experiment::RigForExercise(model::DefaultRigParams(), exercise);
  control::Trajectory trajectory = experiment::MakeTrajectory(exercise, rig.arm, 1000.0);
  experiment::ControlSetup setup = experiment::DefaultControlSetup(rig);
};

// Controller tick alone: readings recorded from a real run are replayed into the loop, so the
// plant's cost is not included (its own benchmark is model_bench).
void BM_ControllerTick(benchmark::State& state) {
  Fixture f;
  f.setup.coordinator = static_cast<coord::CoordinatorType>(state.range(0));
  SimDaq daq(f.rig);
  ControlLoop recorder(f.setup, f.trajectory);
  std::vector<daq::DaqReading> readings;
  RunOnSim(daq, recorder, experiment::StartArmAngles(f.exercise, f.rig.arm, f.trajectory),
           f.trajectory.size(), [&](const session::TickRecord& r) {
             daq::DaqReading reading;
             for (int i = 0; i < 2; ++i)
               for (int j = 0; j < 2; ++j)
                 reading.counts[static_cast<std::size_t>(daq::JointIndex(i + 1, j + 1))] =
                     static_cast<std::int32_t>(r.robot[i].counts[j]);
             readings.push_back(reading);
           });
  ControlLoop loop(f.setup, f.trajectory);
  loop.Reset(readings.front());
  session::TickRecord record;
  TickStatus status;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(loop.Step(readings[k], record, status));
    if (++k == readings.size()) {
      k = 0;
      loop.Reset(readings.front());
    }
  }
}
BENCHMARK(BM_ControllerTick)->Arg(0)->Arg(1)->Arg(2)->ArgName("coordinator_none_crisp_fuzzy");

// A 20 s exercise (20,000 ticks at 1 kHz) end to end: plant + controllers + fuzzy coordinator
// + records in memory. Bar: <= 100 ms (>= 200x real time).
void BM_Exercise20s(benchmark::State& state) {
  Fixture f;
  SimDaq daq(f.rig);
  ControlLoop loop(f.setup, f.trajectory);
  const Eigen::Vector2d start = experiment::StartArmAngles(f.exercise, f.rig.arm, f.trajectory);
  for (auto _ : state) {
    const SimRunResult result = RunOnSim(daq, loop, start, f.trajectory.size());
    benchmark::DoNotOptimize(result.records.data());
  }
  state.counters["x_realtime"] = benchmark::Counter(20.0 * static_cast<double>(state.iterations()),
                                                    benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Exercise20s)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fhc::rig

BENCHMARK_MAIN();
