// The neuro-fuzzy controllers and the coordinators in the
// closed loop on the simulated rig. Every run is deterministic (fixed noise seed).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fhc/core/status.h"
#include "fhc/model/rig.h"
#include "fhc/rig/sim_run.h"
#include "fhc/session/record.h"

namespace fhc::rig {
namespace {

constexpr double kEpsilon = 3e-3;  // the paper's ε (m)

// RMS and peak tracking error e_i = x_i − x_d per robot and axis over ticks [from, to).
struct ErrorStats {
  double rms[2][2] = {};
  double peak[2][2] = {};
  double max_ea = 0;
  double time_outside = 0;  // s with |e_A| > ε on either axis
  double engaged_time = 0;  // s with the switch engaged on either axis
};

ErrorStats Stats(const std::vector<session::TickRecord>& records, long from, long to, double ts) {
  ErrorStats s;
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
    if (std::abs(r.coord.e_a[0]) > kEpsilon || std::abs(r.coord.e_a[1]) > kEpsilon)
      s.time_outside += ts;
    if (r.coord.engaged[0] || r.coord.engaged[1]) s.engaged_time += ts;
  }
  for (auto& row : s.rms) {
    for (double& v : row) v = std::sqrt(v / static_cast<double>(to - from));
  }
  return s;
}

// One exercise on the default rig with the default controllers.
struct ExerciseRun {
  model::RigParams rig;
  experiment::Exercise exercise;
  control::Trajectory trajectory;
  experiment::ControlSetup setup;

  explicit ExerciseRun(const std::string& name, bool with_load_events = true) {
    exercise = experiment::BuiltinExercise(name);
    if (!with_load_events) exercise.load_events.clear();
    rig = experiment::RigForExercise(model::DefaultRigParams(), exercise);
    trajectory = experiment::MakeTrajectory(exercise, rig.arm, 1.0 / rig.control_period);
    setup = experiment::DefaultControlSetup(rig);
  }
  // Repeat the exercise `reps` times with one controller (learning carries over).
  std::vector<SimRunResult> Repeat(int reps, long ticks = -1) {
    SimDaq daq(rig);
    ControlLoop loop(setup, trajectory);
    std::vector<SimRunResult> out;
    for (int r = 0; r < reps; ++r) {
      out.push_back(RunOnSim(daq, loop, experiment::StartArmAngles(exercise, rig.arm, trajectory),
                             ticks > 0 ? ticks : trajectory.size()));
    }
    return out;
  }
};

// Ticks where two runs differ in any logged column, bit for bit (NaN == NaN by bits).
long DifferingTicks(const std::vector<session::TickRecord>& a,
                    const std::vector<session::TickRecord>& b) {
  if (a.size() != b.size()) return -1;
  long n = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    for (const session::Column& c : session::Columns(true)) {
      if (std::bit_cast<std::uint64_t>(session::ColumnValue(a[k], c)) !=
          std::bit_cast<std::uint64_t>(session::ColumnValue(b[k], c))) {
        ++n;
        break;
      }
    }
  }
  return n;
}

// The desired joint motion built beforehand (once for the runs of an exercise that differ in
// the coordinator and the controller tuning, rig::CapturePlan) gives the loop that builds
// its own: a table made from a setup with another coordinator, ε and feedforward gain runs
// the same ticks bit for bit; a table of another trajectory is an internal error.
TEST(ControlLoop, APrebuiltDesiredMotionTableRunsAsTheLoopsOwnAndAMismatchIsRefused) {
  ExerciseRun run("elbow_flexion");
  ASSERT_GT(run.trajectory.stored(), 0);
  experiment::ControlSetup other = run.setup;
  other.coordinator = coord::CoordinatorType::kCrisp;
  other.coordinator_params.epsilon = 9e-3;
  other.controller[0].imc.lambda *= 2;
  const std::shared_ptr<const ControlLoop::DesiredMotion> table =
      ControlLoop::MakeDesiredMotion(other, run.trajectory);
  ASSERT_EQ(table->joint[0].size(), static_cast<std::size_t>(run.trajectory.stored() + 1));
  const Eigen::Vector2d start =
      experiment::StartArmAngles(run.exercise, run.rig.arm, run.trajectory);
  constexpr long kTicks = 3000;  // through the first motion
  SimDaq own_daq(run.rig), shared_daq(run.rig);
  ControlLoop own(run.setup, run.trajectory);
  ControlLoop shared(run.setup, run.trajectory, table);
  const SimRunResult a = RunOnSim(own_daq, own, start, kTicks);
  const SimRunResult b = RunOnSim(shared_daq, shared, start, kTicks);
  ASSERT_EQ(a.records.size(), static_cast<std::size_t>(kTicks));
  EXPECT_EQ(DifferingTicks(a.records, b.records), 0);
  // Non-trivial: the robots moved along the table's motion.
  EXPECT_GT(std::abs(a.records.back().robot[0].qref[0] - a.records.front().robot[0].qref[0]),
            0.02);  // rad

  experiment::Exercise shorter = run.exercise;
  shorter.duration = 2.0;
  const control::Trajectory short_trajectory =
      experiment::MakeTrajectory(shorter, run.rig.arm, 1.0 / run.rig.control_period);
  ASSERT_NE(short_trajectory.stored(), run.trajectory.stored());
  try {
    ControlLoop mismatched(run.setup, run.trajectory,
                           ControlLoop::MakeDesiredMotion(run.setup, short_trajectory));
    ADD_FAILURE() << "a table of another trajectory was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kSoftware) << e.what();
  }
}

TEST(ClosedLoop, TrackingAfterLearningIsWithinOneMillimetreRms) {
  for (const std::string& name : experiment::BuiltinExerciseNames()) {
    ExerciseRun run(name, /*with_load_events=*/false);
    run.setup.coordinator = coord::CoordinatorType::kNone;
    const std::vector<SimRunResult> reps = run.Repeat(2);
    const long n = run.trajectory.size();
    const ErrorStats s = Stats(reps[1].records, 0, n, 1e-3);
    for (int i = 0; i < 2; ++i) {
      for (int a = 0; a < 2; ++a) {
        EXPECT_LE(s.rms[i][a], 1e-3) << name << " robot " << i + 1 << " axis " << a;
      }
    }
    EXPECT_EQ(reps[1].command_unreachable_ticks, 0) << name;
    std::printf("[tracking] %-15s rms mm: r1 x %.3f y %.3f | r2 x %.3f y %.3f\n", name.c_str(),
                s.rms[0][0] * 1e3, s.rms[0][1] * 1e3, s.rms[1][0] * 1e3, s.rms[1][1] * 1e3);
  }
}

TEST(ClosedLoop, FeedbackErrorLearningLowersTheErrorOverRepetitions) {
  // With the Cartesian loop on, the IMC removes most of what the networks have not learned
  // yet, so learning is measured where it is the only thing that improves: joint control
  // alone, on the exercise where both robots move.
  ExerciseRun run("combined_reach", /*with_load_events=*/false);
  run.setup.coordinator = coord::CoordinatorType::kNone;
  for (auto& c : run.setup.controller) c.cartesian_loop = false;
  const std::vector<SimRunResult> reps = run.Repeat(3);
  const long n = run.trajectory.size();
  const ErrorStats first = Stats(reps[0].records, 0, n, 1e-3);
  const ErrorStats third = Stats(reps[2].records, 0, n, 1e-3);
  for (int i = 0; i < 2; ++i) {
    for (int a = 0; a < 2; ++a) {
      EXPECT_LE(third.rms[i][a], 0.7 * first.rms[i][a]) << "robot " << i + 1 << " axis " << a;
      std::printf("[learning] robot %d axis %c: rep 1 %.3f mm -> rep 3 %.3f mm (%.0f%% lower)\n",
                  i + 1, "xy"[a], first.rms[i][a] * 1e3, third.rms[i][a] * 1e3,
                  100.0 * (1.0 - third.rms[i][a] / first.rms[i][a]));
    }
  }
}

TEST(ClosedLoop, ImcRemovesAConstantForceOffsetThatJointControlAloneLeaves) {
  // The taught motion holds still at the rest posture; at t = 1 s a constant 1.5 N·m torque
  // appears at the arm's elbow, i.e. a constant force (~10 N) on robot 1's forearm cuff.
  auto offset_after_step = [](bool cartesian_loop) {
    experiment::Exercise hold;
    hold.name = "hold";
    hold.waypoints = {{model::DefaultRigParams().arm.joint_rest, 0.0, 0.0},
                      {model::DefaultRigParams().arm.joint_rest, 1.0, 2.0}};
    hold.load_events = {{1.0, model::ArmJoint::kElbow, model::LoadEventKind::kTorque, 1.5}};
    const model::RigParams rig = experiment::RigForExercise(model::DefaultRigParams(), hold);
    const control::Trajectory traj = experiment::MakeTrajectory(hold, rig.arm, 1000.0);
    experiment::ControlSetup setup = experiment::DefaultControlSetup(rig);
    setup.coordinator = coord::CoordinatorType::kNone;
    for (auto& c : setup.controller) {
      c.cartesian_loop = cartesian_loop;
      for (auto& j : c.joints) j.learning.enabled = false;  // isolate the Cartesian loop
    }
    SimDaq daq(rig);
    ControlLoop loop(setup, traj);
    const SimRunResult res =
        RunOnSim(daq, loop, experiment::StartArmAngles(hold, rig.arm, traj), traj.size());
    // Steady state 0.9–1.0 s after the step, averaged over 100 ticks so the ½-count sensor
    // noise (~0.05 mm per sample) does not decide the comparison.
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (long k = 1900; k < 2000; ++k) {
      const auto& r = res.records[static_cast<std::size_t>(k)].robot[0];
      mean += Eigen::Vector2d(r.x[0] - r.xd[0], r.x[1] - r.xd[1]) / 100.0;
    }
    return mean.norm();
  };
  const double with_imc = offset_after_step(true);
  const double joint_only = offset_after_step(false);
  std::printf(
      "[imc] steady-state offset 1 s after a 10 N step: IMC %.4f mm, joint control alone %.4f mm\n",
      with_imc * 1e3, joint_only * 1e3);
  EXPECT_LT(with_imc, 0.1e-3);
  EXPECT_GT(joint_only, 0.3e-3)
      << "a PD joint loop must leave a visible offset under a constant load";
}

// The paper's claim (§5), on each exercise with its sudden load change, for none / crisp /
// fuzzy: the table is printed in Markdown (it is the README's table).
TEST(PaperClaim, CoordinationCutsTheConnectionErrorAtTheLoadChange) {
  std::printf(
      "\n| exercise | coordinator | max abs(e_A) mm | time abs(e_A) > ε ms | engaged ms | "
      "RMS e1 x/y mm | RMS e2 x/y mm | peak e1 x/y mm | peak e2 x/y mm |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& name : experiment::BuiltinExerciseNames()) {
    ErrorStats none{};
    for (auto type : {coord::CoordinatorType::kNone, coord::CoordinatorType::kCrisp,
                      coord::CoordinatorType::kFuzzy}) {
      ExerciseRun run(name);
      run.setup.coordinator = type;
      const SimRunResult res = run.Repeat(1)[0];
      // The window around the load change at t = 10 s: 0.5 s before to 1.5 s after.
      const ErrorStats s = Stats(res.records, 9500, 11500, 1e-3);
      std::printf(
          "| %s | %s | %.2f | %.0f | %.0f | %.3f / %.3f | %.3f / %.3f | %.2f / %.2f | %.2f / %.2f "
          "|\n",
          name.c_str(), std::string(coord::CoordinatorTypeName(type)).c_str(), s.max_ea * 1e3,
          s.time_outside * 1e3, s.engaged_time * 1e3, s.rms[0][0] * 1e3, s.rms[0][1] * 1e3,
          s.rms[1][0] * 1e3, s.rms[1][1] * 1e3, s.peak[0][0] * 1e3, s.peak[0][1] * 1e3,
          s.peak[1][0] * 1e3, s.peak[1][1] * 1e3);
      if (type == coord::CoordinatorType::kNone) {
        none = s;
        EXPECT_EQ(s.engaged_time, 0.0);
        continue;
      }
      if (none.max_ea > kEpsilon) {
        // Expected from the paper: coordination cuts max |e_A| and the time outside ±ε.
        EXPECT_LT(s.max_ea, none.max_ea) << name << " " << coord::CoordinatorTypeName(type);
        EXPECT_LT(s.time_outside, none.time_outside)
            << name << " " << coord::CoordinatorTypeName(type);
        EXPECT_GT(s.engaged_time, 0.0);
      }
    }
  }
}

TEST(ClosedLoop, StaysStableAcrossEpsilonAndPlantMismatch) {
  auto check = [](const SimRunResult& res, const std::string& what) {
    double worst = 0;
    bool finite = true;
    for (const session::TickRecord& r : res.records) {
      for (int i = 0; i < 2; ++i) {
        for (int a = 0; a < 2; ++a) {
          const double e = r.robot[i].x[a] - r.robot[i].xd[a];
          finite &= std::isfinite(e) && std::isfinite(r.robot[i].u[a]);
          worst = std::max(worst, std::abs(e));
        }
      }
    }
    EXPECT_TRUE(finite) << what;
    // "No runaway": the worst tracking error stays within a few ε even at the load change.
    EXPECT_LT(worst, 15e-3) << what;
    return worst;
  };
  for (double eps_mm : {0.5, 1.0, 3.0, 10.0}) {
    for (auto type : {coord::CoordinatorType::kCrisp, coord::CoordinatorType::kFuzzy}) {
      ExerciseRun run("elbow_flexion");
      run.setup.coordinator = type;
      run.setup.coordinator_params.epsilon = eps_mm * 1e-3;
      const double worst =
          check(run.Repeat(1, 13000)[0], "epsilon " + std::to_string(eps_mm) + " mm");
      std::printf("[robust] eps %.1f mm %s: worst |e_i| %.2f mm\n", eps_mm,
                  std::string(coord::CoordinatorTypeName(type)).c_str(), worst * 1e3);
    }
  }
  // The simulated plant 30% off what the controllers were tuned for, both ways, in inertia,
  // friction and drive gain at once.
  for (double scale : {0.7, 1.3}) {
    ExerciseRun run("combined_reach");
    for (auto& robot : run.rig.robot) {
      for (auto& link : robot.link) {
        link.mass *= scale;
        link.inertia *= scale;
      }
      for (double& jm : robot.rotor_inertia) jm *= scale;
      for (auto& f : robot.friction) {
        f.viscous *= scale;
        f.coulomb *= scale;
        f.stribeck_peak *= scale;
      }
      for (auto& d : robot.drive) d.torque_constant /= scale;
    }
    const double worst = check(run.Repeat(1, 13000)[0], "plant scale " + std::to_string(scale));
    std::printf("[robust] plant x%.1f: worst |e_i| %.2f mm\n", scale, worst * 1e3);
  }
}

}  // namespace
}  // namespace fhc::rig
