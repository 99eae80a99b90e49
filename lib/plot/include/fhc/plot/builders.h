// Figure builders for the plots fhc needs, from plain vectors in SI units.
//
// Each builder converts to the display units the paper uses (mm for positions and errors,
// degrees for joint angles), labels every axis with its unit, marks the load-change
// instants on every time plot and validates its input loudly (fhc::Error kDataError naming
// the input and both lengths). Panels use the default palette and automatic legends.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fhc/plot/figure.h"

namespace fhc::plot {

/// One time trace: samples value[i] (SI) at t_s[i] (s).
struct TimeTrace {
  std::span<const double> t_s;
  std::span<const double> value;
  std::string label;  ///< legend text, e.g. "without coordination"
};

/// Label of the load-change marker.
inline constexpr const char* kLoadChangeLabel = "load change";

/// Vertical markers at each load-change time (s).
std::vector<VerticalMarker> LoadChangeMarkers(std::span<const double> load_change_s);

/// Shaded spans where engaged[i] is non-zero (NaN counts as disengaged): a span starts at
/// the first engaged sample and ends at the next disengaged sample (zero-order hold), or
/// at the last sample.
std::vector<XSpan> EngagementSpans(std::span<const double> t_s, std::span<const double> engaged,
                                   const std::string& label);

/// EngagementSpans a sample at a time: Add (t[i], engaged[i]) in order, then Finish.
class EngagementTracker {
 public:
  explicit EngagementTracker(std::string label) : label_(std::move(label)) {}
  void Add(double t_s, double engaged);
  std::vector<XSpan> Finish();

 private:
  std::string label_;
  std::vector<XSpan> spans_;
  bool open_ = false;
  double begin_ = 0.0;
  double last_t_ = 0.0;
};

/// The sample of largest |v| (the first of equal ones; finite v and t only), a sample at a
/// time, and the e_A figures' point marker at it: "max |name| = … mm at … s".
class PeakFinder {
 public:
  void Add(double t_s, double v_m);
  /// nullopt without a finite sample.
  std::optional<Series> Marker(const std::string& name) const;

 private:
  bool found_ = false;
  double t_s_ = 0.0;
  double v_m_ = 0.0;
};

/// PeakFinder over whole vectors.
std::optional<Series> PeakMarker(std::span<const double> t_s, std::span<const double> v_m,
                                 const std::string& name);

/// Figs. 8–15: one tracking error (m) in mm against time (s). `quantity` names the error,
/// e.g. "X tracking error e_1,x".
Figure TrackingErrorFigure(const TimeTrace& error_m, const std::string& title,
                           const std::string& quantity, std::span<const double> load_change_s);

/// Two runs of the same error on one axes (e.g. without vs with coordination).
Figure OverlayFigure(const TimeTrace& first_m, const TimeTrace& second_m, const std::string& title,
                     const std::string& quantity, std::span<const double> load_change_s);

/// e_A along x and y (m, eq. 6) in mm, stacked, each with the ±ε band (ε in m).
Figure ConnectionErrorFigure(std::span<const double> t_s, std::span<const double> e_a_x_m,
                             std::span<const double> e_a_y_m, double epsilon_m,
                             std::span<const double> load_change_s, const std::string& title);

/// The coordinator's output along one Cartesian axis.
struct CompensationAxis {
  std::string axis;                 ///< "x" or "y"
  std::span<const double> r1_m;     ///< R_1 (m)
  std::span<const double> r2_m;     ///< R_2 (m)
  std::span<const double> engaged;  ///< hysteresis switch state, 0/1
};

/// R_1 and R_2 in mm with the engaged intervals shaded, one panel per axis.
Figure CompensationFigure(std::span<const double> t_s, const std::vector<CompensationAxis>& axes,
                          std::span<const double> load_change_s, const std::string& title);

struct MembershipCurve {
  std::string term;            ///< "N", "Z", "P" (legend text)
  std::vector<double> degree;  ///< μ at each universe point, in [0, 1]; NaN: not drawn there
  LineStyle style = LineStyle::kSolid;
};

/// One membership-function panel (Figs. 5–6): several terms over one universe.
struct MembershipPanel {
  std::string title;             ///< e.g. "e_A, coordinator disengaged"
  std::string variable;          ///< x-axis quantity, e.g. "connection error e_A"
  std::string unit = "mm";       ///< display unit of the universe
  double display_scale = 1e3;    ///< display value = SI value × scale (m → mm)
  std::vector<double> universe;  ///< SI
  std::vector<MembershipCurve> curves;
  std::vector<double> marks;  ///< SI positions to mark (e.g. ±ε), labelled by mark_labels
  std::vector<std::string> mark_labels;
};

/// Membership functions, one panel per variable/state, in a grid of `cols` columns.
Figure MembershipFigure(const std::vector<MembershipPanel>& panels, const std::string& title,
                        int cols = 2);

/// One metric of an ε sweep.
struct SweepMetric {
  std::string label;           ///< legend text, e.g. "RMS e_1,x"
  std::string quantity;        ///< y-axis quantity of its panel, e.g. "tracking error"
  std::string unit;            ///< display unit ("mm", "%", "")
  double display_scale = 1.0;  ///< display value = value × scale
  std::vector<double> values;  ///< one per ε
  /// ± spread about each value (e.g. the SD over sessions of a mean), drawn as a vertical
  /// bar at each ε; empty = none, NaN at an ε = no bar there.
  std::vector<double> spread = {};
};

/// Metrics against ε (m, shown in mm); metrics with the same quantity and unit share a
/// panel. Points are marked: a sweep has few samples. A metric with a spread gets its bars
/// as an unlabelled series right after its own (NaN-separated vertical segments).
Figure SweepFigure(std::span<const double> epsilon_m, const std::vector<SweepMetric>& metrics,
                   const std::string& title);

/// One joint's validation data.
struct JointComparison {
  std::string joint;  ///< e.g. "robot 1, joint 1"
  std::span<const double> measured_rad;
  std::span<const double> simulated_rad;
};

/// Measured vs simulated joint angles (rad, shown in degrees), one panel per joint.
Figure MeasuredVsSimulatedFigure(std::span<const double> t_s,
                                 const std::vector<JointComparison>& joints,
                                 const std::string& title, int cols = 2);

}  // namespace fhc::plot
