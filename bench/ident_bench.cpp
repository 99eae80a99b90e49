// Identification benchmark: wall time to fit both robots (equation error + output error by
// multiple shooting, 2 Ceres threads, held-out validation) from a 20 s excitation session
// at 1 kHz. Bar: ≤ 10 s. Run: build-*/bench/ident_bench --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include "fhc/ident/fit.h"
#include "fhc/ident/sim_excitation.h"

namespace {

using namespace fhc;

void BM_FitBothRobots20s(benchmark::State& state) {
  const model::RigParams rig = model::DefaultRigParams();
  ident::SimExcitationOptions so;
  so.excitation.duration = 20.0;
  const auto records = ident::RecordSimExcitation(rig, so);
  std::array<ident::RobotSeries, 2> train, held_out;
  for (int r = 0; r < 2; ++r) {
    const ident::RobotSeries all = ident::ExtractRobotSeries(records, r, false);
    const std::size_t cut = all.size() * 3 / 4;
    train[r] = ident::Slice(all, 0, cut);
    held_out[r] = ident::Slice(all, cut, all.size());
  }
  ident::FitOptions o;
  o.oe.threads = 2;
  for (auto _ : state) {
    for (int r = 0; r < 2; ++r) {
      benchmark::DoNotOptimize(ident::FitRobot(train[r], held_out[r], rig, r, o));
    }
  }
}
BENCHMARK(BM_FitBothRobots20s)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
