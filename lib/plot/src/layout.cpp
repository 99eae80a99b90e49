#include "fhc/plot/layout.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "fhc/core/status.h"

namespace fhc::plot {
namespace {

// Point markers are discs of about twice the line width in radius: visible on a 1.25 pt
// line without hiding the neighbouring samples of a sweep.
constexpr double kPointRadiusPerWidth = 1.9;

// Sizes in pixels derived from the options (points × dpi/72).
struct Style {
  double px_per_pt;
  double title_px, label_px, tick_px, legend_px;
  double pad;       // general spacing, 6 pt
  double tick_len;  // outward tick marks, 3.5 pt
  double axis_w;    // frame and tick strokes, 0.8 pt
  double grid_w;    // grid lines, 0.6 pt
};

Style MakeStyle(const RenderOptions& o) {
  const double k = o.PxPerPt();
  return Style{k,       o.title_pt * k, o.label_pt * k, o.tick_pt * k, o.legend_pt * k,
               6.0 * k, 3.5 * k,        0.8 * k,        0.6 * k};
}

std::string PanelName(const Panel& p, std::size_t index) {
  return "panel " + std::to_string(index + 1) + (p.title.empty() ? "" : " ('" + p.title + "')");
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void ValidateAxis(const Axis& a, const std::string& where, const char* name) {
  if (a.min && !std::isfinite(*a.min)) {
    throw Error(ExitCode::kConfig,
                where + ": " + name + "-axis minimum " + Num(*a.min) + " is not finite");
  }
  if (a.max && !std::isfinite(*a.max)) {
    throw Error(ExitCode::kConfig,
                where + ": " + name + "-axis maximum " + Num(*a.max) + " is not finite");
  }
  if (a.min && a.max && !(*a.min < *a.max)) {
    throw Error(ExitCode::kConfig, where + ": " + name + "-axis limits [" + Num(*a.min) + ", " +
                                       Num(*a.max) + "] are empty (need min < max)");
  }
}

void ValidateFigure(const Figure& f) {
  if (f.panels.empty()) throw Error(ExitCode::kDataError, "figure '" + f.title + "' has no panels");
  if (f.cols < 1)
    throw Error(ExitCode::kConfig, "figure columns " + std::to_string(f.cols) + " < 1");
  if (f.rows < 0) throw Error(ExitCode::kConfig, "figure rows " + std::to_string(f.rows) + " < 0");
  if (f.rows > 0 && static_cast<std::size_t>(f.rows * f.cols) < f.panels.size()) {
    throw Error(ExitCode::kConfig, "figure grid " + std::to_string(f.rows) + "×" +
                                       std::to_string(f.cols) + " cannot hold " +
                                       std::to_string(f.panels.size()) + " panels");
  }
  for (std::size_t i = 0; i < f.panels.size(); ++i) {
    const Panel& p = f.panels[i];
    const std::string where = PanelName(p, i);
    ValidateAxis(p.x, where, "x");
    ValidateAxis(p.y, where, "y");
    for (const Series& s : p.series) {
      if (s.x.size() != s.y.size()) {
        throw Error(ExitCode::kDataError,
                    where + ", series '" + s.label + "': " + std::to_string(s.x.size()) +
                        " x values but " + std::to_string(s.y.size()) + " y values");
      }
      if (!(s.width_pt > 0.0) || !std::isfinite(s.width_pt)) {
        throw Error(ExitCode::kConfig, where + ", series '" + s.label + "': line width " +
                                           Num(s.width_pt) + " pt must be positive");
      }
    }
    for (const HorizontalBand& b : p.bands) {
      if (!std::isfinite(b.y_low) || !std::isfinite(b.y_high) || b.y_low > b.y_high) {
        throw Error(ExitCode::kDataError, where + ", band '" + b.label + "': [" + Num(b.y_low) +
                                              ", " + Num(b.y_high) + "] is not a finite interval");
      }
    }
    for (const XSpan& s : p.spans) {
      if (!std::isfinite(s.x_begin) || !std::isfinite(s.x_end) || s.x_begin > s.x_end) {
        throw Error(ExitCode::kDataError, where + ", span '" + s.label + "': [" + Num(s.x_begin) +
                                              ", " + Num(s.x_end) + "] is not a finite interval");
      }
    }
    for (const VerticalMarker& m : p.markers) {
      if (!std::isfinite(m.x)) {
        throw Error(ExitCode::kDataError,
                    where + ", marker '" + m.label + "': x = " + Num(m.x) + " is not finite");
      }
    }
  }
}

// Data extents of a panel before ticks.
struct Extents {
  bool has_data = false;  // some series has a finite sample
  double x_lo = 0.0, x_hi = 1.0;
  double y_lo = 0.0, y_hi = 1.0;
  bool has_y = false;
};

Extents MeasureExtents(const Panel& p) {
  Extents e;
  bool has_x = false;
  auto grow_x = [&](double v) {
    if (!has_x) {
      e.x_lo = e.x_hi = v;
      has_x = true;
    } else {
      e.x_lo = std::min(e.x_lo, v);
      e.x_hi = std::max(e.x_hi, v);
    }
  };
  for (const Series& s : p.series) {
    ForEachChunk(s, [&](std::span<const double> x, std::span<const double> y) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (std::isfinite(x[i]) && std::isfinite(y[i])) {
          grow_x(x[i]);
          e.has_data = true;
        }
      }
    });
  }
  // Without data, markers and spans do not set the x range either: the panel shows a clean
  // "no data" on the default axes rather than a marker on a made-up interval.
  if (p.x.min) e.x_lo = *p.x.min;
  if (p.x.max) e.x_hi = *p.x.max;
  if (p.x.min && !p.x.max && e.x_hi <= e.x_lo) e.x_hi = e.x_lo + 1.0;
  if (p.x.max && !p.x.min && e.x_lo >= e.x_hi) e.x_lo = e.x_hi - 1.0;
  if (!has_x && !p.x.min && !p.x.max) {
    e.x_lo = 0.0;
    e.x_hi = 1.0;
  }

  auto grow_y = [&](double v) {
    if (!e.has_y) {
      e.y_lo = e.y_hi = v;
      e.has_y = true;
    } else {
      e.y_lo = std::min(e.y_lo, v);
      e.y_hi = std::max(e.y_hi, v);
    }
  };
  // Only what is visible in the x range sets the y range.
  const double x_lo = std::min(e.x_lo, e.x_hi), x_hi = std::max(e.x_lo, e.x_hi);
  for (const Series& s : p.series) {
    ForEachChunk(s, [&](std::span<const double> x, std::span<const double> y) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (std::isfinite(x[i]) && std::isfinite(y[i]) && x[i] >= x_lo && x[i] <= x_hi)
          grow_y(y[i]);
      }
    });
  }
  for (const HorizontalBand& b : p.bands) {
    grow_y(b.y_low);
    grow_y(b.y_high);
  }
  if (!e.has_y) {
    e.y_lo = 0.0;
    e.y_hi = 1.0;
  }
  return e;
}

std::string AxisTitle(const Axis& a, int exponent) {
  const std::string mult = ExponentLabel(exponent);
  std::string unit = mult;
  if (!a.unit.empty()) unit += (unit.empty() ? "" : " ") + a.unit;
  if (unit.empty()) return a.label;
  return a.label + " (" + unit + ")";
}

struct LegendEntry {
  enum Kind { kLine, kFill } kind = kLine;
  Color color;
  LineStyle style = LineStyle::kSolid;
  double width_px = 1.0;
  std::string label;
  bool dot = false;  // the series marks its samples
};

// Everything computed for one panel at given margins.
struct PanelWork {
  PanelLayout out;
  std::vector<Primitive> below;  // spans, bands, grid
  std::vector<Primitive> data;   // series, markers
  std::vector<Primitive> above;  // frame, ticks, labels, legend
  std::vector<Pieces> series_pieces;
  double desired_left = 0.0;
  double desired_right = 0.0;
  bool wants_outside_legend = false;
};

Pieces Segment(Point a, Point b) { return Pieces{{a, b}}; }

TickSet XTicks(const Axis& axis, const Extents& e, double plot_w, const Style& st,
               const TextEngine& text) {
  // Start from about one tick per 5 label heights and thin out until the widest label plus
  // a gap of one em fits between neighbours.
  int max_ticks = std::clamp(static_cast<int>(plot_w / (5.0 * st.tick_px)) + 1, 3, 15);
  TickSet t;
  for (; max_ticks >= 2; --max_ticks) {
    t = ComputeTicks(e.x_lo, e.x_hi, max_ticks, false);
    // Automatic x limits are the data range (time plots run edge to edge), except that a
    // limit within 2 % of the span from the next tick moves out to it: a 20 s run whose
    // last sample is at 19.999 s gets its "20" tick.
    double lo = t.lo, hi = t.hi;
    const double slack = 0.02 * (t.hi - t.lo);
    if (!axis.min && std::isfinite(t.step) && t.step > 0.0) {
      const double below = std::floor(t.lo / t.step) * t.step;
      if (t.lo - below < slack) lo = below;
    }
    if (!axis.max && std::isfinite(t.step) && t.step > 0.0) {
      const double above = std::ceil(t.hi / t.step) * t.step;
      if (above - t.hi < slack) hi = above;
    }
    if (lo != t.lo || hi != t.hi) t = ComputeTicks(lo, hi, max_ticks, false);
    double widest = 0.0;
    for (const auto& l : t.labels) widest = std::max(widest, text.Measure(l, st.tick_px).width);
    const double spacing = t.step / (t.hi - t.lo) * plot_w;
    if (t.values.size() < 2 || spacing >= widest + st.tick_px) break;
  }
  return t;
}

TickSet YTicks(const Axis& axis, const Extents& e, double plot_h, const Style& st) {
  // Labels need about 2.6 label heights between ticks to read as a column.
  const int max_ticks = std::clamp(static_cast<int>(plot_h / (2.6 * st.tick_px)) + 1, 3, 11);
  const bool explicit_limits = axis.min.has_value() || axis.max.has_value();
  double lo = e.y_lo, hi = e.y_hi;
  if (!explicit_limits) {
    // 4 % headroom so extremes do not sit on the frame, then out to the enclosing ticks.
    // Non-negative data (RMS, fractions, times) keep zero as the floor.
    const double span = hi - lo;
    lo = (e.y_lo >= 0.0) ? std::max(0.0, lo - 0.04 * span) : lo - 0.04 * span;
    hi += 0.04 * span;
    return ComputeTicks(lo, hi, max_ticks, true);
  }
  if (axis.min) lo = *axis.min;
  if (axis.max) hi = *axis.max;
  return ComputeTicks(lo, hi, max_ticks, false);
}

std::vector<LegendEntry> LegendEntries(const Panel& p, const std::vector<Pieces>& pieces,
                                       const Style& st) {
  std::vector<LegendEntry> entries;
  for (std::size_t i = 0; i < p.series.size(); ++i) {
    const Series& s = p.series[i];
    if (s.label.empty()) continue;
    LegendEntry e;
    e.color = s.color.value_or(palette::SeriesColor(i));
    e.style = s.style;
    e.width_px = s.width_pt * st.px_per_pt;
    e.label = pieces[i].empty() ? s.label + " (no data)" : s.label;
    e.dot = s.point_markers;
    entries.push_back(e);
  }
  for (const HorizontalBand& b : p.bands) {
    if (b.label.empty()) continue;
    entries.push_back(LegendEntry{LegendEntry::kFill, b.color, LineStyle::kSolid, 0.0, b.label});
  }
  std::vector<std::string> seen;
  for (const XSpan& s : p.spans) {
    if (s.label.empty() || std::find(seen.begin(), seen.end(), s.label) != seen.end()) continue;
    seen.push_back(s.label);
    entries.push_back(LegendEntry{LegendEntry::kFill, s.color, LineStyle::kSolid, 0.0, s.label});
  }
  return entries;
}

struct LegendBox {
  double width = 0.0, height = 0.0, row = 0.0, inner = 0.0, glyph = 0.0;
};

LegendBox MeasureLegend(const std::vector<LegendEntry>& entries, const Style& st,
                        const TextEngine& text) {
  LegendBox b;
  b.row = 1.45 * st.legend_px;
  b.inner = 0.55 * st.legend_px;
  b.glyph = 2.2 * st.legend_px;
  double widest = 0.0;
  for (const auto& e : entries)
    widest = std::max(widest, text.Measure(e.label, st.legend_px).width);
  b.width = 2.0 * b.inner + b.glyph + 0.5 * st.legend_px + widest;
  b.height = 2.0 * b.inner + static_cast<double>(entries.size()) * b.row - (b.row - st.legend_px);
  return b;
}

void EmitLegend(const std::vector<LegendEntry>& entries, const LegendBox& box, const Rect& r,
                const Style& st, const TextEngine& text, std::vector<Primitive>* out) {
  out->push_back(FillRect{r, palette::kWhite.WithAlpha(0.92)});
  const Point tl{r.x, r.y}, tr{r.Right(), r.y}, br{r.Right(), r.Bottom()}, bl{r.x, r.Bottom()};
  out->push_back(Stroke{Pieces{{tl, tr, br, bl, tl}}, Color::Hex(0xBBBBBB), st.axis_w,
                        LineStyle::kSolid, -1, -1, ""});
  const TextExtent ext = text.Measure("0", st.legend_px);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    // Row i: the glyph centred on the digit height of the label's baseline.
    const double baseline = r.y + box.inner + static_cast<double>(i) * box.row + ext.ascent +
                            0.5 * (st.legend_px - ext.Height());
    const double mid = baseline - 0.5 * ext.ascent;
    const double gx = r.x + box.inner;
    if (e.kind == LegendEntry::kLine) {
      out->push_back(Stroke{Segment({gx, mid}, {gx + box.glyph, mid}), e.color, e.width_px, e.style,
                            -1, -1, ""});
      if (e.dot)
        out->push_back(Dots{
            {{gx + 0.5 * box.glyph, mid}}, kPointRadiusPerWidth * e.width_px, e.color, -1, -1});
    } else {
      out->push_back(
          FillRect{Rect{gx, mid - 0.42 * st.legend_px, box.glyph, 0.84 * st.legend_px}, e.color});
    }
    const double tx = gx + box.glyph + 0.5 * st.legend_px;
    out->push_back(Text{e.label,
                        {tx, baseline},
                        st.legend_px,
                        palette::kAxis,
                        TextAlign::kLeft,
                        false,
                        text.Measure(e.label, st.legend_px).width});
  }
}

struct Margins {
  double left, right, top, bottom;
  double marker_strip;  // height above the frame reserved for marker labels
};

// The plot rectangle inside the cell's margins, its ticks and the data-to-pixel maps.
void PlaceAxes(const Panel& p, const Extents& e, const Rect& cell, const Margins& m,
               const Style& st, const TextEngine& text, PanelLayout* o) {
  o->no_data = !e.has_data;
  o->plot = Rect{cell.x + m.left, cell.y + m.top, std::max(10.0, cell.width - m.left - m.right),
                 std::max(10.0, cell.height - m.top - m.bottom)};
  const Rect& plot = o->plot;
  o->y_ticks = YTicks(p.y, e, plot.height, st);
  o->x_ticks = XTicks(p.x, e, plot.width, st, text);
  o->x_map = AxisMap{o->x_ticks.lo, o->x_ticks.hi, plot.x, plot.Right()};
  o->y_map = AxisMap{o->y_ticks.lo, o->y_ticks.hi, plot.Bottom(), plot.y};
}

// The column margins this panel asks for: y tick labels and title on the left, the last x
// tick label on the right.
void DesireMargins(const Style& st, const TextEngine& text, const TextExtent& label_ext,
                   PanelWork* w) {
  const PanelLayout& o = w->out;
  const Rect& plot = o.plot;
  double widest_y = 0.0;
  for (const auto& l : o.y_ticks.labels)
    widest_y = std::max(widest_y, text.Measure(l, st.tick_px).width);
  w->desired_left =
      0.5 * st.pad + label_ext.Height() + st.pad + widest_y + 0.6 * st.pad + st.tick_len;
  // The last x tick label is centred on its tick and may reach past the frame.
  double overhang = 0.0;
  if (!o.x_ticks.values.empty()) {
    const double last_px = o.x_map.ToPixel(o.x_ticks.values.back());
    overhang =
        std::max(0.0, last_px + 0.5 * text.Measure(o.x_ticks.labels.back(), st.tick_px).width -
                          plot.Right());
  }
  w->desired_right = std::max(1.5 * st.pad, overhang + 0.5 * st.pad);
}

// Series: decimated in pixel space and clipped to the frame (half a pixel of slack so a
// line on the limit is not cut).
void ClipSeries(const Panel& p, PanelWork* w) {
  const PanelLayout& o = w->out;
  const Rect& plot = o.plot;
  const Rect clip{plot.x - 0.5, plot.y - 0.5, plot.width + 1.0, plot.height + 1.0};
  w->series_pieces.resize(p.series.size());
  for (std::size_t i = 0; i < p.series.size(); ++i) {
    const Series& s = p.series[i];
    MinMaxDecimator d(o.x_map, o.y_map, s.kind == SeriesKind::kStep);
    ForEachChunk(s, [&d](std::span<const double> x, std::span<const double> y) { d.Add(x, y); });
    w->series_pieces[i] = ClipPieces(d.Finish(), clip);
  }
}

// Below the data: spans, bands, grid.
void EmitBelowData(const Panel& p, int panel_index, const PanelLayout& o, const Style& st,
                   std::vector<Primitive>* below) {
  const Rect& plot = o.plot;
  for (const XSpan& s : p.spans) {
    const double x0 = std::max(plot.x, o.x_map.ToPixel(s.x_begin));
    const double x1 = std::min(plot.Right(), o.x_map.ToPixel(s.x_end));
    if (x1 > x0) below->push_back(FillRect{Rect{x0, plot.y, x1 - x0, plot.height}, s.color});
  }
  for (const HorizontalBand& b : p.bands) {
    const double y0 = std::max(plot.y, o.y_map.ToPixel(b.y_high));
    const double y1 = std::min(plot.Bottom(), o.y_map.ToPixel(b.y_low));
    if (y1 > y0) below->push_back(FillRect{Rect{plot.x, y0, plot.width, y1 - y0}, b.color});
  }
  if (p.grid) {
    Pieces grid;
    for (double v : o.x_ticks.values) {
      const double px = o.x_map.ToPixel(v);
      grid.push_back({{px, plot.y}, {px, plot.Bottom()}});
    }
    for (double v : o.y_ticks.values) {
      const double py = o.y_map.ToPixel(v);
      grid.push_back({{plot.x, py}, {plot.Right(), py}});
    }
    below->push_back(
        Stroke{grid, palette::kGrid, st.grid_w, LineStyle::kSolid, panel_index, -1, ""});
  }
}

// Data.
void EmitSeries(const Panel& p, int panel_index, const Style& st, PanelWork* w) {
  for (std::size_t i = 0; i < p.series.size(); ++i) {
    const Series& s = p.series[i];
    if (w->series_pieces[i].empty()) continue;
    const Color c = s.color.value_or(palette::SeriesColor(i));
    const double width = s.width_pt * st.px_per_pt;
    w->data.push_back(
        Stroke{w->series_pieces[i], c, width, s.style, panel_index, static_cast<int>(i), s.label});
    w->out.drawn_series.push_back(static_cast<int>(i));
    if (s.point_markers) {
      Dots d{{}, kPointRadiusPerWidth * width, c, panel_index, static_cast<int>(i)};
      for (const auto& piece : w->series_pieces[i])
        d.centers.insert(d.centers.end(), piece.begin(), piece.end());
      w->data.push_back(std::move(d));
    }
  }
}

// Markers span the plot; their labels sit in a strip above the frame (reserved by the
// row's top margin), centred on the marker, so they never hide data. Returns the marker
// lines drawn, which the legend placement must not cover.
Pieces EmitMarkers(const Panel& p, int panel_index, const PanelLayout& o, const Style& st,
                   const TextEngine& text, PanelWork* w) {
  const Rect& plot = o.plot;
  Pieces marker_lines;
  for (const VerticalMarker& mk : p.markers) {
    const double px = o.x_map.ToPixel(mk.x);
    if (px < plot.x - 0.5 || px > plot.Right() + 0.5) continue;
    w->data.push_back(Stroke{Segment({px, plot.y}, {px, plot.Bottom()}), mk.color,
                             mk.width_pt * st.px_per_pt, mk.style, panel_index, -1, ""});
    marker_lines.push_back({{px, plot.y}, {px, plot.Bottom()}});
    if (mk.label.empty()) continue;
    const TextExtent le = text.Measure(mk.label, st.tick_px);
    const double tx =
        std::clamp(px - 0.5 * le.width, plot.x, std::max(plot.x, plot.Right() - le.width));
    w->above.push_back(Text{mk.label,
                            {tx, plot.y - 0.4 * st.pad - le.descent},
                            st.tick_px,
                            mk.color,
                            TextAlign::kLeft,
                            false,
                            le.width});
  }
  return marker_lines;
}

// Frame, ticks, tick labels.
void EmitFrameAndTicks(int panel_index, const PanelLayout& o, const Style& st,
                       const TextEngine& text, const TextExtent& tick_ext,
                       std::vector<Primitive>* above) {
  const Rect& plot = o.plot;
  const Point tl{plot.x, plot.y}, tr{plot.Right(), plot.y}, br{plot.Right(), plot.Bottom()},
      bl{plot.x, plot.Bottom()};
  above->push_back(Stroke{Pieces{{tl, tr, br, bl, tl}}, palette::kAxis, st.axis_w,
                          LineStyle::kSolid, panel_index, -1, ""});
  Pieces ticks;
  for (std::size_t i = 0; i < o.x_ticks.values.size(); ++i) {
    const double px = o.x_map.ToPixel(o.x_ticks.values[i]);
    ticks.push_back({{px, plot.Bottom()}, {px, plot.Bottom() + st.tick_len}});
    const std::string& l = o.x_ticks.labels[i];
    above->push_back(Text{l,
                          {px, plot.Bottom() + st.tick_len + 0.6 * st.pad + tick_ext.ascent},
                          st.tick_px,
                          palette::kAxis,
                          TextAlign::kCenter,
                          false,
                          text.Measure(l, st.tick_px).width});
  }
  for (std::size_t i = 0; i < o.y_ticks.values.size(); ++i) {
    const double py = o.y_map.ToPixel(o.y_ticks.values[i]);
    ticks.push_back({{plot.x - st.tick_len, py}, {plot.x, py}});
    const std::string& l = o.y_ticks.labels[i];
    above->push_back(Text{l,
                          {plot.x - st.tick_len - 0.6 * st.pad, py + 0.5 * tick_ext.ascent},
                          st.tick_px,
                          palette::kAxis,
                          TextAlign::kRight,
                          false,
                          text.Measure(l, st.tick_px).width});
  }
  above->push_back(
      Stroke{ticks, palette::kAxis, st.axis_w, LineStyle::kSolid, panel_index, -1, ""});
}

// A title's size: its own, or smaller (down to 75 %) so that it fits `available` px; the
// text check refuses what still does not fit.
double FittedSize(const std::string& utf8, double size_px, double available,
                  const TextEngine& text) {
  const double width = text.Measure(utf8, size_px).width;
  if (width <= available || width <= 0.0) return size_px;
  return std::max(0.75 * size_px, size_px * available / width);
}

Text TitleText(const std::string& utf8, Point anchor, double size_px, bool vertical,
               const TextEngine& text) {
  return Text{utf8,
              anchor,
              size_px,
              palette::kAxis,
              TextAlign::kCenter,
              vertical,
              text.Measure(utf8, size_px).width};
}

// Axis titles, panel title.
void EmitTitles(const Panel& p, const PanelLayout& o, const Rect& cell, const Margins& m,
                const Style& st, const TextEngine& text, const TextExtent& tick_ext,
                const TextExtent& label_ext, std::vector<Primitive>* above) {
  const Rect& plot = o.plot;
  const std::string x_title = AxisTitle(p.x, o.x_ticks.exponent);
  const double x_title_baseline =
      plot.Bottom() + st.tick_len + 0.6 * st.pad + tick_ext.Height() + st.pad + label_ext.ascent;
  const double x_centre = plot.x + 0.5 * plot.width;
  const double x_room =
      2.0 * std::min(x_centre - cell.x - label_ext.Height() - st.pad, cell.Right() - x_centre);
  above->push_back(TitleText(x_title, {x_centre, x_title_baseline},
                             FittedSize(x_title, st.label_px, x_room, text), false, text));
  const std::string y_title = AxisTitle(p.y, o.y_ticks.exponent);
  const double y_centre = plot.y + 0.5 * plot.height;
  const double y_room = 2.0 * std::min(y_centre - cell.y, cell.Bottom() - y_centre) - st.pad;
  above->push_back(TitleText(y_title, {cell.x + 0.5 * st.pad + label_ext.ascent, y_centre},
                             FittedSize(y_title, st.label_px, y_room, text), true, text));
  if (!p.title.empty()) {
    // Centred on the plot, which sits right of the cell's centre: the room is twice the
    // nearer side, the y-axis title's column excluded.
    const double centre = plot.x + 0.5 * plot.width;
    const double room =
        2.0 * std::min(centre - cell.x - label_ext.Height() - st.pad, cell.Right() - centre);
    above->push_back(TitleText(p.title,
                               {centre, plot.y - m.marker_strip - 0.8 * st.pad - label_ext.descent},
                               FittedSize(p.title, st.label_px, room, text), false, text));
  }
}

// "no data" centred in the plot on a white patch; returns the text's box, which the legend
// placement must not cover.
Rect EmitNoDataNote(const Rect& plot, const Style& st, const TextEngine& text,
                    std::vector<Primitive>* above) {
  const std::string msg = "no data";
  const TextExtent ne = text.Measure(msg, st.label_px);
  const Point c{plot.x + 0.5 * plot.width, plot.y + 0.5 * plot.height};
  // The baseline sits half a digit height below the centre.
  const Rect no_data_box{c.x - 0.5 * ne.width, c.y - 0.5 * ne.ascent, ne.width, ne.Height()};
  const double margin = 0.4 * st.label_px;
  above->push_back(FillRect{Rect{no_data_box.x - margin, no_data_box.y - margin,
                                 no_data_box.width + 2 * margin, no_data_box.height + 2 * margin},
                            palette::kWhite});
  above->push_back(Text{msg,
                        {c.x, c.y + 0.5 * ne.ascent},
                        st.label_px,
                        palette::kMutedText,
                        TextAlign::kCenter,
                        false,
                        ne.width});
  return no_data_box;
}

// The legend's rectangle at `loc`: inside the plot at an inset, or right of the frame.
Rect LegendCandidate(LegendLocation loc, const Rect& plot, const LegendBox& box, const Style& st) {
  const double inset = 0.6 * st.legend_px;
  const double left = plot.x + inset, right = plot.Right() - inset - box.width;
  const double center = plot.x + 0.5 * (plot.width - box.width);
  const double top = plot.y + inset, bottom = plot.Bottom() - inset - box.height;
  switch (loc) {
    case LegendLocation::kUpperLeft:
      return Rect{left, top, box.width, box.height};
    case LegendLocation::kLowerRight:
      return Rect{right, bottom, box.width, box.height};
    case LegendLocation::kLowerLeft:
      return Rect{left, bottom, box.width, box.height};
    case LegendLocation::kUpperCenter:
      return Rect{center, top, box.width, box.height};
    case LegendLocation::kLowerCenter:
      return Rect{center, bottom, box.width, box.height};
    case LegendLocation::kOutsideRight:
      return Rect{plot.Right() + st.pad, plot.y, box.width, box.height};
    default:
      return Rect{right, top, box.width, box.height};
  }
}

// What a legend at `r` would hide: series and marker length in px, plus the square root of
// the area it takes from the "no data" note.
double LegendOverlap(const Rect& r, const std::vector<Pieces>& series_pieces,
                     const Pieces& marker_lines, const Rect& no_data_box) {
  double covered = 0.0;
  for (const Pieces& pc : series_pieces) covered += LengthInside(pc, r);
  covered += LengthInside(marker_lines, r);
  covered += std::sqrt(no_data_box.IntersectionArea(r));
  return covered;
}

// Legend: each inside candidate is scored by the data length it would cover (markers and
// their labels count too); the least-covering wins, ties go to the earlier candidate.
void PlaceLegend(const Panel& p, bool outside_legend, const Pieces& marker_lines,
                 const Rect& no_data_box, const Style& st, const TextEngine& text, PanelWork* w) {
  PanelLayout& o = w->out;
  const Rect& plot = o.plot;
  const std::vector<LegendEntry> entries = LegendEntries(p, w->series_pieces, st);
  if (p.legend == LegendLocation::kNone || entries.empty()) return;
  const LegendBox box = MeasureLegend(entries, st, text);
  auto overlap = [&](const Rect& r) {
    return LegendOverlap(r, w->series_pieces, marker_lines, no_data_box);
  };
  LegendLocation chosen = p.legend;
  if (outside_legend) {
    chosen = LegendLocation::kOutsideRight;
  } else if (p.legend == LegendLocation::kAuto) {
    static constexpr std::array<LegendLocation, 6> kOrder = {
        LegendLocation::kUpperRight, LegendLocation::kUpperLeft,   LegendLocation::kLowerRight,
        LegendLocation::kLowerLeft,  LegendLocation::kUpperCenter, LegendLocation::kLowerCenter};
    double best = INFINITY;
    for (LegendLocation loc : kOrder) {
      const Rect r = LegendCandidate(loc, plot, box, st);
      if (r.x < plot.x || r.y < plot.y || r.Right() > plot.Right() || r.Bottom() > plot.Bottom())
        continue;  // does not fit inside
      const double cover = overlap(r);
      if (cover < best) {
        best = cover;
        chosen = loc;
      }
    }
    // Outside unless that would take more than half the plot's width (a small figure with
    // large text): then the inside place covering least data.
    const bool inside_fits = std::isfinite(best);
    const bool outside_too_wide = box.width + 2.0 * st.pad > 0.5 * plot.width;
    if (!(best <= 0.0) && !(inside_fits && outside_too_wide)) {
      chosen = LegendLocation::kOutsideRight;
      w->wants_outside_legend = true;
    }
  }
  if (chosen == LegendLocation::kOutsideRight) {
    w->desired_right = std::max(w->desired_right, st.pad + box.width + st.pad);
    w->wants_outside_legend = true;
  }
  o.legend_location = chosen;
  o.legend = LegendCandidate(chosen, plot, box, st);
  o.legend_overlap_px = chosen == LegendLocation::kOutsideRight ? 0.0 : overlap(o.legend);
  EmitLegend(entries, box, o.legend, st, text, &w->above);
}

PanelWork LayPanel(const Panel& p, const Extents& e, int panel_index, const Rect& cell,
                   const Margins& m, bool outside_legend, const Style& st, const TextEngine& text) {
  PanelWork w;
  PlaceAxes(p, e, cell, m, st, text, &w.out);

  const TextExtent tick_ext = text.Measure("0", st.tick_px);
  const TextExtent label_ext = text.Measure("0", st.label_px);
  DesireMargins(st, text, label_ext, &w);
  ClipSeries(p, &w);
  EmitBelowData(p, panel_index, w.out, st, &w.below);
  EmitSeries(p, panel_index, st, &w);
  const Pieces marker_lines = EmitMarkers(p, panel_index, w.out, st, text, &w);
  EmitFrameAndTicks(panel_index, w.out, st, text, tick_ext, &w.above);
  EmitTitles(p, w.out, cell, m, st, text, tick_ext, label_ext, &w.above);
  Rect no_data_box;
  if (w.out.no_data) no_data_box = EmitNoDataNote(w.out.plot, st, text, &w.above);
  PlaceLegend(p, outside_legend, marker_lines, no_data_box, st, text, &w);
  return w;
}

}  // namespace

void RenderOptions::Validate() const {
  if (width_px < 200 || width_px > 20000 || height_px < 150 || height_px > 20000) {
    throw Error(ExitCode::kConfig, "figure size " + std::to_string(width_px) + "×" +
                                       std::to_string(height_px) +
                                       " px is outside 200…20000 × 150…20000");
  }
  if (!(dpi >= 30.0 && dpi <= 1200.0)) {
    throw Error(ExitCode::kConfig, "figure dpi " + Num(dpi) + " is outside [30, 1200]");
  }
  for (double pt : {title_pt, label_pt, tick_pt, legend_pt}) {
    if (!(pt >= 2.0 && pt <= 72.0))
      throw Error(ExitCode::kConfig, "font size " + Num(pt) + " pt is outside [2, 72]");
  }
}

int Layout::SeriesStrokeCount() const {
  int n = 0;
  for (const Primitive& p : primitives) {
    if (const auto* s = std::get_if<Stroke>(&p); s != nullptr && s->series >= 0) ++n;
  }
  return n;
}

namespace {

// Equal cells below the figure title, filled row by row.
struct CellGrid {
  int cols;
  double pad, top, cell_w, cell_h;
  Rect Cell(int i) const {
    return Rect{0.5 * pad + (i % cols) * cell_w, top + (i / cols) * cell_h, cell_w, cell_h};
  }
};

struct RowMargins {
  std::vector<double> top, bottom, strip;
};

// Vertical margins depend on fonts only; a row with any panel title reserves its height.
RowMargins VerticalMargins(const Figure& figure, int rows, const Style& st,
                           const TextExtent& label_ext, const TextExtent& tick_ext) {
  const int n = static_cast<int>(figure.panels.size());
  const int cols = figure.cols;
  RowMargins rm{std::vector<double>(rows, st.pad), std::vector<double>(rows, 0.0),
                std::vector<double>(rows, 0.0)};
  std::vector<bool> row_titled(rows, false);
  for (int i = 0; i < n; ++i) {
    const Panel& p = figure.panels[i];
    if (!p.title.empty()) row_titled[i / cols] = true;
    for (const VerticalMarker& m : p.markers) {
      if (!m.label.empty()) rm.strip[i / cols] = tick_ext.Height() + 0.6 * st.pad;
    }
  }
  for (int r = 0; r < rows; ++r) {
    rm.top[r] = std::max(st.pad, rm.strip[r] + 0.5 * st.pad) +
                (row_titled[r] ? 0.8 * st.pad + label_ext.Height() : 0.0);
  }
  for (int r = 0; r < rows; ++r) {
    rm.bottom[r] =
        st.tick_len + 0.6 * st.pad + tick_ext.Height() + st.pad + label_ext.Height() + 0.8 * st.pad;
  }
  return rm;
}

// Horizontal margins depend on the tick labels and the legend, which depend on the plot
// width: iterate to a fixed point (two or three rounds), with columns aligned.
std::vector<PanelWork> LayPanelsToFixedPoint(const Figure& figure, const CellGrid& grid,
                                             const RowMargins& rm, const Style& st,
                                             const TextEngine& text) {
  const int n = static_cast<int>(figure.panels.size());
  const int cols = figure.cols;
  std::vector<double> col_left(cols, 0.0), col_right(cols, 0.0);
  std::vector<bool> outside(n, false);
  std::vector<PanelWork> work(n);
  // The data extents do not change from round to round: measured once (a streamed series
  // is read once for them, not once per round).
  std::vector<Extents> extents;
  for (const Panel& p : figure.panels) extents.push_back(MeasureExtents(p));
  for (int round = 0; round < 4; ++round) {
    bool changed = false;
    std::vector<double> want_left(cols, 0.0), want_right(cols, 0.0);
    for (int i = 0; i < n; ++i) {
      const int c = i % cols, r = i / cols;
      work[i] = LayPanel(figure.panels[i], extents[i], i, grid.Cell(i),
                         Margins{col_left[c], col_right[c], rm.top[r], rm.bottom[r], rm.strip[r]},
                         outside[i], st, text);
      want_left[c] = std::max(want_left[c], work[i].desired_left);
      want_right[c] = std::max(want_right[c], work[i].desired_right);
      if (work[i].wants_outside_legend && !outside[i]) {
        outside[i] = true;
        changed = true;
      }
    }
    for (int c = 0; c < cols; ++c) {
      if (want_left[c] > col_left[c] + 0.5 || want_right[c] > col_right[c] + 0.5) changed = true;
      col_left[c] = std::max(col_left[c], want_left[c]);
      col_right[c] = std::max(col_right[c], want_right[c]);
    }
    if (!changed) break;
  }
  return work;
}

// Drawing order: what lies below the data in every panel, then all data, then frames,
// labels and legends, so no panel's data covers a neighbour's labels; the figure title last.
void StackLayers(std::vector<PanelWork>* work, std::vector<Primitive>* figure_title,
                 Layout* layout) {
  const std::size_t n = work->size();
  for (std::size_t i = 0; i < n; ++i) {
    for (auto& p : (*work)[i].below) layout->primitives.push_back(std::move(p));
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (auto& p : (*work)[i].data) layout->primitives.push_back(std::move(p));
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (auto& p : (*work)[i].above) layout->primitives.push_back(std::move(p));
    layout->panels.push_back(std::move((*work)[i].out));
  }
  for (auto& p : *figure_title) layout->primitives.push_back(std::move(p));
}

}  // namespace

Layout ComputeLayout(const Figure& figure, const RenderOptions& options, const TextEngine& text) {
  options.Validate();
  ValidateFigure(figure);
  const Style st = MakeStyle(options);
  Layout layout;
  layout.width_px = options.width_px;
  layout.height_px = options.height_px;
  layout.px_per_pt = st.px_per_pt;
  layout.freetype = text.UsesFreeType();

  const int n = static_cast<int>(figure.panels.size());
  const int cols = figure.cols;
  const int rows = figure.rows > 0 ? figure.rows : (n + cols - 1) / cols;

  const TextExtent title_ext = text.Measure("0", st.title_px);
  const TextExtent label_ext = text.Measure("0", st.label_px);
  const TextExtent tick_ext = text.Measure("0", st.tick_px);
  double top = st.pad;
  std::vector<Primitive> figure_title;
  if (!figure.title.empty()) {
    figure_title.push_back(TitleText(
        figure.title, {0.5 * options.width_px, top + title_ext.ascent},
        FittedSize(figure.title, st.title_px, options.width_px - 2.0 * st.pad, text), false, text));
    top += title_ext.Height() + st.pad;
  }
  const double cell_w = (options.width_px - st.pad) / cols;
  const double cell_h = (options.height_px - top - 0.5 * st.pad) / rows;
  const CellGrid grid{cols, st.pad, top, cell_w, cell_h};

  const RowMargins rm = VerticalMargins(figure, rows, st, label_ext, tick_ext);
  std::vector<PanelWork> work = LayPanelsToFixedPoint(figure, grid, rm, st, text);
  StackLayers(&work, &figure_title, &layout);
  for (Primitive& p : layout.primitives) {
    if (auto* t = std::get_if<Text>(&p)) {
      const TextExtent e = text.Measure(t->utf8, t->size_px);
      t->ascent_px = e.ascent;
      t->descent_px = e.descent;
    }
  }
  if (options.refuse_overlapping_text) {
    const std::string problem = TextLayoutProblem(layout);
    if (!problem.empty()) {
      // --no-title is advice only while there is a title it would remove (the figure's, or
      // a single panel's, which is the figure's): never when it was already given.
      const bool titled =
          !figure.title.empty() || (figure.panels.size() == 1 && !figure.panels[0].title.empty());
      throw Error(ExitCode::kUsage,
                  std::string("the figure does not fit ") + std::to_string(options.width_px) + "×" +
                      std::to_string(options.height_px) + " px at " + Num(options.label_pt) +
                      " pt: " + problem +
                      (titled ? "; use a larger --size, a smaller --font-size or --no-title"
                              : "; use a larger --size or a smaller --font-size"));
    }
  }
  return layout;
}

}  // namespace fhc::plot
