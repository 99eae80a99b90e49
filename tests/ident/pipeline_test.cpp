// Identification wired into the pipeline: the excitation exercise
// as a capture CSV, fhc-capture → fhc-fit on the session's own config, the rig plant on
// fitted models (RigParams::model_override), and closed-mode replay of a sim session on its
// fitted plant.yaml against the logged traces.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "exit_code.h"
#include "fhc/commands/commands.h"
#include "fhc/control/trajectory.h"
#include "fhc/core/status.h"
#include "fhc/experiment/resolve.h"
#include "fhc/ident/data.h"
#include "fhc/ident/filter.h"
#include "fhc/ident/load_torque.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/run_fit.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/model/arm.h"
#include "fhc/model/rig.h"
#include "fhc/model/scara.h"
#include "fhc/replay/closed_replay.h"
#include "fhc/replay/fitted_plant.h"
#include "fhc/rig/capture.h"
#include "fhc/session/session.h"
#include "ident_support.h"

namespace fhc::ident {
namespace {

using ::fhc::ident::test_support::RunFit;
using ::fhc::testing::CodeOf;

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The CSV's knots are FK of the designed joint references, so IK of the capture's spline
// through them must give back the references: the spline error of a ≤ 2 Hz harmonic on
// 10 ms knots is ~1e-7 m (h⁴·|x⁗|/384), i.e. ~1e-6 rad on 0.25 m links, so 1e-5 rad.
// The first sample must be the arm's rest cuffs (the capture's start posture), to 1e-12 m.
TEST(ExcitationCsv, CaptureSplineReproducesTheJointReferences) {
  const fs::path csv = fs::temp_directory_path() / "fhc_ident_excitation.csv";
  const model::RigParams rig = model::DefaultRigParams();
  const ExcitationOptions o = CaptureExcitationOptions();
  WriteExcitationCsv(csv, rig, o);
  const control::Trajectory traj = control::Trajectory::LoadCsv(csv, 1000.0);
  EXPECT_NEAR(traj.duration(), o.duration, 1e-9);
  const std::array<Excitation, 2> exc = DesignRigExcitation(rig, o);
  const auto rest = model::CuffPositions(rig.arm, rig.arm.joint_rest);
  EXPECT_LT((traj.At(0).x1 - rest[0]).norm(), 1e-12);
  EXPECT_LT((traj.At(0).x2 - rest[1]).norm(), 1e-12);
  double worst = 0.0, peak_speed[2] = {0.0, 0.0};
  for (long k = 0; k < traj.size(); k += 7) {
    const double t = static_cast<double>(k) * 1e-3;
    for (int r = 0; r < 2; ++r) {
      const Eigen::Vector2d x = r == 0 ? traj.At(k).x1 : traj.At(k).x2;
      const model::IkResult ik =
          model::InverseKinematics(rig.robot[r].geometry, x, rig.robot[r].elbow);
      ASSERT_TRUE(ik.ok()) << "t = " << t;
      for (int j = 0; j < 2; ++j) {
        const JointReference ref = exc[r].Evaluate(j, t);
        worst = std::max(worst, std::abs(ik.q(j) - ref.q));
        peak_speed[j] = std::max(peak_speed[j], std::abs(ref.qd));
        EXPECT_GE(ref.q, rig.robot[r].geometry.q_min(j) + o.limit_margin - 1e-9);
        EXPECT_LE(ref.q, rig.robot[r].geometry.q_max(j) - o.limit_margin + 1e-9);
      }
    }
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_LE(peak_speed[0], o.max_speed[0] + 1e-9);
  EXPECT_LE(peak_speed[1], o.max_speed[1] + 1e-9);
  // The shipped CSV is this file for the shipped rig (regenerate with fhc-fit excitation).
  const fs::path shipped = fs::path(FHC_SOURCE_DIR) / "data/trajectories/excitation.csv";
  const fs::path fresh = fs::temp_directory_path() / "fhc_ident_excitation_shipped.csv";
  ASSERT_EQ(RunFit({"fhc-fit", "excitation", "--out", fresh.string(), "-q"}), ExitCode::kOk);
  EXPECT_EQ(ReadAll(fresh), ReadAll(shipped));
  EXPECT_EQ(CodeOf([] {
              RunFit({"fhc-fit", "excitation", "--duration", "1", "--out", "x"});
            }),
            ExitCode::kUsage);
  fs::remove(csv);
  fs::remove(fresh);
}

// Overriding the models with exactly what MakeRobotModel gives is the same plant, bit for
// bit; a changed model changes the motion; an impossible one is refused by name.
TEST(RigPlantOverride, SimulatesTheGivenModels) {
  model::RigParams rig = model::DefaultRigParams();
  rig.arm_attached = false;
  model::RigParams same = rig;
  model::RigParams heavier = rig;
  for (int r = 0; r < 2; ++r) {
    same.model_override[r] = model::MakeRobotModel(rig.robot[r]);
    heavier.model_override[r] = model::MakeRobotModel(rig.robot[r]);
    heavier.model_override[r]->inertia.p1 *= 1.5;
  }
  model::RigPlant a(rig), b(same), c(heavier);
  const model::RigCommand u{model::Vector2(1.0, -0.5), model::Vector2(-0.7, 0.4)};
  for (int k = 0; k < 200; ++k) {
    a.Step(u);
    b.Step(u);
    c.Step(u);
  }
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(a.truth().q[r], b.truth().q[r]);
    // 1 V for 0.2 s moves joint 1 by ~0.1 rad; 50 % more inertia lags it visibly.
    EXPECT_GT(std::abs(a.truth().q[r](0) - c.truth().q[r](0)), 1e-4);
  }
  model::RigParams bad = rig;
  bad.model_override[1] = model::MakeRobotModel(rig.robot[1]);
  bad.model_override[1]->inertia.p1 = -1.0;  // M11 < 0 at every elbow angle
  std::string msg;
  EXPECT_EQ(CodeOf([&] { model::ValidateRig(bad); }, &msg), ExitCode::kConfig);
  EXPECT_NE(msg.find("robot2.model_override.inertia"), std::string::npos) << msg;
}

double RmsDiff(const std::vector<session::TickRecord>& a, const std::vector<session::TickRecord>& b,
               int what) {
  double sum = 0.0;
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Vector2d d;
    if (what < 2) {
      const auto& ra = a[k].robot[static_cast<std::size_t>(what)];
      const auto& rb = b[k].robot[static_cast<std::size_t>(what)];
      d = Eigen::Vector2d(ra.x[0] - ra.xd[0], ra.x[1] - ra.xd[1]) -
          Eigen::Vector2d(rb.x[0] - rb.xd[0], rb.x[1] - rb.xd[1]);
    } else {
      d = Eigen::Vector2d(a[k].coord.e_a[0] - b[k].coord.e_a[0],
                          a[k].coord.e_a[1] - b[k].coord.e_a[1]);
    }
    sum += d.squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(n));
}

// The whole chain on the sim: capture the shipped excitation exercise (arm detached; the
// supervisor must not trip), fit it with fhc-fit reading the rig from the session's config
// (so the table has the truth), capture an exercise with the fuzzy coordinator, and replay
// it in closed mode on the fitted plant.yaml. The bar: tracking errors of both
// robots and e_A within 0.3 mm RMS of the logged ones.
TEST(Pipeline, ClosedReplayOnTheFittedPlantReproducesTheSession) {
  const fs::path root =
      fs::temp_directory_path() / ("fhc_ident_pipeline_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  rig::CaptureRequest excite;
  excite.sources.exercise = "excitation";
  excite.coordinator = "none";
  excite.pace = "free";
  excite.out = root / "excite";
  const rig::CaptureResult e = rig::RunCapture(excite);
  ASSERT_EQ(e.status, session::SessionStatus::kComplete)
      << (e.trip ? rig::TripCauseName(e.trip->cause) : "");

  const session::Session excite_session = session::ReadSession(excite.out);
  const SessionRig session_rig = ReadSessionRig(excite_session);
  EXPECT_TRUE(session_rig.from_config);
  EXPECT_TRUE(session_rig.simulated);
  const fs::path plant = root / "plant.yaml";
  ASSERT_EQ(RunFit({"fhc-fit", excite.out.string(), "--out", plant.string(), "-q"}), ExitCode::kOk);
  const PlantFile file = ReadPlantFile(plant);
  ASSERT_EQ(file.robots.size(), 2u);
  for (const RobotFit& f : file.robots) {
    const ParamVector truth = ParamsOf(model::MakeRobotModel(session_rig.rig.robot[f.robot]));
    // The identification bars, on the shipped 20 s excitation captured through the real
    // controllers (on 10 s robot 1's p2, p3, Jr2, k2 miss 2 % by 2.6-3.2 %): every parameter
    // within 2 % and 4σ. (With the motor currents taken as algebraic the Coulomb levels came
    // out 4-13 % high: the controllers step the command every tick and each step's current
    // lags by L/R; the fit now integrates the current.)
    for (int p = 0; p < kNumParams; ++p) {
      if (f.fixed[p]) continue;
      EXPECT_NEAR(f.estimate[p], truth[p], 0.02 * std::abs(truth[p]))
          << "robot " << f.robot + 1 << " " << ParamTable()[p].name;
      EXPECT_NEAR(f.estimate[p], truth[p], 4.0 * f.sigma[p])
          << "robot " << f.robot + 1 << " " << ParamTable()[p].name;
    }
  }
  // Equation error alone within 5 % on the same session (worst 4.8 %, robot 2's tc1, with the
  // interval's mean current; 7.4 % when the current was taken as following each command at
  // once).
  {
    const fs::path ee_plant = root / "plant_ee.yaml";
    ASSERT_EQ(RunFit({"fhc-fit", excite.out.string(), "--method", "ee", "--out", ee_plant.string(),
                      "-q"}),
              ExitCode::kOk);
    for (const RobotFit& f : ReadPlantFile(ee_plant).robots) {
      const ParamVector truth = ParamsOf(model::MakeRobotModel(session_rig.rig.robot[f.robot]));
      for (int p = 0; p < kNumParams; ++p) {
        if (f.fixed[p]) continue;
        EXPECT_NEAR(f.estimate[p], truth[p], 0.05 * std::abs(truth[p]))
            << "equation error, robot " << f.robot + 1 << " " << ParamTable()[p].name;
      }
    }
  }

  // fhc-plot fit PLANT SESSION: the fitted robots run free on the excitation's commands.
  {
    std::vector<std::string> args = {"fhc-plot fit",
                                     plant.string(),
                                     excite.out.string(),
                                     "--out",
                                     (root / "plots").string(),
                                     "--format",
                                     "svg",
                                     "-q"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    std::ostringstream out, err;
    ASSERT_EQ(commands::RunPlotFit(static_cast<int>(argv.size()), argv.data(), out, err),
              ExitCode::kOk)
        << err.str();
    EXPECT_FALSE(fs::is_empty(root / "plots"));
    // The free run covers the session but its last partial 1 s window: nothing to warn of.
    EXPECT_EQ(err.str().find("warning"), std::string::npos) << err.str();
    // With 7 s windows it covers 14 of the 20 s, and says so.
    args[4] = (root / "plots7").string();
    args.insert(args.end(), {"--window", "7"});
    argv.clear();
    for (std::string& a : args) argv.push_back(a.data());
    std::ostringstream out7, err7;
    ASSERT_EQ(commands::RunPlotFit(static_cast<int>(argv.size()), argv.data(), out7, err7),
              ExitCode::kOk)
        << err7.str();
    EXPECT_NE(err7.str().find("the free run covers whole 7 s windows: comparing the first 14000 "
                              "of 20001 samples"),
              std::string::npos)
        << err7.str();
  }

  rig::CaptureRequest exercise;
  exercise.sources.exercise = "elbow_flexion";
  exercise.pace = "free";
  exercise.duration = 12.0;  // through the 2 N·m elbow load change at 10 s
  exercise.out = root / "exercise";
  ASSERT_EQ(rig::RunCapture(exercise).status, session::SessionStatus::kComplete);
  const session::Session logged = session::ReadSession(exercise.out);
  const experiment::SessionConfig setup = experiment::ReadSessionConfig(logged, {});
  const replay::FittedPlant fitted(plant);
  // Replays the logged exercise on `on` and checks the 0.3 mm bar on both robots' tracking
  // and on e_A.
  const auto expect_reproduced = [&](const replay::FittedPlant& on, const char* label) {
    const replay::ClosedRun run = replay::ReplayClosed(
        logged, setup, setup.config.control.coordinator,
        setup.config.control.coordinator_params.epsilon, on, root / "replayed", true, YAML::Node());
    ASSERT_EQ(run.status, session::SessionStatus::kComplete) << run.note;
    ASSERT_EQ(run.records.size(), logged.records.size());
    const double track1 = RmsDiff(run.records, logged.records, 0);
    const double track2 = RmsDiff(run.records, logged.records, 1);
    const double ea = RmsDiff(run.records, logged.records, 2);
    std::printf(
        "closed replay on the fitted plant%s: RMS diff tracking r1 %.4f mm, r2 %.4f mm, "
        "e_A %.4f mm\n",
        label, 1e3 * track1, 1e3 * track2, 1e3 * ea);
    EXPECT_LT(track1, 0.3e-3) << label;
    EXPECT_LT(track2, 0.3e-3) << label;
    EXPECT_LT(ea, 0.3e-3) << label;
  };
  expect_reproduced(fitted, "");
  // A plant fitted on another structure is refused.
  experiment::SessionConfig other = setup;
  other.config.sim.rig.robot[0].drive[0].gear_ratio *= 2.0;
  EXPECT_EQ(CodeOf([&] { (void)fitted.Rig(other, logged); }), ExitCode::kDataError);

  // Sessions without simulated truth: the load each robot felt, estimated from the log and
  // the fitted model, against the sim's true J_iᵀ·F_i (truth.tau) seen through the same
  // 20 Hz zero-phase low-pass (the estimate cannot resolve the tissue springs' faster
  // ripple, and need not: the closed loop filters it as well). Bar: RMS error within 10 %
  // of the load's RMS or the joint's Coulomb level τc, whichever is larger — a joint at
  // standstill holds any static friction in ±τc, which no log can tell from load (robot 2
  // on the upper arm barely moves in elbow flexion). Measured with the fitted plant:
  // 2.7-16 % (0.03-0.06 N·m, against τc = 0.05-0.1 N·m). The elbow's 2 N·m step at 10 s
  // must show in the estimate of every joint as in the truth (to 10 % of the truth's change).
  const model::RigParams rig = experiment::SimRigFor(setup.config);
  const auto models = LoadPlantModels(plant, rig);
  for (int r = 0; r < 2; ++r) {
    const RobotSeries series =
        ToDaqVolts(ExtractRobotSeries(logged.records, r, false), rig.robot[r]);
    const std::vector<model::Vector2> tau = EstimateLoadTorque(series, models[r]);
    ASSERT_EQ(tau.size(), logged.records.size());
    for (int j = 0; j < 2; ++j) {
      // The record of tick k carries the truth after period k (the torque of period k+1).
      std::vector<double> true_tau(tau.size());
      for (std::size_t k = 1; k < tau.size(); ++k) {
        true_tau[k] = logged.records[k - 1]
                          .truth.tau[static_cast<std::size_t>(r)][static_cast<std::size_t>(j)];
      }
      true_tau[0] = true_tau[1];
      true_tau = ZeroPhaseLowPass(true_tau, LoadTorqueOptions{}.cutoff, setup.config.loop.rate_hz);
      double err2 = 0.0, ref2 = 0.0, before = 0.0, after = 0.0, true_before = 0.0, true_after = 0.0;
      std::size_t counted = 0;
      for (std::size_t k = 100; k + 100 < tau.size(); ++k) {
        const double truth = true_tau[k];
        err2 += (tau[k](j) - truth) * (tau[k](j) - truth);
        ref2 += truth * truth;
        ++counted;
        const double t = logged.records[k].t;
        if (t > 9.5 && t < 9.9) {
          before += tau[k](j) / 400.0;
          true_before += truth / 400.0;
        } else if (t > 10.2 && t < 10.6) {
          after += tau[k](j) / 400.0;
          true_after += truth / 400.0;
        }
      }
      const double rel = std::sqrt(err2 / ref2);
      std::printf(
          "robot %d joint %d: load estimate RMS error %.1f %% of %.3f N*m RMS; step %.3f "
          "vs true %.3f N*m\n",
          r + 1, j + 1, 100 * rel, std::sqrt(ref2 / static_cast<double>(counted)), after - before,
          true_after - true_before);
      const double coulomb = models[r].friction[j].coulomb;
      EXPECT_LT(std::sqrt(err2 / static_cast<double>(counted)),
                std::max(0.10 * std::sqrt(ref2 / static_cast<double>(counted)), coulomb))
          << "robot " << r + 1 << " joint " << j + 1 << ", tau_c " << coulomb;
      EXPECT_NEAR(after - before, true_after - true_before,
                  0.10 * std::abs(true_after - true_before) + 0.01)
          << "robot " << r + 1 << " joint " << j + 1;
    }
  }

  // Closed replay with the estimated load instead of the arm model (what a hardware
  // session gets): the same 0.3 mm bar on tracking and e_A.
  const replay::FittedPlant estimated(plant, replay::LoadSource::kEstimated);
  EXPECT_EQ(estimated.LoadFor(logged), replay::LoadSource::kEstimated);
  EXPECT_EQ(fitted.LoadFor(logged), replay::LoadSource::kArm) << "auto on a sim session";
  expect_reproduced(estimated, " with the estimated load");
  fs::remove_all(root);
}

}  // namespace
}  // namespace fhc::ident
