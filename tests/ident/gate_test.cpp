// The fit quality gate through fhc-fit's command line, on a matrix of sessions the test
// captures on the simulated rig (the README's "Fit quality gate" table): excitations at the
// default and at a drawn truth are accepted with every parameter within 4σ of the truth;
// arm-attached exercises of each shipped kind, an excitation cut to 2 s and an excitation
// with robot 2 still are refused before the fit with their reason; a forced rejected plant
// is marked so and fhc-replay's plant reader and fhc-tune refuse it without --force.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/model/rig.h"
#include "fhc/replay/fitted_plant.h"
#include "fhc/rig/capture.h"
#include "run_command.h"
#include "sim_truth_plant.h"

namespace fhc::ident {
namespace {

namespace fs = std::filesystem;

using CliRun = testing::CliOutcome;

CliRun Fit(std::vector<std::string> args) {
  return testing::RunCommand(commands::RunFit, "fhc-fit", std::move(args));
}

// ctest runs every case in a process of its own, so each case captures the (short, ≈ 0.2 s
// of CPU each) sessions it needs into its own directory, and removes them.
class FitGate : public ::testing::Test {
 protected:
  void SetUp() override {
    // The pid keeps concurrent runs (other build trees on the machine) apart.
    dir_ = fs::temp_directory_path() /
           ("fhc_fit_gate_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path root() const { return dir_; }
  fs::path Session(const std::string& name) const { return dir_ / name; }

  void Capture(const std::string& name, const std::string& exercise, double duration,
               std::vector<std::string> overrides = {}) const {
    rig::CaptureRequest c;
    c.sources.exercise = exercise;
    c.sources.overrides = std::move(overrides);
    c.coordinator = "none";
    c.pace = "free";
    c.duration = duration;
    c.out = Session(name);
    const rig::CaptureResult r = rig::RunCapture(c);
    ASSERT_EQ(r.status, session::SessionStatus::kComplete)
        << name << (r.trip ? rig::TripCauseName(r.trip->cause) : "");
  }

  // The shipped excitation with robot 2's cuff held at its first knot for the whole run.
  fs::path StillRobot2Csv() const {
    std::ifstream in(fs::path(FHC_SOURCE_DIR) / "data/trajectories/excitation.csv");
    const fs::path csv = dir_ / "still_robot2.csv";
    std::ofstream out(csv);
    std::string line, first_x2;
    // The "# key: value" attribute lines and the header are copied as they are.
    while (std::getline(in, line)) {
      out << line << '\n';
      if (!line.starts_with("#")) break;
    }
    while (std::getline(in, line)) {
      std::size_t comma = 0;
      for (int i = 0; i < 3; ++i) comma = line.find(',', comma) + 1;
      if (first_x2.empty()) first_x2 = line.substr(comma);
      out << line.substr(0, comma) << first_x2 << '\n';
    }
    return csv;
  }

 private:
  fs::path dir_;
};

// Accepted, and every free parameter within 4σ of the truth (σ finite and > 0).
void ExpectAcceptedWithinFourSigma(const fs::path& session, const fs::path& plant) {
  const CliRun r = Fit({session.string(), "--out", plant.string()});
  ASSERT_EQ(r.code, ExitCode::kOk) << r.message << r.err << r.out;
  EXPECT_NE(r.out.find("verdict: accepted\n"), std::string::npos) << r.out;
  const PlantFile file = ReadPlantFile(plant);
  EXPECT_EQ(file.verdict, "accepted");
  EXPECT_TRUE(file.reasons.empty());
  ASSERT_EQ(file.robots.size(), 2u);
  for (const RobotFit& f : file.robots) {
    for (int p = 0; p < kNumParams; ++p) {
      if (f.fixed[p]) continue;
      ASSERT_TRUE(f.truth.has_value());
      EXPECT_GT(f.sigma[p], 0.0) << ParamTable()[p].name;
      EXPECT_LE(std::abs(f.estimate[p] - (*f.truth)[p]), 4.0 * f.sigma[p])
          << session << " robot " << f.robot + 1 << " " << ParamTable()[p].name;
    }
  }
}

// 10 s of the 20 s excitation: enough for the 4σ bar on both robots, at half the fit time.
TEST_F(FitGate, ExcitationAtTheDefaultTruthIsAccepted) {
  Capture("excitation", "excitation", 10.0);
  ExpectAcceptedWithinFourSigma(Session("excitation"), root() / "excitation.yaml");
  // The same --out again: never overwritten without --force (73), never inside a session.
  const CliRun again =
      Fit({Session("excitation").string(), "--out", (root() / "excitation.yaml").string()});
  EXPECT_EQ(again.code, ExitCode::kCantCreate);
  EXPECT_NE(again.message.find("--force"), std::string::npos) << again.message;
  const CliRun inside = Fit({Session("excitation").string(), "--out",
                             (Session("excitation") / "samples.csv").string(), "--force"});
  EXPECT_EQ(inside.code, ExitCode::kUsage);
  EXPECT_NE(inside.message.find("inside the input session"), std::string::npos) << inside.message;
}

// A drawn truth: masses, rotor inertias, friction and drive constants off the defaults (the
// session's config is the truth fhc-fit compares with). A changed Coulomb level keeps the
// break-away peak equal to it: the identified model has no Stribeck term.
TEST_F(FitGate, ExcitationAtADrawnTruthIsAccepted) {
  Capture(
      "drawn", "excitation", 10.0,
      {"sim.robot1.joint1.link.mass=1.3", "sim.robot1.joint2.link.mass=0.55",
       "sim.robot1.joint1.rotor_inertia=4e-6", "sim.robot1.joint2.friction.coulomb=0.08",
       "sim.robot1.joint2.friction.stribeck_peak=0.08",
       "sim.robot1.joint2.drive.torque_constant=0.03", "sim.robot2.joint1.link.mass=0.9",
       "sim.robot2.joint2.drive.efficiency=0.6", "sim.robot2.joint1.friction.coulomb=0.09",
       "sim.robot2.joint1.friction.stribeck_peak=0.09", "sim.robot2.joint2.rotor_inertia=2.5e-6"});
  ExpectAcceptedWithinFourSigma(Session("drawn"), root() / "drawn.yaml");
}

// 5 s: before the exercises' load change at 10 s, so the arm is the reason.
TEST_F(FitGate, ArmAttachedExercisesAreRefusedBeforeTheFit) {
  for (const char* exercise : {"elbow_flexion", "shoulder_sweep", "combined_reach"}) {
    Capture(exercise, exercise, 5.0);
    const fs::path plant = root() / (std::string(exercise) + ".yaml");
    const CliRun r = Fit({Session(exercise).string(), "--robot", "1", "--out", plant.string()});
    EXPECT_EQ(r.code, ExitCode::kDataError) << exercise;
    EXPECT_NE(r.message.find("the arm was attached"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("fhc-fit excitation"), std::string::npos) << "remedy: " << r.message;
    EXPECT_EQ(r.out.find("robot 1 ("), std::string::npos) << "no fit ran: " << r.out;
    EXPECT_FALSE(fs::exists(plant)) << exercise;
  }
}

TEST_F(FitGate, ExcitationCutToTwoSecondsIsRefused) {
  Capture("excitation_2s", "excitation", 2.0);
  const fs::path plant = root() / "excitation_2s.yaml";
  const CliRun r = Fit({Session("excitation_2s").string(), "--out", plant.string()});
  EXPECT_EQ(r.code, ExitCode::kDataError);
  EXPECT_NE(r.message.find("too short"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("--exercise excitation"), std::string::npos) << r.message;
  EXPECT_FALSE(fs::exists(plant));
}

TEST_F(FitGate, SessionWithOneRobotStillIsRefusedNamingThatRobot) {
  Capture("still_robot2", StillRobot2Csv().string(), 10.0, {"exercise.arm_attached=false"});
  const fs::path plant = root() / "still.yaml";
  const CliRun r = Fit({Session("still_robot2").string(), "--out", plant.string()});
  EXPECT_EQ(r.code, ExitCode::kDataError);
  EXPECT_NE(r.message.find("robot 2 was still"), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find("robot 1"), std::string::npos) << "robot 1 moved: " << r.message;
  EXPECT_FALSE(fs::exists(plant));
}

// --force fits a refused session and writes the plant marked rejected (still exit 65).
// Equation error keeps it quick (its unconstrained estimate leaves the physical range, which
// the plant reader refuses on its own).
TEST_F(FitGate, ForcedFitOfARefusedSessionIsWrittenMarkedRejected) {
  Capture("elbow_flexion", "elbow_flexion", 5.0);
  const fs::path plant = root() / "forced.yaml";
  const CliRun r = Fit({Session("elbow_flexion").string(), "--robot", "1", "--method", "ee",
                        "--force", "--out", plant.string()});
  EXPECT_EQ(r.code, ExitCode::kDataError) << r.message;
  EXPECT_NE(r.out.find("verdict: rejected\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("reason: robot 1: the arm was attached"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("marked verdict: rejected"), std::string::npos) << r.err;
  const std::string text = testing::ReadAll(plant);
  EXPECT_NE(text.find("verdict: rejected"), std::string::npos) << text;
  EXPECT_NE(text.find("sigma: unavailable"), std::string::npos) << "equation error has no σ";
}

// A plant marked rejected (here the sim truth's own parameters, so only the mark differs):
// fhc-replay's plant and fhc-tune refuse it without their own --force and take it with it.
TEST_F(FitGate, RejectedPlantIsRefusedByReplayAndTuneWithoutForce) {
  PlantFile file = testing::SimTruthPlant();
  file.verdict = "rejected";
  file.reasons = {"robot 1: a reason the test wrote"};
  const fs::path plant = root() / "rejected.yaml";
  WritePlantFile(plant, file);
  std::string message;
  try {
    replay::FittedPlant refused(plant);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    message = e.what();
  }
  EXPECT_NE(message.find("a reason the test wrote"), std::string::npos) << message;
  EXPECT_NO_THROW(replay::FittedPlant(plant, replay::LoadSource::kAuto, true));

  const std::vector<std::string> tune = {"--exercise",
                                         "elbow_flexion",
                                         "--plant",
                                         plant.string(),
                                         "--set",
                                         "window.start=9.5",
                                         "--set",
                                         "window.end=10",
                                         "--set",
                                         "solver.max_iterations=0",
                                         "--free",
                                         "r_max",
                                         "-q",
                                         "--out",
                                         (root() / "tune").string()};
  const CliRun t = testing::RunCommand(commands::RunTune, "fhc-tune", tune);
  EXPECT_EQ(t.code, ExitCode::kDataError);
  EXPECT_NE(t.message.find("rejected"), std::string::npos) << t.message;
  EXPECT_NE(t.message.find("--force"), std::string::npos) << t.message;
  EXPECT_FALSE(fs::exists(root() / "tune")) << "nothing written";
  std::vector<std::string> forced = tune;
  forced.push_back("--force");
  const CliRun tf = testing::RunCommand(commands::RunTune, "fhc-tune", forced);
  EXPECT_EQ(tf.code, ExitCode::kOk) << tf.message;
}

}  // namespace
}  // namespace fhc::ident

namespace fhc::ident {
namespace {

// A σ the fit never computed (equation error, or a failed covariance) is written as
// "unavailable" and read back as NaN, never as 0; the verdict and reasons round-trip.
TEST(PlantFileGate, UnavailableSigmaAndVerdictRoundTrip) {
  const model::RigParams rig = model::DefaultRigParams();
  PlantFile plant;
  plant.method = "ee";
  plant.verdict = "rejected";
  plant.reasons = {"robot 1: reason one", "robot 1: reason two"};
  RobotFit fit;
  fit.robot = 0;
  fit.method = Method::kEquationError;
  fit.estimate = ParamsOf(model::MakeRobotModel(rig.robot[0]));
  fit.structure = StructureOf(rig.robot[0]);
  fit.fixed[kGain1] = true;
  plant.robots.push_back(fit);
  const fs::path path =
      fs::temp_directory_path() / ("fhc_gate_sigma_" + std::to_string(::getpid()) + ".yaml");
  WritePlantFile(path, plant);
  const PlantFile back = ReadPlantFile(path);
  EXPECT_EQ(back.verdict, "rejected");
  EXPECT_EQ(back.reasons, plant.reasons);
  ASSERT_EQ(back.robots.size(), 1u);
  EXPECT_EQ(back.robots[0].sigma[kGain1], 0.0);
  EXPECT_TRUE(std::isnan(back.robots[0].sigma[kP1]));
  std::string message;
  try {
    RequireAcceptedPlant(back, path, false);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    message = e.what();
  }
  EXPECT_NE(message.find("reason two"), std::string::npos) << message;
  EXPECT_NO_THROW(RequireAcceptedPlant(back, path, true));
  fs::remove(path);
}

}  // namespace
}  // namespace fhc::ident
