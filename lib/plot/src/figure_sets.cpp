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
#include "fhc/plot/sample_columns.h"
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
      ForEachChunk(s, [&](std::span<const double> x, std::span<const double> y) {
        for (std::size_t i = 0; i < y.size(); ++i) {
          if (!std::isfinite(y[i]) || !(x[i] >= x_lo && x[i] <= x_hi)) continue;
          lo = std::min(lo, y[i]);
          hi = std::max(hi, y[i]);
        }
      });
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

void AddSessionWarnings(const Session& s, bool no_samples, const std::string& role,
                        std::vector<std::string>& w) {
  const std::string who = role.empty() ? Name(s) : role + " " + Name(s);
  for (const std::string& m : s.warnings) w.push_back(who + ": " + m);
  if (s.metadata.status == session::SessionStatus::kSafetyStop)
    w.push_back(who + ": the run ended in a safety stop");
  if (s.metadata.status == session::SessionStatus::kInterrupted)
    w.push_back(who + ": the run was interrupted");
  if (no_samples) w.push_back(who + ": has no samples; its figures show \"no data\"");
}

void AddSessionWarnings(const Session& s, const std::string& role, std::vector<std::string>& w) {
  AddSessionWarnings(s, s.records.empty(), role, w);
}

// ---- What the session and paper sets draw of a session, held whole or streamed.

// The quantities drawn against time, each in its display unit.
enum class Quantity {
  kTrackingError,    // e_i = x_i − x_i^d (eq. 1) of robot a, axis b [mm]
  kConnectionError,  // e_A along axis a [mm]
  kR1,               // R_1 along axis a [mm]
  kR2,               // R_2 along axis a [mm]
  kJointAngle,       // q of robot a, joint b [°]
  kReference,        // q_ref of robot a, joint b [°]
  kVoltage,          // u of robot a, joint b [V]
};
constexpr int kQuantities = 7;

// The one place a record becomes a drawn value: both paths call it.
double Value(const TickRecord& r, Quantity q, int a, int b) {
  const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
  switch (q) {
    case Quantity::kTrackingError:
      return MToMm(r.robot[ua].x[ub] - r.robot[ua].xd[ub]);
    case Quantity::kConnectionError:
      return MToMm(r.coord.e_a[ua]);
    case Quantity::kR1:
      return MToMm(r.coord.r1[ua]);
    case Quantity::kR2:
      return MToMm(r.coord.r2[ua]);
    case Quantity::kJointAngle:
      return RadToDeg(r.robot[ua].q[ub]);
    case Quantity::kReference:
      return RadToDeg(r.robot[ua].qref[ub]);
    case Quantity::kVoltage:
      return r.robot[ua].u[ub];
  }
  return std::nan("");
}

// Quantity q with indices (a, b), a and b in {0, 1}, as one index in [0, 4 kQuantities).
constexpr std::size_t Slot(Quantity q, int a, int b) {
  return static_cast<std::size_t>(4 * static_cast<int>(q) + 2 * a + b);
}

constexpr const char* kEngagedLabel = "coordinator engaged";

// What the figure sets read of one session.
class SessionData {
 public:
  virtual ~SessionData() = default;
  /// dir, metadata, warnings (records empty when streamed).
  virtual const Session& info() const = 0;
  virtual std::size_t rows() const = 0;
  /// Time of the last sample (rows() > 0).
  virtual double last_t() const = 0;
  virtual bool ever_engaged() const = 0;
  /// Sets s's samples: x = t, y = the quantity.
  virtual void Fill(Series& s, Quantity q, int a, int b) const = 0;
  /// The marker at the largest |e_A| along `axis`.
  virtual std::optional<Series> Peak(int axis, const std::string& name) const = 0;
  virtual std::vector<XSpan> Spans(int axis) const = 0;
  /// t and x^d (m; [2 robot + axis]) of samples [offset, offset + t.size()).
  virtual void ReadTrajectory(std::size_t offset, std::span<double> t,
                              const std::array<std::span<double>, 4>& xd) const = 0;
};

class WholeSession : public SessionData {
 public:
  explicit WholeSession(const Session& s) : s_(s) {}
  const Session& info() const override { return s_; }
  std::size_t rows() const override { return s_.records.size(); }
  double last_t() const override { return s_.records.back().t; }
  bool ever_engaged() const override {
    return std::any_of(s_.records.begin(), s_.records.end(), [](const TickRecord& r) {
      return r.coord.engaged[0] != 0 || r.coord.engaged[1] != 0;
    });
  }
  void Fill(Series& s, Quantity q, int a, int b) const override {
    s.x = Times(s_);
    s.y = Column(s_, [q, a, b](const TickRecord& r) { return Value(r, q, a, b); });
  }
  std::optional<Series> Peak(int axis, const std::string& name) const override {
    const std::vector<double> t = Times(s_);
    const std::vector<double> e =
        Column(s_, [axis](const TickRecord& r) { return r.coord.e_a[axis]; });
    return PeakMarker(t, e, name);
  }
  std::vector<XSpan> Spans(int axis) const override {
    return EngagementSpans(
        Times(s_), Column(s_, [axis](const TickRecord& r) { return r.coord.engaged[axis]; }),
        kEngagedLabel);
  }
  void ReadTrajectory(std::size_t offset, std::span<double> t,
                      const std::array<std::span<double>, 4>& xd) const override {
    for (std::size_t i = 0; i < t.size(); ++i) {
      const TickRecord& r = s_.records[offset + i];
      t[i] = r.t;
      for (int k = 0; k < 4; ++k) xd[k][i] = r.robot[k / 2].xd[k % 2];
    }
  }

 private:
  const Session& s_;
};

}  // namespace

// A session read once, its drawn quantities kept as sample columns.
struct StreamedSession::Data {
  Session info;
  std::size_t rows = 0;
  double last_t = 0.0;
  bool ever_engaged = false;
  std::shared_ptr<SampleColumn> t = std::make_shared<SampleColumn>();
  std::array<std::shared_ptr<SampleColumn>, 4 * kQuantities> values;
  std::array<std::shared_ptr<SampleColumn>, 4> xd;  // [2 robot + axis], m
  std::array<PeakFinder, 2> peak;
  std::array<std::vector<XSpan>, 2> spans;
};

StreamedSession StreamedSession::Read(const std::filesystem::path& dir) {
  auto d = std::make_shared<Data>();
  session::SampleReader reader(dir);
  for (auto& c : d->values) c = std::make_shared<SampleColumn>();
  for (auto& c : d->xd) c = std::make_shared<SampleColumn>();
  std::array<EngagementTracker, 2> engaged = {EngagementTracker(kEngagedLabel),
                                              EngagementTracker(kEngagedLabel)};
  std::vector<TickRecord> chunk(4096);
  std::vector<double> column(chunk.size());
  for (std::size_t n; (n = reader.Read(chunk)) > 0;) {
    auto append = [&](SampleColumn& c, auto f) {
      for (std::size_t i = 0; i < n; ++i) column[i] = static_cast<double>(f(chunk[i]));
      c.Append(std::span<const double>(column.data(), n));
    };
    append(*d->t, [](const TickRecord& r) { return r.t; });
    for (int q = 0; q < kQuantities; ++q) {
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          const auto quantity = static_cast<Quantity>(q);
          // Axis-only quantities have no second index.
          const bool axis_only = quantity == Quantity::kConnectionError ||
                                 quantity == Quantity::kR1 || quantity == Quantity::kR2;
          if (axis_only && b > 0) continue;
          append(*d->values[Slot(quantity, a, b)],
                 [&](const TickRecord& r) { return Value(r, quantity, a, b); });
        }
      }
    }
    for (int k = 0; k < 4; ++k) {
      append(*d->xd[k], [k](const TickRecord& r) { return r.robot[k / 2].xd[k % 2]; });
    }
    for (std::size_t i = 0; i < n; ++i) {
      const TickRecord& r = chunk[i];
      d->ever_engaged = d->ever_engaged || r.coord.engaged[0] != 0 || r.coord.engaged[1] != 0;
      for (int a = 0; a < 2; ++a) {
        d->peak[a].Add(r.t, r.coord.e_a[a]);
        engaged[a].Add(r.t, static_cast<double>(r.coord.engaged[a]));
      }
    }
    d->rows += n;
    d->last_t = chunk[n - 1].t;
  }
  for (int a = 0; a < 2; ++a) d->spans[a] = engaged[a].Finish();
  d->info.dir = reader.dir();
  d->info.truncated_last_row = reader.truncated_last_row();
  d->info.warnings = reader.warnings();
  d->info.metadata = reader.TakeMetadata();
  StreamedSession s;
  s.data_ = std::move(d);
  return s;
}

const Session& StreamedSession::info() const { return data_->info; }
std::size_t StreamedSession::rows() const { return data_->rows; }

namespace {

class StreamedData : public SessionData {
 public:
  explicit StreamedData(const StreamedSession::Data& d) : d_(d) {}
  const Session& info() const override { return d_.info; }
  std::size_t rows() const override { return d_.rows; }
  double last_t() const override { return d_.last_t; }
  bool ever_engaged() const override { return d_.ever_engaged; }
  void Fill(Series& s, Quantity q, int a, int b) const override {
    s.x.clear();
    s.y.clear();
    s.samples = std::make_shared<ColumnSeries>(d_.t, d_.values[Slot(q, a, b)]);
  }
  std::optional<Series> Peak(int axis, const std::string& name) const override {
    return d_.peak[axis].Marker(name);
  }
  std::vector<XSpan> Spans(int axis) const override { return d_.spans[axis]; }
  void ReadTrajectory(std::size_t offset, std::span<double> t,
                      const std::array<std::span<double>, 4>& xd) const override {
    d_.t->Read(offset, t);
    for (int k = 0; k < 4; ++k) d_.xd[k]->Read(offset, xd[k]);
  }

 private:
  const StreamedSession::Data& d_;
};

Figure ConnectionError(const SessionData& s, std::optional<double> epsilon_m,
                       std::span<const double> load, const std::string& title) {
  Figure f = ConnectionErrorFigure({}, {}, {}, epsilon_m.value_or(0.0), load, title);
  for (std::size_t a = 0; a < f.panels.size(); ++a) {
    Panel& p = f.panels[a];
    s.Fill(p.series[0], Quantity::kConnectionError, static_cast<int>(a), 0);
    if (std::optional<Series> peak =
            s.Peak(static_cast<int>(a), std::string("e_A,") + kAxisLower[a])) {
      p.series.push_back(std::move(*peak));
    }
  }
  if (!epsilon_m) {
    for (Panel& p : f.panels) p.bands.clear();
  }
  return f;
}

Figure Compensation(const SessionData& s, std::span<const double> load, const std::string& title) {
  std::vector<CompensationAxis> axes;
  for (int a = 0; a < 2; ++a) axes.push_back({kAxisLower[a], {}, {}, {}});
  Figure f = CompensationFigure({}, axes, load, title);
  for (int a = 0; a < 2; ++a) {
    Panel& p = f.panels[static_cast<std::size_t>(a)];
    s.Fill(p.series[0], Quantity::kR1, a, 0);
    s.Fill(p.series[1], Quantity::kR2, a, 0);
    p.spans = s.Spans(a);
  }
  return f;
}

// The first sample where two runs' taught trajectories differ by more than `tolerance`, as a
// sentence; empty when they agree on every sample both have.
std::string TrajectoryDifference(const SessionData& without, const SessionData& with,
                                 double tolerance) {
  const std::size_t n = std::min(without.rows(), with.rows());
  constexpr std::size_t kChunk = 4096;
  std::vector<double> t0(kChunk), t1(kChunk);
  std::array<std::vector<double>, 4> xd0, xd1;
  for (int k = 0; k < 4; ++k) {
    xd0[k].resize(kChunk);
    xd1[k].resize(kChunk);
  }
  for (std::size_t at = 0; at < n; at += kChunk) {
    const std::size_t m = std::min(kChunk, n - at);
    auto spans = [m](std::array<std::vector<double>, 4>& v) {
      return std::array<std::span<double>, 4>{
          std::span<double>(v[0].data(), m), std::span<double>(v[1].data(), m),
          std::span<double>(v[2].data(), m), std::span<double>(v[3].data(), m)};
    };
    without.ReadTrajectory(at, std::span<double>(t0.data(), m), spans(xd0));
    with.ReadTrajectory(at, std::span<double>(t1.data(), m), spans(xd1));
    for (std::size_t i = 0; i < m; ++i) {
      for (int r = 0; r < 2; ++r) {
        for (int a = 0; a < 2; ++a) {
          const double d0 = xd0[2 * r + a][i];
          const double d1 = xd1[2 * r + a][i];
          if (std::abs(d0 - d1) > tolerance) {
            return "their taught trajectories differ: robot " + std::to_string(r + 1) + " " +
                   kAxisLower[a] + "_d is " + Fmt(MToMm(d0), "%.3f") + " mm vs " +
                   Fmt(MToMm(d1), "%.3f") + " mm at t = " + Fmt(t0[i], "%.3f") + " s";
          }
        }
      }
    }
  }
  return "";
}

// Where two sessions of one "without vs with" comparison disagree about the experiment.
void CheckSameExperiment(const SessionData& without_data, const RunConfig& config0,
                         const SessionData& with_data, const RunConfig& config1,
                         bool allow_mismatch, std::vector<std::string>& warnings) {
  const Session& without = without_data.info();
  const Session& with = with_data.info();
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
  if (mismatches.empty()) {
    const std::string diff = TrajectoryDifference(without_data, with_data, kTrajectoryTolerance);
    if (!diff.empty()) mismatches.push_back(diff);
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
  if (without_data.rows() > 0 && with_data.rows() > 0) {
    const double d0 = without_data.last_t(), d1 = with_data.last_t();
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
void CheckCoordination(const SessionData& without_data, const RunConfig& config0,
                       const SessionData& with_data, const RunConfig& config1,
                       std::vector<std::string>& warnings) {
  const Session& without = without_data.info();
  const Session& with = with_data.info();
  const bool engaged0 = without_data.ever_engaged();
  const bool engaged1 = with_data.ever_engaged();
  const std::string& type0 = config0.coordinator;
  const std::string& type1 = config1.coordinator;
  if ((!type0.empty() && type0 != "none") || engaged0) {
    warnings.push_back("--without " + Name(without) + " looks coordinated (coordinator '" +
                       (type0.empty() ? std::string("?") : type0) +
                       (engaged0 ? "', engaged at times)" : "')"));
  }
  if (type1 == "none" || !engaged1) {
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
void AddTrackingFigures(const SessionData& without, const SessionData& with,
                        const std::vector<double>& load0, const std::vector<double>& load1,
                        int robot, int axis, const std::string& with_run, FigureSet& set,
                        std::vector<Panel>& zoom_panels) {
  const int fig = 8 + 4 * robot + 2 * axis;
  const std::string what =
      "Robot " + std::to_string(robot + 1) + " " + kAxisName[axis] + "-coordinate trajectory error";
  const std::string quantity =
      std::string(kAxisName[axis]) + " tracking error " + RobotError(robot);
  Figure f0 = TrackingErrorFigure(
      TimeTrace{{}, {}, "without coordination"},
      "Fig. " + std::to_string(fig) + ". " + what + " without coordination", quantity, load0);
  Figure f1 = TrackingErrorFigure(
      TimeTrace{{}, {}, "with coordination"},
      "Fig. " + std::to_string(fig + 1) + ". " + what + " with coordination (" + with_run + ")",
      quantity, load1);
  without.Fill(f0.panels[0].series[0], Quantity::kTrackingError, robot, axis);
  with.Fill(f1.panels[0].series[0], Quantity::kTrackingError, robot, axis);
  // One trace per panel needs no legend; the title says which run it is.
  f0.panels[0].legend = LegendLocation::kNone;
  f1.panels[0].legend = LegendLocation::kNone;
  ShareY({&f0.panels[0], &f1.panels[0]});
  Figure overlay = OverlayFigure(TimeTrace{{}, {}, "without coordination"},
                                 TimeTrace{{}, {}, "with coordination"},
                                 what + " without and with coordination (" + with_run + "; Figs. " +
                                     std::to_string(fig) + "–" + std::to_string(fig + 1) + ")",
                                 quantity, load1);
  without.Fill(overlay.panels[0].series[0], Quantity::kTrackingError, robot, axis);
  with.Fill(overlay.panels[0].series[1], Quantity::kTrackingError, robot, axis);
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
void AddCoordinationFigures(const SessionData& without, const SessionData& with,
                            std::optional<double> eps, const std::vector<double>& load0,
                            const std::vector<double>& load1, const std::string& with_run,
                            FigureSet& set) {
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

FigureSet PaperFiguresOf(const SessionData& without, const RunConfig& without_config,
                         const SessionData& with, const RunConfig& with_config,
                         const PaperOptions& options) {
  FigureSet set;
  AddSessionWarnings(without.info(), without.rows() == 0, "--without", set.warnings);
  AddSessionWarnings(with.info(), with.rows() == 0, "--with", set.warnings);
  const std::vector<double>& load0 = without_config.load_changes_s;
  const std::vector<double>& load1 = with_config.load_changes_s;
  CheckSameExperiment(without, without_config, with, with_config, options.allow_mismatch,
                      set.warnings);

  const std::optional<double> eps = PaperEpsilon(with.info(), with_config, options, set.warnings);
  CheckCoordination(without, without_config, with, with_config, set.warnings);
  // The marker goes where the exercise changes the load; with matching sessions load0 ==
  // load1, and under --allow-mismatch each run keeps its own.
  const std::string with_run = RunLabel(with_config, eps);
  std::vector<Panel> zoom_panels;

  for (int robot = 0; robot < 2; ++robot) {
    for (int axis = 0; axis < 2; ++axis) {
      AddTrackingFigures(without, with, load0, load1, robot, axis, with_run, set, zoom_panels);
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

// The four tracking errors of one session, one panel each.
Figure SessionTrackingErrors(const SessionData& s, const std::vector<double>& load,
                             const std::string& name) {
  Figure tracking;
  tracking.title = "Tracking errors e_i = x_i − x_i^d (eq. 1), session " + name;
  tracking.cols = 2;
  for (int robot = 0; robot < 2; ++robot) {
    for (int axis = 0; axis < 2; ++axis) {
      Figure one = TrackingErrorFigure(
          TimeTrace{{}, {}, ""}, "Robot " + std::to_string(robot + 1) + " " + kAxisName[axis],
          std::string(kAxisName[axis]) + " error " + RobotError(robot), load);
      s.Fill(one.panels[0].series[0], Quantity::kTrackingError, robot, axis);
      one.panels[0].legend = LegendLocation::kNone;
      tracking.panels.push_back(std::move(one.panels[0]));
    }
  }
  return tracking;
}

// One joint's angle q against its reference q_ref.
Panel JointAnglePanel(const SessionData& s, const std::vector<double>& load, int robot, int j,
                      const std::string& title) {
  Panel p;
  p.title = title;
  p.x = Axis{"time t", "s", std::nullopt, std::nullopt};
  p.y = Axis{std::string("joint angle q") + kSub[j + 1], "\u00b0", std::nullopt, std::nullopt};
  Series q;
  s.Fill(q, Quantity::kJointAngle, robot, j);
  q.label = "measured q";
  Series qref;
  s.Fill(qref, Quantity::kReference, robot, j);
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
Panel VoltagePanel(const SessionData& s, const std::vector<double>& load, int robot, int j,
                   const std::string& title) {
  Panel v;
  v.title = title;
  v.x = Axis{"time t", "s", std::nullopt, std::nullopt};
  v.y = Axis{std::string("voltage u") + kSub[j + 1], "V", std::nullopt, std::nullopt};
  Series u;
  s.Fill(u, Quantity::kVoltage, robot, j);
  v.series = {std::move(u)};
  v.legend = LegendLocation::kNone;
  v.markers = LoadChangeMarkers(load);
  return v;
}

FigureSet SessionFiguresOf(const SessionData& data, const RunConfig& config,
                           std::optional<double> epsilon_m) {
  const Session& s = data.info();
  FigureSet set;
  AddSessionWarnings(s, data.rows() == 0, "", set.warnings);
  const std::vector<double>& load = config.load_changes_s;
  if (!epsilon_m) epsilon_m = config.epsilon_m;
  if (!epsilon_m) {
    set.warnings.push_back(Name(s) +
                           ": no coordinator epsilon in its config and no --epsilon: e_A is "
                           "drawn without the ±ε band");
  }
  // Every title names the run: session, coordinator and ε.
  const std::string name = Name(s) + " (" + RunLabel(config, epsilon_m) + ")";

  set.figures.push_back({"tracking_errors", SessionTrackingErrors(data, load, name)});
  set.figures.push_back({"connection_error",
                         ConnectionError(data, epsilon_m, load,
                                         "Connection-vector error e_A (eq. 6), session " + name)});
  set.figures.push_back(
      {"compensation",
       Compensation(data, load,
                    "Compensation R_1, R_2 (shaded: switch engaged), session " + name)});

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
      joints.panels.push_back(JointAnglePanel(data, load, robot, j, title));
      volts.panels.push_back(VoltagePanel(data, load, robot, j, title));
    }
  }
  set.figures.push_back({"joint_angles", std::move(joints)});
  set.figures.push_back({"voltages", std::move(volts)});
  return set;
}

}  // namespace

FigureSet PaperFigures(const Session& without, const RunConfig& without_config, const Session& with,
                       const RunConfig& with_config, const PaperOptions& options) {
  return PaperFiguresOf(WholeSession(without), without_config, WholeSession(with), with_config,
                        options);
}

FigureSet PaperFigures(const StreamedSession& without, const RunConfig& without_config,
                       const StreamedSession& with, const RunConfig& with_config,
                       const PaperOptions& options) {
  return PaperFiguresOf(StreamedData(*without.data_), without_config, StreamedData(*with.data_),
                        with_config, options);
}

FigureSet SessionFigures(const Session& s, const RunConfig& config,
                         std::optional<double> epsilon_m) {
  return SessionFiguresOf(WholeSession(s), config, epsilon_m);
}

FigureSet SessionFigures(const StreamedSession& s, const RunConfig& config,
                         std::optional<double> epsilon_m) {
  return SessionFiguresOf(StreamedData(*s.data_), config, epsilon_m);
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

// One switch state's band in Fig. 5: e_A's Z is flat over ε disengaged, h·ε engaged.
struct StateBand {
  std::string state;  // "engaged" | "disengaged"
  double band;        // m
  std::string name;   // "ε" | "hε"
};

// Fig. 5's panels of one state's engine: e_A with its band, each tracking error with the zero
// band δ (e1 and e2 as one "e_i" panel when their sets are the same).
void AddInputPanels(const coord::CoordinatorEngine<double>& engine, const StateBand& b,
                    double delta, std::vector<MembershipPanel>& inputs) {
  const fuzzy::EngineLabels& labels = engine.labels();
  for (int i = 0; i < engine.num_inputs(); ++i) {
    const std::string& name = labels.inputs[static_cast<std::size_t>(i)];
    if (name == "e2" && i > 0 && SameSets(engine.input(i), engine.input(i - 1))) continue;
    if (name == "eA") {
      inputs.push_back(PanelOf(
          engine.input(i), labels.input_terms[i],
          "e_A, switch " + b.state + " (band " + b.name + " = " + Fmt(MToMm(b.band)) + " mm)",
          "connection error e_A", {-b.band, b.band}, {"\u2212" + b.name, b.name}));
    } else {
      const bool shared = name == "e1" && i + 1 < engine.num_inputs() &&
                          SameSets(engine.input(i), engine.input(i + 1));
      const std::string var = shared ? "e_i" : DisplayName(name);
      inputs.push_back(
          PanelOf(engine.input(i), labels.input_terms[i],
                  var + ", switch " + b.state + " (zero band δ = " + Fmt(MToMm(delta)) + " mm)",
                  "tracking error " + var, {-delta, delta}, {"\u2212δ", "δ"}));
    }
  }
}

// An output panel redrawn on the union of R's and e_A's universes, with the state's e_A Z set
// dashed and its band marked.
void AddEaZ(const Variable& r, const Variable& e_a, const std::vector<std::string>& ea_terms,
            const StateBand& b, MembershipPanel& panel) {
  std::vector<double> x = panel.universe;
  const std::vector<double> ea = Universe(e_a);
  x.insert(x.end(), ea.begin(), ea.end());
  std::sort(x.begin(), x.end());
  x.erase(std::unique(x.begin(), x.end()), x.end());
  panel.universe = x;
  for (std::size_t t = 0; t < panel.curves.size(); ++t) {
    std::vector<double>& d = panel.curves[t].degree;
    d.clear();
    for (double v : x) d.push_back(v < r.minimum || v > r.maximum ? std::nan("") : r.terms[t](v));
  }
  for (int t = 0; t < e_a.num_terms; ++t) {
    if (ea_terms[static_cast<std::size_t>(t)] != "Z") continue;
    MembershipCurve c;
    c.term = "e_A Z (" + b.state + ")";
    c.style = LineStyle::kDashed;
    for (double v : x) c.degree.push_back(e_a.terms[t](v));
    panel.curves.push_back(std::move(c));
  }
  panel.marks.push_back(-b.band);
  panel.marks.push_back(b.band);
  // One label (at +band): ±hε can be too close to label both at a small size.
  panel.mark_labels.push_back("");
  panel.mark_labels.push_back("\u00b1" + b.name);
}

// Fig. 6's panels of one state's engine: the output sets are the same in both states; what
// differs is when they act — the rule "e_A is Z → R is Z" holds over the state's band. Each
// panel draws its R sets (solid, over R's range) and the engine's e_A Z set (dashed) on one mm
// axis (R1 and R2 as one "R_i" panel when their sets are the same).
void AddOutputPanels(const coord::CoordinatorEngine<double>& engine, const StateBand& b,
                     std::vector<MembershipPanel>& outputs) {
  const fuzzy::EngineLabels& labels = engine.labels();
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
        var + ", switch " + b.state + " (e_A Z: " + b.name + " = " + Fmt(MToMm(b.band)) + " mm)",
        "compensation " + var + ", connection error e_A", {}, {});
    if (e_a != nullptr) AddEaZ(r, *e_a, *ea_terms, b, panel);
    outputs.push_back(std::move(panel));
  }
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
    const StateBand b =
        engaged ? StateBand{"engaged", h * eps, "hε"} : StateBand{"disengaged", eps, "ε"};
    AddInputPanels(fc.engine(engaged), b, delta, inputs);
    AddOutputPanels(fc.engine(engaged), b, outputs);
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
