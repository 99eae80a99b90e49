#include "fhc/plot/builders.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "fhc/core/number_format.h"
#include "fhc/core/status.h"
#include "fhc/core/units.h"

namespace fhc::plot {
namespace {

void CheckLength(std::size_t expected, std::size_t got, const std::string& what,
                 const std::string& against) {
  if (expected != got) {
    throw Error(ExitCode::kDataError, what + " has " + std::to_string(got) + " samples but " +
                                          against + " has " + std::to_string(expected));
  }
}

std::vector<double> Scaled(std::span<const double> v, double scale) {
  std::vector<double> out(v.size());
  std::transform(v.begin(), v.end(), out.begin(), [scale](double x) { return x * scale; });
  return out;
}

std::vector<double> Copy(std::span<const double> v) { return {v.begin(), v.end()}; }

Axis TimeAxis() { return Axis{"time t", "s", std::nullopt, std::nullopt}; }

Series TraceSeries(const TimeTrace& tr, const std::string& name) {
  CheckLength(tr.t_s.size(), tr.value.size(), name + " '" + tr.label + "' values",
              "its time vector");
  Series s;
  s.x = Copy(tr.t_s);
  s.y = Scaled(tr.value, MToMm(1.0));
  s.label = tr.label;
  return s;
}

std::string FormatMm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", MToMm(m));
  return buf;
}

}  // namespace

std::vector<VerticalMarker> LoadChangeMarkers(std::span<const double> load_change_s) {
  std::vector<VerticalMarker> markers;
  for (double t : load_change_s) {
    VerticalMarker m;
    m.x = t;
    m.label = kLoadChangeLabel;
    markers.push_back(m);
  }
  return markers;
}

void EngagementTracker::Add(double t, double engaged) {
  const bool on = std::isfinite(engaged) && engaged != 0.0 && std::isfinite(t);
  if (on && !open_) {
    begin_ = t;
    open_ = true;
  } else if (!on && open_ && std::isfinite(t)) {
    spans_.push_back(XSpan{begin_, t, label_, palette::kSpan});
    open_ = false;
  }
  if (std::isfinite(t)) last_t_ = t;
}

std::vector<XSpan> EngagementTracker::Finish() {
  // Open at the end: it ends at the last finite time (there is one: the span's begin).
  if (open_) spans_.push_back(XSpan{begin_, last_t_, label_, palette::kSpan});
  open_ = false;
  return std::move(spans_);
}

std::vector<XSpan> EngagementSpans(std::span<const double> t_s, std::span<const double> engaged,
                                   const std::string& label) {
  CheckLength(t_s.size(), engaged.size(), "engagement flags", "the time vector");
  EngagementTracker tracker(label);
  for (std::size_t i = 0; i < t_s.size(); ++i) tracker.Add(t_s[i], engaged[i]);
  return tracker.Finish();
}

Figure TrackingErrorFigure(const TimeTrace& error_m, const std::string& title,
                           const std::string& quantity, std::span<const double> load_change_s) {
  Panel p;
  p.title = title;
  p.x = TimeAxis();
  p.y = Axis{quantity, "mm", std::nullopt, std::nullopt};
  p.series.push_back(TraceSeries(error_m, "tracking error"));
  p.markers = LoadChangeMarkers(load_change_s);
  Figure f;
  f.panels.push_back(std::move(p));
  return f;
}

Figure OverlayFigure(const TimeTrace& first_m, const TimeTrace& second_m, const std::string& title,
                     const std::string& quantity, std::span<const double> load_change_s) {
  Figure f = TrackingErrorFigure(first_m, title, quantity, load_change_s);
  f.panels[0].series.push_back(TraceSeries(second_m, "tracking error"));
  return f;
}

void PeakFinder::Add(double t_s, double v_m) {
  if (std::isfinite(v_m) && std::isfinite(t_s) && (!found_ || std::abs(v_m) > std::abs(v_m_))) {
    found_ = true;
    t_s_ = t_s;
    v_m_ = v_m;
  }
}

std::optional<Series> PeakFinder::Marker(const std::string& name) const {
  if (!found_) return std::nullopt;
  Series s;
  s.x = {t_s_};
  s.y = {MToMm(v_m_)};
  char mm[32];
  std::snprintf(mm, sizeof mm, "%.3g", MToMm(std::abs(v_m_)));
  s.label = "max |" + name + "| = " + mm + " mm at " +
            FormatShortest(std::round(t_s_ * 1e3) / 1e3) + " s";
  s.color = palette::kBlack;
  s.point_markers = true;
  s.width_pt = 1.5;
  return s;
}

std::optional<Series> PeakMarker(std::span<const double> t_s, std::span<const double> v_m,
                                 const std::string& name) {
  PeakFinder finder;
  for (std::size_t i = 0; i < v_m.size() && i < t_s.size(); ++i) finder.Add(t_s[i], v_m[i]);
  return finder.Marker(name);
}

Figure ConnectionErrorFigure(std::span<const double> t_s, std::span<const double> e_a_x_m,
                             std::span<const double> e_a_y_m, double epsilon_m,
                             std::span<const double> load_change_s, const std::string& title) {
  if (!std::isfinite(epsilon_m) || epsilon_m < 0.0) {
    throw Error(ExitCode::kDataError,
                "tolerance ε = " + FormatMm(epsilon_m) + " mm must be finite and ≥ 0");
  }
  Figure f;
  f.title = title;
  const std::string eps = "\u00b1\u03b5 = \u00b1" + FormatMm(epsilon_m) + " mm";
  for (const auto& [axis, values] :
       {std::pair{std::string("x"), e_a_x_m}, std::pair{std::string("y"), e_a_y_m}}) {
    Panel p;
    p.x = TimeAxis();
    p.y = Axis{"connection error e_A," + axis, "mm", std::nullopt, std::nullopt};
    p.series.push_back(TraceSeries(TimeTrace{t_s, values, "e_A," + axis}, "connection error"));
    if (std::optional<Series> peak = PeakMarker(t_s, values, "e_A," + axis)) {
      p.series.push_back(std::move(*peak));
    }
    p.bands.push_back(HorizontalBand{-MToMm(epsilon_m), MToMm(epsilon_m), eps, palette::kBand});
    p.markers = LoadChangeMarkers(load_change_s);
    f.panels.push_back(std::move(p));
  }
  return f;
}

Figure CompensationFigure(std::span<const double> t_s, const std::vector<CompensationAxis>& axes,
                          std::span<const double> load_change_s, const std::string& title) {
  if (axes.empty())
    throw Error(ExitCode::kDataError, "compensation figure needs at least one axis");
  Figure f;
  f.title = title;
  for (const CompensationAxis& a : axes) {
    Panel p;
    p.x = TimeAxis();
    p.y = Axis{a.axis + " compensation R", "mm", std::nullopt, std::nullopt};
    p.series.push_back(TraceSeries(TimeTrace{t_s, a.r1_m, "R_1," + a.axis}, "compensation"));
    p.series.push_back(TraceSeries(TimeTrace{t_s, a.r2_m, "R_2," + a.axis}, "compensation"));
    p.spans = EngagementSpans(t_s, a.engaged, "coordinator engaged");
    p.markers = LoadChangeMarkers(load_change_s);
    f.panels.push_back(std::move(p));
  }
  return f;
}

Figure MembershipFigure(const std::vector<MembershipPanel>& panels, const std::string& title,
                        int cols) {
  if (panels.empty())
    throw Error(ExitCode::kDataError, "membership figure needs at least one panel");
  Figure f;
  f.title = title;
  f.cols = std::clamp(cols, 1, static_cast<int>(panels.size()));
  for (const MembershipPanel& mp : panels) {
    Panel p;
    p.title = mp.title;
    p.x = Axis{mp.variable, mp.unit, std::nullopt, std::nullopt};
    // μ ∈ [0, 1]: a little headroom keeps the flat tops of Z/N/P off the frame.
    p.y = Axis{"membership degree \u03bc", "", -0.02, 1.08};
    const std::vector<double> x = Scaled(mp.universe, mp.display_scale);
    for (const MembershipCurve& c : mp.curves) {
      CheckLength(mp.universe.size(), c.degree.size(),
                  "membership term '" + c.term + "' of '" + mp.title + "'", "its universe");
      Series s;
      s.x = x;
      s.y = c.degree;
      s.label = c.term;
      s.style = c.style;
      p.series.push_back(std::move(s));
    }
    CheckLength(mp.marks.size(), mp.mark_labels.size(), "mark labels of '" + mp.title + "'",
                "its marks");
    for (std::size_t i = 0; i < mp.marks.size(); ++i) {
      VerticalMarker m;
      m.x = mp.marks[i] * mp.display_scale;
      m.label = mp.mark_labels[i];
      m.color = palette::kMutedText;
      m.style = LineStyle::kDotted;
      p.markers.push_back(m);
    }
    p.legend = LegendLocation::kAuto;
    f.panels.push_back(std::move(p));
  }
  return f;
}

Figure SweepFigure(std::span<const double> epsilon_m, const std::vector<SweepMetric>& metrics,
                   const std::string& title) {
  if (metrics.empty()) throw Error(ExitCode::kDataError, "sweep figure needs at least one metric");
  Figure f;
  f.title = title;
  const std::vector<double> eps_mm = Scaled(epsilon_m, MToMm(1.0));
  for (const SweepMetric& m : metrics) {
    CheckLength(epsilon_m.size(), m.values.size(), "sweep metric '" + m.label + "'", "the ε list");
    auto it = std::find_if(f.panels.begin(), f.panels.end(), [&](const Panel& p) {
      return p.y.label == m.quantity && p.y.unit == m.unit;
    });
    if (it == f.panels.end()) {
      Panel p;
      p.x = Axis{"tolerance \u03b5", "mm", std::nullopt, std::nullopt};
      p.y = Axis{m.quantity, m.unit, std::nullopt, std::nullopt};
      f.panels.push_back(std::move(p));
      it = f.panels.end() - 1;
    }
    Series s;
    s.x = eps_mm;
    s.y = Scaled(m.values, m.display_scale);
    s.label = m.label;
    s.point_markers = true;
    it->series.push_back(std::move(s));
    if (!m.spread.empty()) {
      CheckLength(epsilon_m.size(), m.spread.size(), "spread of sweep metric '" + m.label + "'",
                  "the ε list");
      constexpr double kGap = std::numeric_limits<double>::quiet_NaN();
      Series bars;
      for (std::size_t i = 0; i < eps_mm.size(); ++i) {
        const double mid = m.values[i] * m.display_scale;
        const double half = m.spread[i] * m.display_scale;
        bars.x.insert(bars.x.end(), {eps_mm[i], eps_mm[i], kGap});
        bars.y.insert(bars.y.end(), {mid - half, mid + half, kGap});
      }
      bars.width_pt = 1.0;
      it->series.push_back(std::move(bars));
    }
  }
  f.cols = f.panels.size() > 2 ? 2 : 1;
  return f;
}

Figure MeasuredVsSimulatedFigure(std::span<const double> t_s,
                                 const std::vector<JointComparison>& joints,
                                 const std::string& title, int cols) {
  if (joints.empty())
    throw Error(ExitCode::kDataError, "measured-vs-simulated figure needs at least one joint");
  Figure f;
  f.title = title;
  f.cols = std::clamp(cols, 1, static_cast<int>(joints.size()));
  for (const JointComparison& j : joints) {
    CheckLength(t_s.size(), j.measured_rad.size(), "measured angles of " + j.joint,
                "the time vector");
    CheckLength(t_s.size(), j.simulated_rad.size(), "simulated angles of " + j.joint,
                "the time vector");
    Panel p;
    p.title = j.joint;
    p.x = TimeAxis();
    p.y = Axis{"joint angle q", "\u00b0", std::nullopt, std::nullopt};
    Series measured;
    measured.x = Copy(t_s);
    measured.y = Scaled(j.measured_rad, RadToDeg(1.0));
    measured.label = "measured";
    Series simulated = measured;
    simulated.y = Scaled(j.simulated_rad, RadToDeg(1.0));
    simulated.label = "simulated";
    simulated.style = LineStyle::kDashed;
    p.series.push_back(std::move(measured));
    p.series.push_back(std::move(simulated));
    f.panels.push_back(std::move(p));
  }
  return f;
}

}  // namespace fhc::plot
