// The capture loop on the simulated rig:
//  - a free-running capture read back from disk equals the in-memory closed-loop run
//    (rig::RunOnSim on the C++ defaults) bit for bit;
//  - every injected fault trips the supervisor within one tick of its condition, with 0 V
//    written in that tick (the sim's held amplifier output) and the cause in session.yaml;
//  - the tick does not allocate;
//  - teach-in records the therapist's motion with the drives off and the taught CSV runs
//    as an exercise.
#include "fhc/rig/capture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "alloc_counter.h"
#include "fhc/rig/sim_run.h"
#include "fhc/session/session.h"

namespace fhc::rig {
namespace {

namespace fs = std::filesystem;

struct SimCapture {
  CaptureResult result;
  session::Session session;
  model::RigCommand final_volts{};  // amplifier outputs the sim held in the last period
};

SimCapture CaptureOnSim(const std::string& name, std::vector<std::string> overrides,
                        const std::string& exercise = "elbow_flexion", bool teach = false,
                        const CaptureHooks& hooks = {}) {
  const experiment::ResolvedConfig resolved =
      experiment::ResolveConfig({{}, {}, exercise, std::move(overrides)});
  SimDaq sim(experiment::SimRigFor(resolved.config));
  const fs::path dir = fs::path(::testing::TempDir()) / ("fhc_capture_" + name);
  SimCapture out;
  out.result = CaptureWith(resolved, sim, &sim, dir, /*force=*/true, teach, hooks);
  out.final_volts = sim.plant().truth().motor_volts;
  out.session = session::ReadSession(dir);
  return out;
}

// The wall-clock loop timings are the only fields a capture and an in-memory run may differ in.
session::TickRecord WithoutTimings(session::TickRecord r) {
  r.loop.latency_us = 0;
  r.loop.busy_us = 0;
  return r;
}

TEST(Capture, FreeRunningSessionEqualsTheInMemoryRunBitForBit) {
  for (const char* coordinator : {"none", "crisp", "fuzzy"}) {
    SCOPED_TRACE(coordinator);
    const SimCapture c = CaptureOnSim(std::string("bits_") + coordinator,
                                      {"exercise.duration=3 s", "loop.pace=free",
                                       std::string("control.coordinator.type=") + coordinator});
    ASSERT_EQ(c.result.status, session::SessionStatus::kComplete);

    // The in-memory run, built from the C++ defaults (not from the files the capture read).
    model::RigParams rig = model::DefaultRigParams();
    experiment::Exercise exercise = experiment::BuiltinExercise("elbow_flexion");
    exercise.duration = 3.0;
    rig.load_events = exercise.load_events;
    const control::Trajectory trajectory = experiment::MakeTrajectory(exercise, rig.arm, 1000.0);
    experiment::ControlSetup setup = experiment::DefaultControlSetup(rig);
    setup.coordinator = *config::ParseEnum<coord::CoordinatorType>(coordinator);
    SimDaq daq(rig);
    ControlLoop loop(setup, trajectory);
    const SimRunResult run =
        RunOnSim(daq, loop, experiment::StartArmAngles(exercise, rig.arm, trajectory),
                 CaptureTicks(3.0, 1000.0));

    ASSERT_EQ(c.session.records.size(), run.records.size());
    EXPECT_FALSE(c.session.unfinished());
    EXPECT_TRUE(c.session.metadata.sim_truth);
    for (std::size_t k = 0; k < run.records.size(); ++k) {
      const session::TickRecord a = WithoutTimings(c.session.records[k]);
      const session::TickRecord b = WithoutTimings(run.records[k]);
      ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "tick " << k << " differs";
    }
    EXPECT_EQ(c.session.records.back().loop.overruns, 0);
  }
}

// ---- Safety trips.

// Checks shared by every trip: status, exit code, cause in session.yaml, 0 V in the trip
// tick (logged and as the sim's held amplifier output), the run ends with that tick.
long ExpectTrip(const SimCapture& c, TripCause cause) {
  EXPECT_EQ(c.result.status, session::SessionStatus::kSafetyStop);
  EXPECT_EQ(c.result.exit_code, ExitCode::kSafetyStop);
  EXPECT_EQ(c.session.metadata.status, session::SessionStatus::kSafetyStop);
  EXPECT_TRUE(c.result.trip.has_value());
  if (!c.result.trip) return -1;
  EXPECT_EQ(c.result.trip->cause, cause) << TripCauseName(c.result.trip->cause);
  bool logged = false;
  for (const session::SessionEvent& e : c.session.metadata.events) {
    if (e.kind == "safety_trip" && e.detail.count("cause") &&
        e.detail.at("cause") == TripCauseName(cause)) {
      logged = true;
    }
  }
  EXPECT_TRUE(logged) << "no safety_trip event with cause " << TripCauseName(cause);
  const std::vector<session::TickRecord>& recs = c.session.records;
  EXPECT_FALSE(recs.empty());
  if (recs.empty()) return -1;
  const session::TickRecord& last = recs.back();
  EXPECT_EQ(last.tick, c.result.trip->tick) << "the trip tick is the last row";
  EXPECT_EQ(last.loop.fault, static_cast<std::int64_t>(cause));
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) {
      EXPECT_EQ(last.robot[r].u[j], 0.0);
      EXPECT_EQ(c.final_volts[r](j), 0.0) << "robot " << r + 1 << " joint " << j + 1;
    }
  }
  // Before the trip the drives were on (so the 0 V above is the supervisor's doing).
  double before = 0;
  if (recs.size() >= 2) {
    for (int r = 0; r < 2; ++r)
      for (int j = 0; j < 2; ++j)
        before = std::max(before, std::abs(recs[recs.size() - 2].robot[r].u[j]));
  }
  EXPECT_GT(before, 0.0);
  for (std::size_t k = 0; k + 1 < recs.size(); ++k) EXPECT_EQ(recs[k].loop.fault, 0) << k;
  return last.tick;
}

constexpr long kFaultTick = 1000;  // faults at t = 1 s at 1 kHz

std::vector<std::string> Free(std::vector<std::string> extra) {
  extra.insert(extra.begin(), {"exercise.duration=3 s", "loop.pace=free"});
  return extra;
}

TEST(SafetyTrip, SensorAtRailTripsInTheSameTick) {
  const SimCapture c = CaptureOnSim(
      "rail", Free({"sim.faults.sensor_rail.time=1", "sim.faults.sensor_rail.robot=2",
                    "sim.faults.sensor_rail.joint=1", "sim.faults.sensor_rail.high=false"}));
  EXPECT_EQ(ExpectTrip(c, TripCause::kAdcRail), kFaultTick);
  EXPECT_EQ(c.session.records.back().robot[1].counts[0], 0);
  EXPECT_EQ(c.result.trip->joint, daq::JointIndex(2, 1));
}

TEST(SafetyTrip, JumpingSensorTripsInTheSameTick) {
  const SimCapture c = CaptureOnSim(
      "jump", Free({"sim.faults.sensor_jump.time=1", "sim.faults.sensor_jump.robot=1",
                    "sim.faults.sensor_jump.joint=2", "sim.faults.sensor_jump.counts=400"}));
  EXPECT_EQ(ExpectTrip(c, TripCause::kSensorJump), kFaultTick);
  EXPECT_EQ(c.result.trip->joint, daq::JointIndex(1, 2));
}

TEST(SafetyTrip, FrozenSensorTripsOnceFrozenLongEnoughWhileDriven) {
  const SimCapture c = CaptureOnSim(
      "stuck", Free({"sim.faults.sensor_stuck.time=1", "sim.faults.sensor_stuck.robot=1",
                     "sim.faults.sensor_stuck.joint=1"}));
  const long trip = ExpectTrip(c, TripCause::kSensorFrozen);
  // The condition, from the log: the counts of robot 1 joint 1 equal their predecessor's in
  // each of the last 200 ticks (frozen_time 0.2 s) and the joint was driven (|u| > 2 V) in
  // the tick before each. Find the first tick where it holds.
  const auto& recs = c.session.records;
  long first = -1;
  long run = 0;
  for (std::size_t k = 1; k < recs.size() && first < 0; ++k) {
    const bool same = recs[k].robot[0].counts[0] == recs[k - 1].robot[0].counts[0];
    const bool driven = std::abs(recs[k - 1].robot[0].u[0]) > 2.0;
    run = same && driven ? run + 1 : 0;
    if (run >= 200) first = static_cast<long>(k);
  }
  EXPECT_EQ(trip, first);
  // Stuck from tick 1000; the controller sees no motion and drives the joint harder within
  // a few tens of ms, so the 200-tick run completes soon after.
  EXPECT_GE(trip, kFaultTick + 200);
  EXPECT_LE(trip, kFaultTick + 400);
}

// Largest joint speed the supervisor's estimate gives at row k of the log (window 10).
double LoggedSpeed(const std::vector<session::TickRecord>& recs, std::size_t k, int r, int j) {
  const std::size_t n = std::min<std::size_t>(k, 10);
  if (n == 0) return 0.0;
  return std::abs(recs[k].robot[r].q[j] - recs[k - n].robot[r].q[j]) /
         (static_cast<double>(n) * 1e-3);
}

TEST(SafetyTrip, PushedJointTripsOnSpeedWithinOneTickOfTheLimit) {
  const SimCapture c = CaptureOnSim(
      "push", Free({"sim.faults.joint_push.time=1", "sim.faults.joint_push.robot=1",
                    "sim.faults.joint_push.joint=1", "sim.faults.joint_push.speed=5"}));
  const long trip = ExpectTrip(c, TripCause::kJointSpeed);
  const auto& recs = c.session.records;
  long first = -1;
  for (std::size_t k = 0; k < recs.size() && first < 0; ++k) {
    for (int r = 0; r < 2; ++r)
      for (int j = 0; j < 2; ++j)
        if (LoggedSpeed(recs, k, r, j) > 3.0 && first < 0) first = static_cast<long>(k);
  }
  EXPECT_EQ(trip, first);
  // 5 rad/s on top of ~0 fills the 10-tick window past 3 rad/s after 6–8 ticks.
  EXPECT_GE(trip, kFaultTick + 5);
  EXPECT_LE(trip, kFaultTick + 10);
}

TEST(SafetyTrip, TwistTripsInTheFirstTickAboveTheLimit) {
  const SimCapture c = CaptureOnSim("twist", Free({"sim.faults.twist.time=1"}));
  const long trip = ExpectTrip(c, TripCause::kTwist);
  const auto& recs = c.session.records;
  long first = -1;
  for (std::size_t k = 0; k < recs.size() && first < 0; ++k) {
    if (std::hypot(recs[k].coord.e_a[0], recs[k].coord.e_a[1]) > 0.015)
      first = static_cast<long>(k);
  }
  EXPECT_EQ(trip, first);
  // Robot 1's motors brake at 0 V while robot 2 goes on: at the exercise's cuff speeds
  // (~0.1 m/s) the 15 mm limit is reached after tens to a few hundred ms.
  EXPECT_GE(trip, kFaultTick + 20);
  EXPECT_LE(trip, kFaultTick + 1000);
}

TEST(SafetyTrip, MotorVoltageAboveTheLimitTripsInTheSameTick) {
  const SimCapture c = CaptureOnSim("volts", Free({"safety.max_motor_volts=0.5"}));
  const long trip = ExpectTrip(c, TripCause::kMotorVoltage);
  const auto& recs = c.session.records;
  for (std::size_t k = 0; k + 1 < recs.size(); ++k) {
    for (int r = 0; r < 2; ++r)
      for (int j = 0; j < 2; ++j) ASSERT_LE(std::abs(recs[k].robot[r].u[j]), 0.5) << k;
  }
  EXPECT_GT(std::abs(c.result.trip->value), 0.5);  // the command that was not written
  EXPECT_GT(trip, 0);
}

TEST(SafetyTrip, LeavingTheRangeOfMotionTripsInTheFirstTickOutside) {
  // Robot 1's elbow flexes from 2.06 rad down to ~1.75 rad in this exercise. Stops at
  // [1.75, 2.6] rad put the software limit (0.1 rad inside) at 1.85 rad, which the
  // exercise itself crosses: the load-time trajectory check refuses it before anything runs.
  try {
    CaptureOnSim("range_refused", Free({"sim.robot1.geometry.q_min=[-2.4, 1.75]"}));
    ADD_FAILURE() << "a trajectory outside the range of motion was run";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("outside the software range"), std::string::npos)
        << e.what();
  }
  // The plan's lowest elbow angle is 1.7472–1.7477 rad; the robot overshoots it by about
  // 0.3 mrad near t = 2.44 s. A software limit at 1.7471 rad (stops at 1.6471) lets the
  // plan through the load-time check and trips on the overshoot, in its first tick.
  const SimCapture c = CaptureOnSim("range", Free({"sim.robot1.geometry.q_min=[-2.4, 1.6471]"}));
  const long trip = ExpectTrip(c, TripCause::kJointRange);
  const auto& recs = c.session.records;
  long first = -1;
  for (std::size_t k = 0; k < recs.size() && first < 0; ++k) {
    if (recs[k].robot[0].q[1] < 1.7471) first = static_cast<long>(k);
  }
  EXPECT_EQ(trip, first);
  EXPECT_GT(trip, 0);
  EXPECT_EQ(c.result.trip->joint, daq::JointIndex(1, 2));
}

TEST(SafetyTrip, ImcCommandOutsideTheWorkspaceTripsInTheTickItLeaves) {
  // A 1 m offset on robot 1's IMC command puts it 1 m away from a cuff path that lies well
  // inside the 0.28 + 0.28 m reach: IK fails in that very tick.
  const SimCapture c = CaptureOnSim(
      "command_offset",
      Free({"sim.faults.command_offset.time=1", "sim.faults.command_offset.offset=[1, 0]"}));
  const long trip = ExpectTrip(c, TripCause::kCommandUnreachable);
  EXPECT_EQ(trip, kFaultTick);
  EXPECT_EQ(c.result.trip->robot, 1);
  EXPECT_EQ(c.result.trip->reason, "out of reach");
  EXPECT_GT(c.result.trip->value, c.result.trip->limit);
  // The joint references are the stale ones (what the joint controllers would have chased).
  const auto& recs = c.session.records;
  ASSERT_GE(recs.size(), 2u);
  EXPECT_EQ(recs.back().robot[0].qref, recs[recs.size() - 2].robot[0].qref);
  bool detailed = false;
  for (const session::SessionEvent& e : c.session.metadata.events) {
    if (e.kind == "safety_trip") {
      detailed = e.detail.count("robot") && e.detail.at("robot") == "1" &&
                 e.detail.count("reason") && e.detail.at("reason") == "out of reach" &&
                 e.detail.count("x") && e.detail.count("y");
    }
  }
  EXPECT_TRUE(detailed) << "safety_trip event without robot, point and reason";
  // Robot 2's offset trips the same way; nothing before the fault reports a bad command.
  const SimCapture c2 =
      CaptureOnSim("command_offset2",
                   Free({"sim.faults.command_offset.time=1", "sim.faults.command_offset.robot=2",
                         "sim.faults.command_offset.offset=[0, -2 m]"}));
  EXPECT_EQ(ExpectTrip(c2, TripCause::kCommandUnreachable), kFaultTick);
  EXPECT_EQ(c2.result.trip->robot, 2);
}

TEST(SafetyTrip, OverrunBurstTripsAtTheTenthConsecutiveOverrun) {
  // Realtime: the loop stalls 3 ms per tick from t = 0.5 s, so from the second stalled tick
  // on every tick starts more than a period late. A loaded machine (a parallel test run,
  // a sanitizer build) can stall the real-time loop for 10 periods on its own before the
  // burst; the supervisor must trip then too (the log shows it), but the burst's own trip
  // is checked on a run the machine left alone: up to three attempts.
  long burst_trip = -1;
  for (int attempt = 0; attempt < 3 && burst_trip < 0; ++attempt) {
    const SimCapture c = CaptureOnSim(
        "overrun",
        {"exercise.duration=1.5 s", "loop.pace=realtime", "sim.faults.overrun_burst.time=0.5",
         "sim.faults.overrun_burst.ticks=40", "sim.faults.overrun_burst.stall=3 ms"});
    const long trip = ExpectTrip(c, TripCause::kOverrunBurst);
    const auto& recs = c.session.records;
    // The condition from the log: the cumulative overrun count rose in each of the last 10
    // rows.
    long first = -1;
    for (std::size_t k = 10; k < recs.size() && first < 0; ++k) {
      bool all = true;
      for (std::size_t i = k - 9; i <= k; ++i)
        all = all && recs[i].loop.overruns == recs[i - 1].loop.overruns + 1;
      if (all) first = static_cast<long>(k);
    }
    EXPECT_EQ(trip, first);
    if (trip >= 500) burst_trip = trip;
  }
  EXPECT_GE(burst_trip, 500 + 10) << "every attempt tripped on the machine's own stalls";
  EXPECT_LE(burst_trip, 500 + 12);
}

// ---- The tick does not allocate (house rule; DESIGN §7). Counted on the loop's thread
// between two progress callbacks, i.e. over 1000 ticks of the loop with faults active.
TEST(Capture, TheTickDoesNotAllocate) {
  std::size_t allocations = 0;
  bool counting = false;
  CaptureHooks hooks;
  hooks.progress = [&](long done, long) {
    if (done == 1000) {
      allocations = testing_alloc::StopCounting();
      counting = false;
    } else if (done == 0) {
      testing_alloc::StartCounting();
      counting = true;
    }
  };
  const SimCapture c =
      CaptureOnSim("alloc",
                   Free({"sim.faults.joint_push.time=0.2", "sim.faults.joint_push.speed=0.2",
                         "sim.faults.sensor_jump.time=0.3", "sim.faults.sensor_jump.counts=3"}),
                   "elbow_flexion", false, hooks);
  EXPECT_FALSE(counting);
  EXPECT_EQ(c.result.status, session::SessionStatus::kComplete);
  EXPECT_EQ(allocations, 0u);
}

// ---- Teach-in.
TEST(Teach, RecordsTheTherapistsMotionWithDrivesOffAndTheCsvRunsAsAnExercise) {
  const SimCapture t = CaptureOnSim("teach", {"exercise.duration=4 s", "loop.pace=free"},
                                    "combined_reach", /*teach=*/true);
  ASSERT_EQ(t.result.status, session::SessionStatus::kComplete);
  ASSERT_TRUE(fs::exists(t.result.trajectory_csv));
  for (const session::TickRecord& r : t.session.records) {
    for (int i = 0; i < 2; ++i) ASSERT_EQ(r.robot[i].u[0] + r.robot[i].u[1], 0.0);
  }
  for (int r = 0; r < 2; ++r) EXPECT_EQ(t.final_volts[r].norm(), 0.0);

  // The taught cuffs follow the exercise's cuff path: the robots, drives open, are dragged
  // through the cuff tissue (2 N/mm) by at most ~1 N of rotor inertia and friction, plus
  // 0.1 mm of potentiometer quantisation and the 20 ms knot averaging. 1.5 mm bounds it.
  experiment::Exercise exercise = experiment::BuiltinExercise("combined_reach");
  const model::ArmParams arm = model::DefaultRigParams().arm;
  const control::Trajectory planned = experiment::MakeTrajectory(exercise, arm, 1000.0);
  const control::Trajectory taught = control::Trajectory::LoadCsv(t.result.trajectory_csv, 1000.0);
  ASSERT_GE(taught.size(), 3900);
  double worst = 0;
  for (long k = 0; k < taught.size() - 20; ++k) {
    worst = std::max({worst, (taught.At(k).x1 - planned.At(k).x1).norm(),
                      (taught.At(k).x2 - planned.At(k).x2).norm()});
  }
  EXPECT_LT(worst, 1.5e-3);
  RecordProperty("teach_worst_deviation_mm", std::to_string(worst * 1e3));

  const SimCapture replayed =
      CaptureOnSim("teach_replay", {"loop.pace=free"}, t.result.trajectory_csv.string());
  EXPECT_EQ(replayed.result.status, session::SessionStatus::kComplete);
  EXPECT_GE(replayed.result.samples, 3900);
}

}  // namespace
}  // namespace fhc::rig
