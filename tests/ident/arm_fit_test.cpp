// The patient's arm identified from arm-attached exercise sessions (arm_fit.h): the sim's
// arm truth recovered on each shipped exercise, and what must not give a plausible result
// (a detached-arm session, a wrong plant).
#include "fhc/ident/arm_fit.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "fhc/experiment/capture_config.h"
#include "fhc/experiment/session_config.h"
#include "fhc/ident/output_error.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/model/rig.h"
#include "fhc/rig/capture.h"
#include "fhc/session/session.h"
#include "run_command.h"
#include "sim_truth_plant.h"

namespace fhc::ident {
namespace {

namespace fs = std::filesystem;

fs::path Root() {
  static const fs::path root = [] {
    const fs::path r = fs::temp_directory_path() / ("fhc_arm_fit_" + std::to_string(::getpid()));
    fs::remove_all(r);
    fs::create_directories(r);
    return r;
  }();
  return root;
}

// A free-paced sim capture of `exercise` (coordinator none: the arm's forces are what the
// fit sees either way), once per test binary.
fs::path Captured(const std::string& exercise, double duration = 0.0,
                  const std::string& coordinator = "none") {
  const fs::path out =
      Root() / (exercise + (duration > 0.0 ? "_" + std::to_string(duration) : std::string()) +
                (coordinator == "none" ? std::string() : "_" + coordinator));
  if (fs::exists(out / "session.yaml")) return out;
  rig::CaptureRequest c;
  c.sources.exercise = exercise;
  c.coordinator = coordinator;
  c.pace = "free";
  if (duration > 0.0) c.duration = duration;
  c.out = out;
  const rig::CaptureResult r = rig::RunCapture(c);
  EXPECT_EQ(r.status, session::SessionStatus::kComplete);
  return out;
}

// fhc-fit ARGS... in-process; `out_text` (if given) gets its stdout, stderr and error text.
ExitCode RunFit(std::vector<std::string> args, std::string* out_text = nullptr) {
  const testing::CliOutcome o = testing::RunCommand(commands::RunFit, "fhc-fit", std::move(args));
  if (out_text != nullptr) *out_text = o.out + o.err + o.message;
  return o.code;
}

// plant.yaml with the sim truth's robots, every inertia parameter times `inertia` (1: the
// truth itself).
fs::path WritePlant(double inertia, double gain = 1.0) {
  PlantFile plant = testing::SimTruthPlant();
  plant.verdict = "accepted";
  for (RobotFit& fit : plant.robots) {
    for (const int p : {kP1, kP2, kP3, kJr2}) fit.estimate[static_cast<std::size_t>(p)] *= inertia;
    fit.estimate[kGain2] *= gain;
  }
  const fs::path file =
      Root() / ("plant_" + std::to_string(inertia) + "_" + std::to_string(gain) + ".yaml");
  WritePlantFile(file, plant);
  return file;
}

using testing::ReadAll;

// Every identified parameter and load event within 5 % of the sim truth (and within 4σ: the
// σ are honest), on each shipped exercise, from the robots' true dynamics. The parameters a
// session does not determine are fixed at the prior and not counted: which they are is
// printed (and in the README).
TEST(ArmFit, RecoversTheSimArmOnEachShippedExercise) {
  SetSolverLogging(false);
  for (const std::string exercise : {"elbow_flexion", "shoulder_sweep", "combined_reach"}) {
    ArmFitRequest req;
    req.session = Captured(exercise);
    req.out = Root() / ("arm_" + exercise);
    const ArmFitOutcome o = FitArmSession(req);
    std::cout << "\n"
              << exercise << ": verdict " << (o.accepted ? "accepted" : "rejected") << ", free run "
              << o.fit.free_run_rms << " N = " << o.fit.validation_ratio << "x residual "
              << o.fit.residual_rms << " N\n"
              << FormatArmTable(o.fit);
    for (const auto& p : o.fit.problems) std::cout << "reason: " << p << "\n";
    EXPECT_TRUE(o.accepted) << exercise;
    ASSERT_TRUE(o.fit.truth);
    for (int p = 0; p < kNumArmParams; ++p) {
      if (!o.fit.identified[p]) continue;
      const double t = (*o.fit.truth)[p];
      EXPECT_NEAR(o.fit.estimate[p], t, 0.05 * std::abs(t))
          << exercise << " " << ArmParamTable()[p].name;
      EXPECT_NEAR(o.fit.estimate[p], t, 4.0 * o.fit.sigma[p])
          << exercise << " " << ArmParamTable()[p].name;
    }
    // The tissue stiffness of at least one cuff and the elbow's load are always determined.
    EXPECT_TRUE(o.fit.identified[kArmK2]) << exercise;
    for (const ArmEventFit& e : o.fit.events) {
      EXPECT_TRUE(e.identified) << exercise;
      EXPECT_NEAR(e.estimate, e.event.value, 0.05 * std::abs(e.event.value)) << exercise;
      EXPECT_NEAR(e.estimate, e.event.value, 4.0 * e.sigma) << exercise;
    }
    // arm.yaml says what produced it and how it fared.
    const std::string yaml = ReadAll(req.out / "arm.yaml");
    EXPECT_NE(yaml.find("verdict: accepted"), std::string::npos);
    EXPECT_NE(yaml.find("exercise: " + exercise), std::string::npos);
    EXPECT_NE(yaml.find("sim truth"), std::string::npos);
    EXPECT_TRUE(fs::exists(req.out / "arm_report.md"));
    EXPECT_TRUE(fs::exists(req.out / "arm_fit.csv"));
    EXPECT_FALSE(fs::exists(req.out / "arm.yaml.tmp"));
  }
}

// The prior is the truth on the sim, so the parameters fixed at it are right by construction.
// With a prior 30 % off in every parameter (what an anthropometric table may miss by: the
// body mass, and with it every segment's mass and inertia), the fit fixes what it cannot
// determine at those wrong values. On each shipped exercise it must then either stay within
// 5 % of the truth on what it calls identified, or be rejected with a reason naming the
// prior: never an accepted wrong arm. The inertia's coordinates p1/p2 and rho do not depend
// on the body mass, so fixing them is harmless; a stiffness fixed 30 % off is not, and the
// gate sees it (its rough free estimate is many σ from the prior). Measured: README
// "fhc-fit arm".
// The README's workflow: a session under the paper's (default) fuzzy coordinator, the true
// prior. Releasing a parameter fixed at the prior measures it only roughly (d1 lands 4.6σ
// from its true prior here and moves p2 by 2.8σ): the prior check must not reject the truth.
TEST(ArmFit, TheTruePriorIsAcceptedOnASessionUnderTheFuzzyCoordinator) {
  SetSolverLogging(false);
  ArmFitRequest req;
  req.session = Captured("combined_reach", 0.0, "fuzzy");
  req.out = Root() / "arm_combined_reach_fuzzy";
  const ArmFitOutcome o = FitArmSession(req);
  for (const auto& p : o.fit.problems) std::cout << "reason: " << p << "\n";
  EXPECT_TRUE(o.accepted);
  ASSERT_TRUE(o.fit.truth);
  for (int p = 0; p < kNumArmParams; ++p) {
    if (!o.fit.identified[p]) continue;
    const double t = (*o.fit.truth)[p];
    EXPECT_NEAR(o.fit.estimate[p], t, 0.05 * std::abs(t)) << ArmParamTable()[p].name;
  }
}

TEST(ArmFit, APriorOffBy30PercentIsNeverPassedOffAsTheArm) {
  SetSolverLogging(false);
  for (const std::string exercise : {"elbow_flexion", "shoulder_sweep", "combined_reach"}) {
    const session::Session s = session::ReadSession(Captured(exercise));
    const model::RigParams rig =
        experiment::SimRigFor(experiment::ReadSessionConfig(s).config);  // with its load event
    ASSERT_EQ(rig.load_events.size(), 1u);
    const std::array<model::RobotModel, 2> models = {model::MakeRobotModel(rig.robot[0]),
                                                     model::MakeRobotModel(rig.robot[1])};
    const ArmSeries data = MakeArmSeries(s.records, rig, models, true);
    model::ArmParams prior = rig.arm;
    prior.upper_arm.mass *= 1.3;
    prior.upper_arm.inertia *= 1.3;
    prior.forearm.mass *= 1.3;
    prior.forearm.inertia *= 1.3;
    prior.joint_stiffness *= 1.3;
    prior.joint_damping *= 1.3;
    for (double& k : prior.tissue_stiffness) k *= 1.3;
    for (double& d : prior.tissue_damping) d *= 1.3;
    ArmFitResult fit = FitArm(data, prior, rig.load_events);
    fit.truth = ArmVectorOf(rig.arm);
    std::cout << exercise << ", prior 30 % off:\n" << FormatArmTable(fit);
    for (const auto& c : fit.fixed_checks) {
      std::cout << "fixed " << c.name << ": free " << c.free_estimate << " +- " << c.free_sigma
                << ", prior " << c.prior << "\n";
    }
    for (const auto& p : fit.problems) std::cout << "reason: " << p << "\n";
    // Whatever the verdict, M(θ) is positive definite: the solver cannot leave physical arms.
    EXPECT_GT(fit.estimate[kArmP1] * fit.estimate[kArmP2],
              fit.estimate[kArmP3] * fit.estimate[kArmP3])
        << exercise;
    if (!fit.problems.empty()) {
      // Rejected: nothing is claimed, and the reason says the prior is what is wrong.
      const bool names_prior =
          std::any_of(fit.problems.begin(), fit.problems.end(), [](const std::string& p) {
            return p.find("the prior does not fit this arm") != std::string::npos;
          });
      EXPECT_TRUE(names_prior) << exercise;
      continue;
    }
    for (int p = 0; p < kNumArmParams; ++p) {
      if (!fit.identified[p]) continue;
      const double t = (*fit.truth)[p];
      EXPECT_NEAR(fit.estimate[p], t, 0.05 * std::abs(t))
          << exercise << " " << ArmParamTable()[p].name;
    }
  }
}

// σ of p1, p2, p3 come from the fit's inertia coordinates by the delta method; checked here
// against Monte-Carlo: coordinates drawn from their reported covariance, mapped to p by the
// fit's own mapping, the sample σ of each p within 5 % of the reported one. Shoulder_sweep
// with the 2 % rule relaxed to 5 % keeps p1/p2 free besides p2, so p1 and p3 carry two
// coordinates' (correlated) errors.
TEST(ArmFit, InertiaSigmaByTheDeltaMethodMatchesMonteCarlo) {
  SetSolverLogging(false);
  const session::Session s = session::ReadSession(Captured("shoulder_sweep"));
  const model::RigParams rig = experiment::SimRigFor(experiment::ReadSessionConfig(s).config);
  const std::array<model::RobotModel, 2> models = {model::MakeRobotModel(rig.robot[0]),
                                                   model::MakeRobotModel(rig.robot[1])};
  const ArmSeries data = MakeArmSeries(s.records, rig, models, true);
  ArmFitOptions o;
  o.max_relative_sigma = 0.05;
  const ArmFitResult fit = FitArm(data, rig.arm, rig.load_events, o);
  std::cout << FormatArmTable(fit);
  ASSERT_TRUE(fit.covariance_ok);
  ASSERT_TRUE(fit.coordinates_free[kArmP2]);
  ASSERT_TRUE(fit.coordinates_free[kArmP1]) << "p1/p2 fixed even at 5 %: the check is weak";
  const Eigen::Matrix3d cov = fit.coordinates_covariance;
  // Cholesky of the covariance over the free coordinates (fixed ones have zero rows).
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  std::vector<int> free;
  for (int i = 0; i < 3; ++i) {
    if (fit.coordinates_free[i]) free.push_back(i);
  }
  Eigen::MatrixXd sub(free.size(), free.size());
  for (std::size_t a = 0; a < free.size(); ++a) {
    for (std::size_t b = 0; b < free.size(); ++b) sub(a, b) = cov(free[a], free[b]);
  }
  const Eigen::MatrixXd ls = sub.llt().matrixL();
  for (std::size_t a = 0; a < free.size(); ++a) {
    for (std::size_t b = 0; b < free.size(); ++b) l(free[a], free[b]) = ls(a, b);
  }
  std::mt19937_64 rng(20);
  std::normal_distribution<double> normal;
  const int n = 40000;
  std::array<double, 3> sum{}, sum2{};
  ArmVector u = ArmFitCoordinates(fit.estimate);
  for (int i = 0; i < 3; ++i) u[i] = fit.coordinates[i];
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d z(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d du = l * z;
    ArmVector draw = u;
    for (int i = 0; i < 3; ++i) draw[i] += du(i);
    const ArmVector p = ArmPhysical(draw);
    for (int i = 0; i < 3; ++i) {
      sum[i] += p[i];
      sum2[i] += p[i] * p[i];
    }
  }
  for (int i = 0; i < 3; ++i) {
    const double mean = sum[i] / n;
    const double sd = std::sqrt(std::max(0.0, sum2[i] / n - mean * mean));
    std::cout << ArmParamTable()[i].name << ": delta sigma " << fit.sigma[i] << ", Monte-Carlo "
              << sd << "\n";
    EXPECT_NEAR(fit.sigma[i], sd, 0.05 * sd) << ArmParamTable()[i].name;
    EXPECT_GT(sd, 0.0);
  }
  // p1's σ is not p2's scaled by the ratio: the ratio's own error shows.
  EXPECT_GT(fit.sigma[kArmP1] / fit.estimate[kArmP1],
            1.05 * fit.sigma[kArmP2] / fit.estimate[kArmP2]);
}

// The load event's time estimated (ArmFitOptions::estimate_load_time): on each shipped
// exercise, with the config's time 0.3 s late (a therapist's note of when the load was
// added), the profile finds the sim's true time within 75 ms and within its stated
// resolution (the force estimate's low-pass, 0.1 s) + 4σ + the RK4 step, and the refit at
// that time recovers the load within 5 %. An event the
// data do not show (a second torque event at 5 s whose value the data put at 0) is "not
// detected" and the fit is rejected saying so: never an invented time.
TEST(ArmFit, EstimatesTheLoadEventTime) {
  SetSolverLogging(false);
  ArmFitOptions o;
  o.estimate_load_time = true;
  for (const std::string exercise : {"elbow_flexion", "shoulder_sweep", "combined_reach"}) {
    const session::Session s = session::ReadSession(Captured(exercise));
    const model::RigParams rig = experiment::SimRigFor(experiment::ReadSessionConfig(s).config);
    ASSERT_EQ(rig.load_events.size(), 1u);
    const std::array<model::RobotModel, 2> models = {model::MakeRobotModel(rig.robot[0]),
                                                     model::MakeRobotModel(rig.robot[1])};
    const ArmSeries data = MakeArmSeries(s.records, rig, models, true);
    const double truth = rig.load_events[0].time;
    std::vector<model::LoadEvent> late = rig.load_events;
    late[0].time += 0.3;
    ArmFitResult fit = FitArm(data, rig.arm, late, o);
    fit.truth = ArmVectorOf(rig.arm);
    ASSERT_EQ(fit.events.size(), 1u);
    const ArmEventTime& t = fit.events[0].time;
    std::cout << exercise << ": configured " << t.configured << " s, estimated " << t.time << " +- "
              << t.sigma << " s (truth " << truth << ", error " << 1000.0 * (t.time - truth)
              << " ms), detection " << t.detection_sigma << " sigma, " << t.candidates
              << " candidates; load " << fit.events[0].estimate << "\n";
    for (const auto& p : fit.problems) std::cout << "reason: " << p << "\n";
    EXPECT_TRUE(t.estimated);
    EXPECT_TRUE(t.detected) << exercise;
    EXPECT_FALSE(t.at_edge) << exercise;
    EXPECT_NEAR(t.time, truth, 0.075) << exercise;
    EXPECT_NEAR(t.time, truth, t.resolution + 4.0 * t.sigma + t.step) << exercise;
    EXPECT_DOUBLE_EQ(fit.events[0].event.time, t.time);
    EXPECT_TRUE(fit.problems.empty()) << exercise;
    EXPECT_NEAR(fit.events[0].estimate, rig.load_events[0].value,
                0.05 * std::abs(rig.load_events[0].value))
        << exercise;
  }
  // No change at 5 s: not detected, the fit says so.
  const session::Session s = session::ReadSession(Captured("elbow_flexion"));
  const model::RigParams rig = experiment::SimRigFor(experiment::ReadSessionConfig(s).config);
  const std::array<model::RobotModel, 2> models = {model::MakeRobotModel(rig.robot[0]),
                                                   model::MakeRobotModel(rig.robot[1])};
  const ArmSeries data = MakeArmSeries(s.records, rig, models, true);
  std::vector<model::LoadEvent> events = rig.load_events;
  model::LoadEvent phantom = events[0];
  phantom.time = 5.0;
  phantom.value = 1.0;  // what the therapist thought was added
  events.insert(events.begin(), phantom);
  const ArmFitResult fit = FitArm(data, rig.arm, events, o);
  ASSERT_EQ(fit.events.size(), 2u);
  std::cout << "phantom event: detection " << fit.events[0].time.detection_sigma
            << " sigma; real: " << fit.events[1].time.time << " s, "
            << fit.events[1].time.detection_sigma << " sigma\n";
  for (const auto& p : fit.problems) std::cout << "reason: " << p << "\n";
  EXPECT_FALSE(fit.events[0].time.detected);
  EXPECT_DOUBLE_EQ(fit.events[0].event.time, 5.0);  // the configured time, marked not estimated
  EXPECT_TRUE(fit.events[1].time.detected);
  EXPECT_TRUE(std::any_of(fit.problems.begin(), fit.problems.end(), [](const std::string& p) {
    return p.find("load event 1: no change of the arm's load is detectable") != std::string::npos;
  }));
  EXPECT_NE(FormatArmTable(fit).find("NOT ESTIMATED: no change detected"), std::string::npos);
}

// A plant whose drive gain k2 is 20 % low (every drive torque of joint 2 wrong by 20 %), or
// whose inertias are doubled: the load torques carry errors no arm explains, and the fit must
// not pass them off as an arm. The command line exits 65 with arm.yaml marked rejected; with
// the true plant from a file it accepts. (A plant's inertias 20 % off are NOT detected: the
// arm's p2 and κs absorb ΔM·q̈, README "fhc-fit arm".)
TEST(ArmFit, AWrongPlantIsRejected) {
  SetSolverLogging(false);
  const fs::path session = Captured("combined_reach");
  std::string text;
  const fs::path good = Root() / "cli_good";
  EXPECT_EQ(
      RunFit({"arm", session.string(), "--plant", WritePlant(1.0).string(), "--out", good.string()},
             &text),
      ExitCode::kOk)
      << text;
  EXPECT_NE(text.find("verdict: accepted"), std::string::npos) << text;
  EXPECT_NE(ReadAll(good / "arm.yaml").find("plant_1.000000_1.000000.yaml"), std::string::npos);
  // fhc-plot arm draws the free run beside the report: a PNG and an SVG whose title names the
  // exercise and the verdict.
  auto plot = [](const fs::path& dir) {
    return testing::RunCommand(commands::RunPlot, "fhc-plot",
                               {"arm", dir.string(), "--out", dir.string(), "-q"})
        .code;
  };
  ASSERT_EQ(plot(good), ExitCode::kOk);
  EXPECT_EQ(ReadAll(good / "arm_fit.png").substr(1, 3), "PNG");
  EXPECT_NE(ReadAll(good / "arm_fit.svg").find("combined_reach — verdict accepted"),
            std::string::npos);
  // Never overwritten without --force.
  EXPECT_EQ(RunFit({"arm", session.string(), "--plant", WritePlant(1.0).string(), "--out",
                    good.string()}),
            ExitCode::kCantCreate);

  for (const auto& [inertia, gain] : {std::pair{1.0, 0.8}, std::pair{2.0, 1.0}}) {
    const fs::path bad = Root() / ("cli_bad_" + std::to_string(inertia));
    EXPECT_EQ(RunFit({"arm", session.string(), "--plant", WritePlant(inertia, gain).string(),
                      "--out", bad.string()},
                     &text),
              ExitCode::kDataError)
        << text;
    std::cout << text;
    EXPECT_NE(text.find("verdict: rejected"), std::string::npos) << text;
    EXPECT_NE(ReadAll(bad / "arm.yaml").find("verdict: rejected"), std::string::npos);
    ASSERT_EQ(plot(bad), ExitCode::kOk);
    EXPECT_NE(ReadAll(bad / "arm_fit.svg").find("REJECTED"), std::string::npos);
  }
}

// A session with the arm detached has no arm to identify: refused before any fit, nothing
// written; so is a plant marked rejected, and a call without the robots' dynamics.
TEST(ArmFit, ADetachedArmSessionIsRefused) {
  const fs::path session = Captured("excitation", 5.0);
  const fs::path out = Root() / "detached";
  std::string text;
  EXPECT_EQ(RunFit({"arm", session.string(), "--sim-truth", "--out", out.string()}, &text),
            ExitCode::kDataError);
  EXPECT_NE(text.find("arm detached"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out / "arm.yaml"));
  EXPECT_EQ(RunFit({"arm", Captured("combined_reach").string(), "--out", out.string()}),
            ExitCode::kUsage);
  EXPECT_EQ(RunFit({"arm", "--help"}, &text), ExitCode::kOk);
  EXPECT_NE(text.find("fhc-fit arm"), std::string::npos);
}

}  // namespace
}  // namespace fhc::ident
