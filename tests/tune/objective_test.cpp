// Rollout objective and its derivatives (including a rollout that leaves the workspace).
#include "fhc/tune/objective.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fhc/coord/fuzzy_coordinator.h"
#include "fhc/core/status.h"
#include "fhc/model/rig.h"
#include "fhc/rig/sim_run.h"
#include "fhc/tune/tuner.h"

namespace fhc::tune {
namespace {

// 1.5 s around the elbow load change at 10 s: the coordinator engages there, so the score
// depends on every shape parameter, and a rollout costs ~10 ms.
ScoreWindow ShortWindow() { return {9.5, 11.0}; }

const TuneCase& ShortCase() {
  static const TuneCase c = [] {
    const model::RigParams rig = model::DefaultRigParams();
    return TuneCase(experiment::BuiltinExercise("elbow_flexion"), rig,
                    experiment::DefaultControlSetup(rig), ShortWindow());
  }();
  return c;
}

TEST(TuneObjective, CommonRandomNumbersMakeRolloutsRepeatBitForBit) {
  // Same parameters ⇒ same noise, same trained controller ⇒ identical terms; this is what
  // lets a finite difference of two rollouts see the parameters' effect alone.
  const coord::CoordinatorParams<double> p;
  const ObjectiveTerms a = ShortCase().Rollout(p), b = ShortCase().Rollout(p);
  EXPECT_EQ(a.outside, b.outside);
  EXPECT_EQ(a.tracking, b.tracking);
  EXPECT_EQ(a.effort, b.effort);
  EXPECT_EQ(a.max_e_a, b.max_e_a);
  // The window contains the load change: the coordinator acted and e_A left the band.
  EXPECT_GT(a.effort, 0);
  EXPECT_GT(a.max_e_a, p.epsilon);
  // Parallel evaluation returns the same numbers as the serial rollout.
  const auto par = EvaluateParallel(std::span<const TuneCase>(&ShortCase(), 1), {p, p}, 2);
  EXPECT_EQ(par[1][0].tracking, a.tracking);
}

TEST(TuneObjective, CeresJacobianMatchesAnIndependentFiniteDifference) {
  // The Jacobian RolloutCostFunction hands to Ceres (central differences, step h = 0.08 in
  // scaled units) against central differences of its own residual-only evaluation with 2h.
  // Both estimate the same derivative; they differ by the O(h²) curvature term and by the
  // switch instants that move by a tick between stencil points (the hysteresis makes the
  // cost piecewise smooth; measured jitter ~1e-4 mm²·s per rollout on this window). So:
  //  * the columns that steer the solver (norm >= 10 % of the largest: h, w, R_max here)
  //    agree within 20 % of their norm — a wrong step, sign, scale or column order is off
  //    by ~100 %;
  //  * the others are small (< 10 % of the largest) in both estimates;
  //  * the gradient Jᵀr the solver follows points the same way: cosine >= 0.98.
  std::vector<TuneCase> cases;
  const model::RigParams rig = model::DefaultRigParams();
  cases.emplace_back(experiment::BuiltinExercise("elbow_flexion"), rig,
                     experiment::DefaultControlSetup(rig), ShortWindow());
  TuneSettings settings;
  const coord::CoordinatorParams<double> start;
  RolloutCostFunction cost(cases, start, kAllFree, settings);
  std::vector<double> x = cost.ScaledFree(start);
  const std::size_t n = x.size();
  const std::size_t m = static_cast<std::size_t>(cost.num_residuals());
  std::vector<double> r(m), jac(m * n), fd(m * n);
  const double* params[] = {x.data()};
  double* jacs[] = {jac.data()};
  ASSERT_TRUE(cost.Evaluate(params, r.data(), jacs));
  const double h2 = 2 * settings.solver.fd_step;
  for (std::size_t j = 0; j < n; ++j) {
    std::vector<double> rp(m), rm(m), xp = x, xm = x;
    xp[j] += h2;
    xm[j] -= h2;
    const double* pp[] = {xp.data()};
    const double* pm[] = {xm.data()};
    ASSERT_TRUE(cost.Evaluate(pp, rp.data(), nullptr));
    ASSERT_TRUE(cost.Evaluate(pm, rm.data(), nullptr));
    for (std::size_t i = 0; i < m; ++i) fd[i * n + j] = (rp[i] - rm[i]) / (2 * h2);
  }
  std::vector<double> col(n, 0.0), diff(n, 0.0), g_ceres(n, 0.0), g_fd(n, 0.0);
  double largest = 0;
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t i = 0; i < m; ++i) {
      col[j] = std::max({col[j], std::abs(fd[i * n + j]), std::abs(jac[i * n + j])});
      diff[j] = std::max(diff[j], std::abs(fd[i * n + j] - jac[i * n + j]));
      g_ceres[j] += jac[i * n + j] * r[i];
      g_fd[j] += fd[i * n + j] * r[i];
    }
    largest = std::max(largest, col[j]);
  }
  ASSERT_GT(largest, 0.1);  // the window engages the coordinator: the cost does move
  int steering = 0;
  double dot = 0, na = 0, nb = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const std::string name(kShapeParamNames[static_cast<std::size_t>(cost.free_indices()[j])]);
    std::printf("%-13s |column| %.4f  max |ceres - fd(2h)| %.4f  dJ/dx ceres %.4f fd %.4f\n",
                name.c_str(), col[j], diff[j], g_ceres[j], g_fd[j]);
    if (col[j] >= 0.1 * largest) {
      ++steering;
      EXPECT_LE(diff[j], 0.2 * col[j]) << name;
    } else {
      EXPECT_LT(col[j], 0.1 * largest) << name;
    }
    dot += g_ceres[j] * g_fd[j];
    na += g_ceres[j] * g_ceres[j];
    nb += g_fd[j] * g_fd[j];
  }
  EXPECT_GE(steering, 2);
  EXPECT_GE(dot / std::sqrt(na * nb), 0.98);
}

TEST(TuneObjective, JetDerivativeOfCoordinatorSequenceMatchesCentralDifferences) {
  // The analytically differentiable part of the objective: Σ_k (R1_k² + R2_k²) over a fixed
  // input sequence (e_A rising through ε, held, and falling back through h·ε, so the switch
  // engages and releases) through FuzzyCoordinator<Jet>::Step, w.r.t. the six shape
  // parameters. Central differences with steps of 1e-6 of each parameter's scale (1e-9 m,
  // 1e-6 for h): truncation ~h²·f''' and rounding ~1e-22/1e-9 relative to derivatives of
  // order 1e-3 m: tolerance 1e-6 relative (the switch instants do not move for such steps,
  // since no input lies within 1e-9 m of ε or h·ε).
  using Jet = ceres::Jet<double, kNumShapeParams>;
  std::vector<std::array<double, 3>> inputs;
  for (int k = 0; k <= 60; ++k) {
    const double ea = 1e-3 + 5e-3 * std::sin(M_PI * k / 60.0) + 1.234e-5;
    inputs.push_back({ea, 0.8 * ea + 0.2e-3 * std::cos(0.3 * k), -0.2 * ea});
  }
  auto run = [&](auto params) {
    using T = typename decltype(params)::value_type;
    coord::CoordinatorParams<T> p;
    p.release_ratio = params[0];
    p.zero_band = params[1];
    p.error_slope = params[2];
    p.band_slope = params[3];
    p.r_max = params[4];
    p.output_width = params[5];
    coord::FuzzyCoordinator<T> c(p);
    T sum(0.0);
    for (const auto& in : inputs) {
      const auto out = c.Step(T(in[0]), T(in[1]), T(in[2]));
      sum += out.r1 * out.r1 + out.r2 * out.r2;
    }
    return sum;
  };
  coord::CoordinatorParams<double> base;
  std::array<double, kNumShapeParams> b;
  for (int k = 0; k < kNumShapeParams; ++k) b[static_cast<std::size_t>(k)] = GetShape(base, k);
  std::array<Jet, kNumShapeParams> bj;
  for (int k = 0; k < kNumShapeParams; ++k)
    bj[static_cast<std::size_t>(k)] = Jet(b[static_cast<std::size_t>(k)], k);
  const Jet sj = run(bj);
  int nontrivial = 0;
  for (int k = 0; k < kNumShapeParams; ++k) {
    const double h = IsRatio(k) ? 1e-6 : 1e-9;
    auto bp = b, bm = b;
    bp[static_cast<std::size_t>(k)] += h;
    bm[static_cast<std::size_t>(k)] -= h;
    const double fd = (run(bp) - run(bm)) / (2 * h);
    EXPECT_NEAR(sj.v[k], fd, 1e-6 * std::max(std::abs(fd), 1e-3))
        << kShapeParamNames[static_cast<std::size_t>(k)];
    nontrivial += std::abs(fd) > 1e-6;
  }
  EXPECT_GE(nontrivial, 4);
}

TEST(TuneObjective, ExerciseLeavingTheWorkspaceIsRefused) {
  // The shoulder swept to 2.5 rad carries both cuffs beyond the robots' reach.
  experiment::Exercise ex = experiment::BuiltinExercise("elbow_flexion");
  ex.name = "too_far";
  ex.waypoints = {{{0.3, 1.2}, 1.0, 0.2}, {{2.5, 1.2}, 2.0, 0.2}};
  ex.duration = 3.0;
  const model::RigParams rig = model::DefaultRigParams();
  try {
    TuneCase c(ex, rig, experiment::DefaultControlSetup(rig), ScoreWindow{});
    FAIL() << "accepted an exercise outside the workspace";
  } catch (const Error& e) {
    // Refused at load, as capture refuses it (78), naming the exercise, time and reason.
    EXPECT_EQ(e.code(), ExitCode::kConfig) << e.what();
    EXPECT_NE(std::string(e.what()).find("exercise 'too_far'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("the trajectory is refused"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace fhc::tune
