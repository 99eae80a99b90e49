// Arm model: forces are the negative gradient of one potential, vanish at rest, cuff
// kinematics are consistent, and load events switch at exactly their time.
#include "fhc/model/arm.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fhc/core/status.h"
#include "fhc/model/rig.h"

namespace fhc::model {
namespace {

ArmParams Arm() { return DefaultRigParams().arm; }

TEST(Arm, ForcesAreTheNegativeGradientOfThePotential) {
  // Central differences of V with step 1e-7 (m or rad): truncation ~ V'''·h²/6 < 1e-11,
  // round-off ~ 1e-16·V/h ≈ 1e-10 for V ≈ 0.1 J; the forces are ~1–10 N, so 1e-6 is tight.
  const ArmParams arm = Arm();
  ArmLoad load = InitialLoad(arm);
  load.added_torque = Vector2(0.3, -0.2);  // the added torques are part of V too
  const Vector2 theta = arm.joint_rest + Vector2(0.2, -0.3);
  const auto cuffs = CuffPositions(arm, theta);
  const std::array<Vector2, 2> x = {cuffs[0] + Vector2(0.002, -0.001),
                                    cuffs[1] + Vector2(-0.0015, 0.003)};
  const std::array<Vector2, 2> v = {Vector2::Zero(), Vector2::Zero()};
  const ArmWrench<double> w = ArmInteraction(arm, load, theta, Vector2::Zero().eval(), x, v);
  const double h = 1e-7;
  auto potential = [&](const Vector2& th, const Vector2& x1, const Vector2& x2) {
    return ArmPotential(arm, load, th, x1, x2);
  };
  for (int k = 0; k < 2; ++k) {
    const Vector2 e = Vector2::Unit(k) * h;
    const double d_x1 =
        (potential(theta, x[0] + e, x[1]) - potential(theta, x[0] - e, x[1])) / (2 * h);
    const double d_x2 =
        (potential(theta, x[0], x[1] + e) - potential(theta, x[0], x[1] - e)) / (2 * h);
    const double d_th =
        (potential(theta + e, x[0], x[1]) - potential(theta - e, x[0], x[1])) / (2 * h);
    EXPECT_NEAR(w.cuff_force[0](k), -d_x1, 1e-6);
    EXPECT_NEAR(w.cuff_force[1](k), -d_x2, 1e-6);
    EXPECT_NEAR(w.joint_torque(k), -d_th, 1e-6);
  }
  // Sanity of scale: 2.2 mm at 2000 N/m is ≈ 4.5 N, so the comparison is not trivial.
  EXPECT_GT(w.cuff_force[0].norm(), 4.0);
}

TEST(Arm, ForcesVanishAtRest) {
  const ArmParams arm = Arm();
  const auto cuffs = CuffPositions(arm, arm.joint_rest);
  const std::array<Vector2, 2> v = {Vector2::Zero(), Vector2::Zero()};
  const ArmWrench<double> w =
      ArmInteraction(arm, InitialLoad(arm), arm.joint_rest, Vector2::Zero().eval(), cuffs, v);
  EXPECT_EQ(w.cuff_force[0].norm(), 0.0);
  EXPECT_EQ(w.cuff_force[1].norm(), 0.0);
  EXPECT_EQ(w.joint_torque.norm(), 0.0);
}

TEST(Arm, DampersOpposeRelativeCuffVelocity) {
  // Moving the robot with the cuff (ẋ_i = ċ_i) leaves only spring forces; moving it against
  // the cuff gives −d·Δv.
  const ArmParams arm = Arm();
  const Vector2 theta = arm.joint_rest;
  const Vector2 theta_dot(0.4, -0.9);
  const auto cuffs = CuffPositions(arm, theta);
  const auto cuff_v = CuffVelocities(arm, theta, theta_dot);
  const ArmLoad load = InitialLoad(arm);
  const ArmWrench<double> with = ArmInteraction(arm, load, theta, theta_dot, cuffs, cuff_v);
  EXPECT_LT(with.cuff_force[0].norm() + with.cuff_force[1].norm(), 1e-15);
  const std::array<Vector2, 2> dv = {Vector2(0.01, 0.0), Vector2(0.0, -0.02)};
  const std::array<Vector2, 2> v = {cuff_v[0] + dv[0], cuff_v[1] + dv[1]};
  const ArmWrench<double> against = ArmInteraction(arm, load, theta, theta_dot, cuffs, v);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT((against.cuff_force[i] + arm.tissue_damping[i] * dv[i]).norm(), 1e-14);
  }
}

TEST(Arm, CuffVelocitiesAreTheDerivativeOfCuffPositions) {
  // Central differences in time along θ(t) = θ0 + θ̇·t, step 1e-6 s: error < 1e-10 m/s.
  const ArmParams arm = Arm();
  const Vector2 theta(0.8, 1.4), theta_dot(0.5, -1.2);
  const double h = 1e-6;
  const auto plus = CuffPositions(arm, Vector2(theta + h * theta_dot));
  const auto minus = CuffPositions(arm, Vector2(theta - h * theta_dot));
  const auto v = CuffVelocities(arm, theta, theta_dot);
  for (int i = 0; i < 2; ++i) EXPECT_LT(((plus[i] - minus[i]) / (2 * h) - v[i]).norm(), 1e-9);
  // Geometry: the upper-arm cuff sits a2 from the shoulder, the forearm cuff a1 from the
  // elbow.
  const auto c = CuffPositions(arm, theta);
  const Vector2 elbow = arm.shoulder + arm.upper_arm_length * Vector2(std::cos(0.8), std::sin(0.8));
  EXPECT_NEAR((c[kUpperArmCuff] - arm.shoulder).norm(), arm.upper_arm_cuff, 1e-15);
  EXPECT_NEAR((c[kForearmCuff] - elbow).norm(), arm.forearm_cuff, 1e-15);
}

TEST(Arm, LoadEventTakesEffectAtExactlyItsTime) {
  const ArmParams arm = Arm();
  const std::vector<LoadEvent> events = {
      {0.25, ArmJoint::kElbow, LoadEventKind::kStiffness, 2.4},
      {0.5, ArmJoint::kShoulder, LoadEventKind::kTorque, 0.3},
      {0.75, ArmJoint::kShoulder, LoadEventKind::kTorque, 0.0},
  };
  ValidateArm(arm, events);
  const double before = std::nextafter(0.25, 0.0);
  EXPECT_EQ(LoadAt(arm, events, before).stiffness(1), arm.joint_stiffness(1));
  EXPECT_EQ(LoadAt(arm, events, 0.25).stiffness(1), 2.4);
  EXPECT_EQ(LoadAt(arm, events, std::nextafter(0.5, 0.0)).added_torque(0), 0.0);
  EXPECT_EQ(LoadAt(arm, events, 0.5).added_torque(0), 0.3);
  EXPECT_EQ(LoadAt(arm, events, 0.75).added_torque(0), 0.0);
  // The elbow torque at a deflected posture jumps by exactly Δκ·Δθ at the event.
  const Vector2 theta = arm.joint_rest + Vector2(0.0, 0.2);
  const auto cuffs = CuffPositions(arm, theta);
  const std::array<Vector2, 2> v = {Vector2::Zero(), Vector2::Zero()};
  const auto torque_at = [&](double t) {
    return ArmInteraction(arm, LoadAt(arm, events, t), theta, Vector2::Zero().eval(), cuffs, v)
        .joint_torque(1);
  };
  EXPECT_NEAR(torque_at(before) - torque_at(0.25), (2.4 - arm.joint_stiffness(1)) * 0.2, 1e-15);
}

TEST(Arm, ValidationRejectsUnsortedEventsAndBadGeometry) {
  const ArmParams arm = Arm();
  const std::vector<LoadEvent> unsorted = {{0.5, ArmJoint::kElbow, LoadEventKind::kTorque, 1},
                                           {0.2, ArmJoint::kElbow, LoadEventKind::kTorque, 0}};
  try {
    ValidateArm(arm, unsorted);
    FAIL() << "unsorted events accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("load_events[1]"), std::string::npos);
  }
  ArmParams bad = arm;
  bad.forearm_cuff = 0.3;
  EXPECT_THROW(ValidateArm(bad, {}), Error);
  bad = arm;
  bad.tissue_stiffness[1] = -1;
  EXPECT_THROW(ValidateArm(bad, {}), Error);
}

}  // namespace
}  // namespace fhc::model
