#include "fhc/plot/render.h"

#include <expat.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "fhc/core/status.h"

namespace fhc::plot {
namespace {

using ::testing::HasSubstr;

// What an XML parser sees in an SVG document.
struct SvgScan {
  bool well_formed = false;
  std::string error;
  int series_paths = 0;
  int texts = 0;
  std::vector<std::string> text_content;
  bool in_text = false;
};

SvgScan ParseSvg(const std::string& svg) {
  SvgScan scan;
  XML_Parser parser = XML_ParserCreate("UTF-8");
  XML_SetUserData(parser, &scan);
  XML_SetElementHandler(
      parser,
      [](void* data, const XML_Char* name, const XML_Char** attrs) {
        auto* s = static_cast<SvgScan*>(data);
        const std::string element = name;
        if (element == "text") {
          ++s->texts;
          s->in_text = true;
          s->text_content.emplace_back();
        }
        if (element != "path") return;
        for (int i = 0; attrs[i] != nullptr; i += 2) {
          if (std::string(attrs[i]) == "class" && std::string(attrs[i + 1]) == "series")
            ++s->series_paths;
        }
      },
      [](void* data, const XML_Char* name) {
        if (std::string(name) == "text") static_cast<SvgScan*>(data)->in_text = false;
      });
  XML_SetCharacterDataHandler(parser, [](void* data, const XML_Char* chars, int len) {
    auto* s = static_cast<SvgScan*>(data);
    if (s->in_text) s->text_content.back().append(chars, static_cast<std::size_t>(len));
  });
  scan.well_formed =
      XML_Parse(parser, svg.data(), static_cast<int>(svg.size()), 1) == XML_STATUS_OK;
  if (!scan.well_formed) scan.error = XML_ErrorString(XML_GetErrorCode(parser));
  XML_ParserFree(parser);
  return scan;
}

// Anti-aliased edges blend with the background; the centre of a ≥ 2 px line is the pure
// colour, and 6 levels (of 255) per channel absorb the 8-bit rounding of blends.
constexpr int kColourTolerance = 6;

bool Near(const cv::Vec3b& px, Color c, int tol = kColourTolerance) {
  return std::abs(px[0] - c.b) <= tol && std::abs(px[1] - c.g) <= tol &&
         std::abs(px[2] - c.r) <= tol;
}

// Expected pixel of a translucent fill over white: c·α + 255·(1 − α) per channel.
Color OverWhite(Color c) {
  auto blend = [&](int v) {
    return static_cast<std::uint8_t>(std::lround(v * c.alpha + 255.0 * (1.0 - c.alpha)));
  };
  return Color{blend(c.r), blend(c.g), blend(c.b), 1.0};
}

int CountColour(const cv::Mat& img, const Rect& r, Color c, int tol = kColourTolerance) {
  int n = 0;
  for (int y = static_cast<int>(r.y) + 1; y < static_cast<int>(r.Bottom()); ++y) {
    for (int x = static_cast<int>(r.x) + 1; x < static_cast<int>(r.Right()); ++x) {
      if (Near(img.at<cv::Vec3b>(y, x), c, tol)) ++n;
    }
  }
  return n;
}

std::vector<double> Linspace(double a, double b, std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = a + (b - a) * static_cast<double>(i) / static_cast<double>(n - 1);
  return v;
}

// e_A-like panel: data only in x ∈ [0, 5] of a [0, 10] axis, the ±3 band, a solid
// vermillion marker at x = 6.1; limits explicit so the test knows the rows.
Figure BandFigure() {
  Panel p;
  p.x = Axis{"time t", "s", 0.0, 10.0};
  p.y = Axis{"connection error e_A", "mm", -10.0, 10.0};
  Series s;
  s.x = Linspace(0.0, 5.0, 500);
  for (double t : s.x) s.y.push_back(-6.0 + 1.5 * std::sin(3.0 * t));
  s.label = "e_A,x";
  p.series.push_back(s);
  p.bands.push_back(HorizontalBand{-3.0, 3.0, "\u00b1\u03b5", palette::kBand});
  VerticalMarker m;
  m.x = 6.1;
  m.label = "load change";
  m.color = palette::kVermillion;
  m.style = LineStyle::kSolid;
  m.width_pt = 1.5;
  p.markers.push_back(m);
  Figure f;
  f.panels.push_back(p);
  return f;
}

TEST(RenderPng, EpsilonBandRowsCarryTheBandColour) {
  const RenderedFigure r = RenderFigure(BandFigure(), RenderOptions{});
  ASSERT_TRUE(r.warnings.empty()) << r.warnings.front();
  const PanelLayout& pl = r.layout.panels.at(0);
  // x = 8.7: right of the data and the marker, clear of the grid (ticks every 1 or 2 s) and
  // of the legend, which the layout reports.
  const int col = static_cast<int>(std::lround(pl.x_map.ToPixel(8.7)));
  ASSERT_FALSE(pl.legend.Contains(Point{static_cast<double>(col), pl.y_map.ToPixel(0.0)}));
  const int top = static_cast<int>(std::ceil(pl.y_map.ToPixel(3.0)));
  const int bottom = static_cast<int>(std::floor(pl.y_map.ToPixel(-3.0)));
  const Color band = OverWhite(palette::kBand);
  int inside = 0, rows = 0;
  for (int y = top + 1; y < bottom; ++y, ++rows) {
    if (Near(r.png.at<cv::Vec3b>(y, col), band)) ++inside;
  }
  // Grid lines cross the band at the y ticks (one row each, a handful): all other rows are
  // band-coloured.
  EXPECT_GE(inside, rows - 6 * static_cast<int>(pl.y_ticks.values.size()));
  EXPECT_GT(rows, 100);
  // Just outside the band the background is white again.
  const cv::Vec3b above = r.png.at<cv::Vec3b>(top - 3, col);
  const cv::Vec3b below = r.png.at<cv::Vec3b>(bottom + 3, col);
  EXPECT_TRUE(Near(above, palette::kWhite)) << above;
  EXPECT_TRUE(Near(below, palette::kWhite)) << below;
}

TEST(RenderPng, VerticalMarkerColumnCarriesItsColour) {
  const RenderedFigure r = RenderFigure(BandFigure(), RenderOptions{});
  const PanelLayout& pl = r.layout.panels.at(0);
  const int col = static_cast<int>(std::lround(pl.x_map.ToPixel(6.1)));
  int hits = 0;
  const int y0 = static_cast<int>(pl.plot.y) + 2, y1 = static_cast<int>(pl.plot.Bottom()) - 2;
  for (int y = y0; y < y1; ++y) {
    bool any = false;
    for (int dx = -1; dx <= 1; ++dx)
      any = any || Near(r.png.at<cv::Vec3b>(y, col + dx), palette::kVermillion);
    if (any) ++hits;
  }
  // The marker is solid and drawn above the band; only its own label box may not cover it.
  EXPECT_GE(hits, (y1 - y0) * 97 / 100);
}

TEST(RenderPng, GlobalExtremesOfALongSeriesAreOnTheirPixels) {
  Panel p;
  p.x = Axis{"time t", "s", {}, {}};
  p.y = Axis{"error e", "mm", {}, {}};
  Series s;
  s.x = Linspace(0.0, 20.0, 20000);
  for (double t : s.x) s.y.push_back(0.3 * std::sin(2.0 * t) + 0.05 * std::sin(300.0 * t));
  s.y[7777] = 2.0;  // a one-sample spike: lost by stride decimation, kept by min/max
  s.y[15000] = -1.7;
  s.label = "e";
  s.color = palette::kBluishGreen;
  p.series.push_back(s);
  Figure f;
  f.panels.push_back(p);
  const RenderedFigure r = RenderFigure(f, RenderOptions{});
  const PanelLayout& pl = r.layout.panels.at(0);
  for (std::size_t k : {7777u, 15000u}) {
    const int x = static_cast<int>(std::lround(pl.x_map.ToPixel(s.x[k])));
    const int y = static_cast<int>(std::lround(pl.y_map.ToPixel(s.y[k])));
    bool found = false;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx)
        found = found || Near(r.png.at<cv::Vec3b>(y + dy, x + dx), palette::kBluishGreen);
    }
    EXPECT_TRUE(found) << "sample " << k << " at pixel (" << x << ", " << y << ")";
  }
}

// Three panels: two series with data, one NaN-only series and one empty series.
Figure MixedFigure() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Figure f;
  f.title = "Mixed & <escaped> \"figure\"";
  f.cols = 1;
  for (int k = 0; k < 2; ++k) {
    Panel p;
    p.title = "panel " + std::to_string(k);
    p.x = Axis{"time t", "s", {}, {}};
    p.y = Axis{"error e", "mm", {}, {}};
    Series a;
    a.x = Linspace(0.0, 10.0, 2000);
    for (double t : a.x) a.y.push_back(std::sin(t + k));
    a.label = "run A";
    Series b = a;
    for (double& y : b.y) y *= 0.5;
    b.label = "run B";
    p.series = {a, b};
    f.panels.push_back(p);
  }
  Panel empty;
  empty.title = "nothing recorded";
  empty.x = Axis{"time t", "s", {}, {}};
  empty.y = Axis{"error e", "mm", {}, {}};
  Series nan_only;
  nan_only.x = {0.0, 1.0, 2.0};
  nan_only.y = {nan, nan, nan};
  nan_only.label = "NaN only";
  Series none;
  none.label = "empty";
  empty.series = {nan_only, none};
  f.panels.push_back(empty);
  return f;
}

TEST(RenderSvg, IsWellFormedXmlWithTheSameSeriesAsThePng) {
  const RenderedFigure r = RenderFigure(MixedFigure(), RenderOptions{});
  const SvgScan scan = ParseSvg(r.svg);
  ASSERT_TRUE(scan.well_formed) << scan.error;
  EXPECT_EQ(scan.series_paths, 4);
  EXPECT_EQ(r.layout.SeriesStrokeCount(), 4);
  // The PNG shows each drawn series in its own colour inside its panel.
  for (int panel = 0; panel < 2; ++panel) {
    const Rect& plot = r.layout.panels[panel].plot;
    EXPECT_GT(CountColour(r.png, plot, palette::SeriesColor(0)), 200) << panel;
    EXPECT_GT(CountColour(r.png, plot, palette::SeriesColor(1)), 200) << panel;
  }
  // The escaped title survives the round trip through the parser.
  bool title_found = false;
  for (const auto& t : scan.text_content)
    title_found = title_found || t == "Mixed & <escaped> \"figure\"";
  EXPECT_TRUE(title_found);
}

TEST(RenderPng, EmptyAndNanOnlySeriesDrawNoData) {
  const RenderedFigure r = RenderFigure(MixedFigure(), RenderOptions{});
  const PanelLayout& pl = r.layout.panels.at(2);
  EXPECT_TRUE(pl.no_data);
  EXPECT_TRUE(pl.drawn_series.empty());
  const SvgScan scan = ParseSvg(r.svg);
  int no_data = 0, legend_marks = 0;
  for (const auto& t : scan.text_content) {
    no_data += t == "no data";
    legend_marks += t == "NaN only (no data)" || t == "empty (no data)";
  }
  EXPECT_EQ(no_data, 1);
  EXPECT_EQ(legend_marks, 2);
  // The "no data" text is in the PNG: grey text pixels around the plot centre.
  const Rect centre{pl.plot.x + 0.4 * pl.plot.width, pl.plot.y + 0.3 * pl.plot.height,
                    0.2 * pl.plot.width, 0.4 * pl.plot.height};
  EXPECT_GT(CountColour(r.png, centre, palette::kMutedText), 20);
}

TEST(Legend, AvoidsTheDataAndGoesOutsideWhenEveryCornerIsCovered) {
  // Data fill the upper half: the legend must go low, covering nothing.
  Panel p;
  p.x = Axis{"time t", "s", {}, {}};
  p.y = Axis{"error e", "mm", -1.0, 1.0};
  Series s;
  s.x = Linspace(0.0, 10.0, 4000);
  for (double t : s.x) s.y.push_back(0.55 + 0.4 * std::sin(9.0 * t));
  s.label = "upper half";
  p.series.push_back(s);
  Figure f;
  f.panels.push_back(p);
  RenderOptions o;
  const RenderedFigure r = RenderFigure(f, o, false, false);
  const PanelLayout& pl = r.layout.panels[0];
  EXPECT_TRUE(pl.legend_location == LegendLocation::kLowerRight ||
              pl.legend_location == LegendLocation::kLowerLeft ||
              pl.legend_location == LegendLocation::kLowerCenter);
  // Oracle on the raw samples (not the decimated line): densely sampled segments between
  // consecutive samples never enter the legend box.
  for (std::size_t i = 1; i < s.x.size(); ++i) {
    for (double u = 0.0; u <= 1.0; u += 0.25) {
      const Point q{pl.x_map.ToPixel(s.x[i - 1] + u * (s.x[i] - s.x[i - 1])),
                    pl.y_map.ToPixel(s.y[i - 1] + u * (s.y[i] - s.y[i - 1]))};
      ASSERT_FALSE(pl.legend.Contains(q)) << i;
    }
  }
  // Noise over the whole range covers every inside position: the legend goes outside.
  p.series[0].y.clear();
  for (std::size_t i = 0; i < s.x.size(); ++i)
    p.series[0].y.push_back(std::sin(37.0 * s.x[i]) * 0.98);
  f.panels[0] = p;
  const RenderedFigure full = RenderFigure(f, o, false, false);
  EXPECT_EQ(full.layout.panels[0].legend_location, LegendLocation::kOutsideRight);
  EXPECT_GE(full.layout.panels[0].legend.x, full.layout.panels[0].plot.Right());
  EXPECT_LE(full.layout.panels[0].legend.Right(), o.width_px);
}

TEST(TextFallback, MissingFontFallsBackToHersheyWithAWarning) {
  RenderOptions o;
  o.font_path = "/nonexistent/DejaVuSans.ttf";
  const RenderedFigure r = RenderFigure(BandFigure(), o);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("Hershey"));
  EXPECT_THAT(r.warnings[0], HasSubstr("/nonexistent/DejaVuSans.ttf"));
  EXPECT_FALSE(r.layout.freetype);
  // Tick labels are still drawn: dark pixels below the x axis.
  const PanelLayout& pl = r.layout.panels[0];
  const Rect below{pl.plot.x, pl.plot.Bottom() + 4, pl.plot.width, 40};
  EXPECT_GT(CountColour(r.png, below, palette::kAxis, 60), 50);
  // The SVG keeps the real text.
  EXPECT_THAT(r.svg, HasSubstr("\u2212"));

  o.font_path = RenderOptions{}.font_path;
  o.force_hershey = true;
  const RenderedFigure forced = RenderFigure(BandFigure(), o);
  ASSERT_EQ(forced.warnings.size(), 1u);
  EXPECT_THAT(forced.warnings[0], HasSubstr("Hershey"));
}

TEST(TextFallback, TransliteratesForTheAsciiFont) {
  EXPECT_EQ(TransliterateToAscii("\u22121.5 \u00b1\u03b5 \u03bcm"), "-1.5 +/-eps mum");
  EXPECT_EQ(TransliterateToAscii("\u00d710\u207b\u2079 e\u2081"), "x10^-9 e1");
  EXPECT_EQ(TransliterateToAscii("\xff"), "?");
}

TEST(TextEngine, FreeTypeMeasuresDejaVuAndScalesWithSize) {
  std::vector<std::string> warnings;
  const TextEngine text(RenderOptions{}.font_path, false, &warnings);
  ASSERT_TRUE(text.UsesFreeType()) << (warnings.empty() ? "" : warnings[0]);
  const double w20 = text.Measure("\u22121.25", 20).width;
  const double w40 = text.Measure("\u22121.25", 40).width;
  // Advance widths scale with the em up to one pixel of hinting per glyph.
  EXPECT_NEAR(w40, 2.0 * w20, 5.0);
  EXPECT_GT(w20, 30.0);
}

TEST(RenderOptions, DpiScalesTextAndLines) {
  RenderOptions lo, hi;
  hi.dpi = 2.0 * lo.dpi;
  const RenderedFigure a = RenderFigure(BandFigure(), lo, false, false);
  const RenderedFigure b = RenderFigure(BandFigure(), hi, false, false);
  auto first_text = [](const Layout& l) {
    for (const auto& p : l.primitives) {
      if (const auto* t = std::get_if<Text>(&p)) return *t;
    }
    return Text{};
  };
  EXPECT_DOUBLE_EQ(first_text(b.layout).size_px, 2.0 * first_text(a.layout).size_px);
  EXPECT_LT(b.layout.panels[0].plot.width, a.layout.panels[0].plot.width);
}

TEST(Validation, BadInputNamesTheValue) {
  Figure f = BandFigure();
  f.panels[0].series[0].y.pop_back();
  try {
    RenderFigure(f, RenderOptions{});
    FAIL() << "mismatched series accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_THAT(e.what(), HasSubstr("500 x values but 499 y values"));
  }
  RenderOptions o;
  o.dpi = 5;
  try {
    RenderFigure(BandFigure(), o);
    FAIL() << "dpi 5 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kConfig);
    EXPECT_THAT(e.what(), HasSubstr("dpi 5"));
  }
  Figure none;
  EXPECT_THROW(RenderFigure(none, RenderOptions{}), Error);
}

TEST(WriteFigure, WritesPngAndSvgBesideEachOther) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "fhc_plot_write";
  std::filesystem::create_directories(dir);
  RenderOptions o;
  o.width_px = 800;
  o.height_px = 500;
  const auto warnings = WriteFigure(BandFigure(), o, dir / "band");
  EXPECT_TRUE(warnings.empty());
  const cv::Mat back = cv::imread((dir / "band.png").string());
  EXPECT_EQ(back.cols, 800);
  EXPECT_EQ(back.rows, 500);
  EXPECT_GT(std::filesystem::file_size(dir / "band.svg"), 1000u);
  try {
    WriteFigure(BandFigure(), o, dir / "missing-dir" / "band");
    FAIL() << "wrote into a missing directory";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kCantCreate);
  }
}

}  // namespace
}  // namespace fhc::plot
