// SCARA kinematics: Jacobian against central differences and Jets, IK round trips over the
// workspace, and IK's refusals.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "fhc/model/rig.h"
#include "fhc/model/scara.h"

namespace fhc::model {
namespace {

ScaraGeometry Robot(int r) { return DefaultRigParams().robot[r].geometry; }

TEST(ScaraKinematics, JacobianMatchesCentralDifferences) {
  // Central differences with step 1e-6 rad have truncation error ~ l·h²/6 ≈ 5e-14 m/rad and
  // round-off ~ 1e-16 m / 1e-6 rad = 1e-10 m/rad: 1e-8 bounds both with margin.
  for (int r = 0; r < 2; ++r) {
    const ScaraGeometry g = Robot(r);
    for (double q1 = -2.3; q1 <= 2.3; q1 += 0.37) {
      for (double q2 = -2.5; q2 <= 2.5; q2 += 0.41) {
        const Vector2 q(q1, q2);
        const Matrix2 j = Jacobian(g, q);
        const double h = 1e-6;
        for (int k = 0; k < 2; ++k) {
          const Vector2 dq = Vector2::Unit(k) * h;
          const Vector2 fd =
              (ForwardKinematics(g, Vector2(q + dq)) - ForwardKinematics(g, Vector2(q - dq))) /
              (2 * h);
          EXPECT_NEAR(j(0, k), fd(0), 1e-8) << "robot " << r << " q=" << q.transpose();
          EXPECT_NEAR(j(1, k), fd(1), 1e-8) << "robot " << r << " q=" << q.transpose();
        }
        // det J = l1·l2·sin q2 in any base pose (rotation does not change it).
        EXPECT_NEAR(j.determinant(), g.l1 * g.l2 * std::sin(q2), 1e-14);
      }
    }
  }
}

TEST(ScaraKinematics, JacobianMatchesJetDerivative) {
  // Automatic differentiation is exact up to round-off: 1e-14 m/rad.
  using Jet = ceres::Jet<double, 2>;
  const ScaraGeometry g = Robot(1);
  const Vector2 q(0.7, -1.3);
  const Vec2<Jet> qj(Jet(q(0), 0), Jet(q(1), 1));
  const Vec2<Jet> x = ForwardKinematics(g, qj);
  const Matrix2 j = Jacobian(g, q);
  for (int row = 0; row < 2; ++row) {
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(x(row).v(k), j(row, k), 1e-14);
  }
}

TEST(ScaraKinematics, ForwardOfInverseIsIdentityAcrossTheWorkspace) {
  // Sample the reachable annulus in polar coordinates around each base (avoiding the
  // singular boundary by 1 mm, where acos loses precision as √ of the distance); every
  // reachable solution within the limits must reproduce the target to 1e-12 m (a few ulps
  // of the 0.6 m coordinates amplified by the well-conditioned Jacobian).
  for (int r = 0; r < 2; ++r) {
    const ScaraGeometry g = Robot(r);
    int solved = 0;
    for (double radius = std::abs(g.l1 - g.l2) + 1e-3; radius < g.l1 + g.l2 - 1e-3;
         radius += 0.013) {
      for (double angle = -3.1; angle < 3.1; angle += 0.11) {
        const Vector2 x(g.base.x + radius * std::cos(angle), g.base.y + radius * std::sin(angle));
        for (Elbow elbow : {Elbow::kPositive, Elbow::kNegative}) {
          const IkResult ik = InverseKinematics(g, x, elbow);
          if (ik.status == IkStatus::kOutsideJointLimits) continue;
          ASSERT_TRUE(ik.ok()) << "reachable point refused: " << x.transpose();
          EXPECT_TRUE(WithinJointLimits(g, ik.q));
          EXPECT_EQ(ik.q(1) >= 0.0, elbow == Elbow::kPositive);
          EXPECT_LT((ForwardKinematics(g, ik.q) - x).norm(), 1e-12) << x.transpose();
          ++solved;
        }
      }
    }
    // Most of the annulus is inside the limits for both elbows; make sure the loop ran.
    EXPECT_GT(solved, 2000);
  }
}

TEST(ScaraKinematics, InverseRefusesUnreachablePointsWithoutNan) {
  const ScaraGeometry g = Robot(0);
  const Vector2 base(g.base.x, g.base.y);
  const Vector2 too_far = base + Vector2(g.l1 + g.l2 + 1e-6, 0.0);
  const Vector2 nan_target(std::nan(""), 0.3);
  for (const Vector2& x : {too_far, nan_target}) {
    const IkResult ik = InverseKinematics(g, x, Elbow::kPositive);
    EXPECT_EQ(ik.status, IkStatus::kOutOfReach);
    EXPECT_FALSE(ik.ok());
    EXPECT_TRUE(ik.q.allFinite());
  }
  // Equal links: the base itself is reachable (folded arm, q2 = ±π) but outside the stops.
  const IkResult folded = InverseKinematics(g, base, Elbow::kPositive);
  EXPECT_EQ(folded.status, IkStatus::kOutsideJointLimits);
  EXPECT_TRUE(folded.q.allFinite());
  // An inner hole exists when the links differ.
  ScaraGeometry unequal = g;
  unequal.l2 = 0.2;
  EXPECT_EQ(InverseKinematics(unequal, base + Vector2(0.05, 0.0), Elbow::kNegative).status,
            IkStatus::kOutOfReach);
}

TEST(ScaraKinematics, JointLimitsAreInclusive) {
  const ScaraGeometry g = Robot(0);
  EXPECT_TRUE(WithinJointLimits(g, g.q_min));
  EXPECT_TRUE(WithinJointLimits(g, g.q_max));
  EXPECT_FALSE(WithinJointLimits(g, Vector2(g.q_max(0) + 1e-9, 0.0)));
  EXPECT_FALSE(WithinJointLimits(g, Vector2(0.0, g.q_min(1) - 1e-9)));
}

}  // namespace
}  // namespace fhc::model
