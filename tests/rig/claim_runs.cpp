#include "claim_runs.h"

#include <algorithm>
#include <cmath>

namespace fhc::rig::testing {

std::vector<ClaimCase> ShippedClaimCases() {
  std::vector<ClaimCase> out;
  for (const std::string& name : experiment::BuiltinExerciseNames()) out.push_back({name, name});
  return out;
}

std::vector<ClaimCase> VariantClaimCases() {
  auto eps = [](const char* ex, int mm) {
    return ClaimCase{std::string(ex) + "/eps" + std::to_string(mm), ex, mm * 1e-3};
  };
  auto load = [](const char* ex, const char* tag, double torque) {
    return ClaimCase{std::string(ex) + "/load" + tag, ex, 3e-3, torque};
  };
  auto seed = [](const char* ex, std::uint64_t s) {
    return ClaimCase{std::string(ex) + "/seed" + std::to_string(s), ex, 3e-3, 2.0, s};
  };
  return {eps("elbow_flexion", 2),           eps("elbow_flexion", 4),
          load("elbow_flexion", "-2", -2.0), load("elbow_flexion", "3.5", 3.5),
          eps("shoulder_sweep", 2),          load("shoulder_sweep", "3.5", 3.5),
          eps("combined_reach", 4),          load("combined_reach", "-2", -2.0),
          seed("elbow_flexion", 2),          seed("shoulder_sweep", 3)};
}

ClaimStats WindowStats(const std::vector<session::TickRecord>& records, long from, long to,
                       double ts, double epsilon) {
  ClaimStats s;
  for (long k = from; k < to; ++k) {
    const session::TickRecord& r = records[static_cast<std::size_t>(k)];
    for (int i = 0; i < 2; ++i) {
      for (int a = 0; a < 2; ++a) {
        const double e = r.robot[i].x[a] - r.robot[i].xd[a];
        s.rms[i][a] += e * e;
        s.peak[i][a] = std::max(s.peak[i][a], std::abs(e));
      }
    }
    s.max_ea = std::max({s.max_ea, std::abs(r.coord.e_a[0]), std::abs(r.coord.e_a[1])});
    if (std::abs(r.coord.e_a[0]) > epsilon || std::abs(r.coord.e_a[1]) > epsilon)
      s.time_outside += ts;
    if (r.coord.engaged[0] || r.coord.engaged[1]) s.engaged_time += ts;
    if (k > from) {
      const session::TickRecord& p = records[static_cast<std::size_t>(k - 1)];
      for (int a = 0; a < 2; ++a) s.switch_changes += p.coord.engaged[a] != r.coord.engaged[a];
    }
  }
  for (auto& row : s.rms) {
    for (double& v : row) v = std::sqrt(v / static_cast<double>(to - from));
  }
  return s;
}

ExerciseRun::ExerciseRun(const std::string& name, bool with_load_events) {
  exercise = experiment::BuiltinExercise(name);
  if (!with_load_events) exercise.load_events.clear();
  rig = experiment::RigForExercise(model::DefaultRigParams(), exercise);
  trajectory = experiment::MakeTrajectory(exercise, rig.arm, 1.0 / rig.control_period);
  setup = experiment::DefaultControlSetup(rig);
}

ExerciseRun::ExerciseRun(const ClaimCase& c) {
  exercise = experiment::BuiltinExercise(c.exercise);
  for (model::LoadEvent& e : exercise.load_events) e.value = c.load_torque;
  rig = experiment::RigForExercise(model::DefaultRigParams(), exercise);
  rig.seed = c.seed;
  trajectory = experiment::MakeTrajectory(exercise, rig.arm, 1.0 / rig.control_period);
  setup = experiment::DefaultControlSetup(rig);
  setup.coordinator_params.epsilon = c.epsilon;
}

std::vector<SimRunResult> ExerciseRun::Repeat(int reps, long ticks) {
  SimDaq daq(rig);
  ControlLoop loop(setup, trajectory);
  std::vector<SimRunResult> out;
  for (int r = 0; r < reps; ++r) {
    out.push_back(RunOnSim(daq, loop, experiment::StartArmAngles(exercise, rig.arm, trajectory),
                           ticks > 0 ? ticks : trajectory.size()));
  }
  return out;
}

ClaimStats RunClaim(const ClaimCase& c, coord::CoordinatorType type,
                    const coord::PredictiveParams& predictive) {
  ExerciseRun run(c);
  run.setup.coordinator = type;
  run.setup.coordinator_params.predictive = predictive;
  const SimRunResult res = run.Repeat(1, kClaimTo)[0];
  return WindowStats(res.records, kClaimFrom, kClaimTo, run.rig.control_period, c.epsilon);
}

}  // namespace fhc::rig::testing
