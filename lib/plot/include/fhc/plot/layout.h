// Layout: the figure measured and placed once, as a display list both backends render.
//
// ComputeLayout decides everything a backend needs (text extents, tick positions, panel
// rectangles, decimated and clipped series, legend position); RenderPng and RenderSvg only
// translate primitives. Series are one primitive each (however many gap-separated pieces
// they have), so the PNG and the SVG carry the same series.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "fhc/plot/color.h"
#include "fhc/plot/decimate.h"
#include "fhc/plot/figure.h"
#include "fhc/plot/text.h"
#include "fhc/plot/ticks.h"

namespace fhc::plot {

struct FillRect {
  Rect rect;
  Color color;
};

/// Line pieces. series ≥ 0 marks a data series (index into the panel's series), -1 a
/// decoration (axes, grid, ticks, markers, legend samples).
struct Stroke {
  Pieces pieces;
  Color color;
  double width_px = 1.0;
  LineStyle style = LineStyle::kSolid;
  int panel = -1;
  int series = -1;
  std::string label;  ///< series label (SVG metadata)
};

/// Filled circles (point markers and isolated samples).
struct Dots {
  std::vector<Point> centers;
  double radius_px = 1.0;
  Color color;
  int panel = -1;
  int series = -1;
};

enum class TextAlign { kLeft, kCenter, kRight };

/// Text placed by its baseline: `anchor` is the baseline point at the left end, centre or
/// right end (per `align`). Vertical text runs bottom to top; then the anchor is on the
/// baseline along the vertical direction.
struct Text {
  std::string utf8;
  Point anchor;
  double size_px = 10.0;
  Color color = palette::kAxis;
  TextAlign align = TextAlign::kLeft;
  bool vertical = false;
  double width_px = 0.0;    ///< measured advance width
  double ascent_px = 0.0;   ///< the font's ascent at size_px (set by ComputeLayout)
  double descent_px = 0.0;  ///< the font's descent at size_px (set by ComputeLayout)
};

/// The rectangle `text` covers on the canvas (advance width × font ascent + descent;
/// rotated for vertical text).
Rect TextBox(const Text& text);

using Primitive = std::variant<FillRect, Stroke, Dots, Text>;

struct PanelLayout {
  Rect plot;  ///< the data rectangle (inside the axes frame)
  AxisMap x_map;
  AxisMap y_map;
  TickSet x_ticks;
  TickSet y_ticks;
  LegendLocation legend_location = LegendLocation::kNone;  ///< where it ended up
  Rect legend;                                             ///< empty when kNone
  double legend_overlap_px = 0.0;                          ///< data length under the legend
  bool no_data = false;           ///< nothing finite to draw: "no data" is shown
  std::vector<int> drawn_series;  ///< indices of series with visible data
};

struct Layout {
  int width_px = 0;
  int height_px = 0;
  double px_per_pt = 1.0;
  bool freetype = true;  ///< text measured with FreeType (false: Hershey fallback)
  std::vector<PanelLayout> panels;
  std::vector<Primitive> primitives;  ///< in drawing order
  std::vector<std::string> warnings;

  /// Number of data-series strokes: what both backends draw as series.
  int SeriesStrokeCount() const;
};

/// Validates `figure` and `options` (fhc::Error kDataError / kConfig naming the panel,
/// series and value at fault) and lays it out with `text` measuring.
Layout ComputeLayout(const Figure& figure, const RenderOptions& options, const TextEngine& text);

/// Why `layout`'s text cannot be read: the first two text boxes that intersect, or the first
/// that leaves the canvas, or a plot rectangle squeezed below a readable size, as a
/// sentence; empty when every text box is clear of every other and inside the canvas.
std::string TextLayoutProblem(const Layout& layout);

}  // namespace fhc::plot
