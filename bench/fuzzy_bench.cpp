// fhc's fuzzy hysteresis coordinator (one axis, both outputs, exact centre of area) against
// fuzzylite 6 evaluating the same engine, exported as .fis, on the same inputs, with its
// Centroid at resolution 100 and 1000. The engaged engine is measured (the disengaged
// coordinator outputs 0 without evaluating). Inputs: 1024 random (e_A, e1, e2) with
// 1.5 mm < |e_A| < 12 mm, |e_i| < 6 mm, so the switch stays engaged and every rule region
// is visited.
//
//   build-*/bench/fuzzy_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Both fhc outputs take the closed-form centre of area (centroid.h: the coordinator's N, Z, P
// overlap only edge to edge). On a busy shared machine instruction counts are the stable
// measure. The fhc benchmarks are registered a second time with a fixed 2^17 iterations (one
// run, no calibration trials), so callgrind's total over the benchmark function divided by
// 131072 is instructions per evaluation, including the loop's few and the coordinator's
// construction amortised (< 2 per evaluation):
//   valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.out --toggle-collect='*BM_Fhc*'
//     build-*/bench/fuzzy_bench --benchmark_filter='BM_FhcExactEngine/iterations'
#include <benchmark/benchmark.h>
#include <fl/Headers.h>

#include <array>
#include <memory>
#include <random>
#include <vector>

#include "fhc/coord/fuzzy_coordinator.h"
#include "fhc/fuzzy/export.h"

namespace {

using fhc::coord::CoordinatorParams;
using fhc::coord::FuzzyCoordinator;

const std::vector<std::array<double, 3>>& Inputs() {
  static const std::vector<std::array<double, 3>> inputs = [] {
    std::mt19937 rng(2008);
    std::uniform_real_distribution<double> magnitude(1.5e-3, 12e-3), e(-6e-3, 6e-3);
    std::vector<std::array<double, 3>> v(1024);
    for (std::size_t k = 0; k < v.size(); ++k) {
      v[k] = {(k % 2 ? 1.0 : -1.0) * magnitude(rng), e(rng), e(rng)};
    }
    return v;
  }();
  return inputs;
}

void BM_FhcExactEngine(benchmark::State& state) {
  const FuzzyCoordinator<double> coordinator(CoordinatorParams<double>{});
  const auto& engine = coordinator.engine(true);
  const auto& inputs = Inputs();
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& x = inputs[k++ & 1023];
    auto y = engine.Evaluate({x[0], x[1], x[2]});
    benchmark::DoNotOptimize(y);
  }
}
BENCHMARK(BM_FhcExactEngine);
BENCHMARK(BM_FhcExactEngine)->Iterations(1 << 17);

void BM_FhcCoordinatorStep(benchmark::State& state) {
  FuzzyCoordinator<double> coordinator(CoordinatorParams<double>{});
  coordinator.Step(10e-3, 0, 0);  // engage; |e_A| > h·ε in every input keeps it engaged
  const auto& inputs = Inputs();
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& x = inputs[k++ & 1023];
    auto out = coordinator.Step(x[0], x[1], x[2]);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_FhcCoordinatorStep);
BENCHMARK(BM_FhcCoordinatorStep)->Iterations(1 << 17);

void BM_Fuzzylite(benchmark::State& state) {
  const FuzzyCoordinator<double> coordinator(CoordinatorParams<double>{});
  // Millimetres, as in the oracle test, so fuzzylite's 1e-6 tolerance is negligible.
  const std::string fis = fhc::fuzzy::ExportFis(coordinator.engine(true), {.unit_scale = 1000.0});
  std::unique_ptr<fl::Engine> engine(fl::FisImporter().fromString(fis));
  const int resolution = static_cast<int>(state.range(0));
  for (int o = 0; o < 2; ++o) {
    engine->getOutputVariable(o)->setDefuzzifier(new fl::Centroid(resolution));
  }
  fl::InputVariable* in[3] = {engine->getInputVariable(0), engine->getInputVariable(1),
                              engine->getInputVariable(2)};
  fl::OutputVariable* out[2] = {engine->getOutputVariable(0), engine->getOutputVariable(1)};
  const auto& inputs = Inputs();
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& x = inputs[k++ & 1023];
    for (int i = 0; i < 3; ++i) in[i]->setValue(x[i] * 1000);
    engine->process();
    double y[2] = {out[0]->getValue(), out[1]->getValue()};
    benchmark::DoNotOptimize(y);
  }
}
BENCHMARK(BM_Fuzzylite)->Arg(100)->Arg(1000);

}  // namespace

BENCHMARK_MAIN();
