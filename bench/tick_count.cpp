// Deterministic work for instruction counts (callgrind), the complement of the timed
// Google Benchmark programs: a fixed number of rig periods or one whole closed-loop
// exercise, so "instructions per period/tick" is a difference of two runs, free of setup:
//   valgrind --tool=callgrind --callgrind-out-file=/dev/null build/bench/tick_count rig 2000
//   (Ir(rig 4000) − Ir(rig 2000)) / 2000 = instructions per rig period
//   (Ir(exercise 20) − Ir(exercise 10)) / 10,000 = instructions per closed-loop tick
// and, to measure how far a change of the arithmetic moves a closed loop (old build vs new):
//   tick_count records SECONDS FILE   the elbow_flexion loop's records, raw doubles
//   tick_count diff FILE_A FILE_B     max |A − B| per quantity over all ticks (exit 65 when
//                                     the files differ in length or are not such dumps)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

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

fhc::rig::SimRunResult RunExercise(double seconds) {
  using namespace fhc;
  const experiment::Exercise exercise = experiment::BuiltinExercise("elbow_flexion");
  const model::RigParams rig = experiment::RigForExercise(model::DefaultRigParams(), exercise);
  const control::Trajectory trajectory = experiment::MakeTrajectory(exercise, rig.arm, 1000.0);
  const experiment::ControlSetup setup = experiment::DefaultControlSetup(rig);
  rig::SimDaq daq(rig);
  rig::ControlLoop loop(setup, trajectory);
  const long ticks = std::lround(seconds * 1000.0);
  return rig::RunOnSim(daq, loop, experiment::StartArmAngles(exercise, rig.arm, trajectory), ticks);
}

int Exercise(double seconds) {
  const fhc::rig::SimRunResult result = RunExercise(seconds);
  std::printf("closed-loop ticks %zu, last q1 %.17g\n", result.records.size(),
              result.records.back().robot[0].q[0]);
  return 0;
}

// The quantities compared, in this order per tick (a dump is kQuantities doubles per tick).
constexpr const char* kNames[] = {"joint angles q (measured)",
                                  "cuff positions x (FK of q)",
                                  "voltages u",
                                  "e_A",
                                  "true joint angles",
                                  "true arm angles"};
constexpr int kQuantities = 4 + 4 + 4 + 2 + 4 + 2;
constexpr int kGroup[kQuantities] = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 4, 4, 4, 4, 5, 5};

int Records(double seconds, const char* path) {
  const fhc::rig::SimRunResult result = RunExercise(seconds);
  std::vector<double> out;
  for (const fhc::session::TickRecord& r : result.records) {
    for (const auto& rr : r.robot) out.insert(out.end(), rr.q.begin(), rr.q.end());
    for (const auto& rr : r.robot) out.insert(out.end(), rr.x.begin(), rr.x.end());
    for (const auto& rr : r.robot) out.insert(out.end(), rr.u.begin(), rr.u.end());
    out.insert(out.end(), r.coord.e_a.begin(), r.coord.e_a.end());
    for (const auto& q : r.truth.q) out.insert(out.end(), q.begin(), q.end());
    out.insert(out.end(), r.truth.arm_q.begin(), r.truth.arm_q.end());
  }
  const std::string tmp = std::string(path) + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    std::fprintf(stderr, "tick_count: error: cannot create %s\n", tmp.c_str());
    return 73;
  }
  const bool ok = std::fwrite(out.data(), sizeof(double), out.size(), f) == out.size();
  if (std::fclose(f) != 0 || !ok || std::rename(tmp.c_str(), path) != 0) {
    std::fprintf(stderr, "tick_count: error: cannot write %s\n", path);
    return 74;
  }
  std::printf("%zu ticks of %d quantities -> %s\n", result.records.size(), kQuantities, path);
  return 0;
}

bool ReadDump(const char* path, std::vector<double>& v) {
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) return false;
  double d;
  while (std::fread(&d, sizeof d, 1, f) == 1) v.push_back(d);
  std::fclose(f);
  return !v.empty() && v.size() % kQuantities == 0;
}

int Diff(const char* a_path, const char* b_path) {
  std::vector<double> a, b;
  if (!ReadDump(a_path, a) || !ReadDump(b_path, b) || a.size() != b.size()) {
    std::fprintf(stderr, "tick_count: error: %s and %s are not dumps of the same length\n", a_path,
                 b_path);
    return 65;
  }
  double max[6] = {}, scale[6] = {};
  for (std::size_t i = 0; i < a.size(); ++i) {
    const int g = kGroup[i % kQuantities];
    max[g] = std::fmax(max[g], std::fabs(a[i] - b[i]));
    scale[g] = std::fmax(scale[g], std::fabs(a[i]));
  }
  std::printf("%zu ticks\n", a.size() / kQuantities);
  for (int g = 0; g < 6; ++g) {
    std::printf("  %-28s max |diff| %.3g (largest |value| %.3g)\n", kNames[g], max[g], scale[g]);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "diff" && argc == 4) return Diff(argv[2], argv[3]);
  const bool records = mode == "records" && argc == 4;
  if (!records && (argc != 3 || (mode != "rig" && mode != "exercise"))) {
    std::fprintf(stderr,
                 "usage: tick_count rig PERIODS | tick_count exercise SECONDS |\n"
                 "       tick_count records SECONDS FILE | tick_count diff FILE_A FILE_B\n");
    return 64;
  }
  const double n = std::atof(argv[2]);
  if (!(n > 0)) {
    std::fprintf(stderr, "tick_count: error: '%s' is not a positive count\n", argv[2]);
    return 64;
  }
  if (records) return Records(n, argv[3]);
  return mode == "rig" ? RigPeriods(std::lround(n)) : Exercise(n);
}
