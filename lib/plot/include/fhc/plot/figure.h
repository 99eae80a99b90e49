// The figure model: what is drawn, independent of the output format.
//
// A Figure is a grid of Panels (axes). A Panel holds data in the caller's display units
// (the builders in builders.h convert SI to mm, degrees, ...): line/step series, horizontal
// bands, vertical markers and shaded x-spans. Layout (layout.h) turns a Figure into one
// display list that both backends (PNG via OpenCV, SVG) render, so the two files always
// agree.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fhc/plot/color.h"

namespace fhc::plot {

enum class LineStyle { kSolid, kDashed, kDotted, kDashDot };

/// kStep holds y[i] from x[i] until x[i+1] (zero-order hold, as a sampled switch state).
enum class SeriesKind { kLine, kStep };

/// Where the legend goes. kAuto tries the inside positions and takes the one covering the
/// least data; when every inside position covers some, the legend goes outside right.
enum class LegendLocation {
  kAuto,
  kNone,
  kUpperRight,
  kUpperLeft,
  kLowerRight,
  kLowerLeft,
  kUpperCenter,
  kLowerCenter,
  kOutsideRight
};

/// Samples of a series that are not held in memory (e.g. streamed from a session and kept
/// in temporary files): handed out in order, a chunk at a time, as often as asked.
class SeriesSamples {
 public:
  using ChunkFn = std::function<void(std::span<const double> x, std::span<const double> y)>;
  virtual ~SeriesSamples() = default;
  /// Calls fn with consecutive chunks (x and y of equal length) of every sample, in order.
  /// Errors: fhc::Error (kIoError) when the samples cannot be read back.
  virtual void ForEachChunk(const ChunkFn& fn) const = 0;
};

struct Series {
  std::vector<double> x;
  std::vector<double> y;       ///< same length as x; NaN/inf samples break the line
  std::string label;           ///< legend text; empty = no legend entry
  std::optional<Color> color;  ///< default: palette::SeriesColor(index in panel)
  double width_pt = 1.25;
  LineStyle style = LineStyle::kSolid;
  SeriesKind kind = SeriesKind::kLine;
  bool point_markers = false;  ///< a filled circle on every sample (sparse data: sweeps)
  /// When set, the samples come from here (a chunk at a time) and x, y stay empty.
  std::shared_ptr<const SeriesSamples> samples = nullptr;
};

/// Every sample of `s` in order, a chunk at a time: its x and y, or its `samples`.
inline void ForEachChunk(const Series& s, const SeriesSamples::ChunkFn& fn) {
  if (s.samples) {
    s.samples->ForEachChunk(fn);
  } else {
    fn(s.x, s.y);
  }
}

/// y_low ≤ y ≤ y_high across the whole panel, filled translucent (e.g. ±ε).
struct HorizontalBand {
  double y_low = 0.0;
  double y_high = 0.0;
  std::string label;
  Color color = palette::kBand;
};

/// A labelled vertical line at x (e.g. the load-change instant).
struct VerticalMarker {
  double x = 0.0;
  std::string label;
  Color color = palette::kMarker;
  LineStyle style = LineStyle::kDashed;
  double width_pt = 1.0;
};

/// x_begin ≤ x ≤ x_end shaded over the panel height (e.g. coordinator engaged). Spans with
/// the same label share one legend entry.
struct XSpan {
  double x_begin = 0.0;
  double x_end = 0.0;
  std::string label;
  Color color = palette::kSpan;
};

struct Axis {
  std::string label;          ///< quantity, e.g. "tracking error e_1,x"
  std::string unit;           ///< e.g. "mm"; empty only for dimensionless quantities
  std::optional<double> min;  ///< explicit limit; automatic when empty
  std::optional<double> max;
};

struct Panel {
  std::string title;
  Axis x;
  Axis y;
  std::vector<Series> series;
  std::vector<HorizontalBand> bands;
  std::vector<VerticalMarker> markers;
  std::vector<XSpan> spans;
  LegendLocation legend = LegendLocation::kAuto;
  bool grid = true;
};

struct Figure {
  std::string title;  ///< above all panels; empty = none
  int rows = 0;       ///< grid rows; 0 = as many as needed for the panels in `cols` columns
  int cols = 1;
  std::vector<Panel> panels;  ///< row-major
};

/// Output size and typography. Font sizes and line widths are in points and scale with dpi
/// (1 pt = dpi/72 px), so a larger dpi at the same pixel size gives bigger text.
struct RenderOptions {
  int width_px = 1600;
  int height_px = 1000;
  double dpi = 150.0;
  std::string font_path = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  bool force_hershey = false;  ///< use OpenCV's Hershey font even if FreeType is available
  double title_pt = 13.0;
  double label_pt = 11.0;
  double tick_pt = 10.0;
  double legend_pt = 10.0;
  /// Refuse (fhc::Error kUsage) a layout whose text boxes intersect or leave the canvas
  /// instead of drawing it (fhc-plot always sets it).
  bool refuse_overlapping_text = false;

  /// Throws fhc::Error(kConfig) naming the bad value.
  void Validate() const;
  double PxPerPt() const { return dpi / 72.0; }
};

}  // namespace fhc::plot
