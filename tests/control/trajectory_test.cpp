#include "fhc/control/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "fhc/core/status.h"

namespace fhc::control {
namespace {
namespace fs = std::filesystem;

TEST(MinimumJerk, HasZeroRateAndCurvatureAtBothEnds) {
  EXPECT_DOUBLE_EQ(MinimumJerk(0.0), 0.0);
  EXPECT_DOUBLE_EQ(MinimumJerk(1.0), 1.0);
  EXPECT_DOUBLE_EQ(MinimumJerk(0.5), 0.5);
  const double h = 1e-4;
  EXPECT_NEAR((MinimumJerk(h) - MinimumJerk(0)) / h, 0.0, 1e-6);
  EXPECT_NEAR((MinimumJerk(1) - MinimumJerk(1 - h)) / h, 0.0, 1e-6);
  // Peak speed of the normalised profile is 15/8 at τ = ½.
  EXPECT_NEAR((MinimumJerk(0.5 + h) - MinimumJerk(0.5 - h)) / (2 * h), 15.0 / 8.0, 1e-6);
}

TEST(Trajectory, FromFunctionDerivativesMatchTheAnalyticOnes) {
  const double w = 2.0;
  const Trajectory traj = Trajectory::FromFunction(
      2.0, 1000.0, [&](double t, Eigen::Vector2d& x1, Eigen::Vector2d& x2) {
        x1 = {0.1 * std::sin(w * t), 0.2};
        x2 = {0.0, 0.05 * std::cos(w * t)};
      });
  EXPECT_EQ(traj.size(), 2001);
  for (long k = 0; k < traj.size(); k += 97) {
    const double t = k / 1000.0;
    const CuffTarget& c = traj.At(k);
    // Fourth-order differences with h = 1e-4 s: truncation ~h⁴, round-off ~1e-16/h²; 1e-7 is
    // far above both and far below anything the controller would notice.
    EXPECT_NEAR(c.v1.x(), 0.1 * w * std::cos(w * t), 1e-7);
    EXPECT_NEAR(c.a1.x(), -0.1 * w * w * std::sin(w * t), 1e-5);
    EXPECT_NEAR(c.v2.y(), -0.05 * w * std::sin(w * t), 1e-7);
    EXPECT_NEAR(c.ConnectionVector().y(), 0.2 - 0.05 * std::cos(w * t), 1e-15);
  }
  // Past the end: last pose, at rest.
  EXPECT_EQ(traj.At(5000).x1, traj.At(2000).x1);
  EXPECT_TRUE(traj.At(5000).v1.isZero());
}

TEST(Trajectory, SplineInterpolatesKnotsAndIsTwiceContinuouslyDifferentiable) {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> x1, x2;
  for (int i = 0; i <= 20; ++i) {
    const double ti = 0.25 * i;
    t.push_back(ti);
    x1.emplace_back(std::sin(ti), std::cos(0.5 * ti));
    x2.emplace_back(0.1 * ti, ti * ti * 0.01);
  }
  const Trajectory traj = Trajectory::FromKnots(t, x1, x2, 1000.0);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const CuffTarget& c = traj.At(std::lround(t[i] * 1000.0));
    EXPECT_NEAR(c.x1.x(), x1[i].x(), 1e-12);
    EXPECT_NEAR(c.x2.y(), x2[i].y(), 1e-12);
  }
  // C²: across each interior knot the acceleration changes by at most what one 1 ms step of
  // a smooth curve allows (|x'''| ≲ 2 here ⇒ 2e-3 m/s² per ms; allow 1e-2).
  for (std::size_t i = 1; i + 1 < t.size(); ++i) {
    const long k = std::lround(t[i] * 1000.0);
    EXPECT_NEAR(traj.At(k - 1).a1.x(), traj.At(k + 1).a1.x(), 1e-2);
  }
}

TEST(Trajectory, CsvRoundTripAndClearErrors) {
  const fs::path dir = fs::temp_directory_path() / "fhc_traj_test";
  fs::create_directories(dir);
  const Trajectory a =
      Trajectory::FromFunction(1.0, 100.0, [](double t, Eigen::Vector2d& x1, Eigen::Vector2d& x2) {
        x1 = {0.3 + 0.01 * t, 0.1};
        x2 = {0.1, 0.2 - 0.02 * t};
      });
  a.SaveCsv(dir / "a.csv");
  const Trajectory b = Trajectory::LoadCsv(dir / "a.csv", 100.0);
  ASSERT_EQ(b.size(), a.size());
  for (long k = 0; k < a.size(); ++k) {
    EXPECT_EQ(b.At(k).x1, a.At(k).x1);  // shortest round-trip text ⇒ exact
    EXPECT_EQ(b.At(k).x2, a.At(k).x2);
  }
  auto expect_error = [&](const std::string& text, ExitCode code, const std::string& fragment) {
    std::ofstream(dir / "bad.csv") << text;
    try {
      Trajectory::LoadCsv(dir / "bad.csv", 100.0);
      ADD_FAILURE() << "no error for: " << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), code);
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("t,x,y\n0,1,2\n", ExitCode::kDataError, ":1: header");
  expect_error("t,x1d,y1d,x2d,y2d\n0,0,0,0,0\n0.1,0,abc,0,0\n", ExitCode::kDataError, ":3: 'abc'");
  expect_error("t,x1d,y1d,x2d,y2d\n0,0,0,0,0\n0.1,0,0,0\n", ExitCode::kDataError,
               "expected 5 values");
  expect_error("t,x1d,y1d,x2d,y2d\n0,0,0,0,0\n0.1,0,0,0,0\n0.1,0,0,0,0\n", ExitCode::kDataError,
               "not after");
  expect_error("t,x1d,y1d,x2d,y2d\n0,0,0,0,nan\n0.1,0,0,0,0\n", ExitCode::kDataError,
               "not a finite number");
  expect_error("t,x1d,y1d,x2d,y2d\n0.5,0,0,0,0\n1,0,0,0,0\n", ExitCode::kDataError, "t = 0");
  expect_error("t,x1d,y1d,x2d,y2d\n", ExitCode::kDataError, "at least 2");
  EXPECT_THROW(Trajectory::LoadCsv(dir / "missing.csv", 100.0), Error);
  fs::remove_all(dir);
}

// A generator that holds its end posture keeps memory for its motion only, whatever the
// run's duration, and every tick reads the same bits as when all were sampled.
TEST(Trajectory, AHeldEndPostureIsStoredOnceAndReadsBitIdentical) {
  const ArmJointPath path({{{0.0, 1.0}, 0.0, 0.5}, {{0.2, 1.4}, 2.0, 0.0}});
  const auto position = [&](double t, Eigen::Vector2d& x1, Eigen::Vector2d& x2) {
    const Eigen::Vector2d q = path.AnglesAt(t);
    x1 = {0.3 + 0.2 * std::cos(q.x()), 0.2 * std::sin(q.y())};
    x2 = {0.1 * std::sin(q.x() + q.y()), 0.25};
  };
  const double duration = 60.0;
  const Trajectory all = Trajectory::FromFunction(duration, 1000.0, position);
  const Trajectory held = Trajectory::FromFunction(duration, 1000.0, position, path.duration());
  EXPECT_EQ(all.stored(), 60001);
  EXPECT_EQ(held.size(), all.size());
  // The motion ends at 2.5 s; one tick after its stencil (2 × 0.1 ms) clears it, one sample.
  EXPECT_LE(held.stored(), 2504);
  EXPECT_GE(held.stored(), 2501);
  auto same = [](const CuffTarget& a, const CuffTarget& b) {
    return std::memcmp(&a, &b, sizeof(CuffTarget)) == 0;
  };
  for (long k = -1; k <= all.size() + 1; ++k) ASSERT_TRUE(same(all.At(k), held.At(k))) << k;
  // The held rates are what the differences give (not exactly zero), the rest pose's are 0.
  EXPECT_TRUE(held.At(all.size()).v1.isZero());
}

// A CSV trajectory keeps its rows, not a sample per tick up to its last time: three rows
// ending at t = 5000 s store nothing per tick, and each tick is the spline through them.
TEST(Trajectory, ACsvTrajectoryIsEvaluatedFromItsRowsWhateverItsLength) {
  const fs::path dir = fs::temp_directory_path() / "fhc_traj_long_test";
  fs::create_directories(dir);
  std::ofstream(dir / "long.csv") << "t,x1d,y1d,x2d,y2d\n0,0.3,0.1,0.1,0.2\n"
                                     "2500,0.31,0.12,0.11,0.19\n5000,0.3,0.1,0.1,0.2\n";
  const Trajectory traj = Trajectory::LoadCsv(dir / "long.csv", 1000.0);
  EXPECT_EQ(traj.size(), 5000001);
  EXPECT_EQ(traj.stored(), 0);
  // Through the knots (a spline interpolates them exactly up to rounding), at rest after.
  EXPECT_NEAR(traj.At(0).x1.x(), 0.3, 1e-15);
  EXPECT_NEAR(traj.At(2500000).x1.y(), 0.12, 1e-15);
  EXPECT_NEAR(traj.At(2500000).x2.x(), 0.11, 1e-15);
  EXPECT_NEAR(traj.At(5000000).x2.y(), 0.2, 1e-15);
  EXPECT_EQ(traj.At(6000000).x1, traj.At(5000000).x1);
  EXPECT_TRUE(traj.At(6000000).v1.isZero());
  // The natural spline's ends have zero curvature.
  EXPECT_NEAR(traj.At(0).a1.y(), 0.0, 1e-18);
  fs::remove_all(dir);
}

TEST(ArmJointPath, VisitsWaypointsWithDwellAndMinimumJerkBetween) {
  const ArmJointPath path({{{0.0, 1.0}, 0.0, 0.5}, {{0.2, 1.4}, 2.0, 1.0}, {{0.0, 1.0}, 2.0, 0.0}});
  EXPECT_DOUBLE_EQ(path.duration(), 0.5 + 2.0 + 1.0 + 2.0);
  EXPECT_EQ(path.AnglesAt(0.25), Eigen::Vector2d(0.0, 1.0));
  EXPECT_NEAR(path.AnglesAt(0.5 + 1.0).x(), 0.1, 1e-15);  // halfway through the first move
  EXPECT_EQ(path.AnglesAt(3.0), Eigen::Vector2d(0.2, 1.4));
  EXPECT_EQ(path.AnglesAt(10.0), Eigen::Vector2d(0.0, 1.0));
  EXPECT_THROW(ArmJointPath({{{0, 0}, 1.0, 0.0}}), Error);
  EXPECT_THROW(ArmJointPath({{{0, 0}, 1.0, 0.0}, {{1, 1}, 0.0, 0.0}}), Error);
}

}  // namespace
}  // namespace fhc::control
