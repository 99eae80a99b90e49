// summary.csv, written and read by lib/session's one implementation: RFC 4180 quoting so any
// session name or note round-trips, numbers bit-exact, and malformed files refused with the
// file, line and column named.
#include "fhc/session/summary_csv.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "fhc/core/status.h"

namespace fhc::session {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

SummaryRow Row(const std::string& session, const std::string& note, double epsilon) {
  RunMetrics m;
  m.samples = 20000;
  for (int r = 0; r < 2; ++r) {
    for (int a = 0; a < 2; ++a) {
      m.rms_e[r][a] = 1e-4 * (1 + r + 0.1 * a) / 3.0;  // not short in decimal
      m.max_e[r][a] = 2.5e-3 + 1e-5 * (r + a);
    }
  }
  m.max_e_a = 3.25e-3;
  m.frac_outside = 0.0125;
  m.engaged_frac = 1.0 / 3.0;
  m.switches = 7;
  m.rms_r = 1.1e-4;
  SummaryRow row = SummaryRowOf(m);
  row.session = session;
  row.mode = "signal";
  row.coordinator = "fuzzy";
  row.epsilon_m = epsilon;
  row.run_dir = session + "-fuzzy-eps2.5mm";
  row.note = note;
  row.status = note.empty() ? "complete" : "safety_stop";
  row.cause = note;
  row.source = "/sessions/" + session;
  row.source_status = "complete";
  return row;
}

class SummaryCsv : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fhc_summary_csv_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

ExitCode CodeOf(const std::function<void()>& f, std::string* message) {
  try {
    f();
  } catch (const Error& e) {
    *message = e.what();
    return e.code();
  }
  return ExitCode::kOk;
}

TEST_F(SummaryCsv, HostileNamesAndNotesRoundTripWithEveryNumberBitExact) {
  const std::vector<SummaryRow> rows = {
      Row("plain", "", 2.5e-3),
      Row("a,b", "ε below the noise floor, 0 engagements", 1e-3),
      Row("say \"hi\"", "line one\nline two\r\nline three", 3e-3),
      Row(" padded ", "\"", 4e-3),
      Row("ünï,\"cödé\"\n", ",,", 5e-3),
  };
  const std::string text = FormatSummaryCsv(rows);
  const std::vector<SummaryRow> back = ReadSummaryCsv(Write("summary.csv", text));
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].session, rows[i].session) << i;
    EXPECT_EQ(back[i].note, rows[i].note) << i;
    EXPECT_EQ(back[i].mode, "signal");
    EXPECT_EQ(back[i].coordinator, "fuzzy");
    EXPECT_EQ(back[i].run_dir, rows[i].run_dir) << i;
    EXPECT_EQ(back[i].status, rows[i].status) << i;
    EXPECT_EQ(back[i].cause, rows[i].cause) << i;
    EXPECT_EQ(back[i].source, rows[i].source) << i;
    EXPECT_EQ(back[i].source_status, "complete") << i;
    EXPECT_EQ(back[i].Complete(), rows[i].note.empty()) << i;
    // Lengths go through mm and back: within one rounding of each conversion.
    EXPECT_NEAR(back[i].epsilon_m, rows[i].epsilon_m, 1e-18);
    for (int r = 0; r < 2; ++r) {
      for (int a = 0; a < 2; ++a) {
        EXPECT_NEAR(back[i].rms_e[r][a], rows[i].rms_e[r][a], 1e-19);
        EXPECT_NEAR(back[i].max_e[r][a], rows[i].max_e[r][a], 1e-18);
      }
    }
    // Dimensionless numbers are written in shortest round-trip form: bit-exact.
    EXPECT_EQ(back[i].engaged_frac, rows[i].engaged_frac);
    EXPECT_EQ(back[i].frac_outside, rows[i].frac_outside);
    EXPECT_EQ(back[i].switches, 7.0);
    EXPECT_EQ(back[i].samples, 20000.0);
  }
  // The reader scales the mm the file states by exactly 1e-3.
  EXPECT_EQ(back[0].max_e_a, 3.25 * 1e-3);
  EXPECT_EQ(back[0].epsilon_m, 2.5 * 1e-3);
}

// The row format fhc-replay has always written for ordinary names: nothing quoted, lengths
// in mm, ε rounded to 1 pm.
TEST_F(SummaryCsv, OrdinaryRowsAreUnquotedWithLengthsInMm) {
  SummaryRow row = Row("elbow", "", 2.5e-3);
  for (int r = 0; r < 2; ++r) {
    for (int a = 0; a < 2; ++a) row.rms_e[r][a] = row.max_e[r][a] = 1e-3;
  }
  row.engaged_frac = 0.25;
  row.epsilon_m = 0.1 * 0.025;  // 0.0025000000000000005: prints as 2.5
  row.status = "safety_stop";
  row.cause = "safety stop at t = 1.2 s (joint_speed)";
  row.source = "/data/p01/elbow";
  row.source_status = "complete";
  row.subject_id = "P01";
  row.subject_group = "stroke";
  const std::string text = FormatSummaryCsv(std::vector<SummaryRow>{row});
  EXPECT_EQ(text.substr(text.find('\n') + 1),
            "elbow,signal,fuzzy,2.5,1,1,1,1,1,1,1,1,3.25,0.0125,0.25,7,0.11,20000,"
            "elbow-fuzzy-eps2.5mm,,safety_stop,safety stop at t = 1.2 s (joint_speed),"
            "/data/p01/elbow,complete,P01,stroke\n");
  EXPECT_THAT(text, ::testing::StartsWith("session,mode,coordinator,epsilon_mm,rms_e1_x_mm,"));
  EXPECT_EQ(CsvField("a\"b"), "\"a\"\"b\"");
  EXPECT_EQ(CsvField("ab"), "ab");
}

TEST_F(SummaryCsv, MalformedFilesNameFileLineAndColumn) {
  const std::string good = FormatSummaryCsv(std::vector<SummaryRow>{Row("s", "n", 2e-3)});
  const std::string header = good.substr(0, good.find('\n') + 1);
  const std::string row = good.substr(good.find('\n') + 1);
  std::string message;
  auto code = [&](const std::string& name, const std::string& text) {
    return CodeOf([&] { ReadSummaryCsv(Write(name, text)); }, &message);
  };
  // A quoted note spanning two lines: the next row starts on line 4.
  const std::string two_line =
      "s,signal,fuzzy,2,1,1,1,1,1,1,1,1,1,0,0,0,1,5,d,\"a\nb\",complete,,/s,complete,,\n";
  std::string bad_row = row;
  bad_row.replace(bad_row.find(",0.0125,"), 8, ",abc,");
  EXPECT_EQ(code("nan.csv", header + two_line + bad_row), ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("nan.csv:4: column frac_outside: 'abc' is not a number"));

  std::string inf_row = row;
  inf_row.replace(inf_row.find(",0.0125,"), 8, ",inf,");
  EXPECT_EQ(code("inf.csv", header + inf_row), ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("inf.csv:2: column frac_outside: 'inf' is not a finite number"));

  std::string eps_row = row;
  eps_row.replace(eps_row.find("fuzzy,2,"), 8, "fuzzy,nan,");
  EXPECT_EQ(code("eps.csv", header + eps_row), ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("eps.csv:2: column epsilon_mm must be a finite ε"));

  EXPECT_EQ(code("open.csv", header + row + "s,\"unterminated\n"), ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("open.csv:3: field 2: unterminated quoted field"));

  EXPECT_EQ(code("stray.csv", header + "s,sig\"nal" + row.substr(row.find(",fuzzy"))),
            ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("stray.csv:2: field 2: a quote inside an unquoted field"));

  EXPECT_EQ(code("after.csv", header + "\"s\"x" + row.substr(row.find(','))), ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("after.csv:2: field 1: text after the closing quote"));

  EXPECT_EQ(code("short.csv", header + "s,signal,fuzzy,2\n"), ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("short.csv:2: 4 fields, header has 26"));

  EXPECT_EQ(code("cols.csv", "epsilon_mm,coordinator,rms_e1_x_mm\n3,fuzzy,1\n"),
            ExitCode::kDataError);
  EXPECT_THAT(message, HasSubstr("cols.csv: the header lacks column(s) max_e1_x_mm, rms_e1_y_mm"));
  EXPECT_THAT(message, HasSubstr("switches"));

  EXPECT_EQ(code("empty.csv", ""), ExitCode::kDataError);
  EXPECT_EQ(CodeOf([&] { ReadSummaryCsv(dir_ / "missing.csv"); }, &message), ExitCode::kNoInput);
  EXPECT_THAT(message, HasSubstr("missing.csv"));
}

}  // namespace
}  // namespace fhc::session
