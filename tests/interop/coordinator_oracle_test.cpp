// The files of `fhc-tune export` evaluated by other tools, against `fhc-tune eval` (fhc's
// exact centre of area): fuzzylite 6 (library, FLL and .fis read from disk) and Octave's
// fuzzy-logic-toolkit (readfis + evalfis in an octave process), both switch states, on a
// grid around every breakpoint of the input sets and the switch thresholds. Asked: worst
// difference <= 1e-6 m at the exported resolution (default 1000, mm). The measured worsts
// are printed.
#include <fl/Headers.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "fhc/commands/commands.h"
#include "fhc/coord/params.h"
#include "fhc/core/number_format.h"
#include "fhc/core/status.h"
#include "fhc/session/session.h"
#include "fhc/tune/coordinator_files.h"

namespace fhc {
namespace {

namespace fs = std::filesystem;

constexpr double kAsked = 1e-6;  // m
constexpr double kMm = 1000.0;   // the export unit (default mm)

ExitCode RunTuneCli(std::vector<std::string> args) {
  args.insert(args.begin(), "fhc-tune");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::ostringstream out, err;
  return commands::RunTune(static_cast<int>(args.size()), argv.data(), out, err);
}

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("fhc_interop_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Points in mm around every breakpoint of e_A (both bands, both slopes' ends, so both switch
// thresholds ε and h·ε) and of e_i (±δ, ±(δ + s)), at offsets from 1e-7 mm (inside
// fuzzylite's comparison tolerance) to 1e-3 mm, plus a few interior values.
std::vector<double> AroundBreakpoints(const std::vector<double>& breakpoints_m,
                                      const std::vector<double>& extra_mm,
                                      const std::vector<double>& offsets_mm) {
  std::vector<double> v = extra_mm;
  for (const double b : breakpoints_m) {
    for (const double s : {-1.0, 1.0}) {
      for (const double off : offsets_mm) v.push_back(s * b * kMm + off);
    }
  }
  return v;
}

const std::vector<double> kOffsets = {-1e-3, -1e-7, 0.0, 1e-7, 1e-3};

struct Axes {
  std::vector<double> e_a, e_i;
};
Axes GridAxes(const std::vector<double>& offsets = kOffsets) {
  const coord::CoordinatorParams<double> p;
  const double off = p.epsilon * p.release_ratio;
  return {AroundBreakpoints({off, off + p.band_slope, p.epsilon, p.epsilon + p.band_slope},
                            {0.0, 2.2, -3.7, 7.0}, offsets),
          AroundBreakpoints({p.zero_band, p.zero_band + p.error_slope}, {0.0, 0.8, -2.4}, offsets)};
}

struct Point {
  double e_a, e1, e2;
};

// Writes points as an eval CSV, runs `fhc-tune eval`, returns fhc's (R1, R2) per point (mm).
std::vector<std::array<double, 2>> FhcEval(const std::vector<Point>& points, bool engaged,
                                           const fs::path& dir) {
  const fs::path in = dir / (engaged ? "points_engaged.csv" : "points_disengaged.csv");
  const fs::path out = dir / (engaged ? "fhc_engaged.csv" : "fhc_disengaged.csv");
  {
    std::ofstream f(in);
    f << "e_A,e_1,e_2,engaged\n";
    for (const Point& q : points) {
      f << FormatShortest(q.e_a) << ',' << FormatShortest(q.e1) << ',' << FormatShortest(q.e2)
        << ',' << (engaged ? 1 : 0) << '\n';
    }
  }
  EXPECT_EQ(RunTuneCli({"eval", "control", "--in", in.string(), "--out", out.string()}),
            ExitCode::kOk);
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  std::vector<std::array<double, 2>> r;
  while (std::getline(f, line)) {
    std::vector<double> v;
    std::istringstream fields(line);
    for (std::string x; std::getline(fields, x, ',');) v.push_back(std::stod(x));
    r.push_back({v.at(4), v.at(5)});
  }
  EXPECT_EQ(r.size(), points.size());
  return r;
}

fs::path Export(const fs::path& dir) {
  const fs::path prefix = dir / "fhc_coordinator";
  EXPECT_EQ(RunTuneCli({"export", "control", "--format", "fll,fis", "--out", prefix.string()}),
            ExitCode::kOk);
  return prefix;
}

std::array<double, 2> Process(fl::Engine& e, const Point& q) {
  e.getInputVariable(0)->setValue(q.e_a);
  e.getInputVariable(1)->setValue(q.e1);
  e.getInputVariable(2)->setValue(q.e2);
  e.process();
  return {e.getOutputVariable(0)->getValue(), e.getOutputVariable(1)->getValue()};
}

TEST(CoordinatorOracle, FuzzyliteEvaluatesTheExportedFilesAsFhcDoes) {
  // The full tensor grid (every combination of the three axes) in both switch states, FLL and
  // .fis from disk; the .fis carries no resolution, so fuzzylite gets the sidecar's.
  const fs::path dir = TempDir("fuzzylite");
  const fs::path prefix = Export(dir);
  const tune::CoordinatorSidecar sidecar = tune::ReadCoordinatorSidecar(prefix.string() + ".yaml");
  const Axes axes = GridAxes();
  std::vector<Point> points;
  for (double a : axes.e_a) {
    for (double e1 : axes.e_i) {
      for (double e2 : axes.e_i) points.push_back({a, e1, e2});
    }
  }
  for (const bool engaged : {true, false}) {
    const std::vector<std::array<double, 2>> fhc = FhcEval(points, engaged, dir);
    const std::string state = engaged ? "engaged" : "disengaged";
    const auto& files = engaged ? sidecar.engaged : sidecar.disengaged;
    std::unique_ptr<fl::Engine> fll(fl::FllImporter().fromFile((dir / files.at("fll")).string()));
    std::unique_ptr<fl::Engine> fis(fl::FisImporter().fromFile((dir / files.at("fis")).string()));
    for (int o = 0; o < 2; ++o) {
      fis->getOutputVariable(o)->setDefuzzifier(new fl::Centroid(sidecar.centroid_resolution));
    }
    double worst_fll = 0, worst_fis = 0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const auto y_fll = Process(*fll, points[k]);
      const auto y_fis = Process(*fis, points[k]);
      for (int o = 0; o < 2; ++o) {
        worst_fll = std::max(worst_fll, std::abs(y_fll[o] - fhc[k][o]) / kMm);
        worst_fis = std::max(worst_fis, std::abs(y_fis[o] - fhc[k][o]) / kMm);
      }
    }
    std::printf(
        "fuzzylite vs fhc, %s, %zu points, resolution %d: worst |diff| FLL %.3g m, "
        ".fis %.3g m\n",
        state.c_str(), points.size(), sidecar.centroid_resolution, worst_fll, worst_fis);
    EXPECT_LE(worst_fll, kAsked) << state;
    EXPECT_LE(worst_fis, kAsked) << state;
  }
}

TEST(CoordinatorOracle, FuzzyliteClampsInputsOutsideTheRangesAsFhcContinuesTheShoulders) {
  // The FLL inputs are range-locked: beyond the ranges fuzzylite evaluates the range end,
  // where every set is already saturated, so it still agrees with fhc's open shoulders.
  const fs::path dir = TempDir("clamp");
  const fs::path prefix = Export(dir);
  const std::vector<Point> points = {{20, 5, -5}, {-30, -4, 3.5}, {13, 0.2, 9}, {-12.5, 0, -3.2}};
  for (const bool engaged : {true, false}) {
    const auto fhc = FhcEval(points, engaged, dir);
    std::unique_ptr<fl::Engine> fll(fl::FllImporter().fromFile(
        prefix.string() + (engaged ? "_engaged.fll" : "_disengaged.fll")));
    for (std::size_t k = 0; k < points.size(); ++k) {
      const auto y = Process(*fll, points[k]);
      for (int o = 0; o < 2; ++o) EXPECT_NEAR(y[o] / kMm, fhc[k][o] / kMm, kAsked) << k;
    }
  }
}

// Lines through the grid (one input over its breakpoint values, the other two fixed at a few
// mixed-membership values): Octave's evalfis is ~0.1 s per point at 1000 samples, so the
// tensor grid of the fuzzylite test would take an hour. Octave compares exactly (no
// tolerance), so the ±1e-7 mm offsets aimed at fuzzylite's are left out: the test stays
// well under a minute.
std::vector<Point> GridLines() {
  const Axes axes = GridAxes({-1e-3, 0.0, 1e-3});
  std::vector<Point> points;
  for (std::size_t k = 0; k < axes.e_a.size(); ++k) {
    points.push_back(k % 2 ? Point{axes.e_a[k], 2.2, 0.2} : Point{axes.e_a[k], 0.7, -1.2});
  }
  for (double e : axes.e_i) {
    points.push_back({5.0, e, -0.6});
    points.push_back({-4.0, 1.1, e});
  }
  return points;
}

TEST(CoordinatorOracle, OctaveFuzzyLogicToolkitEvaluatesTheExportedFisAsFhcDoes) {
  // readfis + evalfis(x, fis, N) with the sidecar's resolution N, both switch states, in one
  // octave process; the results are written with 17 significant digits.
  if (std::system("command -v octave > /dev/null 2>&1") != 0) {
    FAIL() << "octave is not installed: scripts/deps.sh installs octave and "
              "octave-fuzzy-logic-toolkit (Debian)";
  }
  const fs::path dir = TempDir("octave");
  const fs::path prefix = Export(dir);
  const tune::CoordinatorSidecar sidecar = tune::ReadCoordinatorSidecar(prefix.string() + ".yaml");
  const std::vector<Point> points = GridLines();
  std::string script = "pkg load fuzzy-logic-toolkit;\n";
  for (const bool engaged : {true, false}) {
    const std::string state = engaged ? "engaged" : "disengaged";
    FhcEval(points, engaged, dir);  // writes points_<state>.csv
    script += "x = dlmread('" + (dir / ("points_" + state + ".csv")).string() +
              "', ',', 1, 0);\nfis = readfis('" +
              (dir / (engaged ? sidecar.engaged : sidecar.disengaged).at("fis")).string() +
              "');\ny = evalfis(x(:, 1:3), fis, " + std::to_string(sidecar.centroid_resolution) +
              ");\nf = fopen('" + (dir / ("octave_" + state + ".csv")).string() +
              "', 'w'); fprintf(f, '%.17g,%.17g\\n', y'); fclose(f);\n";
  }
  std::ofstream(dir / "oracle.m") << script;
  const std::string command = "cd '" + dir.string() +
                              "' && octave --no-gui --no-window-system --quiet --eval "
                              "\"source('oracle.m')\" > octave.log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0)
      << "octave failed; see " << (dir / "octave.log").string();
  for (const bool engaged : {true, false}) {
    const std::string state = engaged ? "engaged" : "disengaged";
    std::ifstream mine(dir / ("fhc_" + state + ".csv")), theirs(dir / ("octave_" + state + ".csv"));
    std::string a, b;
    std::getline(mine, a);  // header
    double worst = 0;
    std::size_t n = 0;
    while (std::getline(mine, a) && std::getline(theirs, b)) {
      std::vector<double> v;
      std::istringstream fa(a), fb(b);
      for (std::string x; std::getline(fa, x, ',');) v.push_back(std::stod(x));
      for (std::string x; std::getline(fb, x, ',');) v.push_back(std::stod(x));
      ASSERT_EQ(v.size(), 9u) << a << " | " << b;
      for (int o = 0; o < 2; ++o) {
        const double diff = std::abs(v[7 + o] - v[4 + o]) / kMm;
        worst = std::max(worst, diff);
        EXPECT_LE(diff, kAsked) << state << " at " << a << " octave " << b;
      }
      ++n;
    }
    EXPECT_EQ(n, points.size()) << state;
    std::printf(
        "octave fuzzy-logic-toolkit vs fhc, %s, %zu points, resolution %d: worst "
        "|diff| %.3g m\n",
        state.c_str(), n, sidecar.centroid_resolution, worst);
  }
}

// The rows of a captured session: (e_A, e_1 = x_1 − x_1^d, e_2 = x_2 − x_2^d) of both axes
// as fhc-capture logged them (samples.csv), each row in the switch state it was logged in,
// through fhc-tune eval, fuzzylite (FLL and .fis) and Octave's evalfis. Up to kPerState rows
// of each state (evenly spaced, plus every row where the switch changes and its neighbours).
TEST(CoordinatorOracle, CapturedSessionRowsInBothSwitchStates) {
  if (std::system("command -v octave > /dev/null 2>&1") != 0) {
    FAIL() << "octave is not installed: scripts/deps.sh installs octave and "
              "octave-fuzzy-logic-toolkit (Debian)";
  }
  const fs::path dir = TempDir("session_rows");
  {
    std::vector<std::string> args = {"fhc-capture",
                                     "--exercise",
                                     "elbow_flexion",
                                     "--coordinator",
                                     "fuzzy",
                                     "--epsilon",
                                     "3",
                                     "--pace",
                                     "free",
                                     "--duration",
                                     "12",
                                     "--out",
                                     (dir / "s").string(),
                                     "-q"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::ostringstream out, err;
    ASSERT_EQ(commands::RunCapture(static_cast<int>(args.size()), argv.data(), out, err),
              ExitCode::kOk)
        << err.str();
  }
  const session::Session s = session::ReadSession(dir / "s");
  struct Row {
    Point p;
    bool engaged;
    bool near_switch;
  };
  std::vector<Row> rows;
  for (std::size_t k = 1; k + 1 < s.records.size(); ++k) {
    for (int a = 0; a < 2; ++a) {
      const session::TickRecord& r = s.records[k];
      const auto& c = r.coord;
      const bool near = s.records[k - 1].coord.engaged[a] != c.engaged[a] ||
                        s.records[k + 1].coord.engaged[a] != c.engaged[a];
      rows.push_back({{c.e_a[a] * kMm, (r.robot[0].x[a] - r.robot[0].xd[a]) * kMm,
                       (r.robot[1].x[a] - r.robot[1].xd[a]) * kMm},
                      c.engaged[a] != 0,
                      near});
    }
  }
  constexpr std::size_t kPerState = 120;
  std::map<bool, std::vector<Point>> points;
  for (const bool engaged : {true, false}) {
    std::vector<std::size_t> of_state;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (rows[i].engaged == engaged) of_state.push_back(i);
    }
    ASSERT_GT(of_state.size(), 10u)
        << "the session has too few " << (engaged ? "engaged" : "disengaged") << " rows";
    const std::size_t step = std::max<std::size_t>(1, of_state.size() / kPerState);
    for (std::size_t j = 0; j < of_state.size(); ++j) {
      const Row& r = rows[of_state[j]];
      if (j % step == 0 || r.near_switch) points[engaged].push_back(r.p);
    }
  }
  const fs::path prefix = Export(dir);
  const tune::CoordinatorSidecar sidecar = tune::ReadCoordinatorSidecar(prefix.string() + ".yaml");
  std::string script = "pkg load fuzzy-logic-toolkit;\n";
  std::map<bool, std::vector<std::array<double, 2>>> fhc;
  for (const bool engaged : {true, false}) {
    const std::string state = engaged ? "engaged" : "disengaged";
    fhc[engaged] = FhcEval(points[engaged], engaged, dir);  // writes points_<state>.csv
    const auto& files = engaged ? sidecar.engaged : sidecar.disengaged;
    std::unique_ptr<fl::Engine> fll(fl::FllImporter().fromFile((dir / files.at("fll")).string()));
    std::unique_ptr<fl::Engine> fis(fl::FisImporter().fromFile((dir / files.at("fis")).string()));
    for (int o = 0; o < 2; ++o) {
      fis->getOutputVariable(o)->setDefuzzifier(new fl::Centroid(sidecar.centroid_resolution));
    }
    double worst_fll = 0, worst_fis = 0, largest_r = 0;
    for (std::size_t k = 0; k < points[engaged].size(); ++k) {
      const auto y_fll = Process(*fll, points[engaged][k]);
      const auto y_fis = Process(*fis, points[engaged][k]);
      for (int o = 0; o < 2; ++o) {
        worst_fll = std::max(worst_fll, std::abs(y_fll[o] - fhc[engaged][k][o]) / kMm);
        worst_fis = std::max(worst_fis, std::abs(y_fis[o] - fhc[engaged][k][o]) / kMm);
        largest_r = std::max(largest_r, std::abs(fhc[engaged][k][o]) / kMm);
      }
    }
    std::printf(
        "session rows, fuzzylite vs fhc, %s, %zu rows (largest |R| %.3g m): worst |diff| FLL "
        "%.3g m, .fis %.3g m\n",
        state.c_str(), points[engaged].size(), largest_r, worst_fll, worst_fis);
    EXPECT_LE(worst_fll, kAsked) << state;
    EXPECT_LE(worst_fis, kAsked) << state;
    // evalfis refuses inputs outside a variable's range (a session's e_i can leave it);
    // the sets end in flat shoulders there, so the range's end is the same input (fhc
    // continues the shoulders: FuzzyliteClampsInputsOutsideTheRangesAsFhcContinuesTheShoulders).
    script += "x = dlmread('" + (dir / ("points_" + state + ".csv")).string() +
              "', ',', 1, 0);\nfis = readfis('" + (dir / files.at("fis")).string() +
              "');\nfor j = 1:3\n  r = fis.input(j).range;\n  x(:, j) = min(max(x(:, j), r(1)), "
              "r(2));\nend\ny = evalfis(x(:, 1:3), fis, " +
              std::to_string(sidecar.centroid_resolution) + ");\nf = fopen('" +
              (dir / ("octave_" + state + ".csv")).string() +
              "', 'w'); fprintf(f, '%.17g,%.17g\\n', y'); fclose(f);\n";
  }
  // The engaged rows must include some where the coordinator commands a compensation, or
  // the comparison would only be of zeros.
  double engaged_r = 0;
  for (const auto& y : fhc[true]) engaged_r = std::max({engaged_r, std::abs(y[0]), std::abs(y[1])});
  EXPECT_GT(engaged_r, 0.1) << "no engaged row with |R| > 0.1 mm";
  std::ofstream(dir / "oracle.m") << script;
  const std::string command = "cd '" + dir.string() +
                              "' && octave --no-gui --no-window-system --quiet --eval "
                              "\"source('oracle.m')\" > octave.log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0)
      << "octave failed; see " << (dir / "octave.log").string();
  for (const bool engaged : {true, false}) {
    const std::string state = engaged ? "engaged" : "disengaged";
    std::ifstream theirs(dir / ("octave_" + state + ".csv"));
    double worst = 0;
    std::size_t n = 0;
    for (std::string line; std::getline(theirs, line) && n < fhc[engaged].size(); ++n) {
      const std::size_t comma = line.find(',');
      ASSERT_NE(comma, std::string::npos) << line;
      const double y[2] = {std::stod(line.substr(0, comma)), std::stod(line.substr(comma + 1))};
      for (int o = 0; o < 2; ++o) {
        const double diff = std::abs(y[o] - fhc[engaged][n][o]) / kMm;
        worst = std::max(worst, diff);
        EXPECT_LE(diff, kAsked) << state << " row " << n;
      }
    }
    EXPECT_EQ(n, fhc[engaged].size()) << state;
    std::printf("session rows, octave evalfis vs fhc, %s, %zu rows: worst |diff| %.3g m\n",
                state.c_str(), n, worst);
  }
}

}  // namespace
}  // namespace fhc
