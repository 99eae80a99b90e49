#include "fhc/plot/figure_sets.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <string_view>

#include "fhc/config/binder.h"
#include "fhc/coord/fuzzy_coordinator.h"
#include "fhc/core/status.h"
#include "fhc/core/units.h"
#include "fhc/plot/builders.h"
#include "fhc/plot/ticks.h"

namespace fhc::plot {

namespace {

using session::Session;
using session::TickRecord;

constexpr const char* kAxisName[2] = {"X", "Y"};
constexpr const char* kAxisLower[2] = {"x", "y"};
// One label typography across the figures: ASCII subscripts with an underscore (e_1, R_2,
// q_1, e_A; an axis after a comma: e_1,x), since e_A has no Unicode subscript capital.
constexpr const char* kSub[3] = {"_0", "_1", "_2"};

std::string Fmt(double v, const char* format = "%g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// The window of the zoomed figures around the first load change: the paper's transient
// ("large errors especially at the instant of sudden load change", §5) settles within about
// a second on the rig; 0.25 s before shows the steady tracking it starts from.
constexpr double kZoomBefore_s = 0.25;
constexpr double kZoomAfter_s = 1.25;

double Period(const Session& s) { return 1.0 / s.metadata.rate_hz; }

template <class F>
std::vector<double> Column(const Session& s, F f) {
  std::vector<double> out;
  out.reserve(s.records.size());
  for (const TickRecord& r : s.records) out.push_back(static_cast<double>(f(r)));
  return out;
}

std::vector<double> Times(const Session& s) {
  return Column(s, [](const TickRecord& r) { return r.t; });
}

// Eq. 1: e_i = x_i − x_i^d against the taught trajectory (not the shifted reference).
std::vector<double> TrackingError(const Session& s, int robot, int axis) {
  return Column(s, [robot, axis](const TickRecord& r) {
    const auto& rr = r.robot[static_cast<std::size_t>(robot)];
    return rr.x[static_cast<std::size_t>(axis)] - rr.xd[static_cast<std::size_t>(axis)];
  });
}

std::string RobotError(int robot) { return std::string("e") + kSub[robot + 1]; }

std::string Name(const Session& s) {
  const std::string n = s.dir.filename().string();
  return n.empty() ? s.dir.parent_path().filename().string() : n;
}

// One y range for panels that are to be compared: the finite data and bands of all of them
// with the layout's 4 % headroom, out to nice ticks, set as explicit limits on each.
void ShareY(const std::vector<Panel*>& panels) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Panel* p : panels) {
    const double x_lo = p->x.min.value_or(-std::numeric_limits<double>::infinity());
    const double x_hi = p->x.max.value_or(std::numeric_limits<double>::infinity());
    for (const Series& s : p->series) {
      for (std::size_t i = 0; i < s.y.size(); ++i) {
        if (!std::isfinite(s.y[i]) || !(s.x[i] >= x_lo && s.x[i] <= x_hi)) continue;
        lo = std::min(lo, s.y[i]);
        hi = std::max(hi, s.y[i]);
      }
    }
    for (const HorizontalBand& b : p->bands) {
      lo = std::min({lo, b.y_low, b.y_high});
      hi = std::max({hi, b.y_low, b.y_high});
    }
  }
  if (!(lo <= hi)) return;  // nothing finite: each panel says "no data"
  const double span = hi - lo;
  const TickSet t = ComputeTicks(lo - 0.04 * span, hi + 0.04 * span, 9, true);
  for (Panel* p : panels) {
    p->y.min = t.lo;
    p->y.max = t.hi;
  }
}

void AddSessionWarnings(const Session& s, const std::string& role, std::vector<std::string>& w) {
  const std::string who = role.empty() ? Name(s) : role + " " + Name(s);
  for (const std::string& m : s.warnings) w.push_back(who + ": " + m);
  if (s.metadata.status == session::SessionStatus::kSafetyStop)
    w.push_back(who + ": the run ended in a safety stop");
  if (s.metadata.status == session::SessionStatus::kInterrupted)
    w.push_back(who + ": the run was interrupted");
  if (s.records.empty()) w.push_back(who + ": has no samples; its figures show \"no data\"");
}

bool EverEngaged(const Session& s) {
  return std::any_of(s.records.begin(), s.records.end(), [](const TickRecord& r) {
    return r.coord.engaged[0] != 0 || r.coord.engaged[1] != 0;
  });
}

Figure ConnectionError(const Session& s, std::optional<double> epsilon_m,
                       std::span<const double> load, const std::string& title) {
  const std::vector<double> t = Times(s);
  const std::vector<double> ex = Column(s, [](const TickRecord& r) { return r.coord.e_a[0]; });
  const std::vector<double> ey = Column(s, [](const TickRecord& r) { return r.coord.e_a[1]; });
  Figure f = ConnectionErrorFigure(t, ex, ey, epsilon_m.value_or(0.0), load, title);
  if (!epsilon_m) {
    for (Panel& p : f.panels) p.bands.clear();
  }
  return f;
}

Figure Compensation(const Session& s, std::span<const double> load, const std::string& title) {
  const std::vector<double> t = Times(s);
  std::array<std::vector<double>, 2> r1, r2, engaged;
  std::vector<CompensationAxis> axes;
  for (int a = 0; a < 2; ++a) {
    r1[a] = Column(s, [a](const TickRecord& r) { return r.coord.r1[a]; });
    r2[a] = Column(s, [a](const TickRecord& r) { return r.coord.r2[a]; });
    engaged[a] = Column(s, [a](const TickRecord& r) { return r.coord.engaged[a]; });
  }
  for (int a = 0; a < 2; ++a) axes.push_back({kAxisLower[a], r1[a], r2[a], engaged[a]});
  return CompensationFigure(t, axes, load, title);
}

// Where two sessions of one "without vs with" comparison disagree about the experiment.
void CheckSameExperiment(const Session& without, const RunConfig& config0, const Session& with,
                         const RunConfig& config1, bool allow_mismatch,
                         std::vector<std::string>& warnings) {
  const std::vector<double>& load_without = config0.load_changes_s;
  const std::vector<double>& load_with = config1.load_changes_s;
  const double rate0 = without.metadata.rate_hz, rate1 = with.metadata.rate_hz;
  if (std::abs(rate0 - rate1) > 1e-9 * std::max(rate0, rate1)) {
    throw Error(ExitCode::kDataError, "the sessions ran at different control rates: --without " +
                                          Name(without) + " at " + Fmt(rate0) + " Hz, --with " +
                                          Name(with) + " at " + Fmt(rate1) + " Hz");
  }
  std::vector<std::string> mismatches;
  const YAML::Node& ex0 = config0.exercise;
  const YAML::Node& ex1 = config1.exercise;
  if (ex0.IsDefined() && !ex0.IsNull() && ex1.IsDefined() && !ex1.IsNull()) {
    const std::string diff = config::FirstDifference(ex0, ex1);
    if (!diff.empty()) mismatches.push_back("their configs differ at exercise." + diff);
  }
  // The taught trajectories must agree sample by sample: both runs read x^d from the same
  // exercise at the same rate. 1 µm is far above CSV round-trip error (exact) and far below
  // anything a figure in mm could show.
  constexpr double kTrajectoryTolerance = 1e-6;
  const std::size_t n = std::min(without.records.size(), with.records.size());
  for (std::size_t i = 0; i < n && mismatches.empty(); ++i) {
    for (int r = 0; r < 2; ++r) {
      for (int a = 0; a < 2; ++a) {
        const double d0 = without.records[i].robot[r].xd[a];
        const double d1 = with.records[i].robot[r].xd[a];
        if (std::abs(d0 - d1) > kTrajectoryTolerance) {
          mismatches.push_back("their taught trajectories differ: robot " + std::to_string(r + 1) +
                               " " + kAxisLower[a] + "_d is " + Fmt(MToMm(d0), "%.3f") + " mm vs " +
                               Fmt(MToMm(d1), "%.3f") +
                               " mm at t = " + Fmt(without.records[i].t, "%.3f") + " s");
          break;
        }
      }
      if (!mismatches.empty()) break;
    }
  }
  const double tol = 0.5 * Period(with);
  bool same_load = load_without.size() == load_with.size();
  for (std::size_t i = 0; same_load && i < load_without.size(); ++i)
    same_load = std::abs(load_without[i] - load_with[i]) <= tol;
  if (!same_load) {
    auto list = [](std::span<const double> v) {
      std::string s;
      for (double t : v) s += (s.empty() ? "" : ", ") + Fmt(t) + " s";
      return s.empty() ? std::string("none") : s;
    };
    mismatches.push_back("their load changes differ (" + list(load_without) + " vs " +
                         list(load_with) + ")");
  }
  for (const std::string& m : mismatches) {
    const std::string msg = "--without " + Name(without) + " and --with " + Name(with) +
                            " are not the same experiment: " + m;
    if (!allow_mismatch) {
      throw Error(ExitCode::kDataError, msg + " (--allow-mismatch plots them anyway)");
    }
    warnings.push_back(msg);
  }
  if (!without.records.empty() && !with.records.empty()) {
    const double d0 = without.records.back().t, d1 = with.records.back().t;
    if (std::abs(d0 - d1) > 1.5 * Period(with)) {
      warnings.push_back("the sessions have different durations (" + Fmt(d0, "%.3f") + " s vs " +
                         Fmt(d1, "%.3f") + " s); each run is drawn over its own samples");
    }
  }
  if (load_without.empty() && load_with.empty()) {
    warnings.push_back(
        "neither session has a load change (no load_change event, no load_events "
        "in the config): the figures carry no load-change marker");
  }
}

}  // namespace

namespace {

// The ε of the ±ε band: --epsilon, else the one the --with session ran with.
std::optional<double> PaperEpsilon(const Session& with, const RunConfig& with_config,
                                   const PaperOptions& options,
                                   std::vector<std::string>& warnings) {
  std::optional<double> eps = options.epsilon_m;
  const std::optional<double> config_eps = with_config.epsilon_m;
  if (!eps) eps = config_eps;
  if (!eps) {
    throw Error(ExitCode::kDataError, "--with " + Name(with) +
                                          ": its config names no coordinator epsilon; pass "
                                          "--epsilon MM for the ±ε band");
  }
  if (options.epsilon_m && config_eps && std::abs(*config_eps - *options.epsilon_m) > 1e-12) {
    warnings.push_back("--epsilon " + Fmt(MToMm(*options.epsilon_m)) + " mm differs from ε = " +
                       Fmt(MToMm(*config_eps)) + " mm the --with session ran with");
  }
  return eps;
}

// Whether --without looks coordinated or --with does not.
void CheckCoordination(const Session& without, const RunConfig& config0, const Session& with,
                       const RunConfig& config1, std::vector<std::string>& warnings) {
  const std::string& type0 = config0.coordinator;
  const std::string& type1 = config1.coordinator;
  if ((!type0.empty() && type0 != "none") || EverEngaged(without)) {
    warnings.push_back("--without " + Name(without) + " looks coordinated (coordinator '" +
                       (type0.empty() ? std::string("?") : type0) +
                       (EverEngaged(without) ? "', engaged at times)" : "')"));
  }
  if (type1 == "none" || !EverEngaged(with)) {
    warnings.push_back("--with " + Name(with) + ": the coordinator " +
                       (type1 == "none" ? "is 'none'" : "never engaged") +
                       "; its figures show an uncoordinated run");
  }
}

// "fuzzy, ε = 3 mm": the coordinator and ε a run was configured with, for titles; with the
// band `band_m` drawn at another ε (an --epsilon override), that too.
std::string RunLabel(const RunConfig& config, std::optional<double> band_m) {
  std::string label = config.coordinator.empty() ? "coordinator unknown" : config.coordinator;
  if (config.epsilon_m) label += ", ε = " + Fmt(MToMm(*config.epsilon_m), "%.4g") + " mm";
  if (band_m && (!config.epsilon_m || *band_m != *config.epsilon_m)) {
    label += "; band ±" + Fmt(MToMm(*band_m), "%.4g") + " mm";
  }
  return label;
}

// Figs. 8–15 for one robot and axis: without, with and their overlay; the overlay's window
// around the first load change joins zoom_panels. `with_run` names the coordinated run's
// coordinator and ε for its titles.
void AddTrackingFigures(const Session& without, const Session& with, const std::vector<double>& t0,
                        const std::vector<double>& t1, const std::vector<double>& load0,
                        const std::vector<double>& load1, int robot, int axis,
                        const std::string& with_run, FigureSet& set,
                        std::vector<Panel>& zoom_panels) {
  const int fig = 8 + 4 * robot + 2 * axis;
  const std::vector<double> e0 = TrackingError(without, robot, axis);
  const std::vector<double> e1 = TrackingError(with, robot, axis);
  const std::string what =
      "Robot " + std::to_string(robot + 1) + " " + kAxisName[axis] + "-coordinate trajectory error";
  const std::string quantity =
      std::string(kAxisName[axis]) + " tracking error " + RobotError(robot);
  Figure f0 = TrackingErrorFigure(
      TimeTrace{t0, e0, "without coordination"},
      "Fig. " + std::to_string(fig) + ". " + what + " without coordination", quantity, load0);
  Figure f1 = TrackingErrorFigure(
      TimeTrace{t1, e1, "with coordination"},
      "Fig. " + std::to_string(fig + 1) + ". " + what + " with coordination (" + with_run + ")",
      quantity, load1);
  // One trace per panel needs no legend; the title says which run it is.
  f0.panels[0].legend = LegendLocation::kNone;
  f1.panels[0].legend = LegendLocation::kNone;
  ShareY({&f0.panels[0], &f1.panels[0]});
  Figure overlay = OverlayFigure(TimeTrace{t0, e0, "without coordination"},
                                 TimeTrace{t1, e1, "with coordination"},
                                 what + " without and with coordination (" + with_run + "; Figs. " +
                                     std::to_string(fig) + "–" + std::to_string(fig + 1) + ")",
                                 quantity, load1);
  overlay.panels[0].y.min = f0.panels[0].y.min;
  overlay.panels[0].y.max = f0.panels[0].y.max;
  // Before the load change both runs coincide (the coordinator is disengaged): the run
  // without coordination is drawn wider underneath, so it shows as a rim around the
  // coordinated trace instead of disappearing under it.
  overlay.panels[0].series[0].width_pt = 2.0;
  overlay.panels[0].series[1].width_pt = 0.9;
  if (!load1.empty()) {
    Panel zoom = overlay.panels[0];
    zoom.title = std::string("Robot ") + std::to_string(robot + 1) + " " + kAxisName[axis];
    zoom.x.min = load1.front() - kZoomBefore_s;
    zoom.x.max = load1.front() + kZoomAfter_s;
    zoom.y.min.reset();  // the window's own range
    zoom.y.max.reset();
    zoom_panels.push_back(std::move(zoom));
  }
  const std::string stem = "robot" + std::to_string(robot + 1) + "_" + kAxisLower[axis];
  char num[8];
  std::snprintf(num, sizeof num, "%02d", fig);
  set.figures.push_back({"fig" + std::string(num) + "_" + stem + "_without", std::move(f0)});
  std::snprintf(num, sizeof num, "%02d", fig + 1);
  set.figures.push_back({"fig" + std::string(num) + "_" + stem + "_with", std::move(f1)});
  set.figures.push_back({"overlay_" + stem, std::move(overlay)});
}

// The connection-vector error of both runs on shared axes, and the --with run's compensation
// (zoomed onto the first load change too, when there is one).
void AddCoordinationFigures(const Session& without, const Session& with, std::optional<double> eps,
                            const std::vector<double>& load0, const std::vector<double>& load1,
                            const std::string& with_run, FigureSet& set) {
  Figure ea0 = ConnectionError(without, eps, load0,
                               "Connection-vector error e_A without coordination (eq. 6)");
  Figure ea1 = ConnectionError(
      with, eps, load1, "Connection-vector error e_A with coordination (" + with_run + "; eq. 6)");
  for (std::size_t p = 0; p < ea0.panels.size(); ++p) ShareY({&ea0.panels[p], &ea1.panels[p]});
  set.figures.push_back({"connection_error_without", std::move(ea0)});
  set.figures.push_back({"connection_error_with", std::move(ea1)});
  set.figures.push_back(
      {"compensation_with", Compensation(with, load1,
                                         "Coordinator compensation R_1, R_2 with coordination (" +
                                             with_run + "; shaded: switch engaged)")});
  if (!load1.empty()) {
    // The switch engages for tens of milliseconds after the load change: invisible on 20 s.
    Figure zoom = Compensation(with, load1,
                               "Compensation R_1, R_2 around the load change (shaded: switch "
                               "engaged)");
    for (Panel& p : zoom.panels) {
      p.x.min = load1.front() - kZoomBefore_s;
      p.x.max = load1.front() + kZoomAfter_s;
    }
    set.figures.push_back({"compensation_with_zoom", std::move(zoom)});
  }
}

}  // namespace

FigureSet PaperFigures(const Session& without, const RunConfig& without_config, const Session& with,
                       const RunConfig& with_config, const PaperOptions& options) {
  FigureSet set;
  AddSessionWarnings(without, "--without", set.warnings);
  AddSessionWarnings(with, "--with", set.warnings);
  const std::vector<double>& load0 = without_config.load_changes_s;
  const std::vector<double>& load1 = with_config.load_changes_s;
  CheckSameExperiment(without, without_config, with, with_config, options.allow_mismatch,
                      set.warnings);

  const std::optional<double> eps = PaperEpsilon(with, with_config, options, set.warnings);
  CheckCoordination(without, without_config, with, with_config, set.warnings);
  // The marker goes where the exercise changes the load; with matching sessions load0 ==
  // load1, and under --allow-mismatch each run keeps its own.
  const std::vector<double> t0 = Times(without), t1 = Times(with);
  const std::string with_run = RunLabel(with_config, eps);
  std::vector<Panel> zoom_panels;

  for (int robot = 0; robot < 2; ++robot) {
    for (int axis = 0; axis < 2; ++axis) {
      AddTrackingFigures(without, with, t0, t1, load0, load1, robot, axis, with_run, set,
                         zoom_panels);
    }
  }
  // Sort so fig08..fig15 come first in the listing, overlays after.
  std::stable_partition(set.figures.begin(), set.figures.end(),
                        [](const NamedFigure& f) { return f.stem.rfind("fig", 0) == 0; });

  if (!zoom_panels.empty()) {
    Figure zoom;
    zoom.title = "Tracking errors around the load change at " + Fmt(load1.front()) +
                 " s, without and with coordination";
    zoom.cols = 2;
    zoom.panels = std::move(zoom_panels);
    set.figures.push_back({"load_change_zoom", std::move(zoom)});
  }
  AddCoordinationFigures(without, with, eps, load0, load1, with_run, set);
  return set;
}

namespace {

// The four tracking errors of one session, one panel each.
Figure SessionTrackingErrors(const Session& s, const std::vector<double>& t,
                             const std::vector<double>& load, const std::string& name) {
  Figure tracking;
  tracking.title = "Tracking errors e_i = x_i − x_i^d (eq. 1), session " + name;
  tracking.cols = 2;
  for (int robot = 0; robot < 2; ++robot) {
    for (int axis = 0; axis < 2; ++axis) {
      const std::vector<double> e = TrackingError(s, robot, axis);
      Figure one = TrackingErrorFigure(
          TimeTrace{t, e, ""}, "Robot " + std::to_string(robot + 1) + " " + kAxisName[axis],
          std::string(kAxisName[axis]) + " error " + RobotError(robot), load);
      one.panels[0].legend = LegendLocation::kNone;
      tracking.panels.push_back(std::move(one.panels[0]));
    }
  }
  return tracking;
}

// One joint's angle q against its reference q_ref.
Panel JointAnglePanel(const Session& s, const std::vector<double>& t,
                      const std::vector<double>& load, int robot, int j, const std::string& title) {
  Panel p;
  p.title = title;
  p.x = Axis{"time t", "s", std::nullopt, std::nullopt};
  p.y = Axis{std::string("joint angle q") + kSub[j + 1], "\u00b0", std::nullopt, std::nullopt};
  Series q;
  q.x = t;
  q.y = Column(s, [robot, j](const TickRecord& r) { return RadToDeg(r.robot[robot].q[j]); });
  q.label = "measured q";
  Series qref;
  qref.x = t;
  qref.y = Column(s, [robot, j](const TickRecord& r) { return RadToDeg(r.robot[robot].qref[j]); });
  qref.label = "reference q_ref";
  qref.style = LineStyle::kDashed;
  p.series = {std::move(q), std::move(qref)};
  // Every panel has the same two series and the title names them by line style; a
  // legend per panel would be pushed outside and squeeze the grid.
  p.legend = LegendLocation::kNone;
  p.markers = LoadChangeMarkers(load);
  return p;
}

// One joint's drive voltage command u.
Panel VoltagePanel(const Session& s, const std::vector<double>& t, const std::vector<double>& load,
                   int robot, int j, const std::string& title) {
  Panel v;
  v.title = title;
  v.x = Axis{"time t", "s", std::nullopt, std::nullopt};
  v.y = Axis{std::string("voltage u") + kSub[j + 1], "V", std::nullopt, std::nullopt};
  Series u;
  u.x = t;
  u.y = Column(s, [robot, j](const TickRecord& r) { return r.robot[robot].u[j]; });
  v.series = {std::move(u)};
  v.legend = LegendLocation::kNone;
  v.markers = LoadChangeMarkers(load);
  return v;
}

}  // namespace

FigureSet SessionFigures(const Session& s, const RunConfig& config,
                         std::optional<double> epsilon_m) {
  FigureSet set;
  AddSessionWarnings(s, "", set.warnings);
  const std::vector<double>& load = config.load_changes_s;
  if (!epsilon_m) epsilon_m = config.epsilon_m;
  if (!epsilon_m) {
    set.warnings.push_back(Name(s) +
                           ": no coordinator epsilon in its config and no --epsilon: e_A is "
                           "drawn without the ±ε band");
  }
  // Every title names the run: session, coordinator and ε.
  const std::string name = Name(s) + " (" + RunLabel(config, epsilon_m) + ")";
  const std::vector<double> t = Times(s);

  set.figures.push_back({"tracking_errors", SessionTrackingErrors(s, t, load, name)});
  set.figures.push_back({"connection_error",
                         ConnectionError(s, epsilon_m, load,
                                         "Connection-vector error e_A (eq. 6), session " + name)});
  set.figures.push_back(
      {"compensation",
       Compensation(s, load, "Compensation R_1, R_2 (shaded: switch engaged), session " + name)});

  Figure joints;
  joints.title = "Joint angles q (solid) and references q_ref (dashed), session " + name;
  joints.cols = 2;
  Figure volts;
  volts.title = "Drive voltage commands u, session " + name;
  volts.cols = 2;
  for (int robot = 0; robot < 2; ++robot) {
    for (int j = 0; j < 2; ++j) {
      const std::string title =
          "Robot " + std::to_string(robot + 1) + ", joint " + std::to_string(j + 1);
      joints.panels.push_back(JointAnglePanel(s, t, load, robot, j, title));
      volts.panels.push_back(VoltagePanel(s, t, load, robot, j, title));
    }
  }
  set.figures.push_back({"joint_angles", std::move(joints)});
  set.figures.push_back({"voltages", std::move(volts)});
  return set;
}

// ---------------------------------------------------------------------------------------
// Membership functions.

namespace {

using Variable = coord::CoordinatorEngine<double>::Variable;

bool SameSets(const Variable& a, const Variable& b) {
  if (a.num_terms != b.num_terms) return false;
  for (int t = 0; t < a.num_terms; ++t) {
    if (a.terms[t].kind != b.terms[t].kind) return false;
    for (int k = 0; k < 4; ++k) {
      if (a.terms[t].p[k] != b.terms[t].p[k]) return false;
    }
  }
  return true;
}

// The variable's range sampled densely, plus every finite vertex of its terms so corners
// (a triangle's peak, a trapezoid's shoulder) are drawn exactly, not cut by sampling.
std::vector<double> Universe(const Variable& v) {
  constexpr int kSamples = 1201;
  std::vector<double> x;
  for (int i = 0; i < kSamples; ++i)
    x.push_back(v.minimum + (v.maximum - v.minimum) * i / (kSamples - 1));
  for (int t = 0; t < v.num_terms; ++t) {
    for (double p : v.terms[t].p) {
      if (std::isfinite(p) && p >= v.minimum && p <= v.maximum) x.push_back(p);
    }
  }
  std::sort(x.begin(), x.end());
  x.erase(std::unique(x.begin(), x.end()), x.end());
  return x;
}

// An engine variable's name as the figures write it: one ASCII subscript convention
// (e1 → e_1, R2 → R_2, eA → e_A).
std::string DisplayName(const std::string& name) {
  return name.size() >= 2 ? name.substr(0, 1) + "_" + name.substr(1) : name;
}

MembershipPanel PanelOf(const Variable& v, const std::vector<std::string>& terms,
                        const std::string& title, const std::string& variable,
                        const std::vector<double>& marks, const std::vector<std::string>& labels) {
  MembershipPanel p;
  p.title = title;
  p.variable = variable;
  p.universe = Universe(v);
  for (int t = 0; t < v.num_terms; ++t) {
    MembershipCurve c;
    c.term = terms[static_cast<std::size_t>(t)];
    for (double x : p.universe) c.degree.push_back(v.terms[t](x));
    p.curves.push_back(std::move(c));
  }
  p.marks = marks;
  p.mark_labels = labels;
  return p;
}

}  // namespace

FigureSet MembershipFigures(const coord::CoordinatorParams<double>& params,
                            const std::string& source) {
  const coord::FuzzyCoordinator<double> fc(params);  // validates (kConfig)
  FigureSet set;
  const double eps = params.epsilon, h = params.release_ratio, delta = params.zero_band;
  const std::string eps_text = "ε = " + Fmt(MToMm(eps)) + " mm";
  std::vector<MembershipPanel> inputs, outputs;
  for (bool engaged : {false, true}) {
    const auto& engine = fc.engine(engaged);
    const fuzzy::EngineLabels& labels = engine.labels();
    const std::string state = engaged ? "engaged" : "disengaged";
    // Fig. 5: e_A's Z is flat over the current band (ε disengaged, h·ε engaged).
    const double band = engaged ? h * eps : eps;
    const std::string band_name = engaged ? "hε" : "ε";
    for (int i = 0; i < engine.num_inputs(); ++i) {
      const std::string& name = labels.inputs[static_cast<std::size_t>(i)];
      if (name == "e2" && i > 0 && SameSets(engine.input(i), engine.input(i - 1))) continue;
      if (name == "eA") {
        inputs.push_back(PanelOf(
            engine.input(i), labels.input_terms[i],
            "e_A, switch " + state + " (band " + band_name + " = " + Fmt(MToMm(band)) + " mm)",
            "connection error e_A", {-band, band}, {"\u2212" + band_name, band_name}));
      } else {
        const bool shared = name == "e1" && i + 1 < engine.num_inputs() &&
                            SameSets(engine.input(i), engine.input(i + 1));
        const std::string var = shared ? "e_i" : DisplayName(name);
        inputs.push_back(
            PanelOf(engine.input(i), labels.input_terms[i],
                    var + ", switch " + state + " (zero band δ = " + Fmt(MToMm(delta)) + " mm)",
                    "tracking error " + var, {-delta, delta}, {"\u2212δ", "δ"}));
      }
    }
    // Fig. 6: the output sets are the same in both states; what differs is when they act —
    // the rule "e_A is Z → R is Z" holds over the state's band. Each state's panel draws
    // its R sets (solid, over R's range) and its engine's e_A Z set (dashed) on one mm axis.
    const Variable* e_a = nullptr;
    const std::vector<std::string>* ea_terms = nullptr;
    for (int i = 0; i < engine.num_inputs(); ++i) {
      if (labels.inputs[static_cast<std::size_t>(i)] != "eA") continue;
      e_a = &engine.input(i);
      ea_terms = &labels.input_terms[static_cast<std::size_t>(i)];
    }
    for (int o = 0; o < engine.num_outputs(); ++o) {
      const std::string& name = labels.outputs[static_cast<std::size_t>(o)];
      if (name == "R2" && o > 0 && SameSets(engine.output(o), engine.output(o - 1))) continue;
      const bool shared = name == "R1" && o + 1 < engine.num_outputs() &&
                          SameSets(engine.output(o), engine.output(o + 1));
      const std::string var = shared ? "R_i" : DisplayName(name);
      const Variable& r = engine.output(o);
      MembershipPanel panel = PanelOf(
          r, labels.output_terms[o],
          var + ", switch " + state + " (e_A Z: " + band_name + " = " + Fmt(MToMm(band)) + " mm)",
          "compensation " + var + ", connection error e_A", {}, {});
      if (e_a != nullptr) {
        const std::vector<double> own = panel.universe;
        std::vector<double> x = own;
        const std::vector<double> ea = Universe(*e_a);
        x.insert(x.end(), ea.begin(), ea.end());
        std::sort(x.begin(), x.end());
        x.erase(std::unique(x.begin(), x.end()), x.end());
        panel.universe = x;
        for (std::size_t t = 0; t < panel.curves.size(); ++t) {
          std::vector<double>& d = panel.curves[t].degree;
          d.clear();
          for (double v : x) {
            d.push_back(v < r.minimum || v > r.maximum ? std::nan("") : r.terms[t](v));
          }
        }
        for (int t = 0; t < e_a->num_terms; ++t) {
          if ((*ea_terms)[static_cast<std::size_t>(t)] != "Z") continue;
          MembershipCurve c;
          c.term = "e_A Z (" + state + ")";
          c.style = LineStyle::kDashed;
          for (double v : x) c.degree.push_back(e_a->terms[t](v));
          panel.curves.push_back(std::move(c));
        }
        panel.marks.push_back(-band);
        panel.marks.push_back(band);
        // One label (at +band): ±hε can be too close to label both at a small size.
        panel.mark_labels.push_back("");
        panel.mark_labels.push_back("\u00b1" + band_name);
      }
      outputs.push_back(std::move(panel));
    }
  }
  set.figures.push_back(
      {"fig05_input_membership",
       MembershipFigure(inputs, "Fig. 5. Input membership functions (" + eps_text +
                                    ", h = " + Fmt(h) + "; " + source + ")")});
  set.figures.push_back(
      {"fig06_output_membership",
       MembershipFigure(outputs,
                        "Fig. 6. Output membership functions (R_max = " + Fmt(MToMm(params.r_max)) +
                            " mm; dashed: the state's e_A Z; " + source + ")")});
  return set;
}

// Sweeps: sweep_figures.cpp.

// ---------------------------------------------------------------------------------------

FigureSet FitFigures(const Session& measured, const Session& simulated) {
  FigureSet set;
  AddSessionWarnings(measured, "measured", set.warnings);
  AddSessionWarnings(simulated, "simulated", set.warnings);
  const double rate0 = measured.metadata.rate_hz, rate1 = simulated.metadata.rate_hz;
  if (std::abs(rate0 - rate1) > 1e-9 * std::max(rate0, rate1)) {
    throw Error(ExitCode::kDataError, "measured " + Name(measured) + " (" + Fmt(rate0) +
                                          " Hz) and simulated " + Name(simulated) + " (" +
                                          Fmt(rate1) + " Hz) have different rates");
  }
  // Samples are matched by tick index: both sessions start at tick 0 of the same input.
  std::size_t n = std::min(measured.records.size(), simulated.records.size());
  if (measured.records.size() != simulated.records.size()) {
    set.warnings.push_back("measured has " + std::to_string(measured.records.size()) +
                           " samples, simulated " + std::to_string(simulated.records.size()) +
                           ": comparing the first " + std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (measured.records[i].tick != simulated.records[i].tick) {
      throw Error(ExitCode::kDataError,
                  "measured and simulated sessions disagree on the tick of "
                  "sample " +
                      std::to_string(i) + " (" + std::to_string(measured.records[i].tick) + " vs " +
                      std::to_string(simulated.records[i].tick) + ")");
    }
  }
  std::vector<double> t = Times(measured);
  t.resize(n);
  std::array<std::vector<double>, 4> qm, qs;
  std::vector<JointComparison> joints;
  Figure residual;
  residual.title =
      "Measured − simulated joint angle (" + Name(measured) + " vs " + Name(simulated) + ")";
  residual.cols = 2;
  for (int robot = 0; robot < 2; ++robot) {
    for (int j = 0; j < 2; ++j) {
      const std::size_t k = static_cast<std::size_t>(2 * robot + j);
      qm[k] = Column(measured, [robot, j](const TickRecord& r) { return r.robot[robot].q[j]; });
      qs[k] = Column(simulated, [robot, j](const TickRecord& r) { return r.robot[robot].q[j]; });
      qm[k].resize(n);
      qs[k].resize(n);
      const std::string joint =
          "Robot " + std::to_string(robot + 1) + ", joint " + std::to_string(j + 1);
      joints.push_back({joint, qm[k], qs[k]});
      Panel p;
      p.title = joint;
      p.x = Axis{"time t", "s", std::nullopt, std::nullopt};
      p.y = Axis{std::string("q") + kSub[j + 1] + " measured − simulated", "\u00b0", std::nullopt,
                 std::nullopt};
      Series d;
      d.x = t;
      for (std::size_t i = 0; i < n; ++i) d.y.push_back(RadToDeg(qm[k][i] - qs[k][i]));
      p.series.push_back(std::move(d));
      p.legend = LegendLocation::kNone;
      residual.panels.push_back(std::move(p));
    }
  }
  set.figures.push_back(
      {"fit_joint_angles",
       MeasuredVsSimulatedFigure(t, joints,
                                 "Measured vs simulated joint angles (" + Name(measured) + " vs " +
                                     Name(simulated) + ")")});
  set.figures.push_back({"fit_residual", std::move(residual)});
  return set;
}

}  // namespace fhc::plot
