// Bit-for-bit regression of the closed loop: the faster tick (vectorised learning, shared
// trigonometry, the plant's per-substep work) must compute the same IEEE results as the
// straightforward code it replaced. The constants below are fingerprints (FNV-1a over the
// bits of every double of every record) of the records that code produced; a change of one
// ulp anywhere in a 2 s closed loop changes them. A deliberate change of the arithmetic must
// re-baseline them and say so. Re-baselined twice (the loop speed-ups), each time measured
// with bench/tick_count records + diff (elbow_flexion, the previous build against the new):
// 1. the network's memberships with one exp per input, normalised per input, and one
//    reciprocal of det M per 2×2 solve: the 2 s loop's voltages moved ≤ 1.0e-15 V and
//    nothing else; over 20 s voltages ≤ 4.4e-15 V, true joint angles ≤ 1.3e-15 rad, arm
//    angles ≤ 2.9e-15 rad; measured angles, cuff positions and e_A not at all;
// 2. inverse kinematics with one atan2 (of the difference angle), sin q2 = √((1−c)(1+c)) and
//    SinCos for the base angle: 2 s: voltages ≤ 1.0e-13 V, true joint angles ≤ 1.3e-15 rad,
//    arm angles ≤ 2.4e-15 rad; 20 s: 1.1e-13 V, 5.5e-15 rad, 5.8e-15 rad; measured angles,
//    cuff positions and e_A not at all. Against main at 4634293 both together: 20 s voltages
//    ≤ 1.1e-13 V, true joint angles ≤ 5.9e-15 rad, arm angles ≤ 5.8e-15 rad.
// The edge-case constant was each time produced with the first stage's reuse disabled (the
// same value as with it). (They hold for this toolchain and flags: x86-64 SSE2, no FMA
// contraction; another compiler may round differently.)
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>

#include "fhc/model/rig.h"
#include "fhc/rig/sim_run.h"

namespace fhc::rig {
namespace {

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void Add(double v) {
    const auto bits = std::bit_cast<std::uint64_t>(v);
    for (int b = 0; b < 8; ++b) {
      h ^= (bits >> (8 * b)) & 0xffu;
      h *= 1099511628211ull;
    }
  }
};

std::uint64_t RecordsFingerprint(const std::vector<session::TickRecord>& records) {
  Fnv f;
  for (const session::TickRecord& r : records) {
    for (const session::RobotRecord& rr : r.robot) {
      for (int j = 0; j < 2; ++j) {
        f.Add(rr.q[j]);
        f.Add(rr.qref[j]);
        f.Add(rr.u[j]);
        f.Add(rr.x[j]);
        f.Add(rr.xref[j]);
        f.Add(static_cast<double>(rr.counts[j]));
      }
    }
    for (int a = 0; a < 2; ++a) {
      f.Add(r.coord.e_a[a]);
      f.Add(r.coord.r1[a]);
      f.Add(r.coord.r2[a]);
      f.Add(r.coord.engaged[a]);
    }
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) {
        f.Add(r.truth.q[i][j]);
        f.Add(r.truth.tau[i][j]);
      }
    }
    f.Add(r.truth.arm_q[0]);
    f.Add(r.truth.arm_q[1]);
  }
  return f.h;
}

std::uint64_t ClosedLoopFingerprint(const char* exercise_name, double seconds) {
  const experiment::Exercise exercise = experiment::BuiltinExercise(exercise_name);
  const model::RigParams rig = experiment::RigForExercise(model::DefaultRigParams(), exercise);
  const control::Trajectory trajectory = experiment::MakeTrajectory(exercise, rig.arm, 1000.0);
  const experiment::ControlSetup setup = experiment::DefaultControlSetup(rig);
  SimDaq daq(rig);
  ControlLoop loop(setup, trajectory);
  const SimRunResult result =
      RunOnSim(daq, loop, experiment::StartArmAngles(exercise, rig.arm, trajectory),
               static_cast<long>(seconds * 1000.0));
  return RecordsFingerprint(result.records);
}

// The plant alone under a fixed command pattern (every state of the rig, all periods).
std::uint64_t PlantFingerprint(long periods) {
  model::RigPlant plant(model::DefaultRigParams());
  Fnv f;
  for (long k = 0; k < periods; ++k) {
    const double s = std::sin(2e-3 * static_cast<double>(k % 3142));
    plant.Step({model::Vector2(1.5 * s, -1.0 * s), model::Vector2(-0.8 * s, 1.2 * s)});
    const model::RigTruth& t = plant.truth();
    for (int r = 0; r < 2; ++r) {
      for (int j = 0; j < 2; ++j) {
        f.Add(t.q[r](j));
        f.Add(t.qd[r](j));
        f.Add(t.current[r](j));
        f.Add(t.position[r](j));
        f.Add(t.cuff_force[r](j));
        f.Add(t.load_torque[r](j));
      }
    }
    f.Add(t.arm_q(0));
    f.Add(t.arm_q(1));
    f.Add(t.arm_qd(0));
    f.Add(t.arm_qd(1));
    f.Add(t.arm_joint_torque(0));
    f.Add(t.arm_joint_torque(1));
  }
  return f.h;
}

// The plant's less common paths: load events inside substeps (split substeps), one drive
// with L = 0 (algebraic current) on robot 2, and the drives opened and closed again. The
// first ETDRK4 stage of a period reuses the truth update's evaluation only where that is
// exact; this pins that every path computes the same bits as evaluating it afresh (the
// constant was produced with the reuse disabled).
// Two plants: the default drives (the reuse applies, also across the events and while the
// drives are open) and one with robot 2's joint-1 drive at L = 0 (it must not apply).
void AddPlantEdgeCases(bool algebraic_current, Fnv& f) {
  model::RigParams params = model::DefaultRigParams();
  if (algebraic_current) params.robot[1].drive[0].inductance = 0.0;
  params.load_events = {{0.10025, model::ArmJoint::kElbow, model::LoadEventKind::kStiffness, 4.0},
                        {0.20061, model::ArmJoint::kShoulder, model::LoadEventKind::kTorque, 0.5},
                        {0.20062, model::ArmJoint::kElbow, model::LoadEventKind::kTorque, -0.3},
                        {0.3, model::ArmJoint::kElbow, model::LoadEventKind::kStiffness, 1.0}};
  model::RigPlant plant(params);
  for (long k = 0; k < 500; ++k) {
    if (k == 150) plant.SetDrivesEnabled(false);
    if (k == 170) plant.SetDrivesEnabled(true);
    const double s = std::sin(2e-2 * static_cast<double>(k));
    plant.Step({model::Vector2(1.5 * s, -1.0 * s), model::Vector2(-0.8 * s, 1.2 * s)});
    const model::RigTruth& t = plant.truth();
    for (int r = 0; r < 2; ++r) {
      for (int j = 0; j < 2; ++j) {
        f.Add(t.q[r](j));
        f.Add(t.qd[r](j));
        f.Add(t.current[r](j));
        f.Add(t.load_torque[r](j));
      }
    }
    f.Add(t.arm_q(0));
    f.Add(t.arm_q(1));
  }
}

std::uint64_t PlantEdgeCaseFingerprint() {
  Fnv f;
  AddPlantEdgeCases(false, f);
  AddPlantEdgeCases(true, f);
  return f.h;
}

TEST(ClosedLoopFingerprint, PlantEventsAlgebraicCurrentAndOpenDrivesAreBitIdentical) {
  EXPECT_EQ(PlantEdgeCaseFingerprint(), 9702855598534497952ull);
}

TEST(ClosedLoopFingerprint, ElbowFlexionTwoSecondsIsBitIdentical) {
  EXPECT_EQ(ClosedLoopFingerprint("elbow_flexion", 2.0), 14644572668554922995ull);
}

TEST(ClosedLoopFingerprint, PlantFiveThousandPeriodsIsBitIdentical) {
  EXPECT_EQ(PlantFingerprint(5000), 16230431782250435521ull);
}

}  // namespace
}  // namespace fhc::rig
