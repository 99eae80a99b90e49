// Deterministic work for instruction counts (callgrind), the complement of the timed
// Google Benchmark programs: a fixed number of rig periods or one whole closed-loop
// exercise, so "instructions per period/tick" is a difference of two runs, free of setup:
//   valgrind --tool=callgrind --callgrind-out-file=/dev/null build/bench/tick_count rig 2000
//   (Ir(rig 4000) − Ir(rig 2000)) / 2000 = instructions per rig period
//   (Ir(exercise 20) − Ir(exercise 10)) / 10,000 = instructions per closed-loop tick
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fhc/model/rig.h"
#include "fhc/rig/sim_run.h"

namespace {

// The same slowly varying commands as model_bench.
fhc::model::RigCommand Command(long tick) {
  const double s = std::sin(2e-3 * static_cast<double>(tick % 3142));
  return {fhc::model::Vector2(1.5 * s, -1.0 * s), fhc::model::Vector2(-0.8 * s, 1.2 * s)};
}

int RigPeriods(long n) {
  fhc::model::RigPlant plant(fhc::model::DefaultRigParams());
  for (long k = 0; k < n; ++k) plant.Step(Command(k));
  std::printf("rig periods %ld, q1 %.17g\n", n, plant.truth().q[0](0));
  return 0;
}

int Exercise(double seconds) {
  using namespace fhc;
  const experiment::Exercise exercise = experiment::BuiltinExercise("elbow_flexion");
  const model::RigParams rig = experiment::RigForExercise(model::DefaultRigParams(), exercise);
  const control::Trajectory trajectory = experiment::MakeTrajectory(exercise, rig.arm, 1000.0);
  const experiment::ControlSetup setup = experiment::DefaultControlSetup(rig);
  rig::SimDaq daq(rig);
  rig::ControlLoop loop(setup, trajectory);
  const long ticks = std::lround(seconds * 1000.0);
  const rig::SimRunResult result =
      rig::RunOnSim(daq, loop, experiment::StartArmAngles(exercise, rig.arm, trajectory), ticks);
  std::printf("closed-loop ticks %ld, last q1 %.17g\n", ticks, result.records.back().robot[0].q[0]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (argc != 3 || (mode != "rig" && mode != "exercise")) {
    std::fprintf(stderr, "usage: tick_count rig PERIODS | tick_count exercise SECONDS\n");
    return 64;
  }
  const double n = std::atof(argv[2]);
  if (!(n > 0)) {
    std::fprintf(stderr, "tick_count: error: '%s' is not a positive count\n", argv[2]);
    return 64;
  }
  return mode == "rig" ? RigPeriods(std::lround(n)) : Exercise(n);
}
