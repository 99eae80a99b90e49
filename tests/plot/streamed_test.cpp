// Bounded-memory plotting: the incremental decimator, the sample columns, and the
// session/paper figure sets of sessions read a chunk at a time (StreamedSession) against the
// same sets of the sessions read whole (ReadSession), compared as SVG text byte for byte.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "fhc/plot/decimate.h"
#include "fhc/plot/figure_files.h"
#include "fhc/plot/figure_sets.h"
#include "fhc/plot/layout.h"
#include "fhc/plot/render.h"
#include "fhc/plot/sample_columns.h"
#include "fhc/session/session.h"
#include "fhc/session/writer.h"

namespace fhc::plot {
namespace {

namespace fs = std::filesystem;

// ---- The decimator as it was before it became incremental (lib/plot/src/decimate.cpp at
// main e66beb5), kept here as the reference the incremental one must reproduce exactly.
class ReferenceDecimator {
 public:
  ReferenceDecimator(const AxisMap& mx, const AxisMap& my) : mx_(mx), my_(my) {}
  void Add(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) {
      Break();
      return;
    }
    const Point p{mx_.ToPixel(x), my_.ToPixel(y)};
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      Break();
      return;
    }
    const auto column = static_cast<std::int64_t>(std::floor(std::clamp(p.x, -1e7, 1e7)));
    if (count_ > 0 && column != column_) Flush();
    if (count_ == 0) {
      column_ = column;
      first_ = last_ = min_ = max_ = Entry{p, index_};
    } else {
      last_ = Entry{p, index_};
      if (p.y > min_.p.y) min_ = last_;
      if (p.y < max_.p.y) max_ = last_;
    }
    ++count_;
    ++index_;
  }
  void Break() {
    Flush();
    if (!current_.empty()) pieces_.push_back(std::move(current_));
    current_.clear();
  }
  Pieces Finish() {
    Break();
    return std::move(pieces_);
  }

 private:
  struct Entry {
    Point p;
    std::int64_t index = 0;
  };
  void Flush() {
    if (count_ == 0) return;
    std::array<Entry, 4> e = {first_, min_, max_, last_};
    std::sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) { return a.index < b.index; });
    std::int64_t previous = -1;
    for (const Entry& entry : e) {
      if (entry.index == previous) continue;
      current_.push_back(entry.p);
      previous = entry.index;
    }
    count_ = 0;
  }
  AxisMap mx_, my_;
  std::int64_t column_ = 0, count_ = 0, index_ = 0;
  Entry first_, last_, min_, max_;
  std::vector<Point> current_;
  Pieces pieces_;
};

Pieces ReferenceDecimate(std::span<const double> x, std::span<const double> y, const AxisMap& mx,
                         const AxisMap& my, bool step) {
  ReferenceDecimator d(mx, my);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (step && i > 0 && std::isfinite(y[i - 1]) && std::isfinite(y[i])) d.Add(x[i], y[i - 1]);
    d.Add(x[i], y[i]);
  }
  return d.Finish();
}

bool SamePieces(const Pieces& a, const Pieces& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].size() != b[i].size()) return false;
    for (std::size_t k = 0; k < a[i].size(); ++k) {
      // Bitwise: the same doubles, not merely close ones.
      if (std::memcmp(&a[i][k], &b[i][k], sizeof(Point)) != 0) return false;
    }
  }
  return true;
}

// A series with what makes decimation hard: quantised plateaus (ties in pixel y), spikes,
// NaN gaps, ±Inf, repeated times, samples far outside the map.
void RandomSeries(std::mt19937_64& rng, std::size_t n, std::vector<double>& x,
                  std::vector<double>& y) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  x.resize(n);
  y.resize(n);
  double t = -0.5, v = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    t += u(rng) < 0.02 ? 0.0 : 1e-3 * (0.5 + u(rng));
    v += (u(rng) - 0.5) * 0.1;
    x[i] = t;
    const double r = u(rng);
    y[i] = r < 0.01    ? std::nan("")
           : r < 0.012 ? std::numeric_limits<double>::infinity()
           : r < 0.02  ? 50.0 * (u(rng) - 0.5)
           : r < 0.5   ? std::round(v * 8.0) / 8.0
                       : v;
    if (u(rng) < 0.003) x[i] = std::nan("");
  }
}

TEST(MinMaxDecimator, ChunksOfAnySizeGiveExactlyTheWholeArrayDecimationOfTheOldCode) {
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<double> x, y;
    RandomSeries(rng, 500 + static_cast<std::size_t>(u(rng) * 20000), x, y);
    const AxisMap mx{0.0, 5.0 + 10.0 * u(rng), 80.0, 80.0 + 200.0 + 1500.0 * u(rng)};
    const AxisMap my{-2.0, 2.0, 900.0, 40.0};
    for (bool step : {false, true}) {
      const Pieces expected = ReferenceDecimate(x, y, mx, my, step);
      ASSERT_FALSE(expected.empty());
      EXPECT_TRUE(SamePieces(DecimateMinMax(x, y, mx, my, step), expected)) << trial;
      for (int sizes = 0; sizes < 4; ++sizes) {
        MinMaxDecimator d(mx, my, step);
        std::size_t at = 0;
        while (at < x.size()) {
          // 1, the whole rest, or a random size.
          const std::size_t left = x.size() - at;
          const std::size_t k =
              sizes == 0 ? 1
              : sizes == 1
                  ? left
                  : 1 + static_cast<std::size_t>(u(rng) * std::min<std::size_t>(left, 3000));
          d.Add(std::span<const double>(x).subspan(at, std::min(k, left)),
                std::span<const double>(y).subspan(at, std::min(k, left)));
          at += std::min(k, left);
        }
        ASSERT_TRUE(SamePieces(d.Finish(), expected)) << "trial " << trial << " sizes " << sizes;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 40 * 2 * 4);
}

TEST(SampleColumn, ReadsBackEveryValueBitForBitInMemoryAndFromItsTemporaryFile) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (std::size_t n :
       {std::size_t{0}, std::size_t{1}, SampleColumn::kInMemoryValues,
        SampleColumn::kInMemoryValues + 1, 3 * SampleColumn::kInMemoryValues + 17}) {
    std::vector<double> values(n);
    for (double& v : values) v = u(rng);
    if (n > 3) values[2] = std::nan("");
    auto x = std::make_shared<SampleColumn>();
    auto y = std::make_shared<SampleColumn>();
    for (std::size_t at = 0; at < n;) {
      const std::size_t k = std::min<std::size_t>(n - at, 1 + rng() % 5000);
      x->Append(std::span<const double>(values).subspan(at, k));
      for (std::size_t i = at; i < at + k; ++i) y->Append(-values[i]);
      at += k;
    }
    ASSERT_EQ(x->size(), n);
    std::vector<double> back_x, back_y;
    ColumnSeries(x, y).ForEachChunk([&](std::span<const double> cx, std::span<const double> cy) {
      ASSERT_EQ(cx.size(), cy.size());
      ASSERT_LE(cx.size(), SampleColumn::kChunkValues);
      back_x.insert(back_x.end(), cx.begin(), cx.end());
      back_y.insert(back_y.end(), cy.begin(), cy.end());
    });
    ASSERT_EQ(back_x.size(), n);
    // (memcmp of an empty column would pass null pointers, which UBSan rightly refuses.)
    if (n > 0) {
      EXPECT_EQ(std::memcmp(back_x.data(), values.data(), n * sizeof(double)), 0) << n;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const double neg = -values[i];
      ASSERT_EQ(std::memcmp(&back_y[i], &neg, sizeof(double)), 0) << i;
    }
  }
}

TEST(SampleColumn, AFullTemporaryDirectoryIsAnIoErrorNamingIt) {
  // A file-size limit below the first spill makes the write fail (EFBIG) like a full disk.
  struct rlimit old {};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  struct rlimit small = old;
  small.rlim_cur = 4096;
  signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  SampleColumn c;
  std::vector<double> values(SampleColumn::kInMemoryValues + 1, 1.0);
  try {
    c.Append(values);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kIoError);
    EXPECT_NE(std::string(e.what()).find("temporary file in "), std::string::npos) << e.what();
  }
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old), 0);
  signal(SIGXFSZ, SIG_DFL);
}

// ---- Figure sets: streamed against read whole.

// One directory per test process: ctest runs the cases of this suite side by side.
std::string Root() {
  static const std::string root =
      (fs::path(::testing::TempDir()) / ("fhc_plot_streamed_" + std::to_string(::getpid())))
          .string();
  return root;
}

int Shell(const std::string& cmd) { return std::system(cmd.c_str()); }

const std::string kBin = FHC_BINARY_DIR;

void Capture(const std::string& name, const std::string& type, double seconds) {
  const std::string cmd =
      kBin + "/apps/fhc-capture --exercise elbow_flexion -d " + std::to_string(seconds) +
      " --pace free -q --force" + " --set exercise.load_events[0].time=1.5" +
      " --set control.coordinator.epsilon=0.0005" + " --set control.coordinator.type=" + type +
      " --out " + Root() + "/" + name;
  ASSERT_EQ(Shell(cmd), 0) << cmd;
}

class Streamed : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::create_directories(Root());
    Capture("s0", "none", 3);
    Capture("s1", "fuzzy", 3);
    // Longer than a column keeps in memory: the streamed path reads its temporary files.
    Capture("long", "fuzzy", 70);
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }
};

RunConfig ConfigOf(double eps, const std::string& coordinator) {
  RunConfig c;
  c.load_changes_s = {1.5};
  c.epsilon_m = eps;
  c.coordinator = coordinator;
  return c;
}

// Every figure of both sets laid out and rendered as SVG: equal text, figure by figure.
void ExpectSameSvg(const FigureSet& whole, const FigureSet& streamed, const RenderOptions& o) {
  ASSERT_EQ(whole.figures.size(), streamed.figures.size());
  EXPECT_EQ(whole.warnings, streamed.warnings);
  std::vector<std::string> w;
  const TextEngine text(o.font_path, false, &w);
  for (std::size_t i = 0; i < whole.figures.size(); ++i) {
    ASSERT_EQ(whole.figures[i].stem, streamed.figures[i].stem);
    const std::string a = RenderSvg(ComputeLayout(whole.figures[i].figure, o, text));
    const std::string b = RenderSvg(ComputeLayout(streamed.figures[i].figure, o, text));
    EXPECT_GT(a.size(), 2000u) << whole.figures[i].stem;
    EXPECT_TRUE(a == b) << whole.figures[i].stem << ": the streamed figure differs (" << a.size()
                        << " vs " << b.size() << " bytes)";
  }
}

TEST_F(Streamed, SessionFiguresAreByteIdenticalSvgToTheSessionReadWhole) {
  for (const char* name : {"s1", "long"}) {
    const fs::path dir = fs::path(Root()) / name;
    const session::Session whole = session::ReadSession(dir);
    const StreamedSession streamed = StreamedSession::Read(dir);
    EXPECT_EQ(streamed.rows(), whole.records.size());
    for (std::optional<double> eps : {std::optional<double>(), std::optional<double>(1e-3)}) {
      ExpectSameSvg(SessionFigures(whole, ConfigOf(5e-4, "fuzzy"), eps),
                    SessionFigures(streamed, ConfigOf(5e-4, "fuzzy"), eps), RenderOptions{});
    }
  }
}

TEST_F(Streamed, PaperFiguresAreByteIdenticalSvgToTheSessionsReadWholeAtTwoSizes) {
  const session::Session w0 = session::ReadSession(fs::path(Root()) / "s0");
  const session::Session w1 = session::ReadSession(fs::path(Root()) / "s1");
  const StreamedSession s0 = StreamedSession::Read(fs::path(Root()) / "s0");
  const StreamedSession s1 = StreamedSession::Read(fs::path(Root()) / "s1");
  const RunConfig c0 = ConfigOf(5e-4, "none"), c1 = ConfigOf(5e-4, "fuzzy");
  RenderOptions small;
  small.width_px = 1004;
  small.height_px = 709;
  small.dpi = 300;
  for (const RenderOptions& o : {RenderOptions{}, small}) {
    ExpectSameSvg(PaperFigures(w0, c0, w1, c1, {}), PaperFigures(s0, c0, s1, c1, {}), o);
  }
  // Mismatched sessions (3 s against 70 s): the same warnings, the same figures.
  const session::Session wl = session::ReadSession(fs::path(Root()) / "long");
  const StreamedSession sl = StreamedSession::Read(fs::path(Root()) / "long");
  PaperOptions allow;
  allow.allow_mismatch = true;
  allow.epsilon_m = 1e-3;
  const FigureSet whole = PaperFigures(w0, c0, wl, c1, allow);
  EXPECT_FALSE(whole.warnings.empty());
  ExpectSameSvg(whole, PaperFigures(s0, c0, sl, c1, allow), RenderOptions{});
}

TEST_F(Streamed, AnUnfinishedTruncatedSessionGivesTheSameWarningsAndFigures) {
  const fs::path dir = fs::path(Root()) / "cut";
  fs::remove_all(dir);
  fs::copy(fs::path(Root()) / "s1", dir);
  // The recorder "died": session.yaml still says recording, the last row is half written.
  {
    std::ifstream in(dir / "session.yaml");
    std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t at = yaml.find("status: complete");
    ASSERT_NE(at, std::string::npos);
    yaml.replace(at, 16, "status: recording");
    std::ofstream(dir / "session.yaml") << yaml;
  }
  fs::resize_file(dir / "samples.csv", fs::file_size(dir / "samples.csv") - 40);
  const session::Session whole = session::ReadSession(dir);
  const StreamedSession streamed = StreamedSession::Read(dir);
  ASSERT_TRUE(whole.truncated_last_row);
  EXPECT_TRUE(streamed.info().truncated_last_row);
  EXPECT_EQ(streamed.info().warnings, whole.warnings);
  ExpectSameSvg(SessionFigures(whole, ConfigOf(5e-4, "fuzzy"), std::nullopt),
                SessionFigures(streamed, ConfigOf(5e-4, "fuzzy"), std::nullopt), RenderOptions{});
}

TEST_F(Streamed, ACorruptRowIsTheSameErrorAsReadSessionGives) {
  const fs::path dir = fs::path(Root()) / "corrupt";
  fs::remove_all(dir);
  fs::copy(fs::path(Root()) / "s0", dir);
  {
    std::fstream f(dir / "samples.csv", std::ios::in | std::ios::out);
    f.seekp(static_cast<std::streamoff>(fs::file_size(dir / "samples.csv") / 2));
    f << "x,NaN,inf,";
  }
  std::string whole_error, streamed_error;
  ExitCode whole_code = ExitCode::kOk, streamed_code = ExitCode::kOk;
  try {
    (void)session::ReadSession(dir);
  } catch (const Error& e) {
    whole_error = e.what();
    whole_code = e.code();
  }
  try {
    (void)StreamedSession::Read(dir);
  } catch (const Error& e) {
    streamed_error = e.what();
    streamed_code = e.code();
  }
  EXPECT_EQ(whole_code, ExitCode::kDataError);
  EXPECT_FALSE(whole_error.empty());
  EXPECT_EQ(streamed_code, whole_code);
  EXPECT_EQ(streamed_error, whole_error);
}

TEST_F(Streamed, FhcPlotSessionWithAnUnusableTmpdirExits74NamingItAndWritesNoFigure) {
  // The 70 s session outgrows the in-memory columns: its temporary files are needed.
  const fs::path out = fs::path(Root()) / "tmpdir_out";
  const fs::path err = fs::path(Root()) / "tmpdir_err.txt";
  const std::string cmd = "TMPDIR=" + Root() + "/no_such_dir " + kBin + "/apps/fhc-plot session " +
                          Root() + "/long --out " + out.string() + " -q 2> " + err.string();
  const int status = Shell(cmd);
  ASSERT_TRUE(WIFEXITED(status)) << cmd;
  EXPECT_EQ(WEXITSTATUS(status), 74) << cmd;
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("fhc-plot: error:"), std::string::npos) << text;
  EXPECT_NE(text.find("temporary file in " + Root() + "/no_such_dir"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out / "tracking_errors.png"));
  EXPECT_FALSE(fs::exists(out / "tracking_errors.svg"));
}

}  // namespace
}  // namespace fhc::plot
