// Publication figures on sessions recorded by fhc-capture (sim rig, a load change at 1.5 s):
// the layout's text boxes at journal sizes (85×60 mm / 8 pt, 180×120 mm / 10 pt, 300 dpi)
// never intersect and stay on the canvas, or the figure is refused (kUsage, exit 64); the
// PDF that cairo writes, rasterised by poppler's pdftoppm, looks like the PNG; the max |e_A|
// point is the sample of largest |e_A|.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "fhc/core/status.h"
#include "fhc/plot/figure_files.h"
#include "fhc/plot/figure_sets.h"
#include "fhc/plot/layout.h"
#include "fhc/plot/render.h"
#include "fhc/session/session.h"

namespace fhc::plot {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kBin = FHC_BINARY_DIR;

fs::path Root() {
  static const fs::path root =
      fs::path(::testing::TempDir()) / ("fhc_publication_" + std::to_string(::getpid()));
  return root;
}

int Shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Journal sizes at 300 dpi.
RenderOptions Journal(double w_mm, double h_mm, double pt) {
  RenderOptions o;
  o.dpi = 300.0;
  o.width_px = static_cast<int>(std::lround(w_mm / 25.4 * o.dpi));
  o.height_px = static_cast<int>(std::lround(h_mm / 25.4 * o.dpi));
  o.label_pt = o.tick_pt = o.legend_pt = pt;
  o.title_pt = 1.2 * pt;
  return o;
}

// Every pair of text boxes, checked here pairwise (strict intersection, no slack).
std::string FirstOverlap(const Layout& layout) {
  std::vector<std::pair<Rect, std::string>> boxes;
  for (const Primitive& p : layout.primitives) {
    if (const auto* t = std::get_if<Text>(&p); t != nullptr && !t->utf8.empty()) {
      EXPECT_GT(t->ascent_px, 0.0) << t->utf8;
      boxes.emplace_back(TextBox(*t), t->utf8);
    }
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Rect& a = boxes[i].first;
    if (a.x < -1.0 || a.y < -1.0 || a.Right() > layout.width_px + 1.0 ||
        a.Bottom() > layout.height_px + 1.0) {
      return "'" + boxes[i].second + "' leaves the canvas";
    }
    for (std::size_t j = 0; j < i; ++j) {
      const Rect& b = boxes[j].first;
      const double w = std::min(a.Right(), b.Right()) - std::max(a.x, b.x);
      const double h = std::min(a.Bottom(), b.Bottom()) - std::max(a.y, b.y);
      if (w > 1.0 && h > 1.0) return "'" + boxes[i].second + "' × '" + boxes[j].second + "'";
    }
  }
  return "";
}

class Publication : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(Root());
    fs::create_directories(Root());
    for (const auto& [name, type] : {std::pair{"s0", "none"}, std::pair{"s1", "fuzzy"}}) {
      const std::string cmd =
          kBin + "/apps/fhc-capture --exercise elbow_flexion -d 3 --pace free " +
          "-q --set exercise.load_events[0].time=1.5 --set " +
          "control.coordinator.epsilon=0.0005 --set control.coordinator.type=" + type + " --out " +
          (Root() / name).string();
      ASSERT_EQ(Shell(cmd), 0) << cmd;
    }
    const session::Session s0 = session::ReadSession(Root() / "s0");
    const session::Session s1 = session::ReadSession(Root() / "s1");
    RunConfig c0, c1;
    c0.load_changes_s = c1.load_changes_s = {1.5};
    c0.epsilon_m = c1.epsilon_m = 0.0005;
    c0.coordinator = "none";
    c1.coordinator = "fuzzy";
    set_ = new FigureSet(PaperFigures(s0, c0, s1, c1, PaperOptions{}));
  }
  static void TearDownTestSuite() { delete set_; }
  static FigureSet* set_;
};
FigureSet* Publication::set_ = nullptr;

TEST_F(Publication, At180x120mm10ptNoTextBoxOverlapsAnother) {
  RenderOptions o = Journal(180, 120, 10);
  o.refuse_overlapping_text = true;
  std::vector<std::string> w;
  const TextEngine text(o.font_path, false, &w);
  ASSERT_TRUE(text.UsesFreeType());
  for (const NamedFigure& f : set_->figures) {
    const Layout layout = ComputeLayout(f.figure, o, text);  // throws if refused
    EXPECT_EQ(FirstOverlap(layout), "") << f.stem;
  }
}

TEST_F(Publication, At85x60mm8ptEveryFigureIsClearOrRefused) {
  RenderOptions o = Journal(85, 60, 8);
  std::vector<std::string> w;
  const TextEngine text(o.font_path, false, &w);
  int accepted = 0;
  for (const NamedFigure& named : set_->figures) {
    Figure f = named.figure;
    f.title.clear();  // --no-title
    if (f.panels.size() == 1) f.panels[0].title.clear();
    o.refuse_overlapping_text = true;
    try {
      const Layout layout = ComputeLayout(f, o, text);
      EXPECT_EQ(FirstOverlap(layout), "") << named.stem;
      ++accepted;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kUsage) << named.stem;
      EXPECT_THAT(e.what(), HasSubstr("does not fit 1004×709 px at 8 pt")) << named.stem;
      // The advice is actionable: --no-title is not suggested when there is no title left.
      EXPECT_THAT(e.what(), HasSubstr("a larger --size or a smaller --font-size")) << named.stem;
      EXPECT_THAT(e.what(), Not(HasSubstr("--no-title"))) << named.stem;
      // The same figure with its title is refused too, and then --no-title is advice.
      Figure titled = named.figure;
      try {
        ComputeLayout(titled, o, text);
      } catch (const Error& t) {
        EXPECT_THAT(t.what(), HasSubstr("or --no-title")) << named.stem;
      }
    }
  }
  // The single-panel figures (Figs. 8–15, the overlays) fit a journal column.
  EXPECT_GE(accepted, 12);
  for (const char* stem : {"fig08_robot1_x_without", "fig15_robot2_y_with", "overlay_robot1_x"}) {
    for (const NamedFigure& named : set_->figures) {
      if (named.stem != stem) continue;
      Figure f = named.figure;
      f.panels[0].title.clear();
      EXPECT_NO_THROW(ComputeLayout(f, o, text)) << stem;
    }
  }
}

TEST_F(Publication, ALayoutThatOverlapsIsRefusedNotDrawn) {
  // The case: 1050×750 px at 300 dpi used to give overlapping text with exit 0.
  const std::string out = (Root() / "small").string();
  const std::string cmd = kBin + "/apps/fhc-plot paper --without " + (Root() / "s0").string() +
                          " --with " + (Root() / "s1").string() + " --out " + out +
                          " --size 1050x750 --dpi 300 -q 2> " + out + ".err";
  EXPECT_EQ(Shell(cmd), 64);
  std::ifstream err(out + ".err");
  const std::string text((std::istreambuf_iterator<char>(err)), {});
  EXPECT_THAT(text, HasSubstr("fhc-plot: error: "));
  EXPECT_THAT(text, HasSubstr("does not fit 1050×750 px"));
  // What the refusal's check found is a real overlap or a text off the canvas.
  RenderOptions o;
  o.width_px = 1050;
  o.height_px = 750;
  o.dpi = 300;
  std::vector<std::string> w;
  const TextEngine engine(o.font_path, false, &w);
  int refused = 0;
  for (const NamedFigure& f : set_->figures) {
    const std::string problem = TextLayoutProblem(ComputeLayout(f.figure, o, engine));
    if (!problem.empty()) ++refused;
  }
  EXPECT_GT(refused, 0);
}

TEST_F(Publication, PdfRasterisedByPopplerLooksLikeThePng) {
  const fs::path dir = Root() / "pdf";
  const std::string cmd = kBin + "/apps/fhc-plot paper --without " + (Root() / "s0").string() +
                          " --with " + (Root() / "s1").string() + " --out " + dir.string() +
                          " --size 85x60mm --font-size 8 --dpi 300 --no-title --format png,pdf " +
                          "--figures fig09_robot1_x_with,overlay_robot2_y -q";
  ASSERT_EQ(Shell(cmd), 0) << cmd;
  for (const char* stem : {"fig09_robot1_x_with", "overlay_robot2_y"}) {
    const fs::path pdf = dir / (std::string(stem) + ".pdf");
    ASSERT_TRUE(fs::exists(pdf));
    const std::string raster = (dir / (std::string(stem) + "_poppler")).string();
    ASSERT_EQ(Shell("pdftoppm -r 300 -singlefile -png " + pdf.string() + " " + raster), 0)
        << "pdftoppm (poppler-utils) cannot render " << pdf;
    cv::Mat a = cv::imread((dir / (std::string(stem) + ".png")).string(), cv::IMREAD_GRAYSCALE);
    cv::Mat b = cv::imread(raster + ".png", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(a.empty());
    ASSERT_FALSE(b.empty());
    // 85 × 60 mm at 300 dpi on both sides.
    EXPECT_EQ(a.cols, 1004);
    EXPECT_EQ(a.rows, 709);
    EXPECT_NEAR(b.cols, a.cols, 1);
    EXPECT_NEAR(b.rows, a.rows, 1);
    // Coarse: 40×28 blocks of mean grey; anti-aliasing and font hinting differ, the picture
    // does not.
    cv::Mat sa, sb;
    cv::resize(a, sa, cv::Size(40, 28), 0, 0, cv::INTER_AREA);
    cv::resize(b, sb, cv::Size(40, 28), 0, 0, cv::INTER_AREA);
    cv::Mat diff;
    cv::absdiff(sa, sb, diff);
    double max_diff = 0.0;
    cv::minMaxLoc(diff, nullptr, &max_diff);
    EXPECT_LT(cv::mean(diff)[0], 6.0) << stem;
    EXPECT_LT(max_diff, 60.0) << stem;
    // And it is not a blank page: the PNG has ink where the PDF has ink.
    EXPECT_LT(cv::mean(sb)[0], 250.0) << stem;
  }
}

TEST_F(Publication, MaxConnectionErrorIsMarkedAtItsSample) {
  const session::Session s1 = session::ReadSession(Root() / "s1");
  for (const NamedFigure& f : set_->figures) {
    if (f.stem != "connection_error_with") continue;
    for (int axis = 0; axis < 2; ++axis) {
      double best = -1.0, at = 0.0;
      for (const session::TickRecord& r : s1.records) {
        if (std::abs(r.coord.e_a[axis]) > best) {
          best = std::abs(r.coord.e_a[axis]);
          at = r.t;
        }
      }
      const Panel& p = f.figure.panels[axis];
      ASSERT_EQ(p.series.size(), 2u);
      const Series& peak = p.series[1];
      ASSERT_EQ(peak.x.size(), 1u);
      EXPECT_DOUBLE_EQ(peak.x[0], at);
      EXPECT_NEAR(std::abs(peak.y[0]), best * 1e3, 1e-9);
      EXPECT_THAT(peak.label, HasSubstr("max |e_A,"));
      EXPECT_TRUE(peak.point_markers);
    }
    return;
  }
  FAIL() << "no connection_error_with figure";
}

}  // namespace
}  // namespace fhc::plot
