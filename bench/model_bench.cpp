// Cost of the simulated rig: one control period of both robots + arm with 4 ETDRK4 substeps
// (16 evaluations of the 16-state equation) must stay ≤ 2 µs, so the plant alone runs
// ≥ 500× real time at 1 kHz and closed-loop replays and tuning sweeps stay cheap.
//   ninja -C build-model model_bench && build-model/bench/model_bench
#include <benchmark/benchmark.h>

#include <cmath>

#include "fhc/model/rig.h"

namespace fhc::model {
namespace {

// Slowly varying commands keep the robots straining the arm (non-trivial forces) while
// the torsion springs keep the motion bounded over millions of periods.
RigCommand Command(std::int64_t tick) {
  const double s = std::sin(2e-3 * static_cast<double>(tick % 3142));
  return {Vector2(1.5 * s, -1.0 * s), Vector2(-0.8 * s, 1.2 * s)};
}

void BM_RigStep(benchmark::State& state) {
  RigParams p = DefaultRigParams();
  p.arm_attached = state.range(0) != 0;
  RigPlant plant(p);
  std::int64_t tick = 0;
  for (auto _ : state) {
    plant.Step(Command(tick++));
    benchmark::DoNotOptimize(plant.truth().q[0](0));
  }
  state.SetLabel(p.arm_attached ? "2 robots + arm, 4 RK4 substeps" : "2 robots, arm detached");
}
BENCHMARK(BM_RigStep)->Arg(1)->Arg(0)->Repetitions(9)->ReportAggregatesOnly(true);

void BM_RigReadCounts(benchmark::State& state) {
  RigPlant plant(DefaultRigParams());
  for (auto _ : state) {
    const RigCounts counts = plant.ReadCounts();
    benchmark::DoNotOptimize(counts);
  }
}
BENCHMARK(BM_RigReadCounts)->Repetitions(9)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace fhc::model

BENCHMARK_MAIN();
