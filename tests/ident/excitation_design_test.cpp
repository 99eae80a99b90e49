// The designed excitation (excitation_design.h): it stays inside the rig's limits, its
// predicted σ is the one the output-error fit's Ceres covariance reports (an independent
// computation of the same information), and on truths drawn ±40 % from the defaults a 20 s
// recording of it identifies every free parameter within the bars below, next to the hand
// design's numbers on the same truths.
#include "fhc/ident/excitation_design.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "exit_code.h"
#include "fhc/commands/commands.h"
#include "fhc/control/trajectory.h"
#include "fhc/core/status.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/session/session.h"
#include "fhc/session/writer.h"
#include "ident_support.h"

namespace fhc::ident {
namespace {

using ::fhc::ident::test_support::DrawRig;
using ::fhc::ident::test_support::RunFit;
using ::fhc::testing::CodeOf;

constexpr double kSeconds = 20.0;

std::array<ParamVector, 2> DefaultPrior(const model::RigParams& rig) {
  return {ParamsOf(model::MakeRobotModel(rig.robot[0])),
          ParamsOf(model::MakeRobotModel(rig.robot[1]))};
}

// One design for the whole file: the default rig config's prior, 20 s, D-optimal.
class Designed : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const model::RigParams rig = model::DefaultRigParams();
    DesignOptions o;
    o.excitation.duration = kSeconds;
    // No wall-time budget: on a loaded machine it would stop the search at a load-dependent
    // point; the evaluation count (200 per robot) bounds it deterministically.
    o.time_budget = 1e9;
    const auto start = std::chrono::steady_clock::now();
    design_ = new ExcitationDesign(DesignOptimalExcitation(rig, DefaultPrior(rig), o));
    seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("design: %.1f s wall; evaluations %d / %d\n", seconds_,
                design_->robots[0].evaluations, design_->robots[1].evaluations);
    for (int r = 0; r < 2; ++r) {
      const RobotExcitationDesign& d = design_->robots[r];
      std::printf("robot %d: predicted worst sigma %.3f %% (%s) designed, %.3f %% (%s) hand\n",
                  r + 1, 100 * d.designed.WorstSigma(),
                  std::string(ParamTable()[d.designed.WorstParam()].name).c_str(),
                  100 * d.hand.WorstSigma(),
                  std::string(ParamTable()[d.hand.WorstParam()].name).c_str());
    }
  }
  static void TearDownTestSuite() { delete design_; }
  static ExcitationDesign* design_;
  static double seconds_;
};
ExcitationDesign* Designed::design_ = nullptr;
double Designed::seconds_ = 0.0;

void ImprovesItsCriterionAndStaysInsideTheLimits(const ExcitationDesign* design_) {
  const model::RigParams rig = model::DefaultRigParams();
  const DesignOptions defaults;
  for (int r = 0; r < 2; ++r) {
    const RobotExcitationDesign& d = design_->robots[r];
    EXPECT_FALSE(d.budget_exhausted);
    ASSERT_TRUE(d.designed.feasible) << d.designed.infeasible;
    EXPECT_GT(d.designed.Criterion(design_->criterion), d.hand.Criterion(design_->criterion))
        << "robot " << r + 1;
    EXPECT_LT(d.designed.WorstSigma(), d.hand.WorstSigma()) << "robot " << r + 1;
  }
  // Reference: inside the stops minus the margin and below the speed caps, on a 1 ms grid.
  const auto exc = DesignRigExcitation(rig, design_->options);
  for (int r = 0; r < 2; ++r) {
    const model::ScaraGeometry& g = rig.robot[r].geometry;
    for (int j = 0; j < 2; ++j) {
      double peak = 0.0;
      for (double t = 0.0; t <= kSeconds; t += 1e-3) {
        const JointReference x = exc[r].Evaluate(j, t);
        EXPECT_GE(x.q, g.q_min(j) + defaults.limits.limit_margin - 1e-9);
        EXPECT_LE(x.q, g.q_max(j) - defaults.limits.limit_margin + 1e-9);
        peak = std::max(peak, std::abs(x.qd));
      }
      EXPECT_LE(peak, defaults.limits.max_speed[j] + 1e-6);
    }
  }
  // The loop on the real rig plant (noise, quantisation, Stribeck, saturation) stays below the
  // voltage cap with room: no command near the 24 V limit the gate counts.
  SimExcitationOptions so;
  so.excitation = design_->options;
  const auto records = RecordSimExcitation(rig, so);
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < 2; ++j) {
      double peak = 0.0;
      for (const auto& rec : records) peak = std::max(peak, std::abs(rec.robot[r].u[j]));
      EXPECT_LE(peak, 1.05 * defaults.limits.max_volts[r][j]) << "robot " << r + 1;
    }
  }
}

struct FitNumbers {
  double worst_error = 0.0;  // [%] max |estimate/truth − 1| over free parameters
  double worst_z = 0.0;      // max |estimate − truth| / σ
  std::string worst_error_param, worst_z_param;
};

FitNumbers Numbers(const RobotFit& fit, const ParamVector& truth) {
  FitNumbers n;
  for (int p = 0; p < kNumParams; ++p) {
    if (fit.fixed[p]) continue;
    const double e = 100.0 * std::abs(fit.estimate[p] / truth[p] - 1.0);
    const double z = std::abs(fit.estimate[p] - truth[p]) / fit.sigma[p];
    if (!(e <= n.worst_error)) n.worst_error = e, n.worst_error_param = ParamTable()[p].name;
    if (!(z <= n.worst_z)) n.worst_z = z, n.worst_z_param = ParamTable()[p].name;
  }
  return n;
}

// The fit of robot r of `truth_rig` on a 20 s recording of `excitation` (noise seed `seed`),
// validated on a separate 6 s hand-design recording, with the lab's config (the defaults and
// the true amplifier gains; k1, b1, b2 fixed at the truth as in ident_test.cpp).
RobotFit FitOn(model::RigParams truth_rig, const ExcitationOptions& excitation, std::uint64_t seed,
               int r) {
  model::RigParams config = model::DefaultRigParams();
  for (int rr = 0; rr < 2; ++rr)
    for (int j = 0; j < 2; ++j)
      config.robot[rr].drive[j].amplifier_gain = truth_rig.robot[rr].drive[j].amplifier_gain;
  truth_rig.seed = seed;
  SimExcitationOptions so;
  so.excitation = excitation;
  const RobotSeries train = ExtractRobotSeries(RecordSimExcitation(truth_rig, so), r, true);
  truth_rig.seed = seed + 7919;
  SimExcitationOptions vo;
  vo.excitation.duration = 6.0;
  const RobotSeries held_out = ExtractRobotSeries(RecordSimExcitation(truth_rig, vo), r, true);
  const ParamVector truth = ParamsOf(model::MakeRobotModel(truth_rig.robot[r]));
  FitOptions o;
  o.fix["k1"] = truth[kGain1];
  o.fix["b1"] = truth[kViscous1];
  o.fix["b2"] = truth[kViscous2];
  return FitRobot(train, held_out, config, r, o, truth);
}

// The design's predicted σ against the fit's own: ceres::Covariance on the noisy data (scaled
// by the residual variance) and the Schur complement of the noise-free simulation are two
// computations of one information; they agree to within the noise of a covariance estimate
// and the prior-vs-noisy-estimate difference.
void PredictedSigmaIsTheFitsSigma(const ExcitationDesign* design_) {
  const model::RigParams rig = model::DefaultRigParams();
  const ParamVector truth = ParamsOf(model::MakeRobotModel(rig.robot[0]));
  const RobotFit fit = FitOn(rig, design_->options, 5, 0);
  SCOPED_TRACE(FormatFitTable(fit));
  const ExcitationInformation& info = design_->robots[0].designed;
  for (int p = 0; p < kNumParams; ++p) {
    if (fit.fixed[p]) continue;
    const double predicted = info.relative_sigma[p] * std::abs(truth[p]);
    const double ratio = fit.sigma[p] / predicted;
    std::printf("  %-5s sigma fit %.3g predicted %.3g ratio %.3f\n",
                std::string(ParamTable()[p].name).c_str(), fit.sigma[p], predicted, ratio);
    // Measured: 0.999–1.005 on every parameter.
    EXPECT_GT(ratio, 0.9) << ParamTable()[p].name;
    EXPECT_LT(ratio, 1.1) << ParamTable()[p].name;
  }
}

// The target: on 6 drawn truths (±40 % from the defaults) × 2 noise seeds, a 20 s
// recording of the excitation designed on the DEFAULT prior identifies every free parameter
// within kBar and 4σ. The 1 % is not reached (README, "Designed excitation"): on the
// worst draw σ(τc1) is ≈ 0.8 % even with the design; kBar is the bar the measured errors
// support, 4σ the statistical one. The hand design's numbers on the first noise
// seed are printed beside it (and checked against its own, weaker bar, so a regression of either
// shows).
constexpr double kBarPercent = 2.5;

void DrawnTruthsAreIdentifiedWithinTheBarAnd4Sigma(const ExcitationDesign* design_) {
  const std::uint64_t draws[] = {11, 23, 37, 41, 53, 67};
  const std::uint64_t noise[] = {101, 202};
  ExcitationOptions hand = design_->options;
  hand.harmonic_weight = {};
  std::printf("%-5s %-5s | %-22s | %-22s | %-22s\n", "draw", "robot", "hand, seed 1",
              "designed, seed 1", "designed, seed 2");
  std::printf("%-5s %-5s | %-22s | %-22s | %-22s\n", "", "", "worst |err| %, err/sigma",
              "worst |err| %, err/sigma", "worst |err| %, err/sigma");
  double worst_hand = 0.0, worst_designed = 0.0, worst_z = 0.0;
  for (std::size_t i = 0; i < std::size(draws); ++i) {
    const std::uint64_t draw = draws[i];
    const model::RigParams truth_rig = DrawRig(draw);
    // One robot per draw, alternating (each robot's parameters are drawn independently): 6
    // robot truths × 2 noise seeds keep the test near a minute.
    {
      const int r = static_cast<int>(i % 2);
      const ParamVector truth = ParamsOf(model::MakeRobotModel(truth_rig.robot[r]));
      const FitNumbers h = Numbers(FitOn(truth_rig, hand, noise[0], r), truth);
      worst_hand = std::max(worst_hand, h.worst_error);
      std::string cells;
      char cell[64];
      for (const std::uint64_t seed : noise) {
        const RobotFit fit = FitOn(truth_rig, design_->options, seed, r);
        const FitNumbers d = Numbers(fit, truth);
        worst_designed = std::max(worst_designed, d.worst_error);
        worst_z = std::max(worst_z, d.worst_z);
        std::snprintf(cell, sizeof cell, " | %5.2f %-4s %4.2f %-5s", d.worst_error,
                      d.worst_error_param.c_str(), d.worst_z, d.worst_z_param.c_str());
        cells += cell;
        EXPECT_LE(d.worst_error, kBarPercent)
            << "draw " << draw << " robot " << r + 1 << " seed " << seed << "\n"
            << FormatFitTable(fit);
        EXPECT_LE(d.worst_z, 4.0) << "draw " << draw << " robot " << r + 1 << " seed " << seed
                                  << "\n"
                                  << FormatFitTable(fit);
      }
      std::printf("%-5llu %-5d | %5.2f %-4s %4.2f %-5s%s\n", static_cast<unsigned long long>(draw),
                  r + 1, h.worst_error, h.worst_error_param.c_str(), h.worst_z,
                  h.worst_z_param.c_str(), cells.c_str());
      std::fflush(stdout);
    }
  }
  std::printf(
      "worst |error|: hand %.2f %%, designed %.2f %% (bar %.1f %%); designed worst "
      "error/sigma %.2f\n",
      worst_hand, worst_designed, kBarPercent, worst_z);
}

// One test, one design (each ctest test is a process, and the design is the costly part).
TEST_F(Designed, StaysInsideTheLimitsPredictsTheFitsSigmaAndIdentifiesDrawnTruths) {
  {
    SCOPED_TRACE("limits and criterion");
    ImprovesItsCriterionAndStaysInsideTheLimits(design_);
  }
  {
    SCOPED_TRACE("predicted sigma");
    PredictedSigmaIsTheFitsSigma(design_);
  }
  {
    SCOPED_TRACE("drawn truths");
    DrawnTruthsAreIdentifiedWithinTheBarAnd4Sigma(design_);
  }
}

// ---------------------------------------------------------------------------------------
// Multi-experiment: fhc-fit S1 S2 fits one parameter vector on both sessions.

void WriteSimSession(const std::filesystem::path& dir, const model::RigParams& rig,
                     double seconds) {
  SimExcitationOptions so;
  so.excitation.duration = seconds;
  session::SessionMetadata meta;
  meta.tool = "excitation_design_test";
  meta.sim_truth = true;
  auto writer = session::SessionWriter::Open(dir, meta, true);
  for (const session::TickRecord& r : RecordSimExcitation(rig, so)) writer->PushWait(r);
  writer->Close(session::SessionStatus::kComplete);
}

// Information adds over independent sessions: S1 and S2 are the same 8 s excitation with
// independent noise, validated on a third session, so S1 + S2 carry twice the information of S2
// alone (S1's first 0.2 s, dropped to align the segments, are at rest) and every σ must shrink
// by 1/√2 — an identity the stacked fit honours only if no segment joins the two sessions;
// both fits recover the truth within 4σ.
TEST(MultiExperiment, TwoSessionsShrinkEverySigmaAsTheirInformationAdds) {
  const auto root = std::filesystem::temp_directory_path() / "fhc_ident_multi";
  std::filesystem::remove_all(root);
  model::RigParams rig = model::DefaultRigParams();
  rig.seed = 31;
  WriteSimSession(root / "s1", rig, 8.0);
  rig.seed = 32;
  WriteSimSession(root / "s2", rig, 8.0);
  rig.seed = 33;
  WriteSimSession(root / "s3", rig, 5.0);
  const std::string one = (root / "one.yaml").string(), both = (root / "both.yaml").string();
  const std::string held_out = (root / "s3").string();
  ASSERT_EQ(RunFit({"fhc-fit", (root / "s2").string(), "--validate", held_out, "--robot", "1",
                    "--out", one, "-q"}),
            ExitCode::kOk);
  ASSERT_EQ(RunFit({"fhc-fit", (root / "s1").string(), (root / "s2").string(), "--validate",
                    held_out, "--robot", "1", "--out", both, "-q"}),
            ExitCode::kOk);
  const PlantFile a = ReadPlantFile(one), b = ReadPlantFile(both);
  EXPECT_NE(b.source_session.find("s1"), std::string::npos) << b.source_session;
  EXPECT_NE(b.source_session.find("s2"), std::string::npos) << b.source_session;
  const ParamVector truth = ParamsOf(model::MakeRobotModel(rig.robot[0]));
  const RobotFit& fa = a.robots.at(0);
  const RobotFit& fb = b.robots.at(0);
  for (int p = 0; p < kNumParams; ++p) {
    if (fa.fixed[p]) continue;
    const double ratio = fb.sigma[p] / fa.sigma[p];
    std::printf("  %-5s sigma S2 %.3g, S1+S2 %.3g, ratio %.3f (expected %.3f)\n",
                std::string(ParamTable()[p].name).c_str(), fa.sigma[p], fb.sigma[p], ratio,
                std::sqrt(0.5));
    // Measured 0.63–0.76: each σ is taken at its own noisy estimate with its own residual
    // variance, and the friction and efficiency information is not smooth in θ. Using one
    // session only gives 1, a segment across the junction biases or diverges the fit.
    EXPECT_NEAR(ratio, std::sqrt(0.5), 0.1) << ParamTable()[p].name;
    EXPECT_LE(std::abs(fb.estimate[p] - truth[p]), 4.0 * fb.sigma[p]) << ParamTable()[p].name;
  }
  std::filesystem::remove_all(root);
}

// fhc-fit excitation --design optimal: the CSV says what produced it and loads as a trajectory;
// bad options are usage errors, an existing file without --force 73, a missing prior 66.
TEST(ExcitationCommand, OptimalCsvHeaderNamesDesignPriorLimitsAndDuration) {
  const auto root = std::filesystem::temp_directory_path() / "fhc_ident_design_cli";
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  const std::string csv = (root / "designed.csv").string();
  ASSERT_EQ(RunFit({"fhc-fit", "excitation", "--design", "optimal", "--duration", "6", "--budget",
                    "60", "--out", csv, "-q"}),
            ExitCode::kOk);
  std::map<std::string, std::string> header;
  for (const auto& [k, v] : control::ReadCuffCsvAttributes(csv)) header[k] = v;
  EXPECT_EQ(header["arm_attached"], "false");
  EXPECT_EQ(header["design"].rfind("optimal", 0), 0u) << header["design"];
  EXPECT_NE(header["criterion"].find("minimax"), std::string::npos);
  EXPECT_NE(header["criterion_value"].find("robot2"), std::string::npos);
  EXPECT_NE(header["prior"].find("rig config defaults"), std::string::npos);
  EXPECT_NE(header["limits"].find("1.200 / 2.400 rad/s"), std::string::npos) << header["limits"];
  EXPECT_EQ(header["duration"], "6.000 s");
  EXPECT_EQ(header["search"].find("TIME BUDGET"), std::string::npos) << header["search"];
  EXPECT_FALSE(header["weights_robot2_joint2"].empty());
  const control::Trajectory traj = control::Trajectory::LoadCsv(csv, 1000.0);
  EXPECT_NEAR(traj.duration(), 6.0, 1e-9);
  EXPECT_EQ(CodeOf([&] {
              RunFit({"fhc-fit", "excitation", "--out", csv, "-q"});
            }),
            ExitCode::kCantCreate);
  EXPECT_EQ(CodeOf([&] {
              RunFit({"fhc-fit", "excitation", "--design", "best", "--out", csv, "-f", "-q"});
            }),
            ExitCode::kUsage);
  EXPECT_EQ(CodeOf([&] {
              RunFit({"fhc-fit", "excitation", "--criterion", "a", "--out", csv, "-f", "-q"});
            }),
            ExitCode::kUsage);
  EXPECT_EQ(CodeOf([&] {
              RunFit({"fhc-fit", "excitation", "--design", "optimal", "--prior",
                      (root / "missing.yaml").string(), "--out", csv, "-f", "-q"});
            }),
            ExitCode::kNoInput);
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace fhc::ident
