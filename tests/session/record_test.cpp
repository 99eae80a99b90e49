// The column table against DESIGN §8's list, every column against the struct field it names,
// and the CSV row codec against itself on adversarial values.
#include "fhc/session/record.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "session_test_util.h"

namespace fhc::session {
namespace {

using ::testing::HasSubstr;

// DESIGN §8 lists the columns; this is that list typed from the brief, not from
// the implementation, so a renamed or forgotten column fails here.
std::vector<std::string> DesignColumnNames() {
  std::vector<std::string> names = {"t", "tick"};
  for (const char* r : {"r1_", "r2_"}) {
    for (const char* c : {"q1", "q2", "counts1", "counts2", "qref1", "qref2", "u1", "u2", "x", "y",
                          "xd", "yd", "xref", "yref"}) {
      names.push_back(std::string(r) + c);
    }
  }
  for (const char* c :
       {"eA_x",         "eA_y",         "R1_x",        "R1_y",       "R2_x",         "R2_y",
        "engaged_x",    "engaged_y",    "latency_us",  "busy_us",    "overruns",     "fault",
        "true_r1_q1",   "true_r1_q2",   "true_r2_q1",  "true_r2_q2", "true_r1_tau1", "true_r1_tau2",
        "true_r2_tau1", "true_r2_tau2", "true_arm_q1", "true_arm_q2"}) {
    names.push_back(c);
  }
  return names;
}

TEST(Columns, AreExactlyTheDesignListInOrderWithTruthLast) {
  std::vector<std::string> names;
  for (const Column& c : Columns(true)) names.push_back(c.name);
  EXPECT_EQ(names, DesignColumnNames());
  EXPECT_EQ(ColumnCount(false), names.size() - 10) << "ten sim-truth columns";
  for (const Column& c : Columns(false)) EXPECT_FALSE(c.sim_truth) << c.name;
  for (std::size_t i = ColumnCount(false); i < ColumnCount(true); ++i) {
    EXPECT_TRUE(Columns(true)[i].sim_truth) << Columns(true)[i].name;
  }
}

TEST(Columns, CoverEveryByteOfTheRecordOnce) {
  // Every TickRecord field is an 8-byte cell; a cell no column points at would be silently
  // dropped by the writer, two columns on one cell would duplicate data.
  std::set<std::size_t> offsets;
  for (const Column& c : Columns(true)) {
    EXPECT_EQ(c.offset % 8, 0u) << c.name;
    EXPECT_LT(c.offset, sizeof(TickRecord)) << c.name;
    EXPECT_TRUE(offsets.insert(c.offset).second) << c.name << " shares a field";
  }
  EXPECT_EQ(offsets.size() * 8, sizeof(TickRecord));
}

TEST(Columns, EachNamesTheFieldItSaysAndHasTheDesignUnit) {
  TickRecord r = testing_util::DistinctRecord();
  struct Expect {
    const char* name;
    double value;
    const char* unit;
  };
  const Expect expects[] = {
      {"t", r.t, "s"},
      {"tick", static_cast<double>(r.tick), "1"},
      {"r1_q1", r.robot[0].q[0], "rad"},
      {"r1_q2", r.robot[0].q[1], "rad"},
      {"r2_q1", r.robot[1].q[0], "rad"},
      {"r1_counts2", static_cast<double>(r.robot[0].counts[1]), "count"},
      {"r2_counts1", static_cast<double>(r.robot[1].counts[0]), "count"},
      {"r2_qref2", r.robot[1].qref[1], "rad"},
      {"r1_u1", r.robot[0].u[0], "V"},
      {"r2_u2", r.robot[1].u[1], "V"},
      {"r1_x", r.robot[0].x[0], "m"},
      {"r2_y", r.robot[1].x[1], "m"},
      {"r1_yd", r.robot[0].xd[1], "m"},
      {"r2_xd", r.robot[1].xd[0], "m"},
      {"r1_xref", r.robot[0].xref[0], "m"},
      {"r2_yref", r.robot[1].xref[1], "m"},
      {"eA_x", r.coord.e_a[0], "m"},
      {"eA_y", r.coord.e_a[1], "m"},
      {"R1_y", r.coord.r1[1], "m"},
      {"R2_x", r.coord.r2[0], "m"},
      {"engaged_y", static_cast<double>(r.coord.engaged[1]), "1"},
      {"latency_us", r.loop.latency_us, "us"},
      {"busy_us", r.loop.busy_us, "us"},
      {"overruns", static_cast<double>(r.loop.overruns), "1"},
      {"fault", static_cast<double>(r.loop.fault), "1"},
      {"true_r1_q2", r.truth.q[0][1], "rad"},
      {"true_r2_q1", r.truth.q[1][0], "rad"},
      {"true_r1_tau1", r.truth.tau[0][0], "N·m"},
      {"true_r2_tau2", r.truth.tau[1][1], "N·m"},
      {"true_arm_q1", r.truth.arm_q[0], "rad"},
      {"true_arm_q2", r.truth.arm_q[1], "rad"},
  };
  for (const Expect& e : expects) {
    const Column* c = FindColumn(e.name);
    ASSERT_NE(c, nullptr) << e.name;
    EXPECT_EQ(ColumnValue(r, *c), e.value) << e.name;
    EXPECT_EQ(c->unit, e.unit) << e.name;
    EXPECT_FALSE(c->meaning.empty()) << e.name;
  }
  EXPECT_EQ(FindColumn("r3_q1"), nullptr);
}

TEST(Columns, MarkdownTableHasOneRowPerColumn) {
  const std::string md = ColumnsMarkdown();
  EXPECT_EQ(md.rfind("| column | unit | meaning |\n|---|---|---|\n", 0), 0u);
  EXPECT_EQ(static_cast<std::size_t>(std::count(md.begin(), md.end(), '\n')),
            ColumnCount(true) + 2);
  EXPECT_THAT(md, HasSubstr("| `r1_q1` | rad | robot 1 joint 1 angle"));
  EXPECT_THAT(md, HasSubstr("| `true_r2_tau1` | N·m | sim truth: robot 2 joint 1 torque due to "
                            "the arm load |"));
  for (const Column& c : Columns(true)) {
    EXPECT_THAT(md, HasSubstr("| `" + c.name + "` | " + c.unit + " | " + c.meaning + " |\n"));
  }
}

TEST(CsvRow, RoundTripsAdversarialValuesBitForBit) {
  std::mt19937_64 rng(20080706);
  std::vector<const Column*> order;
  for (const Column& c : Columns(true)) order.push_back(&c);
  std::vector<char> buffer(MaxRowChars(order.size()));
  for (int trial = 0; trial < 2000; ++trial) {
    const TickRecord in = testing_util::RandomRecord(rng);
    char* end = FormatCsvRow(in, Columns(true), buffer.data());
    ASSERT_LE(static_cast<std::size_t>(end - buffer.data()), buffer.size());
    ASSERT_EQ(end[-1], '\n');
    TickRecord out{};
    ASSERT_EQ(ParseCsvRow(std::string_view(buffer.data(), end - buffer.data() - 1), order, out), -1)
        << std::string(buffer.data(), end);
    EXPECT_EQ(std::memcmp(&in, &out, sizeof in), 0) << std::string(buffer.data(), end);
  }
}

TEST(CsvRow, ReportsTheFirstBadField) {
  const Column* t = FindColumn("t");
  const Column* tick = FindColumn("tick");
  const Column* q = FindColumn("r1_q1");
  const std::vector<const Column*> order = {t, tick, q};
  TickRecord r{};
  EXPECT_EQ(ParseCsvRow("0.5,3,-1e-3", order, r), -1);
  EXPECT_EQ(r.tick, 3);
  EXPECT_EQ(r.robot[0].q[0], -1e-3);
  EXPECT_EQ(ParseCsvRow("0.5,3", order, r), 3) << "too few fields";
  EXPECT_EQ(ParseCsvRow("0.5,3,1,2", order, r), 3) << "too many fields";
  EXPECT_EQ(ParseCsvRow("0.5,,1", order, r), 1) << "empty field";
  EXPECT_EQ(ParseCsvRow("0.5,3.5,1", order, r), 1) << "fraction in an integer column";
  EXPECT_EQ(ParseCsvRow("0.5,3,1x", order, r), 2) << "trailing garbage";
  EXPECT_EQ(ParseCsvRow("abc,3,1", order, r), 0);
  EXPECT_EQ(ParseCsvRow("", order, r), 0);
}

}  // namespace
}  // namespace fhc::session
