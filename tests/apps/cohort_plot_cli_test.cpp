// Cohort figures and table, end to end on real sweeps: the test records sessions of two
// subjects with fhc-capture on the simulated rig (2 s, free-running), sweeps them with
// fhc-replay --manifest (signal mode), and checks
//  - fhc-plot sweep --group subject / cohort: each line is the mean over the group's
//    sessions with ±SD bars, by identities — a subject of two identical sessions (a copied
//    directory) has its session's values and SD 0; for two sessions a and b the sample SD
//    is |a − b|/√2; a single-session group draws no bar;
//  - refusals (exit 65, named): duplicate rows, means over sessions of different ε lists,
//    subject means of sessions without a subject;
//  - fhc-plot cohort: cohort.csv and cohort.md, each row checked against the definition on
//    the summary's own rows;
//  - --manifest: fhc-plot sweep/cohort check the summary covers exactly the manifest's
//    sessions and take each row's subject from it; fhc-plot session --manifest draws each
//    session as fhc-plot session does, into a directory of its own, with an index.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cli_process.h"
#include "fhc/plot/cohort.h"
#include "fhc/session/summary_csv.h"

namespace {

namespace fs = std::filesystem;
using fhc::plot::Figure;
using fhc::plot::FigureSet;
using fhc::plot::Series;
using fhc::plot::SweepGrouping;
using fhc::session::FormatSummaryCsv;
using fhc::session::ParseCsv;
using fhc::session::ReadSummaryCsv;
using fhc::session::SummaryRow;
using fhc::testing_cli::Slurp;
using ::testing::HasSubstr;

fs::path Root() {
  static const fs::path root = fhc::testing_cli::ScratchRoot("cohort_plot");
  return root;
}

fhc::testing_cli::Result Fhc(const std::string& tool, std::vector<std::string> args,
                             const std::string& tag) {
  return fhc::testing_cli::RunTool(Root(), tool, std::move(args), tag);
}

fs::path Capture(const std::string& rel, const std::string& subject, int seed) {
  const fs::path dir = Root() / "sessions" / rel;
  std::vector<std::string> args = {"--exercise",
                                   "elbow_flexion",
                                   "-d",
                                   "2",
                                   "--pace",
                                   "free",
                                   "-q",
                                   "--out",
                                   dir.string(),
                                   "--set",
                                   "sim.seed=" + std::to_string(seed)};
  if (!subject.empty()) {
    args.insert(args.end(), {"--set", "subject.id=" + subject, "--set", "subject.group=stroke"});
  }
  const auto r = Fhc("fhc-capture", args, "capture_" + subject + dir.filename().string());
  EXPECT_EQ(r.code, 0) << r.err;
  return dir;
}

// ε where the 2 s sessions' |e_A| (0.37-0.42 mm at most) spends from most to little of the
// time outside, so the table's thresholds land at different ε, or at none.
const std::string kEpsilons = "0.05,0.1,0.15,0.2,0.25,0.3";

class CohortPlot : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(Root());
    fs::create_directories(Root());
    Capture("p01/day1", "P01", 1);
    Capture("p01/day2", "P01", 2);
    const fs::path p02 = Capture("p02/day1", "P02", 3);
    // A second, identical session of P02: its subject mean must be the session itself.
    fs::copy(p02, Root() / "sessions" / "p02" / "copy", fs::copy_options::recursive);
    std::ofstream(Root() / "sessions" / "manifest.csv")
        << "session,subject\np01/day1,P01\np01/day2,P01\np02/day1,P02\np02/copy,P02\n";
    const auto r =
        Fhc("fhc-replay",
            {"--manifest", (Root() / "sessions" / "manifest.csv").string(), "-E", kEpsilons, "-c",
             "crisp,fuzzy", "--keep", "summary", "-q", "-o", (Root() / "sweep").string()},
            "sweep");
    ASSERT_EQ(r.code, 0) << r.err;
    rows_ = ReadSummaryCsv(Root() / "sweep" / "summary.csv");
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }

  // The rows of one session (by its run directory's prefix) and coordinator, by ε.
  static std::vector<SummaryRow> RowsOf(const std::string& session, const std::string& coord) {
    std::vector<SummaryRow> out;
    for (const SummaryRow& r : rows_) {
      if (r.session == session && r.coordinator == coord) out.push_back(r);
    }
    return out;
  }
  static inline std::vector<SummaryRow> rows_;
};

// The series labelled `label` in the panel of `figure` that has it, and the unlabelled series
// right after it (its ±SD bars), or nullptr.
std::pair<const Series*, const Series*> Find(const Figure& figure, const std::string& label) {
  for (const auto& p : figure.panels) {
    for (std::size_t i = 0; i < p.series.size(); ++i) {
      if (p.series[i].label != label) continue;
      const Series* bars =
          i + 1 < p.series.size() && p.series[i + 1].label.empty() ? &p.series[i + 1] : nullptr;
      return {&p.series[i], bars};
    }
  }
  return {nullptr, nullptr};
}

TEST_F(CohortPlot, SubjectLinesAreMeansOfTheirSessionsWithSdBars) {
  ASSERT_EQ(rows_.size(), 4u * 2u * 6u);
  const FigureSet set =
      fhc::plot::SweepFigures(rows_, "summary.csv", {SweepGrouping::kSubject, false});
  const Figure& coordination = set.figures[1].figure;
  EXPECT_THAT(coordination.title,
              HasSubstr("mean ± SD over each subject's sessions (signal replay; summary.csv)"));
  for (const std::string coord : {"crisp", "fuzzy"}) {
    // P02: two copies of one session — the mean is the session, the SD 0.
    auto [p02, p02_bars] = Find(coordination, "max |e_A| (P02, 2 sessions, " + coord + ")");
    ASSERT_NE(p02, nullptr) << coord;
    ASSERT_NE(p02_bars, nullptr);
    const std::vector<SummaryRow> day1 = RowsOf("p02_day1", coord);
    ASSERT_EQ(day1.size(), 6u);
    for (std::size_t k = 0; k < day1.size(); ++k) {
      EXPECT_DOUBLE_EQ(p02->x[k], day1[k].epsilon_m * 1e3);
      EXPECT_DOUBLE_EQ(p02->y[k], day1[k].max_e_a * 1e3);
      EXPECT_DOUBLE_EQ(p02_bars->y[3 * k], p02->y[k]);  // SD 0: the bar has no length
      EXPECT_DOUBLE_EQ(p02_bars->y[3 * k + 1], p02->y[k]);
    }
    // P01: two different sessions a, b — mean (a + b)/2 and sample SD |a − b|/√2.
    auto [p01, p01_bars] = Find(coordination, "max |e_A| (P01, 2 sessions, " + coord + ")");
    ASSERT_NE(p01, nullptr);
    const std::vector<SummaryRow> a = RowsOf("p01_day1", coord), b = RowsOf("day2", coord);
    ASSERT_EQ(a.size(), 6u);
    ASSERT_EQ(b.size(), 6u);
    bool differ = false;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const double mean = 0.5 * (a[k].max_e_a + b[k].max_e_a) * 1e3;
      const double sd = std::abs(a[k].max_e_a - b[k].max_e_a) * 1e3 / std::sqrt(2.0);
      differ = differ || sd > 0.0;
      // Rounding of two sums and a square root: a few ulps of mm-sized values.
      EXPECT_NEAR(p01->y[k], mean, 1e-12);
      EXPECT_NEAR(p01_bars->y[3 * k + 1] - p01_bars->y[3 * k], 2.0 * sd, 1e-12);
      EXPECT_TRUE(std::isnan(p01_bars->y[3 * k + 2]));  // bars are separate segments
    }
    EXPECT_TRUE(differ) << "two free-running captures should not be identical";
  }
  // The cohort: every session per coordinator; its mean lies within the sessions' range.
  const FigureSet cohort =
      fhc::plot::SweepFigures(rows_, "summary.csv", {SweepGrouping::kCohort, false});
  auto [all, all_bars] = Find(cohort.figures[1].figure, "|e_A| > ε (fuzzy)");
  EXPECT_THAT(cohort.figures[1].figure.title,
              HasSubstr("(cohort of 4 sessions, signal replay; summary.csv)"));
  ASSERT_NE(all, nullptr);
  ASSERT_NE(all_bars, nullptr);
  for (std::size_t k = 0; k < all->y.size(); ++k) {
    double lo = 1e9, hi = -1e9;
    for (const std::string s : {"p01_day1", "day2", "p02_day1", "copy"}) {
      const double v = RowsOf(s, "fuzzy")[k].frac_outside * 100.0;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    EXPECT_GE(all->y[k], lo - 1e-12);
    EXPECT_LE(all->y[k], hi + 1e-12);
  }
}

// More than 4 session lines: one panel per metric, each session a thin unlabelled line, each
// subject's mean a labelled thick one — by identities: P02's two identical sessions average to
// the session itself, P01's two to (a + b)/2; one legend per figure; the ε axis padded past
// the first and last ε.
TEST_F(CohortPlot, ManySessionLinesAreSmallMultiplesWithSubjectMeans) {
  const FigureSet set =
      fhc::plot::SweepFigures(rows_, "summary.csv", {SweepGrouping::kSession, false});
  ASSERT_EQ(set.figures.size(), 2u);
  const Figure& tracking = set.figures[0].figure;
  const Figure& coordination = set.figures[1].figure;
  EXPECT_EQ(tracking.panels.size(), 8u);
  EXPECT_EQ(coordination.panels.size(), 5u);
  EXPECT_THAT(coordination.title,
              HasSubstr("8 session lines of 2 subjects (thin: sessions; thick: subject means)"));
  for (const Figure* f : {&tracking, &coordination}) {
    int legends = 0;
    for (const auto& p : f->panels) {
      legends += p.legend == fhc::plot::LegendLocation::kNone ? 0 : 1;
      std::size_t thin = 0, labelled = 0;
      for (const Series& s : p.series) (s.label.empty() ? thin : labelled) += 1;
      EXPECT_EQ(thin, 8u) << p.title;
      EXPECT_EQ(labelled, 4u) << p.title;  // P01 and P02, crisp and fuzzy
      ASSERT_TRUE(p.x.min && p.x.max);
      EXPECT_LT(*p.x.min, 0.05);
      EXPECT_GT(*p.x.max, 0.3);
    }
    EXPECT_EQ(legends, 1);
  }
  const auto& panel = coordination.panels[0];  // max |e_A|
  EXPECT_EQ(panel.title, "max |e_A|");
  for (const std::string coord : {"crisp", "fuzzy"}) {
    const Series* p02 = nullptr;
    const Series* p01 = nullptr;
    for (const Series& s : panel.series) {
      if (s.label == "P02 mean (" + coord + ")") p02 = &s;
      if (s.label == "P01 mean (" + coord + ")") p01 = &s;
    }
    ASSERT_NE(p02, nullptr);
    ASSERT_NE(p01, nullptr);
    const auto day1 = RowsOf("p02_day1", coord), a = RowsOf("p01_day1", coord),
               b = RowsOf("day2", coord);
    for (std::size_t k = 0; k < day1.size(); ++k) {
      EXPECT_DOUBLE_EQ(p02->y[k], day1[k].max_e_a * 1e3);
      EXPECT_NEAR(p01->y[k], 0.5 * (a[k].max_e_a + b[k].max_e_a) * 1e3, 1e-12);
    }
  }
  // Few lines keep the legend form, padded too.
  std::vector<SummaryRow> two;
  for (const SummaryRow& r : rows_) {
    if (r.coordinator == "fuzzy" && r.subject_id == "P01") two.push_back(r);
  }
  const FigureSet few = fhc::plot::SweepFigures(two, "p01.csv", {SweepGrouping::kSession, false});
  EXPECT_EQ(few.figures[1].figure.panels.size(), 4u);  // the legend form: shared panels
  for (const auto& p : few.figures[1].figure.panels) {
    ASSERT_TRUE(p.x.min && p.x.max);
    EXPECT_LT(*p.x.min, 0.05);
    EXPECT_GT(*p.x.max, 0.3);
  }
}

TEST_F(CohortPlot, CliDrawsEachGroupingAndRefusesWhatItCannotGroup) {
  const std::string csv = (Root() / "sweep" / "summary.csv").string();
  // 2 subjects × 2 coordinators × 4 metrics in a legend: 2400×1600 px fits them; the
  // per-session lines of this summary (8 × 4) do not at any size, and are refused (64) by
  // the text check rather than drawn unreadable.
  for (const std::string group : {"subject", "cohort"}) {
    const fs::path out = Root() / ("fig_" + group);
    const auto r =
        Fhc("fhc-plot", {"sweep", csv, "--group", group, "--size", "2400x1600", "-o", out.string()},
            "plot_" + group);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::file_size(out / "sweep_coordination.png") > 10000) << group;
    EXPECT_TRUE(fs::exists(out / "sweep_tracking.svg")) << group;
  }
  // The summary twice: each (session, coordinator, ε) has two rows.
  const fs::path twice = Root() / "twice.csv";
  {
    const std::string text = Slurp(csv);
    std::ofstream(twice) << text << text.substr(text.find('\n') + 1);
  }
  for (const std::string group : {"session", "subject", "cohort"}) {
    const auto r =
        Fhc("fhc-plot",
            {"sweep", twice.string(), "--group", group, "-o", (Root() / "fig_twice").string()},
            "plot_twice_" + group);
    EXPECT_EQ(r.code, 65) << group;
    EXPECT_THAT(r.err, HasSubstr("cannot group rows")) << group;
  }
  // P02 swept at other ε, its summary appended to P01's: subjects can be averaged, the cohort
  // cannot.
  std::ofstream(Root() / "sessions" / "p01.csv") << "session,subject\np01/day1,P01\np01/day2,P01\n";
  std::ofstream(Root() / "sessions" / "p02.csv") << "session,subject\np02/day1,P02\n";
  for (const auto& [name, eps] :
       std::map<std::string, std::string>{{"p01", kEpsilons}, {"p02", "0.1,0.2"}}) {
    const auto r = Fhc("fhc-replay",
                       {"--manifest", (Root() / "sessions" / (name + ".csv")).string(), "-E", eps,
                        "--keep", "summary", "-q", "-o", (Root() / ("sweep_" + name)).string()},
                       "sweep_" + name);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const fs::path mixed = Root() / "mixed.csv";
  {
    const std::string b = Slurp(Root() / "sweep_p02" / "summary.csv");
    std::ofstream(mixed) << Slurp(Root() / "sweep_p01" / "summary.csv")
                         << b.substr(b.find('\n') + 1);
  }
  auto r = Fhc("fhc-plot",
               {"sweep", mixed.string(), "--group", "subject", "-o",
                (Root() / "fig_mixed_subject").string()},
               "plot_mixed_subject");
  EXPECT_EQ(r.code, 0) << r.err;
  // Per session: P01's two sessions of the mixed summary.
  r = Fhc("fhc-plot",
          {"sweep", (Root() / "sweep_p01" / "summary.csv").string(), "-o",
           (Root() / "fig_session").string()},
          "plot_session");
  EXPECT_EQ(r.code, 0) << r.err;
  // 8 session lines: small multiples instead of a legend that does not fit.
  r = Fhc("fhc-plot", {"sweep", csv, "--group", "session", "-o", (Root() / "fig_all").string()},
          "plot_session_all");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::file_size(Root() / "fig_all" / "sweep_coordination.png") > 10000);
  r = Fhc(
      "fhc-plot",
      {"sweep", mixed.string(), "--group", "cohort", "-o", (Root() / "fig_mixed_cohort").string()},
      "plot_mixed_cohort");
  EXPECT_EQ(r.code, 65);
  // Both sessions are 'day1' in their own sweeps: the message names them by their paths.
  EXPECT_THAT(r.err, HasSubstr("p01/day1' and session '"));
  EXPECT_THAT(r.err, HasSubstr("p02/day1' (signal, fuzzy): they were swept at different"));
  EXPECT_THAT(
      r.err, HasSubstr("swept at different ε (0.05, 0.1, 0.15, 0.2, 0.25, 0.3 mm vs 0.1, 0.2 mm)"));
  EXPECT_FALSE(fs::exists(Root() / "fig_mixed_cohort" / "sweep_tracking.png"));
  // The table makes its subject rows and leaves out the cohort row, saying why.
  r = Fhc("fhc-plot", {"cohort", mixed.string(), "-q", "-o", (Root() / "table_mixed").string()},
          "table_mixed");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("warning: no (all) rows: "));

  // Sessions without a subject: no subject means, but a cohort mean.
  const fs::path anonymous = Capture("anon/day1", "", 4);
  const fs::path anon_out = Root() / "sweep_anon";
  ASSERT_EQ(
      Fhc("fhc-replay",
          {anonymous.string(), "-E", "1,2", "-q", "--keep", "summary", "-o", anon_out.string()},
          "sweep_anon")
          .code,
      0);
  const std::string anon_csv = (anon_out / "summary.csv").string();
  r = Fhc("fhc-plot",
          {"sweep", anon_csv, "--group", "subject", "-o", (Root() / "fig_anon").string()},
          "plot_anon_subject");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("name no subject (empty subject_id)"));
  r = Fhc("fhc-plot", {"cohort", anon_csv, "-o", (Root() / "table_anon").string()}, "table_anon");
  EXPECT_EQ(r.code, 65);
  r = Fhc("fhc-plot",
          {"sweep", anon_csv, "--group", "cohort", "-o", (Root() / "fig_anon").string()},
          "plot_anon_cohort");
  EXPECT_EQ(r.code, 0) << r.err;

  r = Fhc("fhc-plot", {"sweep", csv, "--group", "patient", "-o", (Root() / "x").string()},
          "plot_bad_group");
  EXPECT_EQ(r.code, 64);
  EXPECT_THAT(r.err, HasSubstr("--group: unknown grouping 'patient'"));
  r = Fhc(
      "fhc-plot",
      {"sweep", csv, "--group", "subject", "--include-incomplete", "-o", (Root() / "x").string()},
      "plot_bad_incomplete");
  EXPECT_EQ(r.code, 64);
}

// cohort.csv as a map per row: column → cell.
std::vector<std::map<std::string, std::string>> ReadTable(const fs::path& file) {
  const auto records = ParseCsv(Slurp(file), file.string());
  std::vector<std::map<std::string, std::string>> rows;
  for (std::size_t i = 1; i < records.size(); ++i) {
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < records[0].fields.size(); ++c) {
      row[records[0].fields[c]] = records[i].fields.at(c);
    }
    rows.push_back(row);
  }
  return rows;
}

TEST_F(CohortPlot, CohortTableFollowsItsDefinitionOnTheSummaryRows) {
  const std::string csv = (Root() / "sweep" / "summary.csv").string();
  // Thresholds that put the answer at different ε of the list, and one no ε meets.
  for (const std::string threshold : {"1", "10%", "50", "0.0001"}) {
    const fs::path out = Root() / ("table_" + threshold);
    const auto r = Fhc("fhc-plot", {"cohort", csv, "--threshold", threshold, "-o", out.string()},
                       "table_" + threshold);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("# Cohort table of " + csv));
    EXPECT_EQ(Slurp(out / "cohort.md"), r.out);
    const double limit = std::stod(threshold) / 100.0;
    const auto table = ReadTable(out / "cohort.csv");
    ASSERT_EQ(table.size(), 6u) << "P01, P02 and (all), each crisp and fuzzy";
    for (const auto& row : table) {
      const std::string subject = row.at("subject"), coord = row.at("coordinator");
      // The sessions of the row, from the summary itself.
      std::map<double, std::vector<const SummaryRow*>> by_eps;
      for (const SummaryRow& s : rows_) {
        if (s.coordinator == coord && (subject == "(all)" || s.subject_id == subject)) {
          by_eps[s.epsilon_m].push_back(&s);
        }
      }
      EXPECT_EQ(row.at("sessions"), subject == "(all)" ? "4" : "2");
      EXPECT_EQ(row.at("epsilons"), "6");
      EXPECT_EQ(row.at("mode"), "signal");
      EXPECT_EQ(row.at("summary"), csv);
      auto below = [&](double eps) {
        for (const SummaryRow* s : by_eps.at(eps)) {
          if (!(s->frac_outside < limit)) return false;
        }
        return true;
      };
      // The definition: the smallest ε from which every larger ε is below the threshold too.
      std::optional<double> expected;
      for (auto it = by_eps.rbegin(); it != by_eps.rend() && below(it->first); ++it) {
        expected = it->first;
      }
      const double at = expected.value_or(by_eps.rbegin()->first);
      if (expected) {
        EXPECT_NEAR(std::stod(row.at("epsilon_below_mm")), *expected * 1e3, 1e-9)
            << subject << " " << coord << " at " << threshold;
      } else {
        EXPECT_EQ(row.at("epsilon_below_mm"), "none") << subject << " " << coord;
      }
      EXPECT_NEAR(std::stod(row.at("at_epsilon_mm")), at * 1e3, 1e-9);
      double max_e_a = 0, engaged = 0, outside = 0;
      for (const SummaryRow* s : by_eps.at(at)) {
        max_e_a = std::max(max_e_a, s->max_e_a);
        engaged += s->engaged_frac / static_cast<double>(by_eps.at(at).size());
        outside = std::max(outside, s->frac_outside);
      }
      // The table prints 4 (mm) and 3 (%) significant digits.
      EXPECT_NEAR(std::stod(row.at("max_eA_mm")), max_e_a * 1e3, 5e-4 * max_e_a * 1e3 + 1e-12);
      EXPECT_NEAR(std::stod(row.at("engaged_percent")), engaged * 100,
                  5e-3 * engaged * 100 + 1e-12);
      EXPECT_NEAR(std::stod(row.at("outside_percent")), outside * 100,
                  5e-3 * outside * 100 + 1e-12);
    }
  }
  // Thresholds a hair above a session's time outside ε: the table never prints a value under
  // the threshold as the threshold (3 significant digits would round it up to it).
  int hair = 0;
  for (const SummaryRow& row : rows_) {
    if (!(row.frac_outside > 0.0) || row.coordinator != "fuzzy" || ++hair > 8) continue;
    char t[64];
    std::snprintf(t, sizeof t, "%.10g", row.frac_outside * 100.0 * (1.0 + 3e-5));
    const fs::path out = Root() / "table_hair";
    const auto r =
        Fhc("fhc-plot", {"cohort", csv, "--threshold", t, "-q", "-o", out.string()}, "table_hair");
    ASSERT_EQ(r.code, 0) << r.err;
    for (const auto& line : ReadTable(out / "cohort.csv")) {
      EXPECT_EQ(line.at("threshold_percent"), t);
      const double outside = std::stod(line.at("outside_percent"));
      if (line.at("epsilon_below_mm") == "none") {
        EXPECT_GE(outside, std::stod(t)) << line.at("subject");
      } else {
        EXPECT_LT(outside, std::stod(t)) << line.at("subject") << " " << line.at("outside_percent");
      }
    }
  }
  // The thresholds chosen reach both answers: some ε, and none.
  const std::string strict = Slurp(Root() / "table_0.0001" / "cohort.csv");
  const std::string loose = Slurp(Root() / "table_50" / "cohort.csv");
  EXPECT_THAT(strict, HasSubstr(",none,"));
  EXPECT_THAT(loose, ::testing::Not(HasSubstr(",none,")));
  for (const std::string bad : {"0", "101", "x", "1%%", ""}) {
    const auto r =
        Fhc("fhc-plot", {"cohort", csv, "--threshold", bad, "-o", (Root() / "table_bad").string()},
            "table_bad");
    EXPECT_EQ(r.code, 64) << bad;
    EXPECT_THAT(r.err, HasSubstr("--threshold")) << bad;
  }
  EXPECT_EQ(Fhc("fhc-plot",
                {"cohort", (Root() / "none.csv").string(), "-o", (Root() / "table_none").string()},
                "table_missing")
                .code,
            66);
}

// --manifest with sweep and cohort: a summary whose subject column was lost is labelled by the
// manifest (the table then equals the original summary's, but for its source column); gaps,
// extra sessions and contradicting subjects are refused.
TEST_F(CohortPlot, ManifestLabelsSubjectsAndRefusesSummariesThatDoNotCoverIt) {
  const fs::path manifest = Root() / "sessions" / "manifest.csv";
  std::vector<SummaryRow> blank = rows_;
  for (SummaryRow& r : blank) r.subject_id.clear();
  const fs::path blank_csv = Root() / "blank.csv";
  std::ofstream(blank_csv) << FormatSummaryCsv(blank);
  auto r = Fhc("fhc-plot", {"cohort", blank_csv.string(), "-q", "-o", (Root() / "t0").string()},
               "manifest_blank");
  EXPECT_EQ(r.code, 65) << "no subjects without the manifest";
  r = Fhc("fhc-plot",
          {"cohort", blank_csv.string(), "--manifest", manifest.string(), "-q", "-o",
           (Root() / "t_manifest").string()},
          "manifest_cohort");
  ASSERT_EQ(r.code, 0) << r.err;
  r = Fhc("fhc-plot",
          {"cohort", (Root() / "sweep" / "summary.csv").string(), "-q", "-o",
           (Root() / "t_plain").string()},
          "manifest_plain");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto with = ReadTable(Root() / "t_manifest" / "cohort.csv");
  const auto plain = ReadTable(Root() / "t_plain" / "cohort.csv");
  ASSERT_EQ(with.size(), plain.size());
  for (std::size_t i = 0; i < with.size(); ++i) {
    auto a = with[i], b = plain[i];
    EXPECT_THAT(a.at("summary"), HasSubstr("(manifest " + manifest.string() + ")"));
    a.erase("summary");
    b.erase("summary");
    EXPECT_EQ(a, b) << "row " << i;
  }
  r = Fhc("fhc-plot",
          {"sweep", blank_csv.string(), "--manifest", manifest.string(), "--group", "subject",
           "--size", "2400x1600", "-o", (Root() / "fig_manifest").string()},
          "manifest_sweep");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(Slurp(Root() / "fig_manifest" / "sweep_coordination.svg"),
              HasSubstr("blank.csv, manifest manifest.csv)"));

  // Subjects swapped: the summary's rows contradict the manifest.
  const fs::path swapped = Root() / "sessions" / "swapped.csv";
  std::ofstream(swapped) << "session,subject\np01/day1,P02\np01/day2,P01\np02/day1,P02\n"
                            "p02/copy,P02\n";
  r = Fhc("fhc-plot",
          {"cohort", (Root() / "sweep" / "summary.csv").string(), "--manifest", swapped.string(),
           "-o", (Root() / "t_swapped").string()},
          "manifest_swapped");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err,
              HasSubstr("was swept as subject 'P01' but " + swapped.string() + ":2 says 'P02'"));
  // A session of the manifest without rows (a shard not merged): a gap.
  std::vector<SummaryRow> gap;
  for (const SummaryRow& row : rows_) {
    if (row.session != "copy") gap.push_back(row);
  }
  const fs::path gap_csv = Root() / "gap.csv";
  std::ofstream(gap_csv) << FormatSummaryCsv(gap);
  r = Fhc("fhc-plot",
          {"sweep", gap_csv.string(), "--manifest", manifest.string(), "--group", "cohort", "-o",
           (Root() / "fig_gap").string()},
          "manifest_gap");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("1 of 4 sessions of " + manifest.string() +
                               " have no rows in the summary (first: line 5, "));
  EXPECT_FALSE(fs::exists(Root() / "fig_gap" / "sweep_tracking.png"));
  // Sessions of the summary the manifest does not list.
  const fs::path part = Root() / "sessions" / "part.csv";
  std::ofstream(part) << "session,subject\np01/day1,P01\np01/day2,P01\n";
  r = Fhc("fhc-plot",
          {"cohort", (Root() / "sweep" / "summary.csv").string(), "--manifest", part.string(), "-o",
           (Root() / "t_part").string()},
          "manifest_extra");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("2 session(s) of the summary are not in " + part.string()));
  // The manifest's own errors: missing (66), a session that is not there (66), an unknown
  // column (65, with the nearest name).
  const std::string csv = (Root() / "sweep" / "summary.csv").string();
  r = Fhc("fhc-plot",
          {"sweep", csv, "--manifest", (Root() / "nothere.csv").string(), "-o",
           (Root() / "x").string()},
          "manifest_missing");
  EXPECT_EQ(r.code, 66);
  const fs::path lost = Root() / "sessions" / "lost.csv";
  std::ofstream(lost) << "session,subject\np01/day9,P01\n";
  r = Fhc("fhc-plot", {"sweep", csv, "--manifest", lost.string(), "-o", (Root() / "x").string()},
          "manifest_lost");
  EXPECT_EQ(r.code, 66);
  EXPECT_THAT(r.err, HasSubstr("lost.csv:2: session "));
  const fs::path typo = Root() / "sessions" / "typo.csv";
  std::ofstream(typo) << "session,subjet\np01/day1,P01\n";
  r = Fhc("fhc-plot", {"cohort", csv, "--manifest", typo.string(), "-o", (Root() / "x").string()},
          "manifest_typo");
  EXPECT_EQ(r.code, 65);
  EXPECT_THAT(r.err, HasSubstr("unknown column 'subjet'"));
}

// fhc-plot session --manifest: each session into its own directory, named as fhc-replay names
// its runs (two sessions named day1 apart), each file as fhc-plot session SESSION writes it,
// and an index.
TEST_F(CohortPlot, SessionManifestDrawsEachSessionIntoItsOwnDirectory) {
  const fs::path manifest = Root() / "sessions" / "two_day1.csv";
  std::ofstream(manifest) << "session,subject,tags\np01/day1,P01,baseline\np02/day1,P02,\"a;b\"\n";
  const fs::path out = Root() / "session_figs";
  auto r = Fhc("fhc-plot", {"session", "--manifest", manifest.string(), "-o", out.string()},
               "session_manifest");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path single = Root() / "session_single";
  r = Fhc("fhc-plot",
          {"session", (Root() / "sessions" / "p02" / "day1").string(), "-o", single.string()},
          "session_single");
  ASSERT_EQ(r.code, 0) << r.err;
  std::size_t compared = 0;
  for (const auto& f : fs::directory_iterator(single)) {
    if (f.path().extension() != ".svg") continue;
    EXPECT_EQ(Slurp(out / "p02_day1" / f.path().filename()), Slurp(f.path()))
        << f.path().filename();
    EXPECT_TRUE(fs::exists(out / "p01_day1" / f.path().filename()));
    ++compared;
  }
  EXPECT_GE(compared, 5u);
  const auto index = ParseCsv(Slurp(out / "index.csv"), "index.csv");
  ASSERT_EQ(index.size(), 3u);
  EXPECT_EQ(index[0].fields,
            (std::vector<std::string>{"id", "session", "subject", "tags", "figures"}));
  EXPECT_EQ(index[1].fields[0], "p01_day1");
  EXPECT_EQ(index[2].fields[0], "p02_day1");
  EXPECT_EQ(index[2].fields[2], "P02");
  EXPECT_EQ(index[2].fields[3], "a;b");
  EXPECT_THAT(index[1].fields[4], HasSubstr("connection_error"));
  EXPECT_THAT(Slurp(out / "index.md"),
              HasSubstr("[connection_error](p01_day1/connection_error.png)"));
  r = Fhc("fhc-plot",
          {"session", (Root() / "sessions" / "p02" / "day1").string(), "--manifest",
           manifest.string(), "-o", (Root() / "x").string()},
          "session_both");
  EXPECT_EQ(r.code, 64);
  r = Fhc("fhc-plot", {"session", "-o", (Root() / "x").string()}, "session_none");
  EXPECT_EQ(r.code, 64);
}

}  // namespace
