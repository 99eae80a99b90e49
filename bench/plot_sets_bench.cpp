// fhc-plot paper end to end (bar: all paper figures from two 20 s sessions in
// ≤ 1.5 s wall): read both sessions, check them, build Figs. 8–15, the four overlays, e_A of
// both runs and R, and write every figure as PNG and SVG at 1600×1000 — the whole
// commands::RunPlot("paper"), timed in wall-clock time.
//
// The sessions are real closed-loop runs on the simulated rig (the default exercise with its
// load change at 10 s, without and with the fuzzy coordinator), written with SessionWriter.
// FHC_PLOT_BENCH_DIR=DIR keeps them and the figures in DIR (to look at); otherwise a
// temporary directory is used and removed.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "fhc/commands/commands.h"
#include "fhc/model/rig.h"
#include "fhc/rig/sim_run.h"
#include "fhc/session/writer.h"

namespace {

namespace fs = std::filesystem;

fs::path Root() {
  static const fs::path root = [] {
    const char* keep = std::getenv("FHC_PLOT_BENCH_DIR");
    return keep != nullptr
               ? fs::path(keep)
               : fs::temp_directory_path() / ("fhc_plot_sets_bench_" + std::to_string(::getpid()));
  }();
  return root;
}

// The resolved config as the capture tool will store it: the coordinator section and the
// exercise with its load events (the shape figure_sets.h documents).
YAML::Node Config(const fhc::experiment::Exercise& ex, const fhc::experiment::ControlSetup& setup) {
  YAML::Node c(YAML::NodeType::Map);
  c["control"]["coordinator"]["type"] =
      std::string(fhc::coord::CoordinatorTypeName(setup.coordinator));
  c["control"]["coordinator"]["epsilon"] = setup.coordinator_params.epsilon;
  c["control"]["coordinator"]["release_ratio"] = setup.coordinator_params.release_ratio;
  c["exercise"]["name"] = ex.name;
  for (const auto& e : ex.load_events) {
    YAML::Node n(YAML::NodeType::Map);
    n["time"] = e.time;
    n["value"] = e.value;
    c["exercise"]["load_events"].push_back(n);
  }
  return c;
}

fs::path Capture(const std::string& name, fhc::coord::CoordinatorType type) {
  using namespace fhc;
  const fs::path dir = Root() / name;
  const experiment::Exercise ex =
      experiment::BuiltinExercise(experiment::BuiltinExerciseNames().front());
  const model::RigParams params = experiment::RigForExercise(model::DefaultRigParams(), ex);
  const control::Trajectory traj =
      experiment::MakeTrajectory(ex, params.arm, 1.0 / params.control_period);
  experiment::ControlSetup setup = experiment::DefaultControlSetup(params);
  setup.coordinator = type;
  rig::SimDaq daq(params);
  rig::ControlLoop loop(setup, traj);
  const rig::SimRunResult run =
      rig::RunOnSim(daq, loop, experiment::StartArmAngles(ex, params.arm, traj), traj.size());
  session::SessionMetadata meta;
  meta.tool = "plot_sets_bench";
  meta.rate_hz = 1.0 / params.control_period;
  meta.sim_truth = true;
  meta.config = Config(ex, setup);
  auto writer = session::SessionWriter::Open(dir, meta, /*force=*/true);
  for (const session::TickRecord& r : run.records) writer->PushWait(r);
  std::vector<session::SessionEvent> events;
  for (const auto& e : ex.load_events) events.push_back({e.time, "load_change", {}});
  writer->Close(session::SessionStatus::kComplete, events);
  return dir;
}

void BM_PaperFiguresEndToEnd(benchmark::State& state) {
  static const fs::path without = Capture("without", fhc::coord::CoordinatorType::kNone);
  static const fs::path with = Capture("with", fhc::coord::CoordinatorType::kFuzzy);
  const std::string out = (Root() / "paper").string();
  std::vector<std::string> args = {"fhc-plot",       "paper",  "--without",
                                   without.string(), "--with", with.string(),
                                   "--out",          out,      "-q"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  for (auto _ : state) {
    std::ostringstream o, e;
    fhc::commands::RunPlot(static_cast<int>(argv.size()), argv.data(), o, e);
    benchmark::DoNotOptimize(o);
  }
}
BENCHMARK(BM_PaperFiguresEndToEnd)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (std::getenv("FHC_PLOT_BENCH_DIR") == nullptr) fs::remove_all(Root());
  return 0;
}
