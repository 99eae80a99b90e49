// The designed excitation (excitation_design.h): it stays inside the rig's limits, its
// predicted σ is the one the output-error fit's Ceres covariance reports (an independent
// computation of the same information), and on truths drawn ±40 % from the defaults a 20 s
// recording of it identifies every free parameter within the bars below, next to the hand
// design's numbers on the same truths.
#include "fhc/ident/excitation_design.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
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
#include "fhc/ident/run_fit.h"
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

// The fit of robot r of `truth_rig` on recordings of `excitation`, one per noise seed in
// `seeds`, fitted together as `fhc-fit S1 S2 ...` fits them (StackExperiments: one parameter
// vector, no shooting segment across a junction; one seed is one session), validated on a
// separate 6 s hand-design recording (noise seed seeds[0] + 7919), with the lab's config (the
// defaults and the true amplifier gains; k1, b1, b2 fixed at the truth as in ident_test.cpp).
// `max_segments`: the output-error fit's segment cap (0: none).
RobotFit FitOnSessions(model::RigParams truth_rig, const ExcitationOptions& excitation,
                       const std::vector<std::uint64_t>& seeds, int r,
                       std::size_t max_segments = OutputErrorOptions{}.max_segments) {
  model::RigParams config = model::DefaultRigParams();
  for (int rr = 0; rr < 2; ++rr)
    for (int j = 0; j < 2; ++j)
      config.robot[rr].drive[j].amplifier_gain = truth_rig.robot[rr].drive[j].amplifier_gain;
  FitOptions o;
  o.oe.max_segments = max_segments;
  SimExcitationOptions so;
  so.excitation = excitation;
  std::vector<RobotSeries> parts;
  for (const std::uint64_t seed : seeds) {
    truth_rig.seed = seed;
    parts.push_back(ExtractRobotSeries(RecordSimExcitation(truth_rig, so), r, true));
  }
  const auto seg = static_cast<std::size_t>(
      std::max(2.0, std::round(o.oe.segment_seconds / config.control_period)));
  const RobotSeries train = StackExperiments(parts, seg);
  truth_rig.seed = seeds.front() + 7919;
  SimExcitationOptions vo;
  vo.excitation.duration = 6.0;
  const RobotSeries held_out = ExtractRobotSeries(RecordSimExcitation(truth_rig, vo), r, true);
  const ParamVector truth = ParamsOf(model::MakeRobotModel(truth_rig.robot[r]));
  o.fix["k1"] = truth[kGain1];
  o.fix["b1"] = truth[kViscous1];
  o.fix["b2"] = truth[kViscous2];
  return FitRobot(train, held_out, config, r, o, truth);
}

// One 20 s (or excitation.duration) recording, noise seed `seed`.
RobotFit FitOn(const model::RigParams& truth_rig, const ExcitationOptions& excitation,
               std::uint64_t seed, int r) {
  return FitOnSessions(truth_rig, excitation, {seed}, r);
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
// Several sessions where one is not enough: on the drawn truths above, k designed 20 s
// sessions (each its own noise seed; session 1 is the 20 s recording of the test above) fitted
// together as fhc-fit S1 ... Sk fits them, for k = 1, 2, 4, 8, without the segment cap (k = 4
// has 264 segments, the default cap keeps 200; README "Designed excitation"). Then one k × 20 s
// capture of the same designed weights against k sessions of 20 s on two draws. Slow (about
// 2 × 15 × 20 s of fits per draw): DISABLED_ in the default run; README gives the command.

constexpr int kSessionCounts[] = {1, 2, 4, 8};
// The measured count of 20 s sessions from which on every fit is within 1 % and 4σ (one
// session: 9 of 12; README "Several sessions on the drawn truths").
constexpr int kSessionsForOnePercent = 2;
// Sessions in the comparison with one continuous capture of as many seconds.
constexpr int kComparedSessions = 4;

double WorstSigmaPercent(const RobotFit& fit, std::string* param) {
  double worst = 0.0;
  for (int p = 0; p < kNumParams; ++p) {
    if (fit.fixed[p]) continue;
    const double s = 100.0 * fit.sigma[p] / std::abs(fit.estimate[p]);
    if (!(s <= worst)) worst = s, *param = ParamTable()[p].name;
  }
  return worst;
}

std::vector<std::uint64_t> SessionSeeds(std::uint64_t seed, int k) {
  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < k; ++i) seeds.push_back(seed + 1000 * static_cast<std::uint64_t>(i));
  return seeds;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

TEST_F(Designed, DISABLED_SessionsFittedTogetherIdentifyDrawnTruthsWithinOnePercent) {
  const std::uint64_t draws[] = {11, 23, 37, 41, 53, 67};
  const std::uint64_t noise[] = {101, 202};
  std::printf("per k: worst |err| %% (param), worst err/sigma (param), worst sigma %% (param)\n");
  // σ_k·√k / σ_1 of every free parameter of every fit: 1 if the information adds.
  std::map<int, std::vector<double>> scaled_ratio;
  std::map<int, double> worst_error, worst_z;
  std::map<int, int> within;                       // fits within 1 % and 4σ
  std::map<std::uint64_t, RobotFit> sessions_fit;  // draw → the k-session fit on noise[0]
  double fit_seconds = 0.0;
  int fits = 0;
  for (std::size_t i = 0; i < std::size(draws); ++i) {
    const std::uint64_t draw = draws[i];
    const model::RigParams truth_rig = DrawRig(draw);
    const int r = static_cast<int>(i % 2);  // one robot per draw, as the test above
    const ParamVector truth = ParamsOf(model::MakeRobotModel(truth_rig.robot[r]));
    for (const std::uint64_t seed : noise) {
      std::printf("draw %llu robot %d seed %llu\n", static_cast<unsigned long long>(draw), r + 1,
                  static_cast<unsigned long long>(seed));
      std::optional<RobotFit> one;
      for (const int k : kSessionCounts) {
        const auto start = std::chrono::steady_clock::now();
        const RobotFit fit =
            FitOnSessions(truth_rig, design_->options, SessionSeeds(seed, k), r, 0);
        const double took = Seconds(start);
        fit_seconds += took;
        ++fits;
        const FitNumbers n = Numbers(fit, truth);
        std::string sigma_param;
        const double sigma = WorstSigmaPercent(fit, &sigma_param);
        std::printf(
            "  k=%d (%3.0f s, %3zu segments): %5.2f %-5s %4.2f %-5s %5.3f %-5s  "
            "held-out %.2f x floor; %.0f s wall\n",
            k, fit.oe->segments.seconds_used, fit.oe->segments.used, n.worst_error,
            n.worst_error_param.c_str(), n.worst_z, n.worst_z_param.c_str(), sigma,
            sigma_param.c_str(), fit.validation.ratio(), took);
        std::fflush(stdout);
        EXPECT_EQ(fit.oe->segments.capped, 0u);
        worst_error[k] = std::max(worst_error[k], n.worst_error);
        worst_z[k] = std::max(worst_z[k], n.worst_z);
        if (n.worst_error <= 1.0 && n.worst_z <= 4.0) ++within[k];
        if (k == kComparedSessions && seed == noise[0]) sessions_fit.emplace(draw, fit);
        if (k >= kSessionsForOnePercent) {
          EXPECT_LE(n.worst_error, 1.0) << "draw " << draw << " seed " << seed << "\n"
                                        << FormatFitTable(fit);
          EXPECT_LE(n.worst_z, 4.0) << "draw " << draw << " seed " << seed << "\n"
                                    << FormatFitTable(fit);
        }
        if (k == 1) {
          one = fit;
          continue;
        }
        for (int p = 0; p < kNumParams; ++p) {
          if (fit.fixed[p]) continue;
          scaled_ratio[k].push_back(fit.sigma[p] * std::sqrt(k) / one->sigma[p]);
        }
      }
    }
  }
  for (const int k : kSessionCounts) {
    std::printf(
        "k=%d: worst |err| %.2f %%, worst err/sigma %.2f, %d of %d fits within 1 %% and "
        "4 sigma",
        k, worst_error[k], worst_z[k], within[k],
        static_cast<int>(std::size(draws) * std::size(noise)));
    if (k > 1) {
      std::vector<double>& v = scaled_ratio[k];
      std::sort(v.begin(), v.end());
      const double median = v[v.size() / 2];
      std::printf("; sigma_k*sqrt(k)/sigma_1 median %.3f, range %.3f-%.3f", median, v.front(),
                  v.back());
      // The information of k sessions is k times one's: σ ∝ 1/√k. Each σ is taken at its own
      // noisy estimate with its own residual variance, so single ratios scatter (measured
      // 0.955–1.179, medians 1.020 / 1.036 / 1.044 for k = 2 / 4 / 8); the median must sit on
      // the identity.
      EXPECT_NEAR(median, 1.0, 0.08) << "k = " << k;
      EXPECT_GT(v.front(), 0.75) << "k = " << k;
      EXPECT_LT(v.back(), 1.25) << "k = " << k;
    }
    std::printf("\n");
  }
  std::printf("fits: %d, %.0f s wall in all\n", fits, fit_seconds);

  // One continuous k × 20 s capture of the same designed weights against k sessions of 20 s:
  // the sessions' separate initial states and fades cost what?
  std::printf("one capture of k x 20 s against k sessions of 20 s (seed %llu):\n",
              static_cast<unsigned long long>(noise[0]));
  for (const std::uint64_t draw : {std::uint64_t{11}, std::uint64_t{23}}) {
    const int r = draw == 11 ? 0 : 1;
    const model::RigParams truth_rig = DrawRig(draw);
    const ParamVector truth = ParamsOf(model::MakeRobotModel(truth_rig.robot[r]));
    const int k = kComparedSessions;
    ExcitationOptions longer = design_->options;
    longer.duration = k * kSeconds;
    const RobotFit whole = FitOnSessions(truth_rig, longer, {noise[0]}, r, 0);
    const RobotFit& sessions = sessions_fit.at(draw);  // the same fit as in the table
    const FitNumbers nw = Numbers(whole, truth), ns = Numbers(sessions, truth);
    std::printf(
        "  draw %llu robot %d, k=%d: one %.0f s capture (%zu segments) %.2f %% %.2f sigma;"
        " %d sessions (%zu segments) %.2f %% %.2f sigma; sigma one/sessions:",
        static_cast<unsigned long long>(draw), r + 1, k, whole.oe->segments.seconds_used,
        whole.oe->segments.used, nw.worst_error, nw.worst_z, k, sessions.oe->segments.used,
        ns.worst_error, ns.worst_z);
    for (int p = 0; p < kNumParams; ++p) {
      if (whole.fixed[p]) continue;
      const double ratio = whole.sigma[p] / sessions.sigma[p];
      std::printf(" %s %.3f", std::string(ParamTable()[p].name).c_str(), ratio);
      // The long capture has k − 1 fewer fade-ins and fade-outs (2 s each of weak excitation)
      // and one start state instead of k; otherwise the same signal: its σ may be a little
      // smaller, never much larger.
      EXPECT_LT(ratio, 1.05) << ParamTable()[p].name;
      EXPECT_GT(ratio, 0.75) << ParamTable()[p].name;
    }
    std::printf("\n");
    std::fflush(stdout);
    EXPECT_LE(nw.worst_z, 4.0);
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
                    "--target-sigma", "0.1%", "--out", one, "-q"}),
            ExitCode::kOk);
  ASSERT_EQ(RunFit({"fhc-fit", (root / "s1").string(), (root / "s2").string(), "--validate",
                    held_out, "--robot", "1", "--target-sigma", "0.1", "--out", both, "-q"}),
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
  // --target-sigma: the projection S2's fit makes for more data (σ ∝ 1/√seconds) against what
  // S1 + S2 measured — the worst relative σ it projects for S1 + S2's recorded seconds and the
  // one S1 + S2's fit reports (within the scatter of single σ ratios above).
  const YAML::Node pa = YAML::LoadFile(one)["robots"]["robot1"]["fit"]["projection"];
  const YAML::Node pb = YAML::LoadFile(both)["robots"]["robot1"]["fit"]["projection"];
  ASSERT_TRUE(pa && pb);
  EXPECT_NE(pa["note"].as<std::string>().find("not a measurement"), std::string::npos);
  EXPECT_EQ(pa["sessions"].as<int>(), 1);
  EXPECT_EQ(pb["sessions"].as<int>(), 2);
  EXPECT_DOUBLE_EQ(pa["target_relative_sigma"].as<double>(), 0.001);
  const double seconds_a = pa["seconds_used"].as<double>(),
               seconds_b = pb["seconds_used"].as<double>();
  EXPECT_DOUBLE_EQ(seconds_a, fa.oe ? fa.oe->segments.seconds_used : seconds_a);
  const double projected =
      pa["worst_relative_sigma"].as<double>() * std::sqrt(seconds_a / seconds_b);
  const double measured = pb["worst_relative_sigma"].as<double>();
  std::printf(
      "  projection from S2 (%.1f s) to %.1f s: worst sigma %.3f %%, S1+S2 measured %.3f %%"
      " (ratio %.3f); S2 projects %.0f s, %d sessions for 0.1 %%\n",
      seconds_a, seconds_b, 100 * projected, 100 * measured, projected / measured,
      pa["seconds_needed"].as<double>(), pa["sessions_needed"].as<int>());
  EXPECT_NEAR(projected / measured, 1.0, 0.12);
  // seconds_needed is where the projected worst σ meets the target.
  EXPECT_NEAR(pa["worst_relative_sigma"].as<double>() *
                  std::sqrt(seconds_a / pa["seconds_needed"].as<double>()),
              0.001, 1e-9);
  for (const char* bad : {"abc", "0", "-1%", "100%"}) {
    EXPECT_EQ(CodeOf([&] {
                RunFit({"fhc-fit", (root / "s2").string(), "--target-sigma", bad, "--out",
                        (root / "x.yaml").string(), "-q"});
              }),
              ExitCode::kUsage)
        << bad;
  }
  EXPECT_EQ(CodeOf([&] {
              RunFit({"fhc-fit", (root / "s2").string(), "--max-segments", "-1", "--out",
                      (root / "x.yaml").string(), "-q"});
            }),
            ExitCode::kUsage);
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
