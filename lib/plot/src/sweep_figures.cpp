// Sweep figures (metrics vs ε) and the cohort table, from summary.csv rows (cohort.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "fhc/core/status.h"
#include "fhc/core/units.h"
#include "fhc/plot/builders.h"
#include "fhc/plot/cohort.h"
#include "fhc/plot/figure_sets.h"

namespace fhc::plot {

namespace {

using session::SummaryRow;

constexpr const char* kAxisLower[2] = {"x", "y"};
constexpr const char* kSub[3] = {"_0", "_1", "_2"};
constexpr const char* kAllSubjects = "(all)";

std::string Fmt(double v, const char* format = "%g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string RobotError(int robot) { return std::string("e") + kSub[robot + 1]; }

// One metric a sweep figure draws: where it is read from the row and how it is shown.
struct MetricDef {
  std::string label, quantity, unit;
  double scale = 1.0;
  bool tracking = false;  // sweep_tracking (else sweep_coordination)
  std::function<double(const SummaryRow&)> get;
};

const std::vector<MetricDef>& Metrics() {
  static const std::vector<MetricDef> defs = [] {
    std::vector<MetricDef> d;
    for (int r = 0; r < 2; ++r) {
      for (int a = 0; a < 2; ++a) {
        d.push_back({"RMS " + RobotError(r) + "," + kAxisLower[a], "RMS tracking error", "mm", 1e3,
                     true, [r, a](const SummaryRow& row) { return row.rms_e[r][a]; }});
      }
    }
    for (int r = 0; r < 2; ++r) {
      for (int a = 0; a < 2; ++a) {
        d.push_back({"max |" + RobotError(r) + "," + kAxisLower[a] + "|", "max |tracking error|",
                     "mm", 1e3, true, [r, a](const SummaryRow& row) { return row.max_e[r][a]; }});
      }
    }
    d.push_back({"max |e_A|", "max |e_A|", "mm", 1e3, false,
                 [](const SummaryRow& row) { return row.max_e_a; }});
    d.push_back({"|e_A| > ε", "fraction of time", "%", 100.0, false,
                 [](const SummaryRow& row) { return row.frac_outside; }});
    d.push_back({"engaged", "fraction of time", "%", 100.0, false,
                 [](const SummaryRow& row) { return row.engaged_frac; }});
    d.push_back({"switches", "switch engagements", "", 1.0, false,
                 [](const SummaryRow& row) { return row.switches; }});
    d.push_back({"RMS R", "RMS compensation R", "mm", 1e3, false,
                 [](const SummaryRow& row) { return row.rms_r; }});
    return d;
  }();
  return defs;
}

// The rows of one session line: one session (by its path where the summary states it), one
// mode, one coordinator, and either only complete runs or only the others.
struct SessionLine {
  std::string session, source, subject, subject_group, mode, coordinator;
  bool complete = true;
  std::vector<std::size_t> rows;  // indices into the summary, sorted by ε
};

std::string SessionKey(const SummaryRow& r) { return r.source.empty() ? r.session : r.source; }

std::string RowNames(const std::vector<SummaryRow>& rows, const std::vector<std::size_t>& which) {
  std::string list;
  for (std::size_t k = 0; k < which.size() && k < 5; ++k) {
    const SummaryRow& r = rows[which[k]];
    list += (list.empty() ? "" : "; ") + (r.run_dir.empty() ? r.session : r.run_dir) + " (" +
            (r.status.empty() ? "no status" : r.status) +
            (r.source_status == "complete" ? "" : ", session " + r.source_status) +
            (r.cause.empty() ? "" : ": " + r.cause) + ")";
  }
  if (which.size() > 5) list += "; ...";
  return list;
}

// Groups by session, mode and coordinator; refuses rows that would put two points at one ε
// on a line (summaries of two sweeps of equally named sessions concatenated, a shard merged
// twice), and runs that are not complete unless they are to be drawn as lines of their own.
std::vector<SessionLine> GroupSessionLines(const std::vector<SummaryRow>& rows,
                                           const std::string& source, bool include_incomplete,
                                           const char* average_hint,
                                           std::vector<std::string>& warnings) {
  if (rows.empty()) throw Error(ExitCode::kDataError, source + ": the sweep has no rows");
  bool any_status = false;
  for (const SummaryRow& r : rows) any_status = any_status || !r.status.empty();
  std::vector<std::size_t> incomplete;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (any_status && !rows[i].Complete()) incomplete.push_back(i);
  }
  if (!any_status) {
    warnings.push_back(source +
                       " has no status column: whether its runs ran to their end is unknown");
  } else if (!incomplete.empty() && !include_incomplete) {
    throw Error(ExitCode::kDataError, source + ": " + std::to_string(incomplete.size()) + " of " +
                                          std::to_string(rows.size()) + " runs are not complete: " +
                                          RowNames(rows, incomplete) + " (" + average_hint + ")");
  } else if (!incomplete.empty()) {
    warnings.push_back(std::to_string(incomplete.size()) +
                       " runs not complete, drawn as lines "
                       "marked [not complete]: " +
                       RowNames(rows, incomplete));
  }
  std::vector<SessionLine> lines;
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const SummaryRow& r = rows[i];
    const bool complete = !any_status || r.Complete();
    const std::string key =
        SessionKey(r) + '\n' + r.mode + '\n' + r.coordinator + '\n' + (complete ? "1" : "0");
    auto [it, added] = index.emplace(key, lines.size());
    if (added) {
      lines.push_back({r.session,
                       r.source,
                       r.subject_id,
                       r.subject_group,
                       r.mode,
                       r.coordinator,
                       complete,
                       {}});
    }
    lines[it->second].rows.push_back(i);
  }
  for (SessionLine& g : lines) {
    std::stable_sort(g.rows.begin(), g.rows.end(), [&](std::size_t a, std::size_t b) {
      return rows[a].epsilon_m < rows[b].epsilon_m;
    });
    for (std::size_t k = 1; k < g.rows.size(); ++k) {
      if (rows[g.rows[k]].epsilon_m == rows[g.rows[k - 1]].epsilon_m) {
        throw Error(ExitCode::kDataError,
                    source + ": cannot group rows " + std::to_string(g.rows[k - 1] + 1) + " and " +
                        std::to_string(g.rows[k] + 1) + ": both are session '" + g.session +
                        "', coordinator " + g.coordinator +
                        " at ε = " + Fmt(rows[g.rows[k]].epsilon_m * 1e3) +
                        " mm (two sweeps in one summary? the summary names no session path "
                        "that tells them apart)");
      }
    }
  }
  return lines;
}

std::vector<double> EpsilonsOf(const std::vector<SummaryRow>& rows, const SessionLine& s) {
  std::vector<double> eps;
  for (std::size_t i : s.rows) eps.push_back(rows[i].epsilon_m);
  return eps;
}

std::string EpsilonList(const std::vector<double>& eps) {
  std::string s;
  for (std::size_t k = 0; k < eps.size() && k < 8; ++k) s += (k ? ", " : "") + Fmt(MToMm(eps[k]));
  if (eps.size() > 8) s += ", ... (" + std::to_string(eps.size()) + ")";
  return s + " mm";
}

// Session lines put together for a mean: one subject (or all), one mode, one coordinator,
// every session at the same ε list.
struct LineGroup {
  std::string subject, subject_group, mode, coordinator;
  std::vector<const SessionLine*> sessions;
  std::vector<double> eps;
};

std::vector<LineGroup> GroupForMeans(const std::vector<SummaryRow>& rows,
                                     const std::vector<SessionLine>& lines, bool by_subject,
                                     const std::string& source) {
  if (by_subject) {
    std::vector<std::size_t> unnamed;
    for (const SessionLine& s : lines) {
      if (s.subject.empty()) unnamed.push_back(s.rows.front());
    }
    if (!unnamed.empty()) {
      throw Error(ExitCode::kDataError,
                  source + ": " + std::to_string(unnamed.size()) +
                      " session line(s) name no subject (empty subject_id), first: session '" +
                      rows[unnamed.front()].session + "' at row " +
                      std::to_string(unnamed.front() + 1) +
                      " (record with --set subject.id=..., or sweep a manifest with a subject "
                      "column; --group session or cohort draws them)");
    }
  }
  std::vector<LineGroup> groups;
  std::map<std::string, std::size_t> index;
  for (const SessionLine& s : lines) {
    const std::string subject = by_subject ? s.subject : kAllSubjects;
    auto [it, added] = index.emplace(subject + '\n' + s.mode + '\n' + s.coordinator, groups.size());
    if (added) groups.push_back({subject, s.subject_group, s.mode, s.coordinator, {}, {}});
    LineGroup& g = groups[it->second];
    const std::vector<double> eps = EpsilonsOf(rows, s);
    if (g.sessions.empty()) {
      g.eps = eps;
    } else if (eps != g.eps) {
      const SessionLine& first = *g.sessions.front();
      // Sessions of one name (from different sweeps) are named by their paths.
      const bool namesakes = first.session == s.session;
      auto name = [&](const SessionLine& l) {
        return namesakes && !l.source.empty() ? l.source : l.session;
      };
      throw Error(ExitCode::kDataError,
                  source + ": cannot average session '" + name(first) + "' and session '" +
                      name(s) + "' (" + (by_subject ? "subject " + subject + ", " : "") + s.mode +
                      ", " + s.coordinator + "): they were swept at different ε (" +
                      EpsilonList(g.eps) + " vs " + EpsilonList(eps) +
                      "); sweep them at one ε list, or draw them with --group session");
    }
    if (!s.subject_group.empty() && g.subject_group.find(s.subject_group) == std::string::npos) {
      g.subject_group += (g.subject_group.empty() ? "" : ";") + s.subject_group;
    }
    g.sessions.push_back(&s);
  }
  return groups;
}

// One drawn line: its metric values (display is done by SweepFigure) and, for a mean, the SD.
struct DrawnLine {
  std::string name;        // what tells it from the other lines (session, subject, ...)
  std::string title_name;  // what the title says when every line shares it
  std::string namesake;    // the session path when sessions of one name are drawn
  std::string mode, coordinator;
  bool complete = true;
  std::vector<double> eps;
  std::vector<std::vector<double>> value, spread;  // [metric][k]
  std::string subject;                             // session lines: the session's subject_id
};

// Mean and sample SD (n − 1) of x; SD is NaN for a single value (no spread to show).
std::pair<double, double> MeanSd(const std::vector<double>& x) {
  double sum = 0.0;
  for (double v : x) sum += v;
  const double mean = sum / static_cast<double>(x.size());
  if (x.size() < 2) return {mean, std::numeric_limits<double>::quiet_NaN()};
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return {mean, std::sqrt(ss / static_cast<double>(x.size() - 1))};
}

std::string SessionsText(std::size_t n) {
  return std::to_string(n) + (n == 1 ? " session" : " sessions");
}

std::vector<DrawnLine> DrawnLines(const std::vector<SummaryRow>& rows, const std::string& source,
                                  const SweepOptions& options, std::vector<std::string>& warnings) {
  const bool means = options.grouping != SweepGrouping::kSession;
  const std::vector<SessionLine> lines = GroupSessionLines(
      rows, source, options.include_incomplete && !means,
      means ? "a mean over sessions takes complete runs only; --group session "
              "--include-incomplete draws them as lines of their own, marked"
            : "plot them as lines of their own, marked, with --include-incomplete",
      warnings);
  const std::vector<MetricDef>& defs = Metrics();
  std::vector<DrawnLine> drawn;
  if (!means) {
    for (const SessionLine& s : lines) {
      DrawnLine d{s.session,  "session " + s.session, s.source, s.mode, s.coordinator,
                  s.complete, EpsilonsOf(rows, s),    {},       {},     s.subject};
      for (const MetricDef& m : defs) {
        std::vector<double> v;
        for (std::size_t i : s.rows) v.push_back(m.get(rows[i]));
        d.value.push_back(std::move(v));
      }
      drawn.push_back(std::move(d));
    }
    return drawn;
  }
  const bool by_subject = options.grouping == SweepGrouping::kSubject;
  for (const LineGroup& g : GroupForMeans(rows, lines, by_subject, source)) {
    const std::string n = SessionsText(g.sessions.size());
    DrawnLine d{by_subject ? g.subject + ", " + n : "cohort, " + n,
                by_subject ? "subject " + g.subject + ", " + n : "cohort of " + n,
                "",
                g.mode,
                g.coordinator,
                true,
                g.eps,
                {},
                {},
                {}};
    for (const MetricDef& m : defs) {
      std::vector<double> mean, sd;
      for (std::size_t k = 0; k < g.eps.size(); ++k) {
        std::vector<double> x;
        for (const SessionLine* s : g.sessions) x.push_back(m.get(rows[s->rows[k]]));
        const auto [mu, sigma] = MeanSd(x);
        mean.push_back(mu);
        sd.push_back(sigma);
      }
      d.value.push_back(std::move(mean));
      d.spread.push_back(std::move(sd));
    }
    drawn.push_back(std::move(d));
  }
  return drawn;
}

// The legend tag of a line: the parts that tell it from the other lines.
std::string LineTag(const std::vector<DrawnLine>& lines, const DrawnLine& l) {
  auto varies = [&](auto field) {
    for (const DrawnLine& o : lines) {
      if (field(o) != field(lines.front())) return true;
    }
    return false;
  };
  // Sessions of one name from different directories are told apart by their paths.
  bool namesake = false;
  for (const DrawnLine& o : lines)
    namesake = namesake || (o.name == l.name && o.namesake != l.namesake);
  std::vector<std::string> parts;
  if (namesake) {
    parts.push_back(l.namesake);
  } else if (varies([](const DrawnLine& o) { return o.name; })) {
    parts.push_back(l.name);
  }
  if (varies([](const DrawnLine& o) { return o.mode; })) parts.push_back(l.mode);
  if (varies([](const DrawnLine& o) { return o.coordinator; })) parts.push_back(l.coordinator);
  std::string tag;
  for (const std::string& p : parts) tag += (tag.empty() ? "" : ", ") + p;
  if (!tag.empty()) tag = " (" + tag + ")";
  return tag + (l.complete ? "" : " [not complete]");
}

// What every line shares (session or group, mode, coordinator), for the figure title: a
// reader must see which runs a figure shows even when the legend does not vary them.
std::string SharedTag(const std::vector<DrawnLine>& lines) {
  auto shared = [&](auto field) {
    for (const DrawnLine& o : lines) {
      if (field(o) != field(lines.front())) return false;
    }
    return !field(lines.front()).empty();
  };
  std::string tag;
  auto add = [&](const std::string& part) { tag += (tag.empty() ? "" : ", ") + part; };
  // A session title needs the session's path to be shared (the name alone may be two).
  const bool session_lines = lines.front().spread.empty();
  if (session_lines ? shared([](const DrawnLine& o) { return o.namesake; }) &&
                          shared([](const DrawnLine& o) { return o.name; })
                    : shared([](const DrawnLine& o) { return o.title_name; })) {
    add(lines.front().title_name);
  }
  if (shared([](const DrawnLine& o) { return o.mode; })) add(lines.front().mode + " replay");
  if (shared([](const DrawnLine& o) { return o.coordinator; })) add(lines.front().coordinator);
  return tag;
}

// The ε axis runs 4 % of the swept span (5 % of ε for a single one) past the first and last
// ε (not below 0), so the points and ±SD bars there are not drawn on the panel's frame.
void PadEpsilonRange(Figure& figure) {
  for (Panel& p : figure.panels) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Series& s : p.series) {
      for (double x : s.x) {
        if (!std::isfinite(x)) continue;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
    if (!(lo <= hi)) continue;
    const double pad = hi > lo ? 0.04 * (hi - lo) : std::max(0.05 * std::abs(lo), 1e-3);
    // ε > 0: the axis need not go below zero for the first point to clear the frame.
    p.x.min = lo > 0.0 ? std::max(0.0, lo - pad) : lo - pad;
    p.x.max = hi + pad;
  }
}

// The one legend of a small-multiples figure: in the panel corner (of any panel) that the
// fewest line samples fall in — a corner is half the panel's width and 45 % of its data's
// height; segments are sampled at their ends and middles — so it hides as little as possible.
void PlaceOneLegend(Figure& figure) {
  constexpr LegendLocation kCorners[] = {LegendLocation::kUpperLeft, LegendLocation::kUpperRight,
                                         LegendLocation::kLowerLeft, LegendLocation::kLowerRight};
  std::size_t best_panel = 0, best_corner = 0, best = std::numeric_limits<std::size_t>::max();
  for (std::size_t p = 0; p < figure.panels.size(); ++p) {
    const Panel& panel = figure.panels[p];
    std::vector<std::pair<double, double>> points;
    for (const Series& s : panel.series) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        points.emplace_back(s.x[i], s.y[i]);
        if (i + 1 < s.x.size()) {
          points.emplace_back(0.5 * (s.x[i] + s.x[i + 1]), 0.5 * (s.y[i] + s.y[i + 1]));
        }
      }
    }
    double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
    for (const auto& [x, y] : points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
    if (!(x0 <= x1)) continue;
    for (std::size_t c = 0; c < 4; ++c) {
      const bool left = c % 2 == 0, upper = c < 2;
      std::size_t n = 0;
      for (const auto& [x, y] : points) {
        if (!std::isfinite(x) || !std::isfinite(y)) continue;
        const bool in_x = left ? x <= x0 + 0.5 * (x1 - x0) : x >= x1 - 0.5 * (x1 - x0);
        const bool in_y = upper ? y >= y1 - 0.45 * (y1 - y0) : y <= y0 + 0.45 * (y1 - y0);
        n += in_x && in_y ? 1 : 0;
      }
      if (n < best) {
        best = n;
        best_panel = p;
        best_corner = c;
      }
    }
  }
  if (!figure.panels.empty()) figure.panels[best_panel].legend = kCorners[best_corner];
}

// More session lines than a legend can name (each line × 4 metrics a panel): small multiples
// instead — one panel per metric; each session a thin translucent line in its subject's colour
// (dashes: mode and coordinator), each subject's mean over its complete sessions a thick line
// with points, the legend (first panel) naming the subjects' means. A subject whose sessions
// were swept at different ε lists gets no mean (a warning says so).
constexpr std::size_t kLegendSessionLines = 4;

std::string SubjectOf(const DrawnLine& l) {
  return l.subject.empty() ? std::string("(no subject)") : l.subject;
}
std::string VariantOf(const DrawnLine& l) { return l.mode + ", " + l.coordinator; }

// The subjects and variants (mode, coordinator) of the lines, in order of first appearance,
// and each variant's legend tag: its coordinator, with the mode where modes differ too.
struct SessionGroups {
  std::vector<std::string> subjects, variants, variant_tag;

  explicit SessionGroups(const std::vector<DrawnLine>& lines) {
    bool modes_differ = false;
    for (const DrawnLine& l : lines) {
      IndexOf(subjects, SubjectOf(l));
      IndexOf(variants, VariantOf(l));
      modes_differ = modes_differ || l.mode != lines.front().mode;
    }
    for (const std::string& v : variants) {
      variant_tag.push_back(modes_differ ? v : v.substr(v.find(", ") + 2));
    }
  }
  static std::size_t IndexOf(std::vector<std::string>& list, const std::string& v) {
    const auto it = std::find(list.begin(), list.end(), v);
    if (it != list.end()) return static_cast<std::size_t>(it - list.begin());
    list.push_back(v);
    return list.size() - 1;
  }
  std::size_t Subject(const DrawnLine& l) const {
    return static_cast<std::size_t>(std::find(subjects.begin(), subjects.end(), SubjectOf(l)) -
                                    subjects.begin());
  }
  std::size_t Variant(const DrawnLine& l) const {
    return static_cast<std::size_t>(std::find(variants.begin(), variants.end(), VariantOf(l)) -
                                    variants.begin());
  }
};

// A subject's mean line: per subject and variant, over its complete sessions at one ε list.
struct SubjectMean {
  std::size_t subject = 0, variant = 0, sessions = 0;
  std::vector<double> eps;
  std::vector<std::vector<double>> value;  // [metric][k]
};

// The means of every subject and variant that has complete sessions; a subject whose sessions
// were swept at different ε lists gets none and a warning.
std::vector<SubjectMean> SubjectMeans(const std::vector<DrawnLine>& lines,
                                      const SessionGroups& groups, std::size_t metrics,
                                      std::vector<std::string>& warnings) {
  std::vector<SubjectMean> means;
  for (std::size_t s = 0; s < groups.subjects.size(); ++s) {
    for (std::size_t v = 0; v < groups.variants.size(); ++v) {
      std::vector<const DrawnLine*> members;
      for (const DrawnLine& l : lines) {
        if (groups.Subject(l) == s && groups.Variant(l) == v && l.complete) members.push_back(&l);
      }
      if (members.empty()) continue;
      bool same_eps = true;
      for (const DrawnLine* l : members) same_eps = same_eps && l->eps == members.front()->eps;
      if (!same_eps) {
        warnings.push_back("subject " + groups.subjects[s] + " (" + groups.variants[v] +
                           "): its sessions were swept at different ε lists: no mean "
                           "drawn, only its sessions");
        continue;
      }
      SubjectMean m{s, v, members.size(), members.front()->eps, {}};
      for (std::size_t d = 0; d < metrics; ++d) {
        std::vector<double> mean;
        for (std::size_t k = 0; k < m.eps.size(); ++k) {
          std::vector<double> x;
          for (const DrawnLine* l : members) x.push_back(l->value[d][k]);
          mean.push_back(MeanSd(x).first);
        }
        m.value.push_back(std::move(mean));
      }
      means.push_back(std::move(m));
    }
  }
  return means;
}

// Metric d's panel: each session a thin translucent line in its subject's colour (dashes:
// variant; dotted: not complete), each subject mean a thick line named in the legend.
Panel ManySessionPanel(const MetricDef& def, std::size_t d, const std::vector<DrawnLine>& lines,
                       const SessionGroups& groups, const std::vector<SubjectMean>& means) {
  constexpr LineStyle kStyles[] = {LineStyle::kSolid, LineStyle::kDashed, LineStyle::kDashDot,
                                   LineStyle::kDotted};
  auto one = [&](const std::vector<double>& eps, const std::vector<double>& values) {
    SweepMetric sm{"", def.quantity, def.unit, def.scale, values};
    return std::move(SweepFigure(eps, {sm}, "").panels.front().series.front());
  };
  Panel panel =
      SweepFigure(lines.front().eps,
                  {SweepMetric{"", def.quantity, def.unit, def.scale, lines.front().value[d]}}, "")
          .panels.front();
  panel.series.clear();
  panel.title = def.label;
  panel.legend = LegendLocation::kNone;
  for (const DrawnLine& l : lines) {
    Series s = one(l.eps, l.value[d]);
    s.point_markers = false;
    s.width_pt = 0.6;
    s.color = palette::SeriesColor(groups.Subject(l)).WithAlpha(0.45);
    s.style = l.complete ? kStyles[groups.Variant(l) % 4] : LineStyle::kDotted;
    panel.series.push_back(std::move(s));
  }
  const bool several_variants = groups.variants.size() > 1;
  for (const SubjectMean& m : means) {
    Series s = one(m.eps, m.value[d]);
    s.width_pt = 2.2;
    s.color = palette::SeriesColor(m.subject);
    s.style = kStyles[m.variant % 4];
    s.label = groups.subjects[m.subject] + " mean" +
              (several_variants ? " (" + groups.variant_tag[m.variant] + ")" : "");
    panel.series.push_back(std::move(s));
  }
  return panel;
}

FigureSet ManySessionFigures(const std::vector<DrawnLine>& lines, const std::string& source,
                             FigureSet set) {
  const std::vector<MetricDef>& defs = Metrics();
  const SessionGroups groups(lines);
  const std::vector<SubjectMean> means = SubjectMeans(lines, groups, defs.size(), set.warnings);
  const bool any_incomplete =
      std::any_of(lines.begin(), lines.end(), [](const DrawnLine& l) { return !l.complete; });
  const std::string shared = SharedTag(lines);
  const std::string what =
      std::to_string(lines.size()) + " session lines of " + std::to_string(groups.subjects.size()) +
      (groups.subjects.size() == 1 ? " subject" : " subjects") + " (thin: sessions" +
      (any_incomplete ? ", dotted: not complete" : "") + "; thick: subject means)";
  const std::string of = " (" + (shared.empty() ? "" : shared + "; ") + source + ")";
  Figure tracking, coordination;
  tracking.title = "Tracking error vs tolerance ε, " + what + of;
  coordination.title = "Coordination vs tolerance ε, " + what + of;
  tracking.cols = 4;
  coordination.cols = 3;
  for (std::size_t d = 0; d < defs.size(); ++d) {
    Figure& figure = defs[d].tracking ? tracking : coordination;
    figure.panels.push_back(ManySessionPanel(defs[d], d, lines, groups, means));
  }
  PlaceOneLegend(tracking);
  PlaceOneLegend(coordination);
  PadEpsilonRange(tracking);
  PadEpsilonRange(coordination);
  set.figures.push_back({"sweep_tracking", std::move(tracking)});
  set.figures.push_back({"sweep_coordination", std::move(coordination)});
  return set;
}

}  // namespace

FigureSet SweepFigures(const std::vector<SummaryRow>& rows, const std::string& source,
                       const SweepOptions& options) {
  FigureSet set;
  const std::vector<DrawnLine> lines = DrawnLines(rows, source, options, set.warnings);
  if (options.grouping == SweepGrouping::kSession && lines.size() > kLegendSessionLines) {
    return ManySessionFigures(lines, source, std::move(set));
  }
  const std::vector<MetricDef>& defs = Metrics();
  const std::string shared = SharedTag(lines);
  const char* what = options.grouping == SweepGrouping::kSubject
                         ? ", mean ± SD over each subject's sessions"
                     : options.grouping == SweepGrouping::kCohort ? ", mean ± SD over sessions"
                                                                  : "";
  const std::string of =
      what + std::string(" (") + (shared.empty() ? "" : shared + "; ") + source + ")";
  Figure tracking, coordination;
  for (std::size_t g = 0; g < lines.size(); ++g) {
    const DrawnLine& l = lines[g];
    const std::string tag = LineTag(lines, l);
    std::vector<SweepMetric> track, coord_metrics;
    for (std::size_t m = 0; m < defs.size(); ++m) {
      SweepMetric sm{defs[m].label + tag, defs[m].quantity,
                     defs[m].unit,        defs[m].scale,
                     l.value[m],          l.spread.empty() ? std::vector<double>{} : l.spread[m]};
      (defs[m].tracking ? track : coord_metrics).push_back(std::move(sm));
    }
    Figure ft = SweepFigure(l.eps, track, "Tracking error vs tolerance ε" + of);
    Figure fc = SweepFigure(l.eps, coord_metrics, "Coordination vs tolerance ε" + of);
    // Later lines join the first one's panels: each group of three lines its own colours,
    // within it one dash per line (an incomplete line always dotted); a metric's ±SD bars
    // (the unlabelled series after it) take its colour, solid.
    for (auto [merged, part] : {std::pair{&tracking, &ft}, std::pair{&coordination, &fc}}) {
      for (Panel& p : part->panels) {
        std::size_t n = 0;
        for (const Series& s : p.series) n += s.label.empty() ? 0 : 1;
        std::size_t k = 0;
        for (Series& s : p.series) {
          const bool bars = s.label.empty();
          if (!bars) ++k;
          s.color = palette::SeriesColor((k - 1) + n * (g / 3));
          if (bars) continue;
          if (g % 3 == 1) s.style = LineStyle::kDashed;
          if (g % 3 == 2 || !l.complete) s.style = LineStyle::kDotted;
        }
      }
      if (g == 0) {
        *merged = std::move(*part);
      } else {
        for (std::size_t p = 0; p < merged->panels.size(); ++p) {
          for (Series& s : part->panels[p].series) merged->panels[p].series.push_back(std::move(s));
        }
      }
    }
  }
  PadEpsilonRange(tracking);
  PadEpsilonRange(coordination);
  set.figures.push_back({"sweep_tracking", std::move(tracking)});
  set.figures.push_back({"sweep_coordination", std::move(coordination)});
  return set;
}

FigureSet SweepFigures(const std::vector<SummaryRow>& rows, const std::string& source,
                       bool include_incomplete) {
  return SweepFigures(rows, source, SweepOptions{SweepGrouping::kSession, include_incomplete});
}

// ---------------------------------------------------------------------------------------
// The cohort table.

namespace {

CohortTableRow TableRow(const std::vector<SummaryRow>& rows, const LineGroup& g,
                        double threshold_frac) {
  CohortTableRow t;
  t.subject = g.subject;
  t.subject_group = g.subject_group;
  t.mode = g.mode;
  t.coordinator = g.coordinator;
  t.sessions = static_cast<int>(g.sessions.size());
  t.epsilon_m = g.eps;
  auto worst_outside = [&](std::size_t k) {
    double worst = 0.0;
    for (const SessionLine* s : g.sessions) {
      const double f = rows[s->rows[k]].frac_outside;
      worst = std::isnan(f) ? f : std::max(worst, f);
      if (std::isnan(worst)) return worst;  // unknown is never below the threshold
    }
    return worst;
  };
  // From the largest ε down: the last ε of an unbroken run of ε below the threshold.
  std::size_t at = g.eps.size() - 1;
  for (std::size_t k = g.eps.size(); k-- > 0;) {
    if (!(worst_outside(k) < threshold_frac)) break;
    t.epsilon_below_m = g.eps[k];
    at = k;
  }
  t.at_epsilon_m = g.eps[at];
  double engaged = 0.0;
  for (const SessionLine* s : g.sessions) {
    const SummaryRow& r = rows[s->rows[at]];
    t.max_e_a_m = std::max(t.max_e_a_m, r.max_e_a);
    engaged += r.engaged_frac;
  }
  t.engaged_frac_mean = engaged / static_cast<double>(g.sessions.size());
  t.outside_frac_max = worst_outside(at);
  return t;
}

std::string Mm(double m) { return Fmt(MToMm(m), "%.4g"); }
std::string Percent(double f) { return Fmt(100.0 * f, "%.3g"); }

// A fraction compared with `threshold` (outside_percent against threshold_percent, which is
// printed as given, ThresholdPercent), in %: 3 significant digits, more where 3 would put it on
// the other side of the threshold or on it (0.99951 % under a 1 % threshold prints 0.99951,
// not 1).
std::string ThresholdPercent(double f) { return Fmt(100.0 * f, "%.10g"); }

std::string PercentAgainst(double f, double threshold) {
  const std::string at_threshold = ThresholdPercent(threshold);
  for (int digits = 3; digits <= 17; ++digits) {
    char format[16];
    std::snprintf(format, sizeof format, "%%.%dg", digits);
    const std::string text = Fmt(100.0 * f, format);
    const double shown = std::strtod(text.c_str(), nullptr) / 100.0;
    if (!std::isfinite(f) ||
        ((shown < threshold) == (f < threshold) && (f == threshold || text != at_threshold))) {
      return text;
    }
  }
  return Fmt(100.0 * f, "%.17g");
}

struct TableCells {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

TableCells Cells(const CohortTable& table) {
  TableCells c;
  c.header = {"subject",           "subject_group",    "mode",           "coordinator",
              "sessions",          "epsilons",         "epsilon_min_mm", "epsilon_max_mm",
              "threshold_percent", "epsilon_below_mm", "at_epsilon_mm",  "max_eA_mm",
              "engaged_percent",   "outside_percent",  "summary"};
  for (const CohortTableRow& r : table.rows) {
    c.rows.push_back({r.subject, r.subject_group, r.mode, r.coordinator, std::to_string(r.sessions),
                      std::to_string(r.epsilon_m.size()), Mm(r.epsilon_m.front()),
                      Mm(r.epsilon_m.back()), ThresholdPercent(table.threshold_frac),
                      r.epsilon_below_m ? Mm(*r.epsilon_below_m) : "none", Mm(r.at_epsilon_m),
                      Mm(r.max_e_a_m), Percent(r.engaged_frac_mean),
                      PercentAgainst(r.outside_frac_max, table.threshold_frac), table.source});
  }
  return c;
}

}  // namespace

CohortTable MakeCohortTable(const std::vector<SummaryRow>& rows, const std::string& source,
                            double threshold_frac) {
  if (!(threshold_frac > 0.0 && threshold_frac <= 1.0)) {
    throw Error(ExitCode::kUsage,
                "the threshold must be in (0, 100] %, got " + Fmt(100.0 * threshold_frac) + " %");
  }
  CohortTable table;
  table.source = source;
  table.threshold_frac = threshold_frac;
  const std::vector<SessionLine> lines = GroupSessionLines(
      rows, source, false,
      "the cohort table takes complete runs only: complete or leave out the others",
      table.warnings);
  for (const LineGroup& g : GroupForMeans(rows, lines, true, source)) {
    table.rows.push_back(TableRow(rows, g, threshold_frac));
  }
  try {
    for (const LineGroup& g : GroupForMeans(rows, lines, false, source)) {
      table.rows.push_back(TableRow(rows, g, threshold_frac));
    }
  } catch (const Error& e) {
    if (e.code() != ExitCode::kDataError) throw;
    table.warnings.push_back(std::string("no (all) rows: ") + e.what());
  }
  return table;
}

std::string FormatCohortCsv(const CohortTable& table) {
  const TableCells c = Cells(table);
  std::string out;
  auto line = [&](const std::vector<std::string>& fields) {
    for (std::size_t i = 0; i < fields.size(); ++i) {
      out += (i ? "," : "") + session::CsvField(fields[i]);
    }
    out += "\n";
  };
  line(c.header);
  for (const auto& r : c.rows) line(r);
  return out;
}

std::string FormatCohortMarkdown(const CohortTable& table) {
  const TableCells c = Cells(table);
  std::string out = "# Cohort table of " + table.source + "\n\nPer subject, mode and " +
                    "coordinator: `epsilon_below_mm` is the smallest swept ε from which on (at "
                    "it and every larger swept ε) every session of the subject spends less than " +
                    ThresholdPercent(table.threshold_frac) +
                    " % of its time with |e_A| > ε (`none`: no swept ε does). `max_eA_mm` (max "
                    "over sessions), `engaged_percent` (mean) and `outside_percent` (worst "
                    "session) are at `at_epsilon_mm`: that ε, or the largest swept ε when none. "
                    "Subject `(all)`: every session of the summary.\n\n";
  auto line = [&](const std::vector<std::string>& fields) {
    out += "|";
    for (const std::string& f : fields) {
      std::string cell = f;
      for (std::size_t p = 0; (p = cell.find('|', p)) != std::string::npos; p += 2)
        cell.replace(p, 1, "\\|");
      out += " " + cell + " |";
    }
    out += "\n";
  };
  line(c.header);
  out += "|";
  for (std::size_t i = 0; i < c.header.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& r : c.rows) line(r);
  for (const std::string& w : table.warnings) out += "\nWarning: " + w + "\n";
  return out;
}

}  // namespace fhc::plot
