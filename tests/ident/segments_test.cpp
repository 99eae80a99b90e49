// Output error's shooting segments by information (output_error.h): which segments the fit
// uses, on a still robot (whose angles cannot depend on θ), on the simulated excitation, and
// through fhc-fit on a captured session that holds still for 10 s before its excitation.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "fhc/ident/fit.h"
#include "fhc/ident/output_error.h"
#include "fhc/ident/parameters.h"
#include "fhc/ident/plant_file.h"
#include "fhc/ident/sim_excitation.h"
#include "fhc/model/rig.h"
#include "fhc/rig/capture.h"

namespace fhc::ident {
namespace {

namespace fs = std::filesystem;

// Hand-worked selection: 10 segments, mean share 0.1, threshold 0.1 × 0.1 = 0.01.
TEST(SelectSegments, SkipsBelowTheThresholdAndKeepsTheBestOfEachStretchUnderTheCap) {
  const std::vector<double> shares = {0.005, 0.2, 0.1, 0.009, 0.15, 0.05, 0.3, 0.001, 0.08, 0.1};
  SegmentUse use;
  const std::vector<std::size_t> all = SelectSegments(shares, 10, 0.1, 0, &use);
  EXPECT_EQ(all, (std::vector<std::size_t>{1, 2, 4, 5, 6, 8, 9}));
  EXPECT_EQ(use.uninformative, 3u);
  EXPECT_EQ(use.capped, 0u);
  EXPECT_NEAR(use.information_used, 0.2 + 0.1 + 0.15 + 0.05 + 0.3 + 0.08 + 0.1, 1e-15);
  // Cap 3 over the 7 informative ones: stretches {1, 2}, {4, 5}, {6, 8, 9} → 1, 4, 6.
  const std::vector<std::size_t> capped = SelectSegments(shares, 10, 0.1, 3, &use);
  EXPECT_EQ(capped, (std::vector<std::size_t>{1, 4, 6}));
  EXPECT_EQ(use.used, 3u);
  EXPECT_EQ(use.uninformative, 3u);
  EXPECT_EQ(use.capped, 4u);
  // Unranked (singular information): nothing is skipped as uninformative; the cap takes the
  // middle of each stretch.
  const std::vector<std::size_t> unranked = SelectSegments({}, 6, 0.1, 3, &use);
  EXPECT_FALSE(use.measured);
  EXPECT_EQ(use.uninformative, 0u);
  EXPECT_EQ(unranked, (std::vector<std::size_t>{1, 3, 5}));
  // Never fewer than two: the two most informative when all are below the threshold.
  const std::vector<std::size_t> two = SelectSegments({0.5, 0.001, 0.49, 0.009}, 4, 50.0, 0, &use);
  EXPECT_EQ(two, (std::vector<std::size_t>{0, 2}));
}

// The fit's narrow Jets against Ceres' own AutoDiffCostFunction of the same functor
// (SegmentError::Create, derivatives for all kNumParams + 4 inputs): residuals and the free
// parameters' and start state's derivatives bit for bit, the fixed parameters' columns zero,
// for the default mask (11 free: Jets of 15) and with every parameter free (18).
TEST(SegmentCost, NarrowJetsGiveAutoDiffsResidualsAndDerivativesBitForBit) {
  const model::RigParams rig = model::DefaultRigParams();
  SimExcitationOptions so;
  so.excitation.duration = 6.0;
  const auto records = RecordSimExcitation(rig, so);
  const RobotSeries data = ToDaqVolts(ExtractRobotSeries(records, 1, false), rig.robot[1]);
  const RobotStructure structure = StructureOf(rig.robot[1]);
  ParamVector theta = ParamsOf(model::MakeRobotModel(rig.robot[1]));
  // Off the truth, so the residuals are not all noise.
  for (int p = 0; p < kNumParams; ++p) theta[p] *= 1.0 + 0.01 * (p % 3 - 1);
  ParamVector prior;
  const ParamMask default_fixed = ResolveFixed(FitOptions{}, theta, prior);
  ASSERT_EQ(std::count(default_fixed.begin(), default_fixed.end(), true), 3);
  const std::size_t begin = 3000, length = 300;  // mid-excitation
  const std::array<double, 4> x0 = {data.q[begin](0), data.q[begin](1), 0.3, -0.2};
  const double sigma = NoiseSigma(rig, 1);
  const std::unique_ptr<ceres::CostFunction> full(
      SegmentError::Create(&data, begin, length, &structure, 4, sigma));
  const int rows = static_cast<int>(2 * length);
  auto evaluate = [&](const ceres::CostFunction& cost, std::vector<double>& r,
                      std::vector<double>& jt, std::vector<double>& jx) {
    r.assign(rows, -1.0);
    jt.assign(rows * kNumParams, -1.0);
    jx.assign(rows * 4, -1.0);
    const double* parameters[] = {theta.data(), x0.data()};
    double* jacobians[] = {jt.data(), jx.data()};
    return cost.Evaluate(parameters, r.data(), jacobians);
  };
  std::vector<double> r_full, jt_full, jx_full;
  ASSERT_TRUE(evaluate(*full, r_full, jt_full, jx_full));
  ParamMask all_free{};
  for (const ParamMask& fixed : {default_fixed, all_free}) {
    const std::unique_ptr<ceres::CostFunction> narrow(
        CreateSegmentCost(&data, begin, length, &structure, 4, sigma, fixed));
    ASSERT_EQ(narrow->num_residuals(), rows);
    ASSERT_EQ(narrow->parameter_block_sizes(), (std::vector<int32_t>{kNumParams, 4}));
    std::vector<double> r, jt, jx;
    ASSERT_TRUE(evaluate(*narrow, r, jt, jx));
    EXPECT_EQ(r, r_full);
    EXPECT_EQ(jx, jx_full);
    int nonzero = 0;
    for (int row = 0; row < rows; ++row) {
      for (int p = 0; p < kNumParams; ++p) {
        const double got = jt[static_cast<std::size_t>(row * kNumParams + p)];
        const double want = jt_full[static_cast<std::size_t>(row * kNumParams + p)];
        if (fixed[p]) {
          ASSERT_EQ(got, 0.0) << "fixed parameter " << p << " row " << row;
        } else {
          ASSERT_EQ(got, want) << "parameter " << p << " row " << row;
          nonzero += got != 0.0;
        }
      }
    }
    EXPECT_GT(nonzero, rows);  // the comparison is not one of zeros
    // Residuals alone (no Jacobians) take the plain double path: the same numbers.
    std::vector<double> r_only(rows, -1.0);
    const double* parameters[] = {theta.data(), x0.data()};
    ASSERT_TRUE(narrow->Evaluate(parameters, r_only.data(), nullptr));
    EXPECT_EQ(r_only, r_full);
  }
}

// A robot at rest with 0 V commanded stays at rest whatever θ is, so the segments of a
// still stretch carry no information about θ; the shares of all segments add up to 1
// (Σ tr(I⁻¹·I_k)/n = tr(I⁻¹·I)/n).
TEST(SegmentInformation, StillSegmentsCarryNoneAndTheSharesAddUpToOne) {
  const model::RigParams rig = model::DefaultRigParams();
  SimExcitationOptions so;
  so.excitation.duration = 6.0;
  const auto records = RecordSimExcitation(rig, so);
  const RobotSeries excitation = ToDaqVolts(ExtractRobotSeries(records, 0, false), rig.robot[0]);
  // 6 s of excitation, then 3 s at its last angles with the drives at 0 V.
  RobotSeries data = excitation;
  const model::Vector2 rest = excitation.q.back();
  for (int k = 0; k < 3000; ++k) {
    data.q.push_back(rest);
    data.u.push_back(model::Vector2::Zero());
  }
  const RobotStructure structure = StructureOf(rig.robot[0]);
  const ParamVector truth = ParamsOf(model::MakeRobotModel(rig.robot[0]));
  ParamVector prior;
  const ParamMask fixed = ResolveFixed(FitOptions{}, truth, prior);
  const std::size_t seg = 300;
  const std::size_t count = data.size() / seg;
  std::vector<std::array<double, 4>> states(count);
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t b = k * seg;
    const std::size_t lo = b == 0 ? 0 : b - 1, hi = b + 1;
    for (int j = 0; j < 2; ++j) {
      states[k][j] = data.q[b](j);
      states[k][2 + j] = (data.q[hi](j) - data.q[lo](j)) / (static_cast<double>(hi - lo) * 1e-3);
    }
  }
  // The still segments' start states: at rest.
  const std::size_t first_still = (excitation.size() + seg - 1) / seg;
  for (std::size_t k = first_still; k < count; ++k) states[k][2] = states[k][3] = 0.0;
  const std::vector<double> shares = SegmentInformationShares(data, structure, seg, states, truth,
                                                              fixed, NoiseSigma(rig, 0), 4, 2);
  ASSERT_EQ(shares.size(), count);
  EXPECT_NEAR(std::accumulate(shares.begin(), shares.end(), 0.0), 1.0, 1e-9);
  const double mean = 1.0 / static_cast<double>(count);
  for (std::size_t k = first_still; k < count; ++k) {
    EXPECT_LT(shares[k], 1e-6 * mean) << "still segment " << k;
  }
  // The excitation's middle segments carry more than the threshold's 0.1 × the mean.
  for (std::size_t k = 4; k + 4 < excitation.size() / seg; ++k) {
    EXPECT_GT(shares[k], 0.1 * mean) << "segment " << k;
  }
}

// The shipped 20 s excitation behind 10 s of holding still at its first point, through
// fhc-capture and fhc-fit: the held part is skipped as uninformative and said so on stdout
// and in plant.yaml, the held-out part is the last 25 % of the motion, and the fit meets
// the bars of the shipped excitation alone (every free parameter within 2 % and 4σ).
TEST(SegmentInformation, HeldStillStretchIsSkippedAndTheFitMeetsTheExcitationsBars) {
  const fs::path dir =
      fs::temp_directory_path() / ("fhc_fit_segments_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The CSV: its rows shifted by 10 s behind rows at its first point every 10 ms.
  const fs::path shipped = fs::path(FHC_SOURCE_DIR) / "data/trajectories/excitation.csv";
  const fs::path csv = dir / "hold_then_excite.csv";
  {
    std::ifstream in(shipped);
    std::ofstream out(csv);
    std::string line, first;
    bool header = false;
    while (std::getline(in, line)) {
      if (!header) {
        out << line << '\n';
        header = line.rfind("t,", 0) == 0;
        continue;
      }
      const std::size_t comma = line.find(',');
      if (first.empty()) {
        first = line.substr(comma);
        for (int k = 0; k < 1000; ++k) out << 0.01 * k << first << '\n';
      }
      out << std::stod(line.substr(0, comma)) + 10.0 << line.substr(comma) << '\n';
    }
  }
  rig::CaptureRequest c;
  c.sources.exercise = csv.string();
  c.coordinator = "none";
  c.pace = "free";
  c.out = dir / "session";
  ASSERT_EQ(rig::RunCapture(c).status, session::SessionStatus::kComplete);

  const fs::path plant = dir / "plant.yaml";
  std::vector<std::string> args = {"fhc-fit", c.out.string(), "--out", plant.string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::ostringstream out, err;
  ASSERT_EQ(commands::RunFit(static_cast<int>(args.size()), argv.data(), out, err), ExitCode::kOk)
      << err.str();
  EXPECT_NE(out.str().find("skipped as uninformative"), std::string::npos) << out.str();

  const YAML::Node root = YAML::LoadFile(plant.string());
  // The motion runs from 10 to 30 s: its last 25 % from ≈ 25 s.
  const std::string validation = root["validation_session"].as<std::string>();
  EXPECT_NE(validation.find("of the motion: robot 1 t = 2"), std::string::npos) << validation;
  const PlantFile file = ReadPlantFile(plant);
  ASSERT_EQ(file.robots.size(), 2u);
  for (const RobotFit& f : file.robots) {
    const YAML::Node seg = root["robots"]["robot" + std::to_string(f.robot + 1)]["fit"]["segments"];
    ASSERT_TRUE(seg) << "robot " << f.robot + 1;
    // The 10 s hold is 33 segments of 0.3 s; the training part ≈ 25 s, 83 segments.
    EXPECT_GE(seg["skipped_uninformative"].as<int>(), 33) << "robot " << f.robot + 1;
    EXPECT_GE(seg["seconds_uninformative"].as<double>(), 9.9);
    EXPECT_LE(seg["seconds_used"].as<double>(), 15.5);
    EXPECT_GT(seg["information_used"].as<double>(), 0.95);
    EXPECT_EQ(seg["used"].as<int>() + seg["skipped_uninformative"].as<int>() +
                  seg["skipped_by_cap"].as<int>(),
              seg["total"].as<int>());
    ASSERT_TRUE(f.truth.has_value());
    for (int p = 0; p < kNumParams; ++p) {
      if (f.fixed[p]) continue;
      EXPECT_NEAR(f.estimate[p], (*f.truth)[p], 0.02 * std::abs((*f.truth)[p]))
          << "robot " << f.robot + 1 << " " << ParamTable()[p].name;
      EXPECT_NEAR(f.estimate[p], (*f.truth)[p], 4.0 * f.sigma[p])
          << "robot " << f.robot + 1 << " " << ParamTable()[p].name;
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fhc::ident
