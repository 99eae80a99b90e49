// Identification tests: the default rig, a perturbed rig, and bad input. The excitation sessions
// are simulated with RigPlant (arm detached, 14-bit angles, ½-count noise) and recorded as
// TickRecords exactly as a capture session is; truth is the simulated rig's own model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "exit_code.h"
#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "fhc/ident/equation_error.h"
#include "fhc/ident/excitation.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/run_fit.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/ident/simulate.h"
#include "fhc/model/rng.h"
#include "fhc/session/session.h"
#include "fhc/session/writer.h"
#include "ident_support.h"

namespace fhc::ident {
namespace {

using ::fhc::ident::test_support::DrawRig;
using ::fhc::ident::test_support::RunFit;
using ::fhc::testing::CodeOf;

// 15 s at 1 kHz: long enough that every free parameter's σ is below ≈ 0.7 % with the
// last 25 % held out, short enough to keep the whole binary around a minute on 2 cores.
constexpr double kSessionSeconds = 15.0;

std::vector<session::TickRecord> Simulate(const model::RigParams& rig) {
  SimExcitationOptions o;
  o.excitation.duration = kSessionSeconds;
  return RecordSimExcitation(rig, o);
}

struct Split {
  RobotSeries train, held_out;
};

Split SplitSeries(const std::vector<session::TickRecord>& records, int robot) {
  const RobotSeries all = ExtractRobotSeries(records, robot, true);
  const std::size_t cut = all.size() * 3 / 4;
  return {Slice(all, 0, cut), Slice(all, cut, all.size())};
}

// The parameters a fit estimates (not fixed) must be within `rel` of the truth and, for
// output error, within 4σ.
void ExpectRecovered(const RobotFit& fit, const ParamVector& truth, double rel, bool check_sigma,
                     std::vector<int> skip = {}) {
  for (int p = 0; p < kNumParams; ++p) {
    if (fit.fixed[p] || std::find(skip.begin(), skip.end(), p) != skip.end()) continue;
    const std::string name(ParamTable()[p].name);
    EXPECT_NEAR(fit.estimate[p], truth[p], rel * std::abs(truth[p]))
        << "robot " << fit.robot + 1 << " " << name;
    if (check_sigma) {
      EXPECT_GT(fit.sigma[p], 0.0) << name;
      EXPECT_LE(std::abs(fit.estimate[p] - truth[p]), 4.0 * fit.sigma[p])
          << "robot " << fit.robot + 1 << " " << name << " sigma " << fit.sigma[p];
    }
  }
}

// ---------------------------------------------------------------------------------------
// Excitation.

TEST(Excitation, StaysWithinLimitsStartsAndEndsAtRestAndIsConsistentlyDifferentiated) {
  const model::RigParams rig = model::DefaultRigParams();
  ExcitationOptions o;
  o.duration = 12.0;
  const auto exc = DesignRigExcitation(rig, o);
  for (int r = 0; r < 2; ++r) {
    const model::ScaraGeometry& g = rig.robot[r].geometry;
    for (int j = 0; j < 2; ++j) {
      double max_speed = 0.0;
      const double c = exc[r].centre(j);
      for (double t = 0.0; t <= o.duration; t += 1e-3) {
        const JointReference x = exc[r].Evaluate(j, t);
        EXPECT_LE(std::abs(x.q - c), o.amplitude[j] + 1e-9);
        EXPECT_GE(x.q, g.q_min(j) + o.limit_margin - 1e-9);
        EXPECT_LE(x.q, g.q_max(j) - o.limit_margin + 1e-9);
        max_speed = std::max(max_speed, std::abs(x.qd));
        // Central differences (h = 1e-5 s) as the oracle of the analytic derivatives;
        // their truncation error h²/6·q''' is < 1e-7 for these amplitudes.
        if (t > 1e-3 && t < o.duration - 1e-3) {
          const double h = 1e-5;
          const JointReference a = exc[r].Evaluate(j, t - h), b = exc[r].Evaluate(j, t + h);
          EXPECT_NEAR(x.qd, (b.q - a.q) / (2 * h), 1e-6);
          // The fade's third derivative jumps where the ramp ends; a difference straddling
          // that point errs by ≈ h·Δq''' ≈ 1e-5·30.
          EXPECT_NEAR(x.qdd, (b.qd - a.qd) / (2 * h), 1e-3);
        }
      }
      // Scaled so that one of the two limits is met exactly (to the 1 ms design grid).
      EXPECT_LE(max_speed, o.max_speed[j] + 1e-6);
      const JointReference start = exc[r].Evaluate(j, 1e-6),
                           end = exc[r].Evaluate(j, o.duration - 1e-6);
      EXPECT_NEAR(start.q, c, 1e-9);
      EXPECT_NEAR(start.qd, 0.0, 1e-6);
      EXPECT_NEAR(end.q, c, 1e-6);
      EXPECT_NEAR(end.qd, 0.0, 1e-6);
    }
  }
}

TEST(Excitation, RefusesInconsistentOptionsAndPosturesAtAStop) {
  const model::RigParams rig = model::DefaultRigParams();
  const model::ScaraGeometry& g = rig.robot[0].geometry;
  ExcitationOptions o;
  o.max_frequency = 0.1;  // below 2·f0: no harmonic for joint 2
  EXPECT_THROW(DesignExcitation(g, model::Vector2(0, 1), o), Error);
  o = ExcitationOptions{};
  o.fade = 11.0;
  EXPECT_THROW(DesignExcitation(g, model::Vector2(0, 1), o), Error);
  o = ExcitationOptions{};
  try {
    DesignExcitation(g, model::Vector2(g.q_max(0) - 0.15, 1.0), o);
    FAIL() << "a posture 0.05 rad from the usable range's end must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("joint1"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------
// Parameter map: ToRobotModel(ParamsOf(m)) must be the same dynamics as m, currents included.

TEST(Parameters, MapRoundTripReproducesTheRigModelsStateEquation) {
  const model::RobotModel truth = model::MakeRobotModel(model::DefaultRigParams().robot[0]);
  const RobotStructure s = StructureOf(model::DefaultRigParams().robot[0]);
  const model::RobotModel back = ToRobotModel(ParamsOf(truth), s);
  model::NormalSampler noise(7);
  for (int i = 0; i < 200; ++i) {
    model::RobotState x;
    x.q = model::Vector2(noise.Next(), 1.5 * noise.Next());
    x.qd = model::Vector2(noise.Next(), 2.0 * noise.Next());
    x.current = model::Vector2(3.0 * noise.Next(), 3.0 * noise.Next());
    const model::Vector2 volts(8.0 * noise.Next(), 8.0 * noise.Next());
    const model::Vector2 zero = model::Vector2::Zero();
    const auto a = model::RobotStateDerivative(truth, x, volts, zero);
    const auto b = model::RobotStateDerivative(back, x, volts, zero);
    // Kt and G come back through a square root: agreement to rounding (1e-12 relative).
    EXPECT_NEAR((a.qd - b.qd).norm(), 0.0, 1e-10 * (1.0 + a.qd.norm()));
    EXPECT_NEAR((a.current - b.current).norm(), 0.0, 1e-10 * (1.0 + a.current.norm()));
  }
}

// ---------------------------------------------------------------------------------------
// Default rig.

class DefaultRigFit : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_ = new model::RigParams(model::DefaultRigParams());
    records_ = new std::vector<session::TickRecord>(Simulate(*rig_));
  }
  static void TearDownTestSuite() {
    delete rig_;
    delete records_;
  }
  static model::RigParams* rig_;
  static std::vector<session::TickRecord>* records_;
};
model::RigParams* DefaultRigFit::rig_ = nullptr;
std::vector<session::TickRecord>* DefaultRigFit::records_ = nullptr;

TEST_F(DefaultRigFit, OutputErrorRecoversEveryParameterWithin2PercentAnd4Sigma) {
  for (int r = 0; r < 2; ++r) {
    const Split data = SplitSeries(*records_, r);
    const ParamVector truth = ParamsOf(model::MakeRobotModel(rig_->robot[r]));
    const RobotFit fit = FitRobot(data.train, data.held_out, *rig_, r, FitOptions{}, truth);
    SCOPED_TRACE(FormatFitTable(fit));
    ExpectRecovered(fit, truth, 0.02, true);
    ASSERT_TRUE(fit.oe.has_value());
    EXPECT_TRUE(fit.oe->covariance_ok);
    // The model reaches the noise: residual variance in units of σ_q² within 5 % of 1.
    EXPECT_NEAR(fit.oe->residual_variance, 1.0, 0.05);
    // Held-out free run: within 2× the sensor noise floor, in rad and in mm at the cuff.
    EXPECT_LE(fit.validation.free_run_rms, 2.0 * fit.validation.noise_floor);
    EXPECT_LE(fit.validation.free_run_rms_mm, 2.0 * fit.validation.noise_floor_mm);
    EXPECT_GT(fit.validation.nrmse_fit_percent[0], 99.0);
    EXPECT_GT(fit.validation.nrmse_fit_percent[1], 99.0);
  }
}

TEST_F(DefaultRigFit, EquationErrorAloneIsWithin5Percent) {
  for (int r = 0; r < 2; ++r) {
    const Split data = SplitSeries(*records_, r);
    const ParamVector truth = ParamsOf(model::MakeRobotModel(rig_->robot[r]));
    FitOptions o;
    o.method = Method::kEquationError;
    const RobotFit fit = FitRobot(data.train, data.held_out, *rig_, r, o, truth);
    SCOPED_TRACE(FormatFitTable(fit));
    ExpectRecovered(fit, truth, 0.05, false);
    // A well-excited session: far from the refusal limit.
    EXPECT_LT(fit.ee.condition_number, 1e3);
  }
}

TEST_F(DefaultRigFit, PlantFileRoundTripsAndRefusesAnotherRig) {
  const Split data = SplitSeries(*records_, 0);
  FitOptions o;
  o.method = Method::kEquationError;  // the file format does not depend on the method
  PlantFile plant;
  plant.source_session = "sim";
  plant.validation_session = "sim (last 25 %)";
  plant.method = "ee";
  plant.robots.push_back(FitRobot(data.train, data.held_out, *rig_, 0, o));
  plant.robots.push_back(plant.robots.front());
  plant.robots.back().robot = 1;
  const auto path = std::filesystem::temp_directory_path() / "fhc_ident_plant_test.yaml";
  WritePlantFile(path, plant);
  const auto models = LoadPlantModels(path, *rig_);
  const model::RobotModel expected =
      ToRobotModel(plant.robots[0].estimate, plant.robots[0].structure);
  EXPECT_EQ(models[0].inertia.p1, expected.inertia.p1);  // 17 digits: exact round trip
  EXPECT_EQ(models[0].drive[1].torque_constant, expected.drive[1].torque_constant);
  EXPECT_EQ(models[0].friction[0].coulomb, expected.friction[0].coulomb);
  const PlantFile back = ReadPlantFile(path);
  ASSERT_EQ(back.robots.size(), 2u);
  EXPECT_EQ(back.robots[0].estimate, plant.robots[0].estimate);
  EXPECT_EQ(back.robots[0].fixed, plant.robots[0].fixed);

  model::RigParams other = *rig_;
  other.robot[1].drive[0].gear_ratio = 100.0;
  try {
    LoadPlantModel(path, other, 1);
    FAIL() << "a plant fitted with N = 224 must not load onto a rig with N = 100";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_NE(std::string(e.what()).find("gear_ratio"), std::string::npos) << e.what();
  }
  // A duplicated key (yaml-cpp would answer with the first) or a second document is refused.
  {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    const std::string original = text.str();
    const auto bad = std::filesystem::temp_directory_path() / "fhc_ident_plant_dup.yaml";
    std::ofstream(bad) << original << "fhc_plant: 2\n";
    try {
      ReadPlantFile(bad);
      FAIL() << "a duplicate top-level key was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataError);
      EXPECT_NE(std::string(e.what()).find("fhc_plant: duplicate key (first given at line"),
                std::string::npos)
          << e.what();
    }
    std::ofstream(bad) << original << "---\nfhc_plant: 2\n";
    try {
      ReadPlantFile(bad);
      FAIL() << "a second document was ignored";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataError);
      EXPECT_NE(std::string(e.what()).find("a second YAML document"), std::string::npos)
          << e.what();
    }
    std::filesystem::remove(bad);
  }
  std::filesystem::remove(path);
  EXPECT_EQ(
      [&] {
        try {
          ReadPlantFile(path);
        } catch (const Error& e) {
          return e.code();
        }
        return ExitCode::kOk;
      }(),
      ExitCode::kNoInput);
}

// ---------------------------------------------------------------------------------------
// Truth drawn up to ±40 % from the defaults. Every estimated parameter
// starts from the equation-error fit, which uses no prior value of any of them; the fit is
// given the true values of the parameters it holds fixed (k1, the torque scale a lab reads
// off its data sheets, and b1, b2), as a lab's config would carry them.

class DrawnTruthFit : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(DrawnTruthFit, SameBarsHoldWithoutStartingAtTheTruth) {
  const model::RigParams truth_rig = DrawRig(GetParam());
  // The lab's config knows its amplifier gains: they define the logged motor volts
  // (u = G·DAQ volts), which the fit turns back into DAQ volts.
  model::RigParams config = model::DefaultRigParams();
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) {
      config.robot[r].drive[j].amplifier_gain = truth_rig.robot[r].drive[j].amplifier_gain;
    }
  }
  const auto records = Simulate(truth_rig);
  for (int r = 0; r < 2; ++r) {
    const Split data = SplitSeries(records, r);
    const ParamVector truth = ParamsOf(model::MakeRobotModel(truth_rig.robot[r]));
    FitOptions o;
    o.fix["k1"] = truth[kGain1];
    o.fix["b1"] = truth[kViscous1];
    o.fix["b2"] = truth[kViscous2];
    const RobotFit oe = FitRobot(data.train, data.held_out, config, r, o, truth);
    SCOPED_TRACE(FormatFitTable(oe));
    ExpectRecovered(oe, truth, 0.02, true);
    EXPECT_LE(oe.validation.free_run_rms, 2.0 * oe.validation.noise_floor);
    EXPECT_LE(oe.validation.free_run_rms_mm, 2.0 * oe.validation.noise_floor_mm);
    // The equation-error start alone (the output-error fit's only initial guess).
    RobotFit ee_only;
    ee_only.robot = r;
    ee_only.fixed = oe.fixed;
    ee_only.estimate = oe.ee.theta;
    ee_only.truth = truth;
    ee_only.method = Method::kEquationError;
    SCOPED_TRACE(FormatFitTable(ee_only));
    // Bar: 5 %. Measured with the 20 Hz regressor filter: ≤ 3.9 % on every parameter
    // of both draws (the former 10 Hz filter left up to 9 % on τc2 and 6 % on Jr2).
    ExpectRecovered(ee_only, truth, 0.05, false);
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, DrawnTruthFit, ::testing::Values(11u, 23u));

// ---------------------------------------------------------------------------------------
// Bad input.

std::string FitHelpText() { return commands::Info(commands::Tool::kFit).table->HelpText(); }

TEST(BadInput, RobotThatNeverMovedIsRefusedWithTheConditionNumber) {
  model::RigParams rig = model::DefaultRigParams();
  rig.arm_attached = false;
  model::RigPlant plant(rig);
  std::vector<session::TickRecord> records(6000);
  const model::AdcCalibration cal = model::NominalCalibration(rig.sensor[0][0]);
  for (std::size_t k = 0; k < records.size(); ++k) {
    records[k].t = 1e-3 * static_cast<double>(k);
    const model::RigCounts counts = plant.ReadCounts();
    for (int j = 0; j < 2; ++j) records[k].robot[0].q[j] = model::CountsToAngle(cal, counts[0][j]);
    plant.Step({model::Vector2::Zero(), model::Vector2::Zero()});
  }
  const RobotSeries s = ExtractRobotSeries(records, 0, false);
  std::string msg;
  EXPECT_EQ(CodeOf([&] { FitRobot(s, s, rig, 0, FitOptions{}); }, &msg), ExitCode::kDataError);
  EXPECT_NE(msg.find("unidentifiable"), std::string::npos) << msg;
  EXPECT_NE(msg.find("condition number"), std::string::npos) << msg;
}

TEST(BadInput, OnlyOneJointMovingIsRefusedToo) {
  // Joint 2 held still: p2, p3, Jr2 and the joint-2 drive cannot be told apart.
  model::RigParams rig = model::DefaultRigParams();
  SimExcitationOptions o;
  o.excitation.duration = 6.0;
  auto records = RecordSimExcitation(rig, o);
  for (auto& rec : records) {
    rec.robot[0].q[1] = records.front().robot[0].q[1];
    rec.robot[0].u[1] = 0.0;
  }
  const RobotSeries s = ExtractRobotSeries(records, 0, false);
  std::string msg;
  EXPECT_EQ(CodeOf([&] { FitRobot(s, s, rig, 0, FitOptions{}); }, &msg), ExitCode::kDataError);
  EXPECT_NE(msg.find("condition number"), std::string::npos) << msg;
}

TEST(BadInput, NanRowsShortSessionsAndBrokenTimeAreRefusedByName) {
  std::vector<session::TickRecord> records(6000);
  for (std::size_t k = 0; k < records.size(); ++k) records[k].t = 1e-3 * static_cast<double>(k);
  std::string msg;
  auto nan = records;
  nan[1234].robot[1].u[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(CodeOf([&] { ExtractRobotSeries(nan, 1, false); }, &msg), ExitCode::kDataError);
  EXPECT_NE(msg.find("r2_u1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("row 1234"), std::string::npos) << msg;

  const std::vector<session::TickRecord> short_session(records.begin(), records.begin() + 2000);
  EXPECT_EQ(CodeOf([&] { ExtractRobotSeries(short_session, 0, false); }, &msg),
            ExitCode::kDataError);
  EXPECT_NE(msg.find("too short"), std::string::npos) << msg;

  auto gap = records;
  for (std::size_t k = 3000; k < gap.size(); ++k) gap[k].t += 0.05;  // 50 missed ticks
  EXPECT_EQ(CodeOf([&] { ExtractRobotSeries(gap, 0, false); }, &msg), ExitCode::kDataError);
  EXPECT_NE(msg.find("uniform"), std::string::npos) << msg;

  EXPECT_EQ(CodeOf([&] { ExtractRobotSeries({}, 0, false); }), ExitCode::kDataError);
}

TEST(BadInput, SessionWithAMissingColumnIsRefusedByTheReader) {
  // A samples.csv whose header lacks r1_u1: the session reader names the column.
  const auto dir = std::filesystem::temp_directory_path() / "fhc_ident_missing_column";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::string header;
  std::string row;
  for (const session::Column& c : session::Columns(false)) {
    if (c.name == "r1_u1") continue;
    header += (header.empty() ? "" : ",") + c.name;
    row += std::string(row.empty() ? "" : ",") + "0";
  }
  {
    std::ofstream csv(dir / "samples.csv");
    csv << header << "\n" << row << "\n";
  }
  // Take session.yaml from a real writer so only the column is wrong.
  {
    const auto good = std::filesystem::temp_directory_path() / "fhc_ident_good_session";
    std::filesystem::remove_all(good);
    session::SessionMetadata meta;
    auto writer = session::SessionWriter::Open(good, meta, true);
    writer->Close(session::SessionStatus::kComplete);
    std::filesystem::copy_file(good / "session.yaml", dir / "session.yaml",
                               std::filesystem::copy_options::overwrite_existing);
    std::filesystem::remove_all(good);
  }
  std::string msg;
  EXPECT_EQ(CodeOf([&] { session::ReadSession(dir); }, &msg), ExitCode::kDataError);
  EXPECT_NE(msg.find("r1_u1"), std::string::npos) << msg;
  std::filesystem::remove_all(dir);
}

TEST(BadInput, CommandLineErrorsAreUsageErrors) {
  EXPECT_EQ(RunFit({"fhc-fit", "--help"}), ExitCode::kOk);
  const std::string help = FitHelpText();
  EXPECT_NE(help.find("Torque scale"), std::string::npos);
  EXPECT_NE(help.find("k1"), std::string::npos);
  EXPECT_EQ(CodeOf([] {
              RunFit({"fhc-fit", "s", "--out", "p.yaml", "--robot", "3"});
            }),
            ExitCode::kUsage);
  EXPECT_EQ(CodeOf([] {
              RunFit({"fhc-fit", "s", "--out", "p.yaml", "--method", "x"});
            }),
            ExitCode::kUsage);
  EXPECT_EQ(CodeOf([] { RunFit({"fhc-fit", "s"}); }), ExitCode::kUsage);
  std::string msg;
  FitOptions o;
  o.fix["mass"] = 1.0;
  ParamVector values;
  EXPECT_EQ(CodeOf([&] { ResolveFixed(o, ParamVector{}, values); }, &msg), ExitCode::kUsage);
  EXPECT_NE(msg.find("valid: P1"), std::string::npos) << msg;
  o.fix = {{"eta1", 1.5}};
  EXPECT_EQ(CodeOf([&] { ResolveFixed(o, ParamVector{}, values); }), ExitCode::kUsage);
  // Fixing another torque parameter moves the scale off k1.
  o.fix = {{"p3", 0.03}};
  const ParamMask fixed = ResolveFixed(o, ParamVector{}, values);
  EXPECT_TRUE(fixed[kP3]);
  EXPECT_FALSE(fixed[kGain1]);
  EXPECT_EQ(values[kP3], 0.03);
}

}  // namespace
}  // namespace fhc::ident

namespace fhc::ident {
namespace {

// End to end through the command line: a recorded session on disk → fhc-fit → plant.yaml
// → LoadPlantModel. Equation error on robot 1 only keeps it quick; the fitted k2 must still
// be within the equation-error bar of the truth, which shows the file carries the fit.
TEST(CommandLine, FitsARecordedSessionAndWritesALoadablePlant) {
  const auto root = std::filesystem::temp_directory_path() / "fhc_ident_cli";
  std::filesystem::remove_all(root);
  const model::RigParams rig = model::DefaultRigParams();
  SimExcitationOptions so;
  so.excitation.duration = 8.0;
  {
    session::SessionMetadata meta;
    meta.tool = "ident_test";
    meta.sim_truth = true;
    auto writer = session::SessionWriter::Open(root / "excite", meta, true);
    for (const session::TickRecord& r : RecordSimExcitation(rig, so)) writer->PushWait(r);
    writer->Close(session::SessionStatus::kComplete);
  }
  const std::string out = (root / "plant.yaml").string();
  ASSERT_EQ(RunFit({"fhc-fit", (root / "excite").string(), "--robot", "1", "--method", "ee",
                    "--out", out, "-q"}),
            ExitCode::kOk);
  const model::RobotModel fitted = LoadPlantModel(out, rig, 0);
  const ParamVector truth = ParamsOf(model::MakeRobotModel(rig.robot[0]));
  EXPECT_NEAR(ParamsOf(fitted)[kGain2], truth[kGain2], 0.05 * truth[kGain2]);
  EXPECT_NEAR(ParamsOf(fitted)[kP1], truth[kP1], 0.05 * truth[kP1]);
  EXPECT_EQ(CodeOf([&] { LoadPlantModel(out, rig, 1); }), ExitCode::kDataError);
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace fhc::ident
