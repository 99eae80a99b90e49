// Turning long series into drawable pixel-space polylines without losing peaks.
//
// Decimation keeps, per pixel column, the first, last, minimum and maximum sample in their
// original order (min/max decimation), so a 20 000-sample run becomes at most four
// vertices per column while every peak, including the global extremes, stays on its exact
// pixel. Non-finite samples end the current piece (a gap in the line). Clipping then cuts
// the pieces to the plot rectangle (Liang–Barsky per segment).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace fhc::plot {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

/// Axis-aligned rectangle in pixels (y grows downwards, as in images and SVG).
struct Rect {
  double x = 0.0;
  double y = 0.0;
  double width = 0.0;
  double height = 0.0;
  double Right() const { return x + width; }
  double Bottom() const { return y + height; }
  bool Contains(Point p) const { return p.x >= x && p.x <= Right() && p.y >= y && p.y <= Bottom(); }
  bool Intersects(const Rect& o) const {
    return x < o.Right() && o.x < Right() && y < o.Bottom() && o.y < Bottom();
  }
  double IntersectionArea(const Rect& o) const;
};

/// Affine map from data units to pixels: data_lo ↦ px_lo, data_hi ↦ px_hi (px_hi < px_lo
/// for a y axis, whose pixels grow downwards).
struct AxisMap {
  double data_lo = 0.0;
  double data_hi = 1.0;
  double px_lo = 0.0;
  double px_hi = 1.0;
  double ToPixel(double v) const {
    return px_lo + (v - data_lo) * (px_hi - px_lo) / (data_hi - data_lo);
  }
  double ToData(double px) const {
    return data_lo + (px - px_lo) * (data_hi - data_lo) / (px_hi - px_lo);
  }
};

/// Pieces of one series: each piece is a connected run of vertices (pixel coordinates).
using Pieces = std::vector<std::vector<Point>>;

/// Min/max decimation of (x[i], y[i]) mapped through (mx, my); columns are whole pixels of
/// the mapped x. `step` draws a zero-order hold (y[i] kept until x[i+1]). Requires
/// x.size() == y.size().
Pieces DecimateMinMax(std::span<const double> x, std::span<const double> y, const AxisMap& mx,
                      const AxisMap& my, bool step);

/// DecimateMinMax a chunk at a time: Add the samples in order, in chunks of any sizes, then
/// Finish; the pieces are exactly DecimateMinMax's of the whole series. Holds the pieces
/// made so far and one pixel column, never the samples.
class MinMaxDecimator {
 public:
  MinMaxDecimator(const AxisMap& mx, const AxisMap& my, bool step)
      : mx_(mx), my_(my), step_(step) {}
  /// The next samples (x[i], y[i]), i < min(x.size(), y.size()).
  void Add(std::span<const double> x, std::span<const double> y);
  /// The pieces of everything added (the decimator is spent afterwards).
  Pieces Finish();

 private:
  struct Entry {
    Point p;
    std::int64_t index = 0;
  };
  void AddPoint(double x, double y);
  void Break();
  void Flush();

  AxisMap mx_;
  AxisMap my_;
  bool step_ = false;
  bool has_previous_ = false;
  double previous_y_ = 0.0;
  std::int64_t column_ = 0;
  std::int64_t count_ = 0;
  std::int64_t index_ = 0;
  Entry first_, last_, min_, max_;
  std::vector<Point> current_;
  Pieces pieces_;
};

/// The parts of `pieces` inside `clip`; a piece that leaves and re-enters is split.
/// Isolated single vertices inside `clip` are kept (drawn as dots).
Pieces ClipPieces(const Pieces& pieces, const Rect& clip);

/// Total length (px) of the polyline pieces inside `rect`: how much data a legend placed
/// there would cover. Isolated vertices inside count one pixel each.
double LengthInside(const Pieces& pieces, const Rect& rect);

/// Number of vertices over all pieces.
std::size_t VertexCount(const Pieces& pieces);

}  // namespace fhc::plot
