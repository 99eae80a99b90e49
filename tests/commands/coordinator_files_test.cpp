// fhc-tune export / eval / import in-process: the whole coordinator (both switch states,
// sidecar read back), every --set honoured, options that do not apply refused, units,
// resolution, eval on points whose outputs Table 2 fixes (consequent peaks), and import:
// export -> import -> capture reproduces the session, edits are read or refused.
#include "fhc/tune/coordinator_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fhc/commands/commands.h"
#include "fhc/core/status.h"
#include "fhc/tune/run_tune.h"
#include "fhc/tune/tuner.h"
#include "tune_cli.h"

namespace fhc::commands {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path TempDir(const std::string& name) {
  const fs::path dir = testing::RemovedTempPath("fhc_coordinator_files_" + name);
  fs::create_directories(dir);
  return dir;
}

TEST(CoordinatorExport, WritesBothSwitchStatesAndASidecarFhcReadsBack) {
  const fs::path dir = TempDir("both");
  const Outcome o = RunCli(
      {"export", "control", "--format", "fll,fis", "--out", (dir / "fhc_coordinator").string()});
  ASSERT_EQ(o.code, ExitCode::kOk) << o.message;
  for (const char* state : {"engaged", "disengaged"}) {
    for (const char* ext : {"fll", "fis"}) {
      const std::string text = ReadAll(dir / ("fhc_coordinator_" + std::string(state) + "." + ext));
      EXPECT_THAT(text, HasSubstr("fhc_coordinator_" + std::string(state)));
      // The switch in the description, in mm; closed shoulders: no infinity anywhere.
      EXPECT_THAT(text, HasSubstr("engage at |e_A| >= eps = 3 mm"));
      EXPECT_THAT(text, HasSubstr("release at |e_A| <= h*eps = 1.5 mm"));
      EXPECT_THAT(text, Not(HasSubstr("inf")));
      EXPECT_THAT(text, HasSubstr("-12"));  // e_A range in mm
    }
  }
  EXPECT_THAT(ReadAll(dir / "fhc_coordinator_engaged.fll"), HasSubstr("lock-range: true"));
  EXPECT_THAT(ReadAll(dir / "fhc_coordinator_engaged.fll"), HasSubstr("Centroid 1000"));
  const tune::CoordinatorSidecar s = tune::ReadCoordinatorSidecar(dir / "fhc_coordinator.yaml");
  const coord::CoordinatorParams<double> defaults;
  EXPECT_EQ(s.unit, "mm");
  EXPECT_EQ(s.centroid_resolution, 1000);
  EXPECT_EQ(s.epsilon, defaults.epsilon);
  EXPECT_EQ(s.release_threshold, defaults.epsilon * defaults.release_ratio);
  EXPECT_EQ(s.params.band_slope, defaults.band_slope);
  EXPECT_EQ(s.params.output_width, defaults.output_width);
  EXPECT_EQ(s.engaged.at("fis"), "fhc_coordinator_engaged.fis");
  EXPECT_EQ(s.disengaged.at("fll"), "fhc_coordinator_disengaged.fll");
}

TEST(CoordinatorExport, MakesAMissingOutputDirectoryAndRefusesOneItCannotMake) {
  const fs::path dir = TempDir("mkdir");
  const Outcome made =
      RunCli({"export", "control", "--out", (dir / "a" / "b" / "fhc_coordinator").string()});
  ASSERT_EQ(made.code, ExitCode::kOk) << made.message;
  EXPECT_TRUE(fs::is_regular_file(dir / "a" / "b" / "fhc_coordinator.yaml"));
  std::ofstream(dir / "file") << "x";
  const Outcome refused = RunCli({"export", "control", "--out", (dir / "file" / "c").string()});
  EXPECT_EQ(refused.code, ExitCode::kCantCreate);
  EXPECT_THAT(refused.message, HasSubstr("cannot create directory"));
}

TEST(CoordinatorExport, HonoursEverySetUnitAndResolution) {
  const fs::path dir = TempDir("set");
  const Outcome o = RunCli({"export", "control", "--unit", "m", "--resolution", "2500", "--set",
                            "control.coordinator.r_max=4mm", "--set",
                            "control.coordinator.epsilon=5mm", "--out", (dir / "c").string()});
  ASSERT_EQ(o.code, ExitCode::kOk) << o.message;
  const std::string fll = ReadAll(dir / "c_engaged.fll");
  EXPECT_THAT(fll, HasSubstr("term: P Triangle 0.001 0.004 0.007"));  // r_max 4 mm, W 3 mm
  EXPECT_THAT(fll, HasSubstr("engage at |e_A| >= eps = 0.005 m"));
  EXPECT_THAT(fll, HasSubstr("Centroid 2500"));
  const tune::CoordinatorSidecar s = tune::ReadCoordinatorSidecar(dir / "c.yaml");
  EXPECT_EQ(s.unit, "m");
  EXPECT_EQ(s.centroid_resolution, 2500);
  EXPECT_EQ(s.params.r_max, 0.004);
  EXPECT_EQ(s.epsilon, 0.005);
  EXPECT_EQ(s.release_threshold, 0.005 * 0.5);
  // A key that does not exist is refused, not ignored.
  EXPECT_EQ(RunCli({"export", "control", "--set", "control.coordinator.rmax=4mm", "--out",
                    (dir / "d").string()})
                .code,
            ExitCode::kConfig);
}

TEST(CoordinatorExport, RefusesWhatDoesNotApply) {
  const std::string out = (TempDir("refuse") / "c").string();
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--exercise", "elbow_flexion"},
        {"--plant", "sim"},
        {"--in", "x.csv"},
        {"--force"},
        {"--free", "r_max"},
        {"--rig", "sim"}}) {
    std::vector<std::string> args = {"export", "control", "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const Outcome o = RunCli(args);
    EXPECT_EQ(o.code, ExitCode::kUsage) << extra[0];
    EXPECT_THAT(o.message, HasSubstr(extra[0] + " does not apply to export"));
  }
  EXPECT_EQ(RunCli({"export", "control"}).code, ExitCode::kUsage);  // no --out
  EXPECT_EQ(RunCli({"export", "control", "--unit", "cm", "--out", out}).code, ExitCode::kUsage);
  EXPECT_EQ(RunCli({"export", "control", "--resolution", "0", "--out", out}).code,
            ExitCode::kUsage);
  EXPECT_EQ(RunCli({"eval", "control", "--in", "x.csv", "--resolution", "10"}).code,
            ExitCode::kUsage);
  EXPECT_EQ(RunCli({"eval", "control", "--in", "x.csv", "--format", "fis"}).code, ExitCode::kUsage);
  EXPECT_EQ(RunCli({"--exercise", "elbow_flexion", "--unit", "mm", "--out", out}).code,
            ExitCode::kUsage);
  const Outcome crisp =
      RunCli({"export", "control", "--set", "control.coordinator.type=crisp", "--out", out});
  EXPECT_EQ(crisp.code, ExitCode::kConfig);
  EXPECT_THAT(crisp.message, HasSubstr("crisp"));
  // fhc's predictive coordinator has no fuzzy engine to export (fhc-tune tunes it:
  // TunePredictiveCommand.*).
  const Outcome predictive =
      RunCli({"export", "control", "--set", "control.coordinator.type=predictive", "--out", out});
  EXPECT_EQ(predictive.code, ExitCode::kConfig);
  EXPECT_THAT(predictive.message, HasSubstr("'predictive', which is not a fuzzy engine"));
  EXPECT_FALSE(fs::exists(out)) << "refused before anything is written";
}

// The numeric rows of an eval CSV (header dropped).
std::vector<std::vector<double>> Rows(const std::string& csv) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

TEST(CoordinatorEval, GivesTable2PeaksInEitherUnitAndFlagsOutOfRangeRows) {
  // Where one rule's antecedent is fully true and no other fires, each output is its
  // consequent set alone, which defuzzifies to its peak (to rounding, 1e-12 of the unit):
  // Table 2 row 1 (P P P -> R1 N, R2 Z) at e_A = 6 mm (fully P in both states: beyond
  // ε + w), e_i = 3 mm; "e_A is Z" at 0.
  const fs::path dir = TempDir("eval");
  std::ofstream(dir / "mm.csv") << "t,engaged,e_2,e_1,e_A\n"
                                   "0.1,1,3,3,6\n0.2,0,3,3,6\n0.3,1,1,-2,0\n0.4,1,3,3,20\n";
  const Outcome mm = RunCli({"eval", "control", "--in", (dir / "mm.csv").string()});
  ASSERT_EQ(mm.code, ExitCode::kOk) << mm.message;
  EXPECT_THAT(mm.out, ::testing::StartsWith("t,engaged,e_2,e_1,e_A,R1,R2,in_range\n0.1,1,3,3,6,"));
  const std::vector<std::vector<double>> want = {{0.1, 1, 3, 3, 6, -3, 0, 1},
                                                 {0.2, 0, 3, 3, 6, -3, 0, 1},
                                                 {0.3, 1, 1, -2, 0, 0, 0, 1},
                                                 {0.4, 1, 3, 3, 20, -3, 0, 0}};
  const auto got = Rows(mm.out);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t r = 0; r < want.size(); ++r) {
    ASSERT_EQ(got[r].size(), want[r].size());
    for (std::size_t c = 0; c < want[r].size(); ++c) EXPECT_NEAR(got[r][c], want[r][c], 1e-12);
  }
  EXPECT_THAT(mm.err, HasSubstr("1 of 4 rows have an input outside the exported ranges"));
  std::ofstream(dir / "m.csv") << "e_A,e_1,e_2,engaged\n0.006,0.003,0.003,1\n";
  const Outcome m = RunCli({"eval", "control", "--unit", "m", "--in", (dir / "m.csv").string(),
                            "--out", (dir / "m_out.csv").string()});
  ASSERT_EQ(m.code, ExitCode::kOk) << m.message;
  const auto metres = Rows(ReadAll(dir / "m_out.csv"));
  ASSERT_EQ(metres.size(), 1u);
  EXPECT_NEAR(metres[0][4], -0.003, 1e-15);
  EXPECT_NEAR(metres[0][5], 0, 1e-15);
  // --set reaches eval too: R_max = 4 mm moves the peak.
  const Outcome set = RunCli({"eval", "control", "--set", "control.coordinator.r_max=4mm", "--in",
                              (dir / "mm.csv").string()});
  ASSERT_EQ(set.code, ExitCode::kOk) << set.message;
  EXPECT_NEAR(Rows(set.out)[0][5], -4, 1e-12);
}

TEST(CoordinatorEval, BadInputIsADataErrorNamingTheLine) {
  const fs::path dir = TempDir("bad");
  std::ofstream(dir / "nocol.csv") << "e_A,e_1,engaged\n1,2,1\n";
  std::ofstream(dir / "bad.csv") << "e_A,e_1,e_2,engaged\n1,2,3,1\n1,x,3,1\n";
  std::ofstream(dir / "flag.csv") << "e_A,e_1,e_2,engaged\n1,2,3,2\n";
  std::ofstream(dir / "short.csv") << "e_A,e_1,e_2,engaged\n1,2,3\n";
  const Outcome nocol = RunCli({"eval", "control", "--in", (dir / "nocol.csv").string()});
  EXPECT_EQ(nocol.code, ExitCode::kDataError);
  EXPECT_THAT(nocol.message, HasSubstr("no column 'e_2'"));
  const Outcome bad = RunCli({"eval", "control", "--in", (dir / "bad.csv").string()});
  EXPECT_EQ(bad.code, ExitCode::kDataError);
  EXPECT_THAT(bad.message, HasSubstr("bad.csv:3: 'x' is not a finite number"));
  EXPECT_EQ(RunCli({"eval", "control", "--in", (dir / "flag.csv").string()}).code,
            ExitCode::kDataError);
  EXPECT_EQ(RunCli({"eval", "control", "--in", (dir / "short.csv").string()}).code,
            ExitCode::kDataError);
  EXPECT_EQ(RunCli({"eval", "control", "--in", (dir / "missing.csv").string()}).code,
            ExitCode::kNoInput);
  EXPECT_EQ(RunCli({"eval", "control"}).code, ExitCode::kUsage);
}

}  // namespace
}  // namespace fhc::commands

namespace fhc::commands {
namespace {

ExitCode RunCaptureCli(std::vector<std::string> args) {
  args.insert(args.begin(), "fhc-capture");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::ostringstream out, err;
  try {
    return RunCapture(static_cast<int>(args.size()), argv.data(), out, err);
  } catch (const Error& e) {
    ADD_FAILURE() << e.what();
    return e.code();
  }
}

void Replace(const fs::path& file, const std::string& from, const std::string& to) {
  std::string text = ReadAll(file);
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " in " << file;
  text.replace(at, from.size(), to);
  std::ofstream(file) << text;
}

// A coordinator with values whose mm form does not convert back exactly (e.g. (h·ε + w)·1000),
// and ε small enough that elbow_flexion's load change engages it.
coord::CoordinatorParams<double> Awkward() {
  coord::CoordinatorParams<double> p;
  p.epsilon = 1.3e-3;
  p.release_ratio = 0.55;
  p.zero_band = 0.45e-3;
  p.error_slope = 1.1e-3;
  p.band_slope = 2.9e-3;
  p.r_max = 3.7e-3;
  p.output_width = 2.7e-3;
  return p;
}

TEST(CoordinatorImport, RoundTripReproducesTheCoordinatorAndItsCaptureBitForBit) {
  const fs::path dir = TempDir("roundtrip");
  tune::WriteText(dir / "orig.yaml", tune::CoordinatorYaml(Awkward()));
  for (const char* format : {"fll", "fis"}) {
    const std::string f = format;
    ASSERT_EQ(RunCli({"export", (dir / "orig.yaml").string(), "--format", f, "--out",
                      (dir / ("c_" + f)).string()})
                  .code,
              ExitCode::kOk);
    const Outcome o = RunCli({"import", (dir / ("c_" + f + ".yaml")).string(), "--out",
                              (dir / ("imported_" + f + ".yaml")).string()});
    ASSERT_EQ(o.code, ExitCode::kOk) << o.message;
    // The same parameters to the bit: the files' text equals.
    EXPECT_EQ(ReadAll(dir / ("imported_" + f + ".yaml")), ReadAll(dir / "orig.yaml")) << f;
  }
  // samples.csv without the loop's wall-clock columns (busy_us, latency_us), the only ones a
  // rerun of the same config may change.
  auto capture = [&](const std::string& control, const std::string& name) {
    EXPECT_EQ(RunCaptureCli({"--exercise", "elbow_flexion", "--duration", "12", "--pace", "free",
                             "--control", control, "-q", "--out", (dir / name).string()}),
              ExitCode::kOk);
    std::istringstream in(ReadAll(dir / name / "samples.csv"));
    std::vector<std::vector<std::string>> rows;
    for (std::string line; std::getline(in, line);) {
      std::vector<std::string> row;
      std::istringstream fields(line);
      for (std::string f; std::getline(fields, f, ',');) row.push_back(f);
      rows.push_back(row);
    }
    const std::vector<std::string> header = rows.at(0);
    for (auto& row : rows) {
      for (std::size_t c = header.size(); c-- > 0;) {
        if (header[c] == "busy_us" || header[c] == "latency_us") row.erase(row.begin() + c);
      }
    }
    return rows;
  };
  const auto original = capture((dir / "orig.yaml").string(), "s_orig");
  ASSERT_GT(original.size(), 1000u);
  // The coordinator acted (engaged, non-zero R1_x), so its parameters shaped the session.
  const auto col = std::find(original[0].begin(), original[0].end(), "R1_x") - original[0].begin();
  ASSERT_LT(col, static_cast<long>(original[0].size()));
  int acting = 0;
  for (std::size_t r = 1; r < original.size(); ++r) acting += std::stod(original[r][col]) != 0;
  EXPECT_GT(acting, 10);
  EXPECT_TRUE(original == capture((dir / "imported_fis.yaml").string(), "s_fis"));
  EXPECT_TRUE(original == capture((dir / "imported_fll.yaml").string(), "s_fll"));
}

TEST(CoordinatorImport, AnEditThatKeepsTheStructureIsRead) {
  // δ 0.5 -> 0.6 mm in both engines (the e_i range ±(δ + s) unchanged: s becomes 0.9 mm).
  const fs::path dir = TempDir("edit");
  ASSERT_EQ(RunCli({"export", "control", "--out", (dir / "c").string()}).code, ExitCode::kOk);
  for (const char* state : {"c_engaged.fll", "c_disengaged.fll"}) {
    for (int k = 0; k < 2; ++k) {  // e1 and e2
      Replace(dir / state, "Trapezoid -1.5 -0.5 0.5 1.5", "Trapezoid -1.5 -0.6 0.6 1.5");
      Replace(dir / state, "Trapezoid -3.006 -3 -1.5 -0.5\n", "Trapezoid -3.006 -3 -1.5 -0.6\n");
      Replace(dir / state, "Trapezoid 0.5 1.5 3 3.006", "Trapezoid 0.6 1.5 3 3.006");
    }
  }
  const Outcome o = RunCli({"import", (dir / "c.yaml").string(), "--format", "fll", "--out",
                            (dir / "edited.yaml").string()});
  ASSERT_EQ(o.code, ExitCode::kOk) << o.message;
  const coord::CoordinatorParams<double> p =
      tune::ReadCoordinatorConfig((dir / "edited.yaml").string(), {});
  EXPECT_NEAR(p.zero_band, 0.6e-3, 1e-15);
  EXPECT_NEAR(p.error_slope, 0.9e-3, 1e-15);
  EXPECT_EQ(p.r_max, coord::CoordinatorParams<double>{}.r_max);
}

TEST(CoordinatorImport, AnEditThatBreaksTheStructureIsRefused) {
  const fs::path dir = TempDir("broken");
  auto fresh = [&] {
    EXPECT_EQ(
        RunCli({"export", "control", "--format", "fll,fis", "--out", (dir / "c").string()}).code,
        ExitCode::kOk);
  };
  auto import = [&](const char* format) {
    return RunCli({"import", (dir / "c.yaml").string(), "--format", format, "--out",
                   (dir / "x.yaml").string()});
  };
  fresh();
  Replace(dir / "c_engaged.fll", "term: P Trapezoid 0.5 1.5 3 3.006",
          "term: P Trapezoid 0.7 1.5 3 3.006");
  Outcome o = import("fll");
  EXPECT_EQ(o.code, ExitCode::kConfig);
  EXPECT_THAT(o.message, HasSubstr("c_engaged.fll: the file no longer has the coordinator's "
                                   "structure: variable 'e1' term 'P'"));
  fresh();
  Replace(dir / "c_engaged.fis", "3 3 3, 1 2 (1) : 1", "3 3 3, 2 2 (1) : 1");
  o = import("fis");
  EXPECT_EQ(o.code, ExitCode::kConfig);
  EXPECT_THAT(o.message, HasSubstr("rules differ"));
  fresh();
  Replace(dir / "c_disengaged.fis", "MF2='Z':'trapmf',[-6 -3 3 6]", "MF2='Z':'trapmf',[-6 -2 2 6]");
  o = import("fis");
  EXPECT_EQ(o.code, ExitCode::kConfig);
  EXPECT_THAT(o.message, HasSubstr("sidecar's switch thresholds"));
  fresh();
  Replace(dir / "c_engaged.fis", "MF3='P':'trimf'", "MF3='Q':'trimf'");
  EXPECT_EQ(import("fis").code, ExitCode::kConfig);
  EXPECT_EQ(RunCli({"import", (dir / "c.yaml").string()}).code, ExitCode::kUsage);  // no --out
  EXPECT_EQ(RunCli({"import", (dir / "none.yaml").string(), "--out", "x"}).code,
            ExitCode::kNoInput);
}

}  // namespace
}  // namespace fhc::commands
