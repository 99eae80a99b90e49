// The .mat export read back by another program: Octave's load (which checks the file is
// MATLAB v7.3) prints every column with 17 significant digits, and the test compares them
// with samples.csv parsed here with strtod (not through fhc's session reader), the units and
// meanings with session.yaml's column list, the events with session.yaml's events.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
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

TEST_F(MatExport, StreamedWithReadAndWriteChunksThatAreNotMultiplesIsTheSame) {
  // 5 records read at a time, 7 rows appended per column: flushes fall inside read chunks,
  // read chunks straddle flushes, and the last append is partial.
  std::vector<std::string> names;
  const std::size_t rows = ReadCsv(session_ / "samples.csv", names).at("t").size();
  ASSERT_NE(rows % 7, 0u);
  ASSERT_NE(rows % 5, 0u);
  const fs::path mat = Root() / "streamed.mat";
  const fhc::matfile::MatExportStats stats =
      fhc::matfile::ExportSessionMat(session_, mat, {.read_chunk_rows = 5, .write_chunk_rows = 7});
  EXPECT_EQ(stats.rows, rows);
  EXPECT_EQ(stats.columns, names.size());
  EXPECT_FALSE(stats.truncated_last_row);
  EXPECT_TRUE(stats.warnings.empty());
  ExpectEqualToSession(session_, mat, "octave_streamed");
}

// A copy of the captured session under sessions/NAME.
fs::path CopyOfSession(const fs::path& from, const std::string& name) {
  const fs::path dir = Root() / "sessions" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(from / "session.yaml", dir / "session.yaml");
  fs::copy_file(from / "samples.csv", dir / "samples.csv");
  return dir;
}

TEST_F(MatExport, AGzipSessionExportsTheSame) {
  const fs::path gz = CopyOfSession(session_, "s1gz");
  // Compressed by gzip(1), not by fhc: the reader inflates what another program wrote.
  ASSERT_EQ(std::system(("gzip -n '" + (gz / "samples.csv").string() + "'").c_str()), 0);
  ASSERT_TRUE(fs::exists(gz / "samples.csv.gz"));
  ASSERT_FALSE(fs::exists(gz / "samples.csv"));
  const fs::path mat = Root() / "s1gz.mat";
  const auto r = Fhc("fhc-plot", {"export", gz.string(), "--out", mat.string()}, "export_gz");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  ExpectEqualToSession(session_, mat, "octave_gz");  // against the plain samples.csv
}

// Runs `script` in Octave (S = load(mat) first); returns what it printed with fprintf.
std::string OctaveEval(const fs::path& mat, const std::string& script, const std::string& tag) {
  const fs::path dir = Root() / tag;
  fs::create_directories(dir);
  std::ofstream(dir / "eval.m") << "S = load('" << mat.string() << "');\n" << script;
  const std::string cmd = "cd '" + dir.string() +
                          "' && octave-cli --no-gui --quiet --eval \"source('eval.m')\" "
                          "> out.txt 2> err.txt";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << Slurp(dir / "err.txt");
  return Slurp(dir / "out.txt");
}

TEST_F(MatExport, AnIncompleteLastRowIsDroppedWithTheReadersWarning) {
  // A recorder killed mid-row: status still 'recording', the last line cut without newline.
  const fs::path dir = CopyOfSession(session_, "cut");
  std::string yaml = Slurp(dir / "session.yaml");
  const std::size_t at = yaml.find("status: complete");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 16, "status: recording");
  std::ofstream(dir / "session.yaml", std::ios::trunc) << yaml;
  std::string csv = Slurp(dir / "samples.csv");
  const std::size_t last = csv.rfind('\n', csv.size() - 2) + 1;  // start of the last row
  const std::size_t second_last = csv.rfind('\n', last - 2) + 1;
  const double second_last_t = std::strtod(csv.c_str() + second_last, nullptr);
  csv.resize(last + 20);
  std::ofstream(dir / "samples.csv", std::ios::trunc) << csv;
  std::vector<std::string> names;
  const std::size_t kept = ReadCsv(session_ / "samples.csv", names).at("t").size() - 1;

  const fs::path mat = Root() / "cut.mat";
  const auto r = Fhc("fhc-plot", {"export", dir.string(), "--out", mat.string()}, "export_cut");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("fhc-plot: warning: "));
  EXPECT_THAT(r.err, HasSubstr("incomplete last row dropped"));
  EXPECT_THAT(r.err, HasSubstr("unfinished session"));
  const std::string out = OctaveEval(mat,
                                     "fprintf('%d %d %d %d %s %.17g\\n', numel(S.t), "
                                     "numel(S.r1_q1), S.metadata.samples, "
                                     "S.metadata.truncated_last_row, char(S.metadata.status), "
                                     "S.t(end));\n",
                                     "octave_cut");
  const std::vector<std::string> f = Split(out, ' ');
  ASSERT_EQ(f.size(), 6u) << out;
  EXPECT_EQ(std::stoul(f[0]), kept) << "rows of t";
  EXPECT_EQ(std::stoul(f[1]), kept) << "rows of r1_q1";
  EXPECT_EQ(std::stoul(f[2]), kept) << "metadata.samples";
  EXPECT_EQ(f[3], "1") << "metadata.truncated_last_row";
  EXPECT_EQ(f[4], "recording");
  EXPECT_EQ(std::strtod(f[5].c_str(), nullptr), second_last_t) << "the last row kept";
}

// Max RSS in kB of `argv` run to completion (exit 0 required).
long PeakRssKb(const std::vector<std::string>& argv, const std::string& tag) {
  const fhc::testing_cli::Child c = fhc::testing_cli::Spawn(argv, Root() / tag);
  int status = 0;
  rusage usage{};
  EXPECT_EQ(::wait4(c.pid, &status, 0, &usage), c.pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << Slurp(c.err);
  return usage.ru_maxrss;
}

TEST_F(MatExport, PeakMemoryDoesNotGrowWithTheSessionLength) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ASan's quarantine holds freed memory: RSS is not the program's";
#endif
  // 20 s and 80 s sessions (both longer than the export's 16384-row column buffers): reading
  // either whole holds every record, ~0.37 kB per row, 22 MB between them.
  std::vector<long> rss;
  for (const int seconds : {20, 80}) {
    const fs::path dir = Root() / "sessions" / ("rss" + std::to_string(seconds));
    const auto cap = Fhc("fhc-capture",
                         {"--exercise", "elbow_flexion", "--pace", "free", "-q", "--duration",
                          std::to_string(seconds), "--out", dir.string()},
                         "capture_rss" + std::to_string(seconds));
    ASSERT_EQ(cap.code, 0) << cap.err;
    const fs::path mat = Root() / ("rss" + std::to_string(seconds) + ".mat");
    rss.push_back(PeakRssKb({Tool("fhc-plot"), "export", dir.string(), "-o", mat.string(), "-q"},
                            "export_rss" + std::to_string(seconds)));
    ASSERT_TRUE(fs::exists(mat));
    fs::remove_all(dir);
    fs::remove(mat);
  }
  RecordProperty("rss_20s_kB", std::to_string(rss[0]));
  RecordProperty("rss_80s_kB", std::to_string(rss[1]));
  EXPECT_LT(rss[1] - rss[0], 8 * 1024) << "20 s: " << rss[0] << " kB, 80 s: " << rss[1] << " kB";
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
