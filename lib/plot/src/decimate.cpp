#include "fhc/plot/decimate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace fhc::plot {
namespace {

// Pixel columns far outside the plot collapse into one column each side: their samples
// are invisible anyway, but the first/last/min/max of them keep the line entering and
// leaving the plot at the right angle.
constexpr double kColumnClamp = 1e7;

// Liang–Barsky: clips the segment a→b to `r`; returns false when nothing is inside.
bool ClipSegment(Point a, Point b, const Rect& r, Point* ca, Point* cb) {
  double t0 = 0.0;
  double t1 = 1.0;
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  const std::array<double, 4> p = {-dx, dx, -dy, dy};
  const std::array<double, 4> q = {a.x - r.x, r.Right() - a.x, a.y - r.y, r.Bottom() - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
  }
  *ca = Point{a.x + t0 * dx, a.y + t0 * dy};
  *cb = Point{a.x + t1 * dx, a.y + t1 * dy};
  return true;
}

bool Same(Point a, Point b) { return a.x == b.x && a.y == b.y; }

}  // namespace

double Rect::IntersectionArea(const Rect& o) const {
  const double w = std::min(Right(), o.Right()) - std::max(x, o.x);
  const double h = std::min(Bottom(), o.Bottom()) - std::max(y, o.y);
  return (w > 0.0 && h > 0.0) ? w * h : 0.0;
}

void MinMaxDecimator::AddPoint(double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) {
    Break();
    return;
  }
  const Point p{mx_.ToPixel(x), my_.ToPixel(y)};
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
    Break();
    return;
  }
  const auto column =
      static_cast<std::int64_t>(std::floor(std::clamp(p.x, -kColumnClamp, kColumnClamp)));
  if (count_ > 0 && column != column_) Flush();
  if (count_ == 0) {
    column_ = column;
    first_ = last_ = min_ = max_ = Entry{p, index_};
  } else {
    last_ = Entry{p, index_};
    // Pixel y grows downwards: the data maximum is the smallest pixel y.
    if (p.y > min_.p.y) min_ = last_;
    if (p.y < max_.p.y) max_ = last_;
  }
  ++count_;
  ++index_;
}

void MinMaxDecimator::Break() {
  Flush();
  if (!current_.empty()) pieces_.push_back(std::move(current_));
  current_.clear();
}

// Emit the column's first, extremes and last in sample order, each once.
void MinMaxDecimator::Flush() {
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

void MinMaxDecimator::Add(std::span<const double> x, std::span<const double> y) {
  const std::size_t n = std::min(x.size(), y.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (step_ && has_previous_ && std::isfinite(previous_y_) && std::isfinite(y[i])) {
      // Zero-order hold: the previous value reaches x[i] before the jump.
      AddPoint(x[i], previous_y_);
    }
    AddPoint(x[i], y[i]);
    previous_y_ = y[i];
    has_previous_ = true;
  }
}

Pieces MinMaxDecimator::Finish() {
  Break();
  return std::move(pieces_);
}

Pieces DecimateMinMax(std::span<const double> x, std::span<const double> y, const AxisMap& mx,
                      const AxisMap& my, bool step) {
  MinMaxDecimator d(mx, my, step);
  d.Add(x, y);
  return d.Finish();
}

Pieces ClipPieces(const Pieces& pieces, const Rect& clip) {
  Pieces out;
  for (const auto& piece : pieces) {
    if (piece.size() == 1) {
      if (clip.Contains(piece[0])) out.push_back(piece);
      continue;
    }
    std::vector<Point> run;
    for (std::size_t i = 1; i < piece.size(); ++i) {
      Point a, b;
      if (!ClipSegment(piece[i - 1], piece[i], clip, &a, &b)) {
        if (!run.empty()) out.push_back(std::move(run));
        run.clear();
        continue;
      }
      if (!run.empty() && !Same(run.back(), a)) {
        out.push_back(std::move(run));
        run.clear();
      }
      if (run.empty()) run.push_back(a);
      run.push_back(b);
    }
    if (!run.empty()) out.push_back(std::move(run));
  }
  return out;
}

double LengthInside(const Pieces& pieces, const Rect& rect) {
  double length = 0.0;
  for (const auto& piece : pieces) {
    if (piece.size() == 1) {
      if (rect.Contains(piece[0])) length += 1.0;
      continue;
    }
    for (std::size_t i = 1; i < piece.size(); ++i) {
      Point a, b;
      if (ClipSegment(piece[i - 1], piece[i], rect, &a, &b)) {
        // A segment that only touches the rectangle still counts as one covered pixel.
        length += std::max(std::hypot(b.x - a.x, b.y - a.y), 1.0);
      }
    }
  }
  return length;
}

std::size_t VertexCount(const Pieces& pieces) {
  std::size_t n = 0;
  for (const auto& p : pieces) n += p.size();
  return n;
}

}  // namespace fhc::plot
