// Rigid-body dynamics: M(q) from automatic differentiation of inverse dynamics, its
// positive definiteness, the Coriolis terms against the Lagrangian, friction dissipation.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "fhc/model/rig.h"
#include "fhc/model/robot.h"
#include "fhc/model/scara_dynamics.h"
#include "fhc/model/types.h"

namespace fhc::model {
namespace {

ScaraInertia LabInertia() { return MakeRobotModel(DefaultRigParams().robot[0]).inertia; }

TEST(ScaraDynamics, MassMatrixEqualsJetDerivativeOfInverseDynamics) {
  // τ(q, q̇, q̈) is affine in q̈, so ∂τ/∂q̈ by Jets is M(q) up to round-off (1e-15 kg·m²
  // on entries of order 0.1); q̇ ≠ 0 checks that the Coriolis terms do not leak into it.
  using Jet = ceres::Jet<double, 2>;
  const ScaraInertiaT<Jet> p = LabInertia().Cast<Jet>();
  for (double q2 = -2.6; q2 <= 2.6; q2 += 0.2) {
    const Vec2<Jet> q(Jet(0.3), Jet(q2));
    const Vec2<Jet> qd(Jet(1.1), Jet(-0.7));
    const Vec2<Jet> qdd(Jet(0.2, 0), Jet(-0.4, 1));
    const Vec2<Jet> tau = InverseDynamics(p, q, qd, qdd);
    const Matrix2 m = MassMatrix(LabInertia(), Vector2(0.3, q2));
    for (int i = 0; i < 2; ++i) {
      for (int k = 0; k < 2; ++k) EXPECT_NEAR(tau(i).v(k), m(i, k), 1e-15) << "q2=" << q2;
    }
  }
}

TEST(ScaraDynamics, MassMatrixIsSymmetricPositiveDefiniteAcrossTheJointRange) {
  // det M = (p1 + Jr1)·p2 + (p1 + p2 + Jr1 + 2·p3·cos q2)·Jr2 − p3²·cos² q2, positive
  // because p1·p2 ≥ m2²·l1²·lc2² = p3² for real links. Scan q2 over a full turn for the
  // robot and the (Jr = 0, hence least well-conditioned) arm; the smallest eigenvalue must
  // stay clear of zero (the arm's is ≈ 3.6e-3 kg·m² when stretched).
  for (const ScaraInertia& p : {LabInertia(), ArmInertia(DefaultRigParams().arm)}) {
    double min_eig = 1e9;
    for (double q2 = -kPi; q2 <= kPi; q2 += 0.01) {
      const Matrix2 m = MassMatrix(p, Vector2(0.0, q2));
      EXPECT_EQ(m(0, 1), m(1, 0));
      min_eig = std::min(min_eig, Eigen::SelfAdjointEigenSolver<Matrix2>(m).eigenvalues()(0));
    }
    EXPECT_GT(min_eig, 1e-4) << "p1=" << p.p1;
  }
}

TEST(ScaraDynamics, CoriolisTermsFollowFromTheLagrangian) {
  // Lagrange: c(q, q̇) = Ṁ(q)·q̇ − ∂/∂q(½ q̇ᵀ M q̇). Both parts by Jets (exact), compared with
  // the closed-form c to round-off.
  using Jet = ceres::Jet<double, 2>;
  const ScaraInertia p = LabInertia();
  for (double q2 = -2.5; q2 <= 2.5; q2 += 0.5) {
    const Vector2 q(0.4, q2), qd(0.9, -1.7);
    // ∂T/∂q and ∂M/∂q2 from Jets.
    const Vec2<Jet> qj(Jet(q(0), 0), Jet(q(1), 1));
    const Jet kinetic = KineticEnergy(p.Cast<Jet>(), qj, Vec2<Jet>(Jet(qd(0)), Jet(qd(1))));
    const Mat2<Jet> mj = MassMatrix(p.Cast<Jet>(), qj);
    Matrix2 m_dot;
    for (int i = 0; i < 2; ++i) {
      for (int k = 0; k < 2; ++k) m_dot(i, k) = mj(i, k).v(0) * qd(0) + mj(i, k).v(1) * qd(1);
    }
    const Vector2 expected = m_dot * qd - Vector2(kinetic.v(0), kinetic.v(1));
    const Vector2 c = CoriolisTorque(p, q, qd);
    EXPECT_NEAR(c(0), expected(0), 1e-14);
    EXPECT_NEAR(c(1), expected(1), 1e-14);
  }
}

TEST(ScaraDynamics, FrictionNeverAddsEnergyAndIsOdd) {
  JointFriction f{0.05, 0.12, 0.2, 0.05, 1e-3};  // with Stribeck
  for (double v = -3.0; v <= 3.0; v += 0.001) {
    EXPECT_GE(FrictionTorque(f, v) * v, 0.0) << v;
    EXPECT_EQ(FrictionTorque(f, -v), -FrictionTorque(f, v));
  }
  // Beyond the smoothing width the sign is exact and at 3 rad/s the Stribeck term has
  // decayed to exp(−3600) = 0, so the model is b·v + τc to round-off.
  EXPECT_NEAR(FrictionTorque(f, 3.0), 0.05 * 3.0 + 0.12, 1e-15);
  // The smoothed sign is continuous at its width and monotone inside it.
  EXPECT_NEAR(SmoothSign(std::nextafter(1e-3, 0.0), 1e-3), 1.0, 1e-12);
  for (double v = -1e-3; v < 1e-3; v += 1e-5) {
    EXPECT_LT(SmoothSign(v, 1e-3), SmoothSign(v + 1e-5, 1e-3));
  }
  // Just above the smoothing width, Stribeck raises the level towards τs.
  EXPECT_GT(FrictionTorque(f, 0.01), 0.19);
}

TEST(RobotModel, StateEquationDifferentiatesWithJetsLikeFiniteDifferences) {
  // What identification does: the whole robot state equation (drives with L > 0, gear
  // loss, friction, Coriolis, mass solve) on Jets seeded in two parameters, p3 and joint 2's
  // Kt. Central differences with a relative step 1e-6 agree to ~1e-8 relative (truncation
  // ∝ step², round-off 1e-16/1e-6); 1e-6 relative is the bound.
  using Jet = ceres::Jet<double, 2>;
  const RobotModel model = MakeRobotModel(DefaultRigParams().robot[0]);
  RobotState x;
  x.q = Vector2(0.3, 1.1);
  x.qd = Vector2(0.8, -1.4);
  x.current = Vector2(0.4, -0.2);
  const Vector2 volts(6.0, -3.0), load(0.2, -0.1);
  RobotModelT<Jet> mj = model.Cast<Jet>();
  mj.inertia.p3.v(0) = 1.0;
  mj.drive[1].torque_constant.v(1) = 1.0;
  RobotStateT<Jet> xj;
  xj.q = x.q.cast<Jet>();
  xj.qd = x.qd.cast<Jet>();
  xj.current = x.current.cast<Jet>();
  const RobotStateT<Jet> dj =
      RobotStateDerivative(mj, xj, volts.cast<Jet>().eval(), load.cast<Jet>().eval());
  auto qdd = [&](const RobotModel& m) { return RobotStateDerivative(m, x, volts, load).qd; };
  for (int k = 0; k < 2; ++k) {
    RobotModel plus = model, minus = model;
    double& p_plus = k == 0 ? plus.inertia.p3 : plus.drive[1].torque_constant;
    double& p_minus = k == 0 ? minus.inertia.p3 : minus.drive[1].torque_constant;
    const double step = 1e-6 * p_plus;
    p_plus += step;
    p_minus -= step;
    const Vector2 fd = (qdd(plus) - qdd(minus)) / (2 * step);
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(dj.qd(j).v(k), fd(j), 1e-6 * std::abs(fd(j)) + 1e-9) << k << " " << j;
    }
    EXPECT_GT(fd.norm(), 1.0);  // the parameters matter
  }
}

TEST(ScaraDynamics, SolveMassInvertsM) {
  const Matrix2 m = MassMatrix(LabInertia(), Vector2(0.0, 0.8));
  const Vector2 rhs(0.3, -1.2);
  EXPECT_LT((m * SolveMass(m, rhs) - rhs).norm(), 1e-14);
}

}  // namespace
}  // namespace fhc::model
