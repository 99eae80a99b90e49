// The .mat export read back by another program: Octave's load (which checks the file is
// MATLAB v7.3) prints every column with 17 significant digits, and the test compares them
// with samples.csv parsed here with strtod (not through fhc's session reader), the units and
// meanings with session.yaml's column list, the events with session.yaml's events.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../apps/cli_process.h"
#include "fhc/matfile/session_mat.h"
#include "fhc/session/session.h"

namespace {

namespace fs = std::filesystem;
using fhc::testing_cli::Run;
using fhc::testing_cli::Slurp;
using fhc::testing_cli::Tool;
using ::testing::HasSubstr;

fs::path Root() {
  static const fs::path root = fhc::testing_cli::ScratchRoot("matfile");
  return root;
}

fhc::testing_cli::Result Fhc(const std::string& tool, std::vector<std::string> args,
                             const std::string& tag) {
  return fhc::testing_cli::RunTool(Root(), tool, std::move(args), tag);
}

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string field;
  while (std::getline(s, field, sep)) out.push_back(field);
  return out;
}

// samples.csv as columns of doubles, by header name.
std::map<std::string, std::vector<double>> ReadCsv(const fs::path& csv,
                                                   std::vector<std::string>& names) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  names = Split(line, ',');
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = Split(line, ',');
    EXPECT_EQ(f.size(), names.size()) << line;
    for (std::size_t i = 0; i < f.size() && i < names.size(); ++i)
      cols[names[i]].push_back(std::strtod(f[i].c_str(), nullptr));
  }
  return cols;
}

// Octave loads FILE and writes, per variable of the column list, a line
// "name|class|unit code points|meaning code points|v1,v2,...", then the events.
fs::path DumpWithOctave(const fs::path& mat, const std::vector<std::string>& names,
                        const std::string& tag) {
  const fs::path dir = Root() / tag;
  fs::create_directories(dir);
  const fs::path dump = dir / "dump.txt";
  std::ofstream m(dir / "dump.m");
  m << "S = load('" << mat.string() << "');\nf = fopen('" << dump.string() << "', 'w');\n";
  m << "names = {";
  for (const std::string& n : names) m << "'" << n << "' ";
  m << "};\n"
       "for i = 1:numel(names)\n"
       "  n = names{i}; v = S.(n);\n"
       "  fprintf(f, '%s|%s|%s|%s|', n, class(v), sprintf('%d ', double(S.units.(n))), "
       "sprintf('%d ', double(S.meaning.(n))));\n"
       "  if size(v, 2) ~= 1, fprintf(f, 'NOT A COLUMN'); end\n"
       "  if isinteger(v), fprintf(f, '%d,', v); else fprintf(f, '%.17g,', v); end\n"
       "  fprintf(f, '\\n');\n"
       "end\n"
       "fprintf(f, 'events|%d\\n', S.events.count);\n"
       "for k = 1:S.events.count\n"
       "  fprintf(f, 'event|%.17g|%s\\n', S.events.t(k), strtrim(char(S.events.kind(k, :))));\n"
       "end\n"
       "fprintf(f, 'rate|%.17g\\n', S.metadata.rate_hz);\n"
       "if S.events.count > 0, fprintf(f, 'detail|%s|%.17g\\n', "
       "char(S.events.detail.e1.joint), S.events.detail.e1.value); end\n"
       "fprintf(f, 'epsilon|%.17g\\n', S.config.control.coordinator.epsilon);\n"
       "fclose(f);\n";
  m.close();
  const std::string cmd = "cd '" + dir.string() +
                          "' && octave-cli --no-gui --quiet --eval \"source('dump.m')\" "
                          "> octave.log 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << Slurp(dir / "octave.log");
  return dump;
}

std::string CodePoints(const std::u16string& s) {
  std::string out;
  for (char16_t c : s) out += std::to_string(static_cast<int>(c)) + " ";
  return out;
}

std::u16string Utf16Of(const std::string& utf8) {
  std::u16string out;
  for (std::size_t i = 0; i < utf8.size();) {
    const auto b = static_cast<unsigned char>(utf8[i]);
    char32_t cp = b;
    int len = 1;
    if (b >= 0xF0) {
      cp = b & 0x07, len = 4;
    } else if (b >= 0xE0) {
      cp = b & 0x0F, len = 3;
    } else if (b >= 0xC0) {
      cp = b & 0x1F, len = 2;
    }
    for (int k = 1; k < len; ++k) cp = (cp << 6) | (utf8[i + k] & 0x3F);
    i += len;
    if (cp >= 0x10000) {
      cp -= 0x10000;
      out += static_cast<char16_t>(0xD800 + (cp >> 10));
      out += static_cast<char16_t>(0xDC00 + (cp & 0x3FF));
    } else {
      out += static_cast<char16_t>(cp);
    }
  }
  return out;
}

class MatExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(Root());
    fs::create_directories(Root());
    // A session with a load change (elbow flexion's load event) and sim truth.
    session_ = Root() / "sessions" / "s1";
    const auto r = Fhc("fhc-capture",
                       {"--exercise", "elbow_flexion", "-d", "2", "--pace", "free", "-q", "--set",
                        "control.coordinator.type=fuzzy", "--set", "exercise.load_events[0].time=1",
                        "--out", session_.string()},
                       "capture");
    ASSERT_EQ(r.code, 0) << r.err;
  }
  static fs::path session_;
};
fs::path MatExport::session_;

// Octave's view of `mat` against the session's samples.csv and session.yaml.
void ExpectEqualToSession(const fs::path& session_, const fs::path& mat, const std::string& tag) {
  std::vector<std::string> names;
  const auto csv = ReadCsv(session_ / "samples.csv", names);
  ASSERT_GT(names.size(), 40u);
  ASSERT_GT(csv.at("t").size(), 1000u);
  const YAML::Node yaml = YAML::LoadFile((session_ / "session.yaml").string());
  // Units from session.yaml's column list, meanings from fhc's documented column table.
  std::map<std::string, std::pair<std::string, std::string>> units;
  for (const YAML::Node& c : yaml["columns"]) {
    const std::string name = c["name"].as<std::string>();
    const fhc::session::Column* column = fhc::session::FindColumn(name);
    ASSERT_NE(column, nullptr) << name;
    units[name] = {c["unit"].as<std::string>(""), column->meaning};
  }
  const fs::path dump = DumpWithOctave(mat, names, tag);
  std::ifstream in(dump);
  std::string line;
  std::size_t columns_seen = 0;
  std::vector<std::pair<double, std::string>> events;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = Split(line, '|');
    ASSERT_GE(f.size(), 2u) << line;
    if (f[0] == "events") {
      EXPECT_EQ(std::stoul(f[1]), yaml["events"].size());
      continue;
    }
    if (f[0] == "event") {
      events.emplace_back(std::strtod(f[1].c_str(), nullptr), f.size() > 2 ? f[2] : "");
      continue;
    }
    if (f[0] == "detail") {
      ASSERT_EQ(f.size(), 3u) << line;
      EXPECT_EQ(f[1], yaml["events"][0]["detail"]["joint"].as<std::string>());
      EXPECT_EQ(std::strtod(f[2].c_str(), nullptr),
                yaml["events"][0]["detail"]["value"].as<double>());
      continue;
    }
    if (f[0] == "rate") {
      EXPECT_EQ(std::strtod(f[1].c_str(), nullptr), yaml["rate_hz"].as<double>());
      continue;
    }
    if (f[0] == "epsilon") {
      EXPECT_EQ(std::strtod(f[1].c_str(), nullptr),
                yaml["config"]["control"]["coordinator"]["epsilon"].as<double>());
      continue;
    }
    ASSERT_EQ(f.size(), 5u) << line.substr(0, 200);
    const std::string& name = f[0];
    ++columns_seen;
    const bool integer = name == "tick" || name.find("counts") != std::string::npos ||
                         name.rfind("engaged", 0) == 0 || name == "overruns" || name == "fault";
    EXPECT_EQ(f[1], integer ? "int64" : "double") << name;
    EXPECT_EQ(f[2], CodePoints(Utf16Of(units.at(name).first))) << name << " unit";
    EXPECT_EQ(f[3], CodePoints(Utf16Of(units.at(name).second))) << name << " meaning";
    const std::vector<std::string> values = Split(f[4], ',');
    const std::vector<double>& expected = csv.at(name);
    ASSERT_EQ(values.size(), expected.size()) << name;
    std::size_t mismatches = 0;
    for (std::size_t k = 0; k < values.size(); ++k) {
      const double v = std::strtod(values[k].c_str(), nullptr);
      const bool same = std::isnan(expected[k]) ? std::isnan(v) : v == expected[k];
      if (!same && mismatches++ < 3) ADD_FAILURE() << name << "[" << k << "]: " << values[k];
    }
    EXPECT_EQ(mismatches, 0u) << name;
  }
  EXPECT_EQ(columns_seen, names.size());
  ASSERT_EQ(events.size(), yaml["events"].size());
  ASSERT_GE(events.size(), 1u) << "the exercise's load change should be an event";
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].first, yaml["events"][i]["t"].as<double>());
    EXPECT_EQ(events[i].second, yaml["events"][i]["kind"].as<std::string>());
  }
}

TEST_F(MatExport, OctaveLoadsEveryColumnEqualToSamplesCsvWithUnitsAndEvents) {
  const fs::path mat = Root() / "s1.mat";
  const auto r = Fhc("fhc-plot", {"export", session_.string(), "--out", mat.string()}, "export");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, mat.string() + "\n");
  ExpectEqualToSession(session_, mat, "octave_full");
}

TEST_F(MatExport, ColumnsAppendedInSmallChunksAreTheSame) {
  // 7-row chunks: hundreds of appends per column, the last one partial.
  const fhc::session::Session s = fhc::session::ReadSession(session_);
  ASSERT_NE(s.records.size() % 7, 0u);
  const fs::path mat = Root() / "chunked.mat";
  const fhc::matfile::MatExportStats stats = fhc::matfile::WriteSessionMat(s, mat, 7);
  EXPECT_EQ(stats.rows, s.records.size());
  ExpectEqualToSession(session_, mat, "octave_chunked");
}

TEST_F(MatExport, AnExistingFileIsReplacedOnlyWithForce) {
  const fs::path mat = Root() / "twice.mat";
  ASSERT_EQ(Fhc("fhc-plot", {"export", session_.string(), "-o", mat.string()}, "e1").code, 0);
  auto r = Fhc("fhc-plot", {"export", session_.string(), "-o", mat.string()}, "e2");
  EXPECT_EQ(r.code, 73);
  EXPECT_THAT(r.err, HasSubstr("fhc-plot: error: "));
  EXPECT_THAT(r.err, HasSubstr("--force"));
  r = Fhc("fhc-plot", {"export", session_.string(), "-o", mat.string(), "--force"}, "e3");
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(MatExport, BadInputsAreRefusedAndLeaveNothingBehind) {
  auto r = Fhc("fhc-plot", {"export", session_.string(), "--format", "csv", "-o", "x.mat"}, "b1");
  EXPECT_EQ(r.code, 64);
  EXPECT_THAT(r.err, HasSubstr("unknown format 'csv'"));
  r = Fhc("fhc-plot", {"export", session_.string()}, "b2");
  EXPECT_EQ(r.code, 64);
  r = Fhc("fhc-plot", {"export", (Root() / "missing").string(), "-o", "x.mat"}, "b3");
  EXPECT_EQ(r.code, 66);
  const fs::path nodir = Root() / "no" / "such" / "dir" / "x.mat";
  r = Fhc("fhc-plot", {"export", session_.string(), "-o", nodir.string()}, "b4");
  EXPECT_EQ(r.code, 73) << r.err;
  EXPECT_FALSE(fs::exists(nodir));
  // A session whose samples.csv is corrupt: a data error, and no file under the final name.
  const fs::path bad = Root() / "sessions" / "corrupt";
  fs::create_directories(bad);
  fs::copy_file(session_ / "session.yaml", bad / "session.yaml");
  std::ofstream(bad / "samples.csv")
      << Slurp(session_ / "samples.csv").substr(0, 2000) << "garbage,row\n1,2\n";
  const fs::path out = Root() / "corrupt.mat";
  r = Fhc("fhc-plot", {"export", bad.string(), "-o", out.string()}, "b5");
  EXPECT_EQ(r.code, 65) << r.err;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(Root())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

}  // namespace
