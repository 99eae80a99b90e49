// The rig plant: energy, determinism, event timing, real-time safety, reachability of the
// default exercises, detached mode, validation.
#include "fhc/model/rig.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "alloc_counter.h"
#include "fhc/core/status.h"

namespace fhc::model {
namespace {

// A rig with no dissipation: friction, tissue and joint dampers off, amplifiers open
// (no current can flow, so no resistive loss), no inputs.
RigParams Lossless() {
  RigParams p = DefaultRigParams();
  for (auto& robot : p.robot) {
    for (auto& f : robot.friction) f.viscous = f.coulomb = f.stribeck_peak = 0.0;
  }
  p.arm.tissue_damping = {0.0, 0.0};
  p.arm.joint_damping.setZero();
  return p;
}

// Start from the rest posture with everything moving, so springs, arm and both robots
// exchange energy (≈ 0.08 J).
void Kick(RigPlant& plant) {
  RigState s = plant.State();
  s.arm_qd = Vector2(1.0, -1.5);
  s.robot[0].qd = Vector2(0.6, -0.9);
  s.robot[1].qd = Vector2(-0.4, 0.7);
  plant.SetState(s);
}

// Field by field (RigState has padding after `time`, which memcmp would compare).
bool BitIdentical(const RigState& a, const RigState& b) {
  auto same = [](const Vector2& u, const Vector2& v) {
    return std::memcmp(u.data(), v.data(), sizeof(double) * 2) == 0;
  };
  bool ok = std::memcmp(&a.time, &b.time, sizeof(double)) == 0 && same(a.arm_q, b.arm_q) &&
            same(a.arm_qd, b.arm_qd);
  for (int r = 0; r < 2; ++r) {
    ok = ok && same(a.robot[r].q, b.robot[r].q) && same(a.robot[r].qd, b.robot[r].qd) &&
         same(a.robot[r].current, b.robot[r].current);
  }
  return ok;
}

TEST(RigPlant, ResetPutsRobotsOnRelaxedCuffs) {
  RigPlant plant(DefaultRigParams());
  const RigTruth& t = plant.truth();
  const auto cuffs = CuffPositions(plant.params().arm, plant.params().arm.joint_rest);
  for (int r = 0; r < 2; ++r) {
    // FK(IK(c)) = c to 1e-15 m, i.e. < 1e-11 N through the 2000 N/m tissue springs.
    EXPECT_LT((t.position[r] - cuffs[r]).norm(), 1e-15);
    EXPECT_LT(t.cuff_force[r].norm(), 1e-11);
    EXPECT_EQ(t.qd[r].norm(), 0.0);
  }
  EXPECT_EQ(t.arm_q, plant.params().arm.joint_rest);
  EXPECT_LT(t.arm_joint_torque.norm(), 1e-11);
  EXPECT_EQ(t.time, 0.0);
}

TEST(RigPlant, EnergyIsConservedWithoutFrictionInputsOrDamping) {
  // RK4's energy error for the fastest conservative mode (cuff spring against the robot's
  // reflected inertia, ω ≈ 100 rad/s, h = 0.25 ms, ωh ≈ 0.025) is ~ (ωh)⁵/120 per period
  // relative; measured drift is 8e-9 of E0 over 10⁴ periods (the stiff electrical pole is
  // out of play with the amplifiers open). 1e-7 relative bounds it with margin while a
  // missing Coriolis term or an inconsistent force (≥ 1e-2 effects) fails it.
  RigPlant plant(Lossless());
  plant.SetDrivesEnabled(false);
  Kick(plant);
  const double e0 = plant.Energy();
  ASSERT_GT(e0, 0.05);
  double worst = 0.0;
  for (int k = 0; k < 10000; ++k) {
    plant.Step({Vector2(3.0, -2.0), Vector2(1.0, 5.0)});  // ignored: amplifiers are open
    worst = std::max(worst, std::abs(plant.Energy() - e0));
  }
  EXPECT_EQ(plant.truth().current[0].norm() + plant.truth().current[1].norm(), 0.0);
  EXPECT_LT(worst / e0, 1e-7) << "E0 = " << e0 << " J, worst drift " << worst << " J";
  // The motion really exchanged energy: the arm is no longer at rest.
  EXPECT_GT((plant.truth().arm_q - plant.params().arm.joint_rest).norm(), 1e-3);
}

TEST(RigPlant, EnergyNeverIncreasesWithFrictionAndDamping) {
  // Default rig: friction, dampers, gear losses, amplifiers at 0 V (motors shorted through
  // R: dynamic braking, with ½·L·i² counted). The conservative test bounds the integration
  // error at ~1e-12·E0 per period (8e-9 over 10⁴ periods), which is the tolerance; the
  // measured energy falls every period (by ≥ 4.7e-8·E0).
  RigPlant plant(DefaultRigParams());
  Kick(plant);
  const double e0 = plant.Energy();
  double previous = e0;
  for (int k = 0; k < 3000; ++k) {
    plant.Step({Vector2::Zero(), Vector2::Zero()});
    const double e = plant.Energy();
    ASSERT_LE(e, previous + 1e-12 * e0) << "tick " << k;
    previous = e;
  }
  EXPECT_LT(previous, 0.01 * e0);  // and it does dissipate
}

TEST(RigPlant, SameSeedIsBitIdenticalOtherSeedChangesTheNoise) {
  auto run = [](std::uint64_t seed, std::vector<std::int32_t>& counts, RigState& end) {
    RigParams p = DefaultRigParams();
    p.seed = seed;
    p.load_events = {{0.35, ArmJoint::kElbow, LoadEventKind::kStiffness, 1.8}};
    RigPlant plant(p);
    for (int k = 0; k < 1000; ++k) {
      const RigCounts c = plant.ReadCounts();
      for (const auto& robot : c) counts.insert(counts.end(), robot.begin(), robot.end());
      const double s = std::sin(0.01 * k);
      plant.Step({Vector2(0.8 * s, -0.5 * s), Vector2(0.3 * s, 0.6 * s)});
    }
    end = plant.State();
  };
  std::vector<std::int32_t> a, b, c;
  RigState ea, eb, ec;
  run(123, a, ea);
  run(123, b, eb);
  run(124, c, ec);
  EXPECT_EQ(a, b);
  EXPECT_TRUE(BitIdentical(ea, eb));
  EXPECT_NE(a, c);
  // Noise does not feed back into the open-loop plant, so the truth is the same.
  EXPECT_TRUE(BitIdentical(ea, ec));
  // The noise has the configured size: ½ count rms plus rounding (1/12 count²) gives a
  // count-difference variance between seeds of 2·(0.25 + 1/12) ≈ 0.67; 4000 samples give
  // ±5 % sampling error, so [0.55, 0.8] passes and a missing or doubled noise fails.
  double var = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) var += std::pow(a[k] - c[k], 2);
  var /= static_cast<double>(a.size());
  EXPECT_GT(var, 0.55);
  EXPECT_LT(var, 0.8);
}

TEST(RigPlant, LoadEventActsFromExactlyItsTimeInsideAPeriod) {
  // Arm and robots at rest; from t_e = 50.3 ms a 0.5 N·m torque acts at the shoulder. At
  // the end of the period (51 ms, δ = 0.7 ms later) the arm has turned by ½·M_a⁻¹·τ·δ²,
  // up to the tissue springs' reaction, relative O((ωδ)²/12) ≈ 1e-4 (dampers are switched
  // off: their reaction would be first order in δ). An event applied at the period start
  // (δ = 1 ms) would give twice that, one applied at its end nothing.
  RigParams p = DefaultRigParams();
  p.arm.tissue_damping = {0.0, 0.0};
  p.arm.joint_damping.setZero();
  const double t_event = 0.0503;
  p.load_events = {{t_event, ArmJoint::kShoulder, LoadEventKind::kTorque, 0.5}};
  RigPlant plant(p);
  for (int k = 0; k < 50; ++k) plant.Step({Vector2::Zero(), Vector2::Zero()});
  EXPECT_EQ(plant.truth().load.added_torque(0), 0.0);
  EXPECT_LT((plant.truth().arm_q - p.arm.joint_rest).norm(), 1e-12);
  plant.Step({Vector2::Zero(), Vector2::Zero()});
  EXPECT_EQ(plant.truth().load.added_torque(0), 0.5);
  const Matrix2 m = MassMatrix(ArmInertia(p.arm), p.arm.joint_rest);
  const double delta = plant.time() - t_event;
  const Vector2 expected = 0.5 * m.inverse() * Vector2(0.5, 0.0) * delta * delta;
  const Vector2 moved = plant.truth().arm_q - p.arm.joint_rest;
  EXPECT_NEAR(moved(0), expected(0), 2e-3 * std::abs(expected(0)));
  EXPECT_NEAR(moved(1), expected(1), 2e-3 * std::abs(expected(1)));
  // The truth's arm joint torque includes the added torque from then on.
  EXPECT_NEAR(plant.truth().arm_joint_torque(0), 0.5, 0.01);
}

TEST(RigPlant, StepAndReadCountsDoNotAllocate) {
  RigParams p = DefaultRigParams();
  p.load_events = {{0.2, ArmJoint::kElbow, LoadEventKind::kStiffness, 2.0}};
  RigPlant plant(p);
  const std::size_t before = testing::AllocationCount();
  std::int64_t sum = 0;
  for (int k = 0; k < 500; ++k) {
    const RigCounts c = plant.ReadCounts();
    sum += c[0][0];
    plant.Step({Vector2(1.0, -1.0), Vector2(0.5, 0.5)});
  }
  EXPECT_EQ(testing::AllocationCount(), before);
  EXPECT_GT(sum, 0);
  // The counter itself works.
  auto* probe = new double(1.0);
  EXPECT_EQ(testing::AllocationCount(), before + 1);
  delete probe;
}

TEST(RigPlant, DefaultRigReachesTheExercisesWithMarginAndTorque) {
  // The default exercises move the arm joints ±40° around the rest posture at up to
  // 1.3 rad/s (minimum-jerk peak for 80° in 2 s is 1.875·1.4/2). Over that box both
  // robots must reach their cuffs with ≥ 10° to the stops and |q2| in [20°, 160°] (away
  // from singularities), and hold the torsion springs doubled by load events with
  // the minimum-norm pair of cuff forces inside the motors' continuous rating (RE 25:
  // ≈ 1.0 A) and the 24 V supply.
  const RigParams p = DefaultRigParams();
  const double span = DegToRad(40.0);
  const double continuous_current = 1.0;
  double worst_margin = 1e9, worst_current = 0.0, worst_volts = 0.0;
  for (double ds = -span; ds <= span + 1e-9; ds += span / 8) {
    for (double de = -span; de <= span + 1e-9; de += span / 8) {
      const Vector2 theta = p.arm.joint_rest + Vector2(ds, de);
      const auto cuffs = CuffPositions(p.arm, theta);
      const auto jc = CuffJacobians(p.arm, ComputeArmTrig(theta));
      // Arm statics: Σ J_ciᵀ·f_i = κ∘Δθ; minimum-norm f = Aᵀ(AAᵀ)⁻¹τ.
      const Vector2 tau = 2.0 * p.arm.joint_stiffness.cwiseProduct(Vector2(ds, de)).cwiseAbs();
      Eigen::Matrix<double, 2, 4> a;
      a << jc[0].transpose(), jc[1].transpose();
      const Eigen::Vector4d f = a.transpose() * (a * a.transpose()).inverse() * tau;
      for (int r = 0; r < 2; ++r) {
        const RobotParams& robot = p.robot[r];
        const IkResult ik = InverseKinematics(robot.geometry, cuffs[r], robot.elbow);
        ASSERT_TRUE(ik.ok()) << "robot " << r + 1 << " at θ = " << theta.transpose();
        const Vector2 lo = ik.q - robot.geometry.q_min, hi = robot.geometry.q_max - ik.q;
        worst_margin = std::min({worst_margin, lo.minCoeff(), hi.minCoeff()});
        EXPECT_GE(std::abs(ik.q(1)), DegToRad(20.0));
        EXPECT_LE(std::abs(ik.q(1)), DegToRad(160.0));
        const Matrix2 jr = Jacobian(robot.geometry, ik.q);
        const Vector2 joint_torque = jr.transpose() * f.segment<2>(2 * r);
        for (const Vector2& rate : {Vector2(1.3, 1.3), Vector2(1.3, -1.3)}) {
          const Vector2 qd = jr.inverse() * jc[r] * rate;
          for (int j = 0; j < 2; ++j) {
            const Drive& d = robot.drive[j];
            const double torque = std::abs(joint_torque(j)) + robot.friction[j].coulomb +
                                  robot.friction[j].viscous * std::abs(qd(j));
            const double current = torque / (d.efficiency * d.gear_ratio * d.torque_constant);
            const double volts =
                d.resistance * current + d.torque_constant * d.gear_ratio * std::abs(qd(j));
            worst_current = std::max(worst_current, current);
            worst_volts = std::max(worst_volts, volts);
          }
        }
      }
    }
  }
  EXPECT_GE(worst_margin, DegToRad(10.0));
  EXPECT_LE(worst_current, continuous_current);
  EXPECT_LE(worst_volts, p.robot[0].drive[0].voltage_limit);
  RecordProperty("worst_joint_margin_deg", std::to_string(RadToDeg(worst_margin)));
  RecordProperty("worst_current_A", std::to_string(worst_current));
  RecordProperty("worst_volts_V", std::to_string(worst_volts));
}

TEST(RigPlant, DetachedArmLeavesTheRobotsFree) {
  RigParams p = DefaultRigParams();
  p.arm_attached = false;
  RigPlant plant(p);
  for (int k = 0; k < 200; ++k) plant.Step({Vector2(2.0, 0.0), Vector2(0.0, -2.0)});
  const RigTruth& t = plant.truth();
  EXPECT_EQ(t.cuff_force[0].norm() + t.cuff_force[1].norm(), 0.0);
  EXPECT_EQ(t.load_torque[0].norm() + t.load_torque[1].norm(), 0.0);
  EXPECT_GT(std::abs(t.qd[0](0)), 0.5);  // moved well beyond where a 2000 N/m cuff allows
  EXPECT_GT(std::abs(t.qd[1](1)), 0.5);
}

TEST(RigPlant, LoadTorqueIsJacobianTransposeTimesCuffForce) {
  RigPlant plant(DefaultRigParams());
  for (int k = 0; k < 100; ++k) plant.Step({Vector2(1.5, -1.0), Vector2(-0.5, 1.0)});
  const RigTruth& t = plant.truth();
  for (int r = 0; r < 2; ++r) {
    const Matrix2 j = Jacobian(plant.params().robot[r].geometry, t.q[r]);
    EXPECT_LT((t.load_torque[r] - j.transpose() * t.cuff_force[r]).norm(), 1e-12);
    EXPECT_GT(t.cuff_force[r].norm(), 0.1);  // the commands did strain the arm
  }
}

TEST(RigPlant, ExternalTorqueProfileDoesExactlyItsWork) {
  // Arm detached, lossless, amplifiers open: the only power into the robots is the profile's
  // τ_k·q̇, so over each period the stored energy grows by τ_k·(q(t_k+1) − q(t_k)) (τ held
  // constant). The sum over 3000 periods matches to RK4's error (1e-7 relative), and the
  // truth reports the torque of the period in force.
  RigParams p = Lossless();
  p.arm_attached = false;
  constexpr int kPeriods = 3000;
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < kPeriods; ++k) {
      const double t = 1e-3 * k;
      p.joint_torque_profile[r].push_back(
          Vector2(0.3 * std::sin(5.0 * t + r), -0.2 * std::cos(7.0 * t - r)));
    }
  }
  RigPlant plant(p);
  plant.SetDrivesEnabled(false);
  EXPECT_EQ(plant.truth().load_torque[1], p.joint_torque_profile[1][0]);
  const double e0 = plant.Energy();
  double work = 0.0;
  for (int k = 0; k < kPeriods; ++k) {
    std::array<Vector2, 2> q0 = plant.truth().q;
    plant.Step({Vector2::Zero(), Vector2::Zero()});
    for (int r = 0; r < 2; ++r)
      work += p.joint_torque_profile[r][k].dot(plant.truth().q[r] - q0[r]);
    if (k + 1 < kPeriods) {
      ASSERT_EQ(plant.truth().load_torque[0], p.joint_torque_profile[0][k + 1]) << k;
    }
  }
  ASSERT_GT(std::abs(work), 1e-3) << "the profile must do real work";
  EXPECT_NEAR(plant.Energy() - e0, work, 1e-7 * std::abs(work) + 1e-12);
  // Past its end the last entry holds.
  plant.Step({Vector2::Zero(), Vector2::Zero()});
  EXPECT_EQ(plant.truth().load_torque[0], p.joint_torque_profile[0].back());
  // A non-finite entry is a config error naming the profile.
  p.joint_torque_profile[1][7](0) = std::nan("");
  try {
    RigPlant bad(p);
    FAIL() << "a NaN torque was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("robot2.joint_torque_profile period 7"), std::string::npos)
        << e.what();
  }
}

TEST(RigPlant, ValidationNamesTheParameter) {
  RigParams p = DefaultRigParams();
  p.robot[1].drive[0].inductance = -1e-5;
  try {
    RigPlant plant(p);
    FAIL() << "negative inductance accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("robot2.joint1.inductance"), std::string::npos);
  }
  p = DefaultRigParams();
  p.robot[0].drive[1].efficiency = 1.2;
  EXPECT_THROW(RigPlant{p}, Error);
  p = DefaultRigParams();
  p.robot[0].geometry.base.x = 3.0;  // robot 1 cannot reach its cuff
  EXPECT_THROW(RigPlant{p}, Error);
  p = DefaultRigParams();
  p.model_override[0] = MakeRobotModel(p.robot[0]);
  p.model_override[0]->drive[1].inductance = std::nan("");
  EXPECT_THROW(RigPlant{p}, Error);
}

// Robot 1 of a detached rig driven by a voltage pattern that steps every period (what a
// controller does), for `periods` periods at `substeps` per period.
std::vector<RigTruth> DriveSteps(RigParams p, int substeps, int periods) {
  p.arm_attached = false;
  p.substeps = substeps;
  RigPlant plant(p);
  std::vector<RigTruth> out;
  for (int k = 0; k < periods; ++k) {
    const double u = 1.5 * std::sin(0.05 * k) + ((k % 3 == 0) ? 0.8 : -0.4);
    plant.Step({Vector2(u, -0.7 * u), Vector2::Zero()});
    out.push_back(plant.truth());
  }
  return out;
}

TEST(RigPlant, CurrentTransientsAreIntegratedAccuratelyAtTheDefaultSubsteps) {
  // Against 64 substeps (h·R/L = 0.14, where any RK4 is accurate), the default 4 substeps
  // (h·R/L = 2.27) must give the same currents and angles. Classic RK4 settled each voltage
  // step 3x too slowly there (decay 0.46 instead of 0.10 per substep): its currents were off
  // by 5 % of their range and the angles by 8.3e-4 rad after 0.4 s. ETDRK4 measured 3.8e-5
  // rad (what is left is Simpson's quadrature of each step's transient in the torque).
  const RigParams p = DefaultRigParams();
  const std::vector<RigTruth> coarse = DriveSteps(p, 4, 400);
  const std::vector<RigTruth> fine = DriveSteps(p, 64, 400);
  double worst_i = 0.0, worst_q = 0.0, scale_i = 0.0;
  for (std::size_t k = 0; k < coarse.size(); ++k) {
    worst_i = std::max(worst_i, (coarse[k].current[0] - fine[k].current[0]).cwiseAbs().maxCoeff());
    worst_q = std::max(worst_q, (coarse[k].q[0] - fine[k].q[0]).cwiseAbs().maxCoeff());
    scale_i = std::max(scale_i, fine[k].current[0].cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_i, 1e-3 * scale_i) << "current scale " << scale_i << " A";
  EXPECT_LT(worst_q, 1e-4) << "rad";
}

TEST(RigPlant, StiffInductanceApproachesTheAlgebraicCurrent) {
  // L = 1e-6 H (R/L = 2.2e6 1/s, h·R/L = 545, far past classic RK4's limit of 2.785):
  // stable, and the angles match L = 0 closely. (The stage quadrature sees each voltage
  // step's transient as a lag of up to h/6 = 42 µs instead of L/R = 0.46 µs; measured
  // 2.4e-5 rad at worst over the run, a tenth of an LSB.)
  RigParams stiff = DefaultRigParams(), algebraic = DefaultRigParams();
  for (auto& d : stiff.robot[0].drive) d.inductance = 1e-6;
  for (auto& d : algebraic.robot[0].drive) d.inductance = 0.0;
  const std::vector<RigTruth> a = DriveSteps(stiff, 4, 400);
  const std::vector<RigTruth> b = DriveSteps(algebraic, 4, 400);
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_TRUE(a[k].q[0].allFinite()) << "period " << k;
    worst = std::max(worst, (a[k].q[0] - b[k].q[0]).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-4) << "rad";
  EXPECT_GT(b.back().q[0].cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace fhc::model
