#include "fhc/plot/figure_sets.h"

#include <expat.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fhc/core/status.h"
#include "fhc/plot/figure_files.h"
#include "fhc/plot/render.h"
#include "fhc/session/session.h"
#include "fhc/session/writer.h"

namespace fhc::plot {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// ---- Synthetic sessions in the real file format (SessionWriter → ReadSession).
//
// Taught cuff paths circle slowly; each robot's tracking error is a small sinusoid plus,
// after the load change, a decaying transient of amplitude `transient_m` (the paper's
// picture: large errors at the instant of the sudden load change). e_A = e₁ − e₂ (eqs. 5–6
// with consistent data) and the switch engages at |e_A| ≥ ε, releases at |e_A| ≤ ε/2.
struct SyntheticRun {
  double rate_hz = 1000.0;
  double duration_s = 2.0;
  double load_s = 1.0;  ///< < 0: no load change
  double transient_m = 6e-3;
  double epsilon_m = 3e-3;
  std::string coordinator = "none";
  std::string exercise = "elbow_flexion";
  double xd_offset_m = 0.0;  ///< shifts robot 1's taught x (a different exercise)
  bool nan_positions = false;
  bool load_in_config = true;
  bool load_as_event = true;
};

YAML::Node SyntheticConfig(const SyntheticRun& run) {
  YAML::Node config(YAML::NodeType::Map);
  config["control"]["coordinator"]["type"] = run.coordinator;
  config["control"]["coordinator"]["epsilon"] = run.epsilon_m;
  config["control"]["coordinator"]["release_ratio"] = 0.5;
  config["exercise"]["name"] = run.exercise;
  config["exercise"]["duration"] = 2.0;  // a shorter run is one cut short
  // A config fhc-capture could have written: the exercise's arm path (not what the
  // synthetic records follow; the figures read x^d from the records).
  config["exercise"]["waypoints"] =
      YAML::Load("[{angles: [0.3, 1.2]}, {angles: [0.3, 1.4], move_time: 2}]");
  if (run.load_in_config && run.load_s >= 0) {
    YAML::Node event(YAML::NodeType::Map);
    event["time"] = run.load_s;
    event["joint"] = "elbow";
    event["kind"] = "stiffness";
    event["value"] = 3.0;
    config["exercise"]["load_events"].push_back(event);
  }
  return config;
}

std::vector<session::TickRecord> SyntheticRecords(const SyntheticRun& run) {
  const long n = std::lround(run.duration_s * run.rate_hz);
  std::vector<session::TickRecord> records(static_cast<std::size_t>(n));
  bool engaged[2] = {false, false};
  for (long k = 0; k < n; ++k) {
    session::TickRecord& r = records[static_cast<std::size_t>(k)];
    const double t = static_cast<double>(k) / run.rate_hz;
    r.t = t;
    r.tick = k;
    const double after = t - run.load_s;
    const double transient = (run.load_s >= 0 && after >= 0)
                                 ? run.transient_m * std::exp(-after / 0.2) * std::sin(12.0 * after)
                                 : 0.0;
    for (int robot = 0; robot < 2; ++robot) {
      auto& rr = r.robot[robot];
      const double sign = robot == 0 ? 1.0 : -0.6;
      rr.xd = {0.30 - 0.25 * robot + 0.05 * std::sin(0.5 * t) + (robot == 0 ? run.xd_offset_m : 0),
               0.10 + 0.03 * std::cos(0.5 * t)};
      const double e[2] = {sign * transient + 2e-4 * std::sin(3.0 * t + robot),
                           0.5 * sign * transient + 1e-4 * std::cos(2.0 * t)};
      for (int a = 0; a < 2; ++a) {
        rr.x[a] = run.nan_positions ? std::nan("") : rr.xd[a] + e[a];
        rr.xref[a] = rr.xd[a];
        rr.q[a] = 0.3 * (a + 1) + 0.2 * std::sin(0.5 * t + robot);
        rr.qref[a] = rr.q[a] + 1e-3 * std::sin(5.0 * t);
        rr.u[a] = 2.0 * std::sin(t + a);
        rr.counts[a] = 8000 + k % 7;
      }
    }
    for (int a = 0; a < 2; ++a) {
      const double e_a =
          (r.robot[0].x[a] - r.robot[0].xd[a]) - (r.robot[1].x[a] - r.robot[1].xd[a]);
      r.coord.e_a[a] = e_a;
      if (run.coordinator != "none") {
        if (!engaged[a] && std::abs(e_a) >= run.epsilon_m) engaged[a] = true;
        if (engaged[a] && std::abs(e_a) <= 0.5 * run.epsilon_m) engaged[a] = false;
      }
      r.coord.engaged[a] = engaged[a] ? 1 : 0;
      r.coord.r1[a] = engaged[a] ? -0.5 * e_a : 0.0;
      r.coord.r2[a] = engaged[a] ? 0.5 * e_a : 0.0;
    }
  }
  return records;
}

fs::path WriteSession(const fs::path& dir, const SyntheticRun& run) {
  session::SessionMetadata meta;
  meta.tool = "figure_sets_test";
  meta.rate_hz = run.rate_hz;
  meta.config = SyntheticConfig(run);
  auto writer = session::SessionWriter::Open(dir, meta, /*force=*/true);
  for (const session::TickRecord& r : SyntheticRecords(run)) writer->PushWait(r);
  std::vector<session::SessionEvent> events;
  if (run.load_as_event && run.load_s >= 0) events.push_back({run.load_s, "load_change", {}});
  writer->Close(session::SessionStatus::kComplete, events);
  return dir;
}

// What fhc-plot's command decodes from such a session's config (experiment's session-config
// reader, covered in tests/experiment): stated here from the run that was synthesised.
RunConfig ConfigOf(const SyntheticRun& run) {
  RunConfig c;
  c.epsilon_m = run.epsilon_m;
  c.coordinator = run.coordinator;
  if (run.load_s >= 0 && (run.load_in_config || run.load_as_event)) c.load_changes_s = {run.load_s};
  c.exercise = SyntheticConfig(run)["exercise"];
  return c;
}

class FigureSetsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            (std::string("fhc_figure_sets_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  session::Session Make(const std::string& name, const SyntheticRun& run) {
    session::Session s = session::ReadSession(WriteSession(root_ / name, run));
    configs_[s.dir.string()] = ConfigOf(run);
    return s;
  }
  // The config of a session Make wrote.
  const RunConfig& ConfigFor(const session::Session& s) const {
    return configs_.at(s.dir.string());
  }
  FigureSet Paper(const session::Session& without, const session::Session& with,
                  const PaperOptions& options) const {
    return PaperFigures(without, ConfigFor(without), with, ConfigFor(with), options);
  }
  SyntheticRun With() const {
    SyntheticRun r;
    r.coordinator = "fuzzy";
    r.transient_m = 4.5e-3;  // peak |e_A| ≈ 3.7 mm: engages at ε = 3 mm
    return r;
  }
  fs::path root_;
  std::map<std::string, RunConfig> configs_;
};

// ---- SVG scan: a real XML parser counts the series paths.
struct SvgScan {
  bool well_formed = false;
  int series_paths = 0;
};

SvgScan ScanSvg(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string svg = ss.str();
  SvgScan scan;
  XML_Parser parser = XML_ParserCreate("UTF-8");
  XML_SetUserData(parser, &scan);
  XML_SetStartElementHandler(parser, [](void* data, const XML_Char* name, const XML_Char** attrs) {
    if (std::string(name) != "path") return;
    for (int i = 0; attrs[i] != nullptr; i += 2) {
      if (std::string(attrs[i]) == "class" && std::string(attrs[i + 1]) == "series")
        ++static_cast<SvgScan*>(data)->series_paths;
    }
  });
  scan.well_formed =
      XML_Parse(parser, svg.data(), static_cast<int>(svg.size()), 1) == XML_STATUS_OK;
  XML_ParserFree(parser);
  return scan;
}

// Small images keep the suite fast; the layout is the same at any size.
OutputOptions SmallOutput() {
  OutputOptions o;
  o.render.width_px = 800;
  o.render.height_px = 500;
  o.render.dpi = 90;
  return o;
}

int SeriesIn(const Figure& f) {
  int n = 0;
  for (const Panel& p : f.panels) n += static_cast<int>(p.series.size());
  return n;
}

const NamedFigure& Find(const FigureSet& set, const std::string& stem) {
  for (const NamedFigure& f : set.figures) {
    if (f.stem == stem) return f;
  }
  throw std::runtime_error("no figure " + stem);
}

// ---------------------------------------------------------------------------------------

TEST_F(FigureSetsTest, PaperSetHasFigs8To15OverlaysConnectionErrorAndCompensation) {
  const session::Session s0 = Make("without", SyntheticRun{});
  const session::Session s1 = Make("with", With());
  const FigureSet set = Paper(s0, s1, {});
  EXPECT_TRUE(set.warnings.empty()) << set.warnings.front();
  const std::vector<std::string> expected = {"fig08_robot1_x_without", "fig09_robot1_x_with",
                                             "fig10_robot1_y_without", "fig11_robot1_y_with",
                                             "fig12_robot2_x_without", "fig13_robot2_x_with",
                                             "fig14_robot2_y_without", "fig15_robot2_y_with"};
  ASSERT_GE(set.figures.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(set.figures[i].stem, expected[i]);
  // Figs. 8–15, 4 overlays, the load-change zoom, e_A of both runs, R and its zoom.
  EXPECT_EQ(set.figures.size(), 8u + 4u + 1u + 2u + 1u + 1u);
  const Figure& zoom = Find(set, "load_change_zoom").figure;
  ASSERT_EQ(zoom.panels.size(), 4u);
  EXPECT_DOUBLE_EQ(*zoom.panels[0].x.min, 0.75);  // 0.25 s before the change at 1 s
  EXPECT_EQ(zoom.panels[3].series.size(), 2u);
  EXPECT_THAT(Find(set, "fig13_robot2_x_with").figure.panels[0].title,
              HasSubstr("Fig. 13. Robot 2 X-coordinate trajectory error with coordination"));
  // Every figure of the coordinated run names its coordinator and ε.
  for (const char* stem :
       {"fig13_robot2_x_with", "overlay_robot2_x", "connection_error_with", "compensation_with"}) {
    const Figure& f = Find(set, stem).figure;
    const std::string& title = f.panels.size() == 1 ? f.panels[0].title : f.title;
    EXPECT_THAT(title, HasSubstr("fuzzy, ε = 3 mm")) << stem;
  }

  // Fig. 8 is e₁ₓ = x₁ − x₁^d of the run without coordination, in mm: sample 1500 (t =
  // 1.5 s) read straight from the records.
  const auto& rec = s0.records[1500];
  EXPECT_DOUBLE_EQ(Find(set, "fig08_robot1_x_without").figure.panels[0].series[0].y[1500],
                   (rec.robot[0].x[0] - rec.robot[0].xd[0]) * 1e3);

  const fs::path out = root_ / "figs";
  std::vector<std::string> warnings;
  const auto files = WriteFigureSet(set, out, SmallOutput(), &warnings);
  EXPECT_EQ(files.size(), 2 * set.figures.size());
  for (const NamedFigure& f : set.figures) {
    ASSERT_TRUE(fs::exists(out / (f.stem + ".png"))) << f.stem;
    const SvgScan scan = ScanSvg(out / (f.stem + ".svg"));
    EXPECT_TRUE(scan.well_formed) << f.stem;
    // Every series has finite data here, so each is one <path class="series">.
    EXPECT_EQ(scan.series_paths, SeriesIn(f.figure)) << f.stem;
  }
  EXPECT_EQ(SeriesIn(Find(set, "fig09_robot1_x_with").figure), 1);
  EXPECT_EQ(SeriesIn(Find(set, "overlay_robot1_x").figure), 2);
  // e_A per axis and its max |e_A| point per axis.
  EXPECT_EQ(SeriesIn(Find(set, "connection_error_with").figure), 4);
  EXPECT_EQ(SeriesIn(Find(set, "compensation_with").figure), 4);
}

TEST_F(FigureSetsTest, EachPairSharesOneYScaleThatHoldsBothRuns) {
  const FigureSet set = Paper(Make("without", SyntheticRun{}), Make("with", With()), {});
  for (const std::string stem : {"robot1_x", "robot1_y", "robot2_x", "robot2_y"}) {
    const Panel* panels[3] = {};
    int k = 0;
    for (const NamedFigure& f : set.figures) {
      if (f.stem.find(stem) != std::string::npos) panels[k++] = &f.figure.panels[0];
    }
    ASSERT_EQ(k, 3) << stem;
    for (const Panel* p : panels) {
      ASSERT_TRUE(p->y.min && p->y.max);
      EXPECT_EQ(*p->y.min, *panels[0]->y.min);
      EXPECT_EQ(*p->y.max, *panels[0]->y.max);
      for (const Series& s : p->series) {
        for (double y : s.y) {
          EXPECT_GE(y, *p->y.min);
          EXPECT_LE(y, *p->y.max);
        }
      }
    }
  }
  // e_A of both runs too, per axis.
  const Figure& a = Find(set, "connection_error_without").figure;
  const Figure& b = Find(set, "connection_error_with").figure;
  for (std::size_t p = 0; p < 2; ++p) EXPECT_EQ(*a.panels[p].y.min, *b.panels[p].y.min);
}

// Rendering check of a known feature: the load-change marker of Fig. 9 is a dashed black
// line in the pixel column that the panel's axis map gives for t = 1 s, and only there.
TEST_F(FigureSetsTest, Fig09LoadChangeMarkerSitsInTheColumnOfItsTime) {
  SyntheticRun with = With();
  with.load_s = 1.25;
  SyntheticRun without;
  without.load_s = 1.25;
  const FigureSet set = Paper(Make("without", without), Make("with", with), {});
  const Figure& fig09 = Find(set, "fig09_robot1_x_with").figure;
  ASSERT_EQ(fig09.panels[0].markers.size(), 1u);
  const RenderedFigure r = RenderFigure(fig09, RenderOptions{}, true, false);
  const PanelLayout& pl = r.layout.panels.at(0);
  const double x_px = pl.x_map.ToPixel(1.25);
  // Independent of the layout's maps: the data range runs edge to edge (0 … 2 s, the x
  // limits snap to the 2 s tick), so t = 1.25 s is 62.5 % across the plot rectangle.
  EXPECT_NEAR(x_px, pl.plot.x + 0.625 * pl.plot.width, 1.0);
  auto dark_rows = [&](int col) {
    int n = 0;
    for (int y = static_cast<int>(pl.plot.y) + 2; y < static_cast<int>(pl.plot.Bottom()) - 2; ++y) {
      const cv::Vec3b px = r.png.at<cv::Vec3b>(y, col);
      if (px[0] < 90 && px[1] < 90 && px[2] < 90) ++n;
    }
    return n;
  };
  const int col = static_cast<int>(std::lround(x_px));
  const int marker = std::max({dark_rows(col - 1), dark_rows(col), dark_rows(col + 1)});
  const int rows = static_cast<int>(pl.plot.height) - 4;
  // A dash pattern covers about half the column; the trace crosses it in a few rows only.
  EXPECT_GT(marker, rows / 3);
  for (int off : {-40, -15, 15, 40}) EXPECT_LT(dark_rows(col + off), rows / 10) << off;
}

TEST_F(FigureSetsTest, MismatchedSessionsAreRefusedWithTheDataErrorCode) {
  const session::Session s0 = Make("without", SyntheticRun{});
  auto expect_data_error = [&](const session::Session& s1, const std::string& what) {
    try {
      Paper(s0, s1, {});
      ADD_FAILURE() << "accepted: " << what;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataError);
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  SyntheticRun rate = With();
  rate.rate_hz = 500;
  expect_data_error(Make("rate", rate), "different control rates");
  SyntheticRun exercise = With();
  exercise.exercise = "shoulder_sweep";
  expect_data_error(Make("exercise", exercise), "exercise.name");
  SyntheticRun path = With();
  path.xd_offset_m = 0.01;
  path.exercise = "elbow_flexion";
  expect_data_error(Make("path", path), "taught trajectories differ");
  SyntheticRun load = With();
  load.load_s = 1.5;
  expect_data_error(Make("load", load), "exercise.load_events[0].time");
  // Without load events in the configs, the logged load_change events are compared.
  SyntheticRun event_only;
  event_only.load_in_config = false;
  SyntheticRun later = With();
  later.load_in_config = false;
  later.load_s = 1.5;
  try {
    Paper(Make("event0", event_only), Make("event1", later), {});
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_THAT(e.what(), HasSubstr("load changes differ (1 s vs 1.5 s)"));
  }

  // --allow-mismatch turns exercise mismatches into warnings; a rate mismatch stays fatal.
  PaperOptions allow;
  allow.allow_mismatch = true;
  const FigureSet set = Paper(s0, Make("exercise2", exercise), allow);
  EXPECT_THAT(set.warnings.at(0), HasSubstr("not the same experiment"));
  EXPECT_THROW(Paper(s0, Make("rate2", rate), allow), Error);
}

TEST_F(FigureSetsTest, MissingLoadEventShorterRunAndUncoordinatedWithAreWarnings) {
  SyntheticRun without;
  without.load_s = -1;
  SyntheticRun with = With();
  with.load_s = -1;
  with.transient_m = 0;  // |e_A| stays far below ε: never engages
  with.duration_s = 1.5;
  const FigureSet set = Paper(Make("without", without), Make("with", with), {});
  const std::string all = ::testing::PrintToString(set.warnings);
  EXPECT_THAT(all, HasSubstr("no load-change marker"));
  EXPECT_THAT(all, HasSubstr("different durations"));
  EXPECT_THAT(all, HasSubstr("never engaged"));
  EXPECT_TRUE(Find(set, "fig08_robot1_x_without").figure.panels[0].markers.empty());
}

TEST_F(FigureSetsTest, EpsilonComesFromTheConfigOrTheOptionOrIsAnError) {
  SyntheticRun with = With();
  with.epsilon_m = 2.5e-3;
  const session::Session s0 = Make("without", SyntheticRun{});
  const session::Session s1 = Make("with", with);
  const FigureSet set = Paper(s0, s1, {});
  EXPECT_DOUBLE_EQ(Find(set, "connection_error_with").figure.panels[0].bands.at(0).y_high, 2.5);

  PaperOptions opt;
  opt.epsilon_m = 4e-3;
  const FigureSet forced = Paper(s0, s1, opt);
  EXPECT_DOUBLE_EQ(Find(forced, "connection_error_with").figure.panels[1].bands.at(0).y_low, -4.0);
  EXPECT_THAT(::testing::PrintToString(forced.warnings), HasSubstr("differs from"));

  // A session that carries no config: only its logged load_change event is known.
  const session::Session& no_eps = s1;
  RunConfig no_config;
  no_config.load_changes_s = ConfigFor(s1).load_changes_s;
  try {
    PaperFigures(s0, ConfigFor(s0), no_eps, no_config, {});
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_THAT(e.what(), HasSubstr("--epsilon"));
  }
}

// Figs. 5–6 are the coordinator's own sets: e_A's Z is flat exactly over the band (ε
// disengaged, h·ε engaged) and gone at band + w; each variable is a partition of unity.
TEST(MembershipFigures, BothSwitchStatesWithTheirBands) {
  coord::CoordinatorParams<double> p;
  p.epsilon = 3e-3;
  p.release_ratio = 0.5;
  p.band_slope = 2e-3;
  const FigureSet set = MembershipFigures(p, "test");
  ASSERT_EQ(set.figures.size(), 2u);
  const Figure& in = set.figures[0].figure;
  const Figure& out = set.figures[1].figure;
  ASSERT_EQ(in.panels.size(), 4u);   // e_A and e_i (e₁ ≡ e₂) per state
  ASSERT_EQ(out.panels.size(), 2u);  // R_i (R₁ ≡ R₂) per state
  EXPECT_THAT(in.panels[0].title, HasSubstr("disengaged"));
  EXPECT_THAT(in.panels[2].title, HasSubstr("engaged (band hε = 1.5 mm)"));
  EXPECT_THAT(in.panels[1].title, HasSubstr("e_i"));
  EXPECT_THAT(out.panels[0].title, HasSubstr("R_i"));
  auto degree_at = [](const Panel& panel, const std::string& term, double x_mm) {
    for (const Series& s : panel.series) {
      if (s.label != term) continue;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (std::abs(s.x[i] - x_mm) < 1e-9) return s.y[i];
      }
    }
    return std::nan("");
  };
  // The band edges and band + w are sampled (vertices are added to the universe); the
  // lookup may find a grid sample within 1e-9 mm of a vertex instead, whose degree differs
  // by (1e-9 mm)/(w = 2 mm) at most: 1e-9 covers it with room.
  constexpr double kTol = 1e-9;
  EXPECT_NEAR(degree_at(in.panels[0], "Z", 3.0), 1.0, kTol);
  EXPECT_NEAR(degree_at(in.panels[0], "Z", 5.0), 0.0, kTol);
  EXPECT_NEAR(degree_at(in.panels[2], "Z", 1.5), 1.0, kTol);
  EXPECT_NEAR(degree_at(in.panels[2], "Z", 3.5), 0.0, kTol);
  EXPECT_NEAR(degree_at(in.panels[2], "P", 3.5), 1.0, kTol);
  EXPECT_NEAR(degree_at(out.panels[0], "P", 3.0), 1.0, kTol);  // peak at R_max
  for (const Panel& panel : in.panels) {
    ASSERT_EQ(panel.series.size(), 3u);
    for (std::size_t i = 0; i < panel.series[0].x.size(); ++i) {
      // N + Z + P = 1 up to the rounding of one subtraction per ramp (a few ulps).
      EXPECT_NEAR(panel.series[0].y[i] + panel.series[1].y[i] + panel.series[2].y[i], 1.0, 1e-12);
    }
  }
  coord::CoordinatorParams<double> bad;
  bad.epsilon = 0;
  EXPECT_THROW(MembershipFigures(bad, "bad"), Error);
}

// Fig. 6: the R sets are the same in both states, so each state's panel adds its own e_A Z
// set (the rule "e_A is Z → R is Z"): flat to the state's band, gone at band + w. The two
// panels differ exactly there, and each is titled with its state.
TEST(MembershipFigures, Fig6PanelsShowWhatDiffersBetweenTheSwitchStates) {
  coord::CoordinatorParams<double> p;
  p.epsilon = 3e-3;
  p.release_ratio = 0.5;
  p.band_slope = 2e-3;
  const FigureSet set = MembershipFigures(p, "test");
  const Figure& out = set.figures[1].figure;
  ASSERT_EQ(out.panels.size(), 2u);
  EXPECT_THAT(out.panels[0].title, HasSubstr("switch disengaged"));
  EXPECT_THAT(out.panels[0].title, HasSubstr("(e_A Z: ε = 3 mm)"));
  EXPECT_THAT(out.title, HasSubstr("R_max = 3 mm"));
  EXPECT_THAT(out.panels[1].title, HasSubstr("switch engaged"));
  EXPECT_THAT(out.panels[1].title, HasSubstr("(e_A Z: hε = 1.5 mm)"));
  auto series = [](const Panel& panel, const std::string& label) -> const Series& {
    for (const Series& s : panel.series) {
      if (s.label == label) return s;
    }
    throw std::runtime_error("no series " + label + " in " + panel.title);
  };
  auto at = [](const Series& s, double x_mm) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (std::abs(s.x[i] - x_mm) < 1e-9) return s.y[i];
    }
    return std::nan("");
  };
  const Series& z_off = series(out.panels[0], "e_A Z (disengaged)");
  const Series& z_on = series(out.panels[1], "e_A Z (engaged)");
  EXPECT_EQ(z_off.style, LineStyle::kDashed);
  // Disengaged: Z = 1 up to ε = 3 mm, 0 from ε + w = 5 mm; engaged: 1 to 1.5, 0 from 3.5.
  EXPECT_NEAR(at(z_off, 3.0), 1.0, 1e-9);
  EXPECT_NEAR(at(z_off, 5.0), 0.0, 1e-9);
  EXPECT_NEAR(at(z_on, 1.5), 1.0, 1e-9);
  EXPECT_NEAR(at(z_on, 3.5), 0.0, 1e-9);
  EXPECT_NEAR(at(z_on, 3.0), 0.25, 1e-9);  // on the ramp: (3.5 − 3) / 2
  EXPECT_NEAR(at(z_off, 3.0) - at(z_on, 3.0), 0.75, 1e-9);
  // The R sets themselves are the same in both panels, drawn only over R's range (±R_max).
  for (const char* term : {"N", "Z", "P"}) {
    const Series& a = series(out.panels[0], term);
    const Series& b = series(out.panels[1], term);
    EXPECT_NEAR(at(a, 3.0), at(b, 3.0), 0.0) << term;
    // Drawn over R's own range only: NaN (not drawn) at the ends of the wider e_A axis,
    // numbers over one contiguous span inside it.
    std::size_t first = a.y.size(), last = 0, nan = 0;
    for (std::size_t i = 0; i < a.y.size(); ++i) {
      if (std::isnan(a.y[i])) {
        ++nan;
      } else {
        first = std::min(first, i);
        last = i;
      }
    }
    EXPECT_GT(nan, 0u) << term;
    EXPECT_EQ(last - first + 1 + nan, a.y.size()) << term;
    EXPECT_TRUE(std::isnan(a.y.front()) && std::isnan(a.y.back())) << term;
  }
  EXPECT_NEAR(at(series(out.panels[0], "P"), 3.0), 1.0, 1e-9);  // peak at R_max
  // Each panel marks its own band (R_max is in the title: ±R_max would collide with ±ε when
  // they are equal, as in the paper).
  auto has_mark = [](const Panel& panel, double x_mm) {
    for (const VerticalMarker& m : panel.markers) {
      if (std::abs(m.x - x_mm) < 1e-9) return true;
    }
    return false;
  };
  EXPECT_TRUE(has_mark(out.panels[0], 3.0));
  EXPECT_TRUE(has_mark(out.panels[1], 1.5));
  EXPECT_FALSE(has_mark(out.panels[0], 1.5));
}

// One label typography: ASCII subscripts (e_1, R_2, q_1, e_A, e_1,x), never a Unicode
// subscript character (U+2080–U+209C, U+1D62–U+1D6A) nor a bare index (e1, R2, q1) in any
// title, axis label, legend or marker label of any figure set.
std::vector<std::string> LabelsOf(const FigureSet& set) {
  std::vector<std::string> labels;
  for (const NamedFigure& f : set.figures) {
    labels.push_back(f.stem + ": " + f.figure.title);
    for (const Panel& p : f.figure.panels) {
      labels.push_back(f.stem + ": " + p.title);
      labels.push_back(f.stem + ": " + p.x.label);
      labels.push_back(f.stem + ": " + p.y.label);
      for (const Series& s : p.series) labels.push_back(f.stem + ": " + s.label);
      for (const HorizontalBand& b : p.bands) labels.push_back(f.stem + ": " + b.label);
      for (const VerticalMarker& m : p.markers) labels.push_back(f.stem + ": " + m.label);
      for (const XSpan& x : p.spans) labels.push_back(f.stem + ": " + x.label);
    }
  }
  return labels;
}

std::string OtherTypography(const std::string& label) {
  for (std::size_t i = 0; i + 2 < label.size(); ++i) {
    const auto b0 = static_cast<unsigned char>(label[i]);
    const auto b1 = static_cast<unsigned char>(label[i + 1]);
    const auto b2 = static_cast<unsigned char>(label[i + 2]);
    const unsigned cp =
        b0 == 0xE2 || b0 == 0xE1 ? ((b0 & 0x0Fu) << 12) | ((b1 & 0x3Fu) << 6) | (b2 & 0x3Fu) : 0;
    if ((cp >= 0x2080 && cp <= 0x209C) || (cp >= 0x1D62 && cp <= 0x1D6A)) {
      return "Unicode subscript in '" + label + "'";
    }
  }
  for (std::size_t i = 0; i + 1 < label.size(); ++i) {
    const char c = label[i];
    const bool start = i == 0 || !std::isalnum(static_cast<unsigned char>(label[i - 1]));
    const bool end =
        i + 2 >= label.size() || !std::isalnum(static_cast<unsigned char>(label[i + 2]));
    if (start && end && (c == 'e' || c == 'R' || c == 'q' || c == 'u') &&
        (label[i + 1] == '1' || label[i + 1] == '2' || label[i + 1] == 'A')) {
      return "bare index in '" + label + "'";
    }
  }
  return "";
}

TEST_F(FigureSetsTest, EveryFigureSetUsesOneLabelTypography) {
  // The scan itself finds both other conventions.
  EXPECT_NE(OtherTypography("tracking error e\u2081"), "");
  EXPECT_NE(OtherTypography("R\u2082,x"), "");
  EXPECT_NE(OtherTypography("e1, switch engaged"), "");
  EXPECT_EQ(OtherTypography("e_1,x and R_2, q_1 (δ, ε, μ, −hε)"), "");

  const session::Session s0 = Make("without", SyntheticRun{});
  const session::Session s1 = Make("with", With());
  std::vector<FigureSet> sets;
  sets.push_back(Paper(s0, s1, {}));
  sets.push_back(SessionFigures(s1, ConfigFor(s1), std::nullopt));
  coord::CoordinatorParams<double> p;
  sets.push_back(MembershipFigures(p, "defaults"));
  session::SummaryRow row;
  row.session = "with";
  row.mode = "closed";
  row.coordinator = "fuzzy";
  row.status = row.source_status = "complete";
  std::vector<session::SummaryRow> rows;
  for (double eps : {1e-3, 2e-3, 3e-3}) {
    row.epsilon_m = eps;
    rows.push_back(row);
  }
  sets.push_back(SweepFigures(rows, "summary.csv"));
  session::Session simulated = s0;
  for (auto& r : simulated.records) r.robot[0].q[1] += 0.01;
  sets.push_back(FitFigures(s0, simulated));
  int scanned = 0;
  for (const FigureSet& set : sets) {
    for (const std::string& label : LabelsOf(set)) {
      EXPECT_EQ(OtherTypography(label), "");
      ++scanned;
    }
  }
  EXPECT_GT(scanned, 200);
}

TEST_F(FigureSetsTest, SweepCsvByHeaderNameAndFigures) {
  const fs::path csv = root_ / "summary.csv";
  {
    std::ofstream f(csv);
    // Columns in an unusual order, an extra column, rms_R in m (no _mm suffix).
    f << "coordinator,epsilon_mm,extra,rms_e1_x_mm,rms_e1_y_mm,rms_e2_x_mm,rms_e2_y_mm,"
         "max_e1_x_mm,max_e1_y_mm,max_e2_x_mm,max_e2_y_mm,max_eA_mm,frac_outside,engaged_frac,"
         "switches,rms_R\n";
    for (const char* c : {"fuzzy", "crisp"}) {
      for (double eps : {3.0, 1.0, 2.0}) {
        f << c << "," << eps << ",x,1,1.1,1.2,1.3,2,2.1,2.2,2.3," << 2 * eps << ",0.1,0.2,"
          << 10 - eps << "," << (eps == 2.0 ? "nan" : "0.0005") << "\n";
      }
    }
  }
  const std::vector<session::SummaryRow> rows = session::ReadSummaryCsv(csv);
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_DOUBLE_EQ(rows[1].epsilon_m, 1e-3);
  EXPECT_DOUBLE_EQ(rows[0].rms_e[1][0], 1.2e-3);
  EXPECT_DOUBLE_EQ(rows[0].rms_r, 5e-4);
  EXPECT_TRUE(std::isnan(rows[2].rms_r));
  const FigureSet set = SweepFigures(rows, "summary.csv");
  ASSERT_EQ(set.figures.size(), 2u);
  const Figure& tracking = set.figures[0].figure;
  ASSERT_EQ(tracking.panels.size(), 2u);
  EXPECT_EQ(tracking.panels[0].series.size(), 8u);  // 4 errors × 2 coordinators
  // Sorted by ε within a coordinator: 1, 2, 3 mm.
  EXPECT_EQ(tracking.panels[0].series[0].x, (std::vector<double>{1.0, 2.0, 3.0}));
  const Figure& coordination = set.figures[1].figure;
  ASSERT_EQ(coordination.panels.size(), 4u);
  EXPECT_EQ(coordination.panels[0].series[0].y, (std::vector<double>{2.0, 4.0, 6.0}));
  EXPECT_EQ(coordination.panels[1].series[0].y[0], 10.0);  // 0.1 → 10 %
  WriteFigureSet(set, root_ / "out", SmallOutput(), nullptr);
  EXPECT_EQ(ScanSvg(root_ / "out" / "sweep_tracking.svg").series_paths, 16);
  // The title names what every line shares; here the coordinator varies (legend) and the
  // rows name no session or mode.
  EXPECT_EQ(coordination.title, "Coordination vs tolerance ε (summary.csv)");
  std::vector<session::SummaryRow> fuzzy_rows;
  for (session::SummaryRow r : rows) {
    if (r.coordinator != "fuzzy") continue;
    r.session = r.source = "day1";
    r.mode = "signal";
    fuzzy_rows.push_back(r);
  }
  const FigureSet one = SweepFigures(fuzzy_rows, "summary.csv");
  EXPECT_EQ(one.figures[0].figure.title,
            "Tracking error vs tolerance ε (session day1, signal replay, fuzzy; summary.csv)");

  const fs::path bad = root_ / "bad.csv";
  std::ofstream(bad) << "epsilon_mm,coordinator,rms_e1_x_mm\n3,fuzzy,1\n";
  try {
    session::ReadSummaryCsv(bad);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_THAT(e.what(), HasSubstr("max_eA_mm"));
    EXPECT_THAT(e.what(), HasSubstr("rms_e2_y_mm"));
  }
  std::string text;
  {
    std::ifstream in(csv);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  text.replace(text.find(",0.1,"), 5, ",abc,");
  std::ofstream(bad) << text;
  try {
    session::ReadSummaryCsv(bad);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_THAT(e.what(), HasSubstr("bad.csv:2: column frac_outside: 'abc'"));
  }
  EXPECT_EQ(
      [&] {
        try {
          session::ReadSummaryCsv(root_ / "missing.csv");
        } catch (const Error& e) {
          return e.code();
        }
        return ExitCode::kOk;
      }(),
      ExitCode::kNoInput);
}

TEST_F(FigureSetsTest, FitFiguresShowMeasuredSimulatedAndTheirDifference) {
  const session::Session measured = Make("measured", SyntheticRun{});
  session::Session simulated = measured;
  for (auto& r : simulated.records) r.robot[1].q[0] += 0.01;  // a known model error
  const FigureSet set = FitFigures(measured, simulated);
  ASSERT_EQ(set.figures.size(), 2u);
  ASSERT_EQ(set.figures[0].figure.panels.size(), 4u);
  for (const Panel& p : set.figures[0].figure.panels) EXPECT_EQ(p.series.size(), 2u);
  const Panel& r2j1 = set.figures[1].figure.panels[2];
  EXPECT_EQ(r2j1.title, "Robot 2, joint 1");
  for (double d : r2j1.series[0].y) EXPECT_NEAR(d, -0.01 * 180.0 / M_PI, 1e-9);
  for (double d : set.figures[1].figure.panels[0].series[0].y) EXPECT_EQ(d, 0.0);

  SyntheticRun slow;
  slow.rate_hz = 500;
  EXPECT_THROW(FitFigures(measured, Make("slow", slow)), Error);
}

// NaN-only and empty series are "no data" panels, never a crash.
TEST_F(FigureSetsTest, SessionTitlesNameTheCoordinatorAndEpsilonAndAnOverriddenBand) {
  SyntheticRun crisp = With();
  crisp.coordinator = "crisp";
  crisp.epsilon_m = 2.5e-3;
  const session::Session s = Make("crisp", crisp);
  for (const NamedFigure& f : SessionFigures(s, ConfigFor(s), std::nullopt).figures) {
    EXPECT_THAT(f.figure.title, HasSubstr("session crisp (crisp, ε = 2.5 mm)")) << f.stem;
  }
  for (const NamedFigure& f : SessionFigures(s, ConfigFor(s), 4e-3).figures) {
    EXPECT_THAT(f.figure.title, HasSubstr("(crisp, ε = 2.5 mm; band ±4 mm)")) << f.stem;
  }
  RunConfig unknown;
  for (const NamedFigure& f : SessionFigures(s, unknown, 3e-3).figures) {
    EXPECT_THAT(f.figure.title, HasSubstr("(coordinator unknown; band ±3 mm)")) << f.stem;
  }
}

// Figures are written whole-or-absent through a temporary: a symlink planted at a figure's
// name is replaced, its target untouched, and no temporary is left behind.
TEST_F(FigureSetsTest, ASymlinkPlantedAtAFigureNameIsReplacedNotWrittenThrough) {
  const session::Session s = Make("linked", With());
  const fs::path out = root_ / "figs";
  fs::create_directories(out);
  const fs::path victim = root_ / "victim.txt";
  std::ofstream(victim) << "keep me";
  fs::create_symlink(victim, out / "connection_error.svg");
  fs::create_symlink(victim, out / "voltages.png.tmp");
  WriteFigureSet(SessionFigures(s, ConfigFor(s), std::nullopt), out, SmallOutput(), nullptr);
  std::ifstream in(victim);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "keep me");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(out / "connection_error.svg")));
  EXPECT_TRUE(ScanSvg(out / "connection_error.svg").well_formed);
  EXPECT_FALSE(fs::exists(fs::symlink_status(out / "voltages.png.tmp")));
  EXPECT_TRUE(fs::is_regular_file(out / "voltages.png"));
}

TEST_F(FigureSetsTest, NanOnlyAndEmptySessionsRenderAsNoData) {
  SyntheticRun nan_run = With();
  nan_run.nan_positions = true;
  // On disk, NaN where fhc never writes one is refused by the reader, naming the column.
  try {
    session::ReadSession(WriteSession(root_ / "nan_file", nan_run));
    ADD_FAILURE() << "a session with NaN cuff positions was read";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_THAT(e.what(), HasSubstr("samples.csv:2: column 'r1_x' is .nan"));
  }
  // In memory (a caller's own traces), plot still renders NaN-only traces as "no data".
  session::Session s = Make("nan", With());
  for (session::TickRecord& r : s.records) {
    for (auto& robot : r.robot) robot.x = {std::nan(""), std::nan("")};
  }
  const FigureSet set = SessionFigures(s, ConfigFor(s), std::nullopt);
  EXPECT_EQ(set.figures.size(), 5u);
  const RenderedFigure r = RenderFigure(Find(set, "tracking_errors").figure, RenderOptions{});
  for (const PanelLayout& p : r.layout.panels) EXPECT_TRUE(p.no_data);

  session::Session empty = s;
  empty.records.clear();
  const FigureSet none = SessionFigures(empty, ConfigFor(empty), 3e-3);
  EXPECT_THAT(::testing::PrintToString(none.warnings), HasSubstr("no samples"));
  EXPECT_NO_THROW(WriteFigureSet(none, root_ / "empty", SmallOutput(), nullptr));
  EXPECT_TRUE(fs::exists(root_ / "empty" / "voltages.png"));
}

// ---- The fhc-plot binary, end to end.

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

CliRun Plot(const std::string& args, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string cmd =
      std::string(FHC_PLOT_BINARY) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

TEST_F(FigureSetsTest, CliPaperSessionMfAndErrors) {
  const fs::path s0 = WriteSession(root_ / "s0", SyntheticRun{});
  const fs::path s1 = WriteSession(root_ / "s1", With());
  const std::string small = " --size 800x500 --dpi 90";

  const CliRun paper = Plot("paper --without " + s0.string() + " --with " + s1.string() +
                                " --out " + (root_ / "paper").string() + small,
                            root_);
  ASSERT_EQ(paper.code, 0) << paper.err;
  EXPECT_EQ(std::count(paper.out.begin(), paper.out.end(), '\n'), 34);  // 17 figures × 2
  EXPECT_THAT(paper.out, HasSubstr("fig15_robot2_y_with.svg"));
  const cv::Mat png = cv::imread((root_ / "paper" / "fig08_robot1_x_without.png").string());
  EXPECT_EQ(png.cols, 800);
  EXPECT_EQ(png.rows, 500);

  const CliRun svg_only = Plot(
      "session " + s1.string() + " --format svg -q --out " + (root_ / "session").string() + small,
      root_);
  ASSERT_EQ(svg_only.code, 0) << svg_only.err;
  EXPECT_TRUE(svg_only.out.empty());
  EXPECT_TRUE(fs::exists(root_ / "session" / "joint_angles.svg"));
  EXPECT_FALSE(fs::exists(root_ / "session" / "joint_angles.png"));
  EXPECT_EQ(ScanSvg(root_ / "session" / "joint_angles.svg").series_paths, 8);

  const CliRun mf = Plot("mf " + s1.string() + " --out " + (root_ / "mf").string() + small, root_);
  ASSERT_EQ(mf.code, 0) << mf.err;
  EXPECT_TRUE(fs::exists(root_ / "mf" / "fig05_input_membership.png"));
  EXPECT_TRUE(fs::exists(root_ / "mf" / "fig06_output_membership.svg"));
  // A control file is read as fhc-capture reads it: units, the type, validation.
  std::ofstream(root_ / "crisp.yaml") << "coordinator:\n  type: crisp\n  epsilon: 2 mm\n";
  const CliRun crisp = Plot(
      "mf " + (root_ / "crisp.yaml").string() + " --out " + (root_ / "mf").string() + small, root_);
  ASSERT_EQ(crisp.code, 0) << crisp.err;
  EXPECT_THAT(crisp.err, HasSubstr("configures the 'crisp' coordinator"));
  std::ofstream(root_ / "volts.yaml") << "coordinator:\n  epsilon: 2 V\n";
  const CliRun volts = Plot(
      "mf " + (root_ / "volts.yaml").string() + " --out " + (root_ / "mf").string() + small, root_);
  EXPECT_EQ(volts.code, 78);
  EXPECT_THAT(volts.err, HasSubstr("control.coordinator.epsilon"));

  EXPECT_EQ(Plot("--help", root_).code, 0);
  const CliRun help = Plot("paper --help", root_);
  EXPECT_EQ(help.code, 0);
  EXPECT_THAT(help.out, HasSubstr("--without"));
  EXPECT_THAT(help.out, HasSubstr("--format"));

  auto code = [&](const std::string& args) { return Plot(args, root_).code; };
  const std::string out = " --out " + (root_ / "x").string();
  EXPECT_EQ(code("paper --without " + (root_ / "nope").string() + " --with " + s1.string() + out),
            66);
  EXPECT_EQ(code("paper --without " + s1.string() + " --with " + s1.string() + out), 64);
  EXPECT_EQ(code("paper --with " + s1.string() + out), 64);
  EXPECT_EQ(code("session " + s1.string() + " --size 80x" + out), 64);
  EXPECT_EQ(code("session " + s1.string() + " --format gif" + out), 64);
  EXPECT_EQ(code("session " + s1.string()), 64);  // no --out
  EXPECT_EQ(code("plot " + s1.string() + out), 64);
  EXPECT_EQ(code(""), 64);
  EXPECT_EQ(code("fit " + s0.string() + " " + (s1 / "session.yaml").string() + out), 64);
  EXPECT_EQ(code("sweep " + (root_ / "none.csv").string() + out), 66);
  std::ofstream(root_ / "partial.csv") << "epsilon_mm,coordinator\n3,fuzzy\n";
  const CliRun sweep = Plot("sweep " + (root_ / "partial.csv").string() + out, root_);
  EXPECT_EQ(sweep.code, 65);
  EXPECT_THAT(sweep.err, HasSubstr("fhc-plot: error:"));
  EXPECT_THAT(sweep.err, HasSubstr("rms_e1_x_mm"));
  // An output path that is a file: cannot create.
  std::ofstream(root_ / "file") << "x";
  EXPECT_EQ(code("session " + s1.string() + " --out " + (root_ / "file").string()), 73);
  // A corrupt samples.csv is bad data.
  std::ofstream(s0 / "samples.csv", std::ios::app) << "1,2,3\nnot,a,row\n";
  EXPECT_EQ(code("session " + s0.string() + out), 65);
}

}  // namespace
}  // namespace fhc::plot
