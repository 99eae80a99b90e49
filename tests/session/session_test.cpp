// SessionWriter and ReadSession: bit-for-bit round trips, unfinished and truncated sessions,
// corrupt files refused with file:line, existing sessions protected, drops reported, and a
// real-time Push that never allocates.
#include "fhc/session/session.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "alloc_counter.h"
#include "fhc/core/version.h"
#include "fhc/session/writer.h"
#include "session_test_util.h"

namespace fhc::session {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

fs::path FreshDir(const std::string& name) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("fhc_session_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

SessionMetadata Metadata(bool sim_truth) {
  SessionMetadata m;
  m.tool = "fhc-session-test";
  m.backend = "sim";
  m.rate_hz = 1000;
  m.sim_truth = sim_truth;
  m.config = YAML::Load(
      "rig: {robot1: {drive: {gear_ratio: 224, efficiency: 0.8}}}\n"
      "control: {coordinator: fuzzy, epsilon: 0.003, gains: [1, 2.5]}\n");
  return m;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}
std::string ReplaceOnce(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not found";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}
// Lines of a file, each without its newline.
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(line);
  return lines;
}
std::string JoinLines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  return text;
}

// A closed session of `n` simple records (tick = index) to corrupt in the tests below.
fs::path MakeClosedSession(const std::string& name, int n) {
  const fs::path dir = FreshDir(name);
  auto writer = SessionWriter::Open(dir, Metadata(false), false);
  for (int i = 0; i < n; ++i) {
    TickRecord r = testing_util::DistinctRecord();
    r.t = i * 1e-3;
    r.tick = i;
    writer->PushWait(r);
  }
  writer->Close(SessionStatus::kComplete);
  return dir;
}

void ExpectReadError(const fs::path& dir, ExitCode code, const std::vector<std::string>& parts) {
  try {
    ReadSession(dir);
    FAIL() << "ReadSession accepted " << dir;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    for (const std::string& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
  }
}

TEST(Session, RoundTripIsBitForBitWithMetadata) {
  for (const bool truth : {true, false}) {
    SCOPED_TRACE(truth ? "with sim truth" : "without sim truth");
    const fs::path dir = FreshDir(truth ? "roundtrip_truth" : "roundtrip");
    std::mt19937_64 rng(truth ? 1 : 2);
    std::vector<TickRecord> written;
    auto writer = SessionWriter::Open(dir, Metadata(truth), false);
    for (int i = 0; i < 3000; ++i) {
      written.push_back(testing_util::FiniteRandomRecord(rng, i));
      writer->PushWait(written.back());
    }
    const std::vector<SessionEvent> events = {
        {2.0, "load_change", {{"joint", "elbow"}, {"stiffness", "5"}}},
        {2.75, "safety_trip", {{"cause", "twist"}, {"value", "0.0123"}}}};
    writer->Close(SessionStatus::kSafetyStop, events,
                  {{"rms_e1_x", 1.25e-3}, {"max_abs_eA_x", std::nan("")}});
    EXPECT_EQ(writer->rows_written(), 3000u);
    EXPECT_EQ(writer->dropped(), 0u) << "PushWait never drops";

    const Session s = ReadSession(dir);
    ASSERT_EQ(s.records.size(), written.size());
    for (std::size_t i = 0; i < written.size(); ++i) {
      if (truth) {
        ASSERT_EQ(std::memcmp(&s.records[i], &written[i], sizeof(TickRecord)), 0) << "row " << i;
      } else {
        ASSERT_EQ(std::memcmp(&s.records[i], &written[i], offsetof(TickRecord, truth)), 0)
            << "row " << i;
        EXPECT_TRUE(std::isnan(s.records[i].truth.tau[1][0])) << "absent truth reads as NaN";
      }
    }
    EXPECT_FALSE(s.unfinished());
    EXPECT_FALSE(s.truncated_last_row);
    EXPECT_TRUE(s.warnings.empty());
    const SessionMetadata& m = s.metadata;
    EXPECT_EQ(m.status, SessionStatus::kSafetyStop);
    EXPECT_EQ(m.samples, 3000);
    EXPECT_EQ(m.tool, "fhc-session-test");
    EXPECT_EQ(m.tool_version, kVersion);
    EXPECT_EQ(m.backend, "sim");
    EXPECT_EQ(m.rate_hz, 1000);
    EXPECT_EQ(m.sim_truth, truth);
    EXPECT_TRUE(
        std::regex_match(m.start_time_utc, std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")))
        << m.start_time_utc;
    EXPECT_FALSE(m.end_time_utc.empty());
    EXPECT_EQ(config::FirstDifference(m.config, Metadata(truth).config), "");
    ASSERT_EQ(m.events.size(), 2u);
    EXPECT_EQ(m.events[1].t, 2.75);
    EXPECT_EQ(m.events[1].kind, "safety_trip");
    EXPECT_EQ(m.events[0].detail, events[0].detail);
    EXPECT_EQ(m.summary.at("rms_e1_x"), 1.25e-3);
    EXPECT_TRUE(std::isnan(m.summary.at("max_abs_eA_x")));
    EXPECT_EQ(m.summary.at("dropped_records"), 0);
    EXPECT_FALSE(fs::exists(dir / "session.yaml.tmp")) << "atomic replace leaves no temp file";
    fs::remove_all(dir);
  }
}

TEST(Session, WriterWithoutThreadWritesTheSameFile) {
  // Replay sweeps format rows on the loop's own thread (writer_thread false): the file
  // must be byte for byte what the threaded writer produces, 1 MiB buffer refills included.
  std::mt19937_64 rng(7);
  std::vector<TickRecord> records;
  for (int i = 0; i < 5000; ++i) records.push_back(testing_util::FiniteRandomRecord(rng, i));
  std::string csv[2];
  for (const bool threaded : {true, false}) {
    const fs::path dir = FreshDir(threaded ? "threaded" : "inline");
    WriterOptions options;
    options.writer_thread = threaded;
    auto writer = SessionWriter::Open(dir, Metadata(true), false, options);
    for (const TickRecord& r : records) writer->PushWait(r);
    writer->Close(SessionStatus::kComplete);
    EXPECT_EQ(writer->rows_written(), records.size());
    csv[threaded] = ReadText(dir / "samples.csv");
    EXPECT_EQ(ReadSession(dir).records.size(), records.size());
    fs::remove_all(dir);
  }
  EXPECT_GT(csv[0].size(), std::size_t{1} << 20) << "the test must cross a buffer refill";
  EXPECT_TRUE(csv[0] == csv[1]) << "inline and threaded samples.csv differ";
}

TEST(Session, WriterWithoutThreadFlushesOnTheIntervalAndOnDestruction) {
  const fs::path dir = FreshDir("inline_flush");
  WriterOptions options;
  options.writer_thread = false;
  options.flush_interval = std::chrono::milliseconds(20);
  {
    auto writer = SessionWriter::Open(dir, Metadata(false), false, options);
    for (int i = 0; i < 64; ++i) {
      TickRecord r{};
      r.t = i * 1e-3;
      r.tick = i;
      writer->PushWait(r);
    }
    EXPECT_EQ(writer->rows_written(), 0u) << "a fresh buffer is not flushed row by row";
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    for (int i = 64; i < 128; ++i) {
      TickRecord r{};
      r.t = i * 1e-3;
      r.tick = i;
      writer->PushWait(r);
    }
    EXPECT_EQ(writer->rows_written(), 128u) << "the 128th row finds the interval passed";
    for (int i = 128; i < 150; ++i) {
      TickRecord r{};
      r.t = i * 1e-3;
      r.tick = i;
      writer->Push(r);
    }
  }  // destroyed without Close: what was buffered still reaches the file
  const Session s = ReadSession(dir);
  EXPECT_TRUE(s.unfinished());
  EXPECT_EQ(s.records.size(), 150u);
  fs::remove_all(dir);
}

TEST(Session, SessionYamlIsWrittenAtOpenWithStatusRecording) {
  const fs::path dir = FreshDir("at_open");
  auto writer = SessionWriter::Open(dir, Metadata(true), false);
  const std::string yaml = ReadText(dir / "session.yaml");
  EXPECT_THAT(yaml,
              AllOf(HasSubstr("status: recording"), HasSubstr("backend: sim"),
                    HasSubstr("- {name: true_arm_q2, unit: rad}"), HasSubstr("gear_ratio: 224")));
  EXPECT_EQ(Lines(ReadText(dir / "samples.csv")).at(0).substr(0, 13), "t,tick,r1_q1,");
  writer->Close(SessionStatus::kInterrupted);
  EXPECT_THAT(ReadText(dir / "session.yaml"), HasSubstr("status: interrupted"));
  fs::remove_all(dir);
}

// A summary-only batch run (announce false, no samples) writes its one session.yaml at Close,
// with the final status and the rows it counted; nothing before.
TEST(Session, WithoutAnnounceTheOnlySessionYamlIsCloses) {
  const fs::path dir = FreshDir("no_announce");
  WriterOptions options;
  options.samples = false;
  options.announce = false;
  auto writer = SessionWriter::Open(dir, Metadata(true), false, options);
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_FALSE(fs::exists(dir / "session.yaml")) << "no recording session.yaml at Open";
  EXPECT_FALSE(fs::exists(dir / "samples.csv"));
  for (int i = 0; i < 10; ++i) {
    TickRecord r{};
    r.t = i * 1e-3;
    r.tick = i;
    writer->PushWait(r);
  }
  writer->Close(SessionStatus::kComplete);
  const std::string yaml = ReadText(dir / "session.yaml");
  EXPECT_THAT(yaml, AllOf(HasSubstr("status: complete"), HasSubstr("samples: 10")));
  fs::remove_all(dir);
}

// Open stamps the start time before writing session.yaml; MarkLoopStart moves it to tick 0
// and the writer thread rewrites the recording session.yaml with it (what a SIGKILL leaves).
TEST(Session, MarkLoopStartRestampsTheRecordingSessionYaml) {
  const fs::path dir = FreshDir("loop_start");
  SessionMetadata meta = Metadata(false);
  meta.start_time_utc.clear();
  auto writer = SessionWriter::Open(dir, meta, false);
  const std::string at_open = ReadSession(dir).metadata.start_time_utc;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::string before = UtcNowIso8601();
  writer->MarkLoopStart();
  std::string now = at_open;
  for (int i = 0; i < 400 && now == at_open; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    now = ReadSession(dir).metadata.start_time_utc;  // replaced atomically: always whole
  }
  EXPECT_NE(now, at_open) << "session.yaml was not rewritten";
  EXPECT_GE(now, before) << "ISO 8601 UTC strings of one format compare as times";
  EXPECT_THAT(ReadText(dir / "session.yaml"), HasSubstr("status: recording"));
  writer->Close(SessionStatus::kComplete);
  EXPECT_EQ(ReadSession(dir).metadata.start_time_utc, now);
  fs::remove_all(dir);
}

TEST(Session, UnclosedSessionIsReportedUnfinishedWithItsRows) {
  const fs::path dir = FreshDir("unfinished");
  {
    auto writer = SessionWriter::Open(dir, Metadata(false), false);
    for (int i = 0; i < 500; ++i) {
      TickRecord r{};
      r.t = i * 1e-3;
      r.tick = i;
      writer->PushWait(r);
    }
  }  // destroyed without Close, as after a crash of the control code
  const Session s = ReadSession(dir);
  EXPECT_TRUE(s.unfinished());
  EXPECT_EQ(s.records.size(), 500u);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_THAT(s.warnings[0], HasSubstr("unfinished session"));
  fs::remove_all(dir);
}

TEST(Session, TruncatedLastRowIsDroppedAndReported) {
  const fs::path dir = FreshDir("truncated");
  {
    auto writer = SessionWriter::Open(dir, Metadata(false), false);
    for (int i = 0; i < 300; ++i) {
      TickRecord r{};
      r.t = i * 1e-3;
      r.tick = i;
      writer->PushWait(r);
    }
  }
  // The process died in the middle of write(2): half a row, no newline.
  std::ofstream(dir / "samples.csv", std::ios::app) << "0.3,300,0.12";
  const Session s = ReadSession(dir);
  EXPECT_TRUE(s.truncated_last_row);
  EXPECT_TRUE(s.unfinished());
  EXPECT_EQ(s.records.size(), 300u);
  EXPECT_EQ(s.records.back().tick, 299);
  EXPECT_THAT(s.warnings.at(0), AllOf(HasSubstr("samples.csv:302: incomplete last row dropped"),
                                      HasSubstr("12 bytes")));
  fs::remove_all(dir);
}

TEST(Session, CorruptRowInTheMiddleIsRefusedWithFileAndLine) {
  const fs::path dir = MakeClosedSession("corrupt", 100);
  const std::string csv = ReadText(dir / "samples.csv");
  std::vector<std::string> lines = Lines(csv);
  // Line 50 of the file (lines[49]): a non-number in the first column.
  lines[49] = "x1" + lines[49].substr(lines[49].find(','));
  WriteText(dir / "samples.csv", JoinLines(lines));
  ExpectReadError(dir, ExitCode::kDataError,
                  {"samples.csv:50: corrupt row: column 't': 'x1' is not a number"});
  // A row missing its last field.
  lines = Lines(csv);
  lines[19] = lines[19].substr(0, lines[19].rfind(','));
  WriteText(dir / "samples.csv", JoinLines(lines));
  ExpectReadError(dir, ExitCode::kDataError,
                  {"samples.csv:20: corrupt row: has " + std::to_string(ColumnCount(false) - 1) +
                   " fields, expected " + std::to_string(ColumnCount(false))});
  // A fraction where an integer belongs.
  lines = Lines(csv);
  lines[9] = ReplaceOnce(lines[9], ",8,", ",8.5,");
  WriteText(dir / "samples.csv", JoinLines(lines));
  ExpectReadError(dir, ExitCode::kDataError, {"samples.csv:10: corrupt row: column 'tick'"});
  fs::remove_all(dir);
}

// A row of numbers can still be unusable: NaN where fhc never writes one, ±Inf anywhere,
// time that stands still or runs back. Each is refused naming file, line and column; NaN
// where it means "not applicable" (a joint-space exercise's x^d) is read as NaN.
TEST(Session, NonFiniteValuesAndTimeThatDoesNotAdvanceAreRefused) {
  const fs::path dir = MakeClosedSession("nonfinite", 5);
  const std::string csv = ReadText(dir / "samples.csv");
  std::vector<std::string> lines = Lines(csv);
  const std::vector<std::string> header = [&] {
    std::vector<std::string> names;
    std::stringstream h(lines[0]);
    for (std::string n; std::getline(h, n, ',');) names.push_back(n);
    return names;
  }();
  auto with_field = [&](std::size_t line, const std::string& column, const std::string& value) {
    std::vector<std::string> copy = lines;
    std::vector<std::string> fields;
    std::stringstream row(copy[line - 1]);  // `line` counts from 1, the header
    for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
    const auto at = std::find(header.begin(), header.end(), column) - header.begin();
    fields.at(static_cast<std::size_t>(at)) = value;
    std::string joined;
    for (std::size_t i = 0; i < fields.size(); ++i) joined += (i ? "," : "") + fields[i];
    copy[line - 1] = joined;
    return JoinLines(copy);
  };
  const fs::path samples = dir / "samples.csv";
  WriteText(samples, with_field(3, "eA_x", "nan"));
  ExpectReadError(dir, ExitCode::kDataError,
                  {"samples.csv:3: column 'eA_x' is .nan: a session holds finite values only"});
  WriteText(samples, with_field(2, "r2_u1", "-inf"));
  ExpectReadError(dir, ExitCode::kDataError, {"samples.csv:2: column 'r2_u1' is -.inf"});
  WriteText(samples, with_field(4, "r1_xd", "inf"));
  ExpectReadError(dir, ExitCode::kDataError, {"samples.csv:4: column 'r1_xd' is .inf"});
  WriteText(samples, with_field(4, "t", "0.001"));  // row 3 (line 4) repeats row 2's time
  ExpectReadError(dir, ExitCode::kDataError,
                  {"samples.csv:4: column 't' = 0.001 s does not advance past the previous "
                   "row's 0.001 s"});
  WriteText(samples, with_field(5, "t", "0"));
  ExpectReadError(dir, ExitCode::kDataError, {"samples.csv:5: column 't' = 0 s"});
  WriteText(samples, with_field(3, "r1_xd", "nan"));
  const Session s = ReadSession(dir);
  EXPECT_TRUE(std::isnan(s.records[1].robot[0].xd[0])) << "x^d may be NaN: not applicable";
  fs::remove_all(dir);
}

TEST(Session, ColumnsThatDoNotMatchTheTableAreRefused) {
  const fs::path dir = MakeClosedSession("columns", 10);
  const std::string yaml = ReadText(dir / "session.yaml");
  WriteText(dir / "session.yaml", ReplaceOnce(yaml, "  - {name: r1_x, unit: m}\n", ""));
  ExpectReadError(dir, ExitCode::kDataError, {"columns: missing column 'r1_x'"});
  WriteText(dir / "session.yaml",
            ReplaceOnce(yaml, "{name: r1_x, unit: m}", "{name: r1_x, unit: mm}"));
  ExpectReadError(dir, ExitCode::kDataError,
                  {"column 'r1_x' is in 'mm' but fhc's column table has it in 'm'"});
  WriteText(dir / "session.yaml",
            ReplaceOnce(yaml, "{name: r1_x, unit: m}", "{name: r1_xx, unit: m}"));
  ExpectReadError(dir, ExitCode::kDataError,
                  {"unknown column 'r1_xx' (did you mean 'r1_x'?)", "missing column 'r1_x'"});
  WriteText(dir / "session.yaml", yaml);
  const std::string csv = ReadText(dir / "samples.csv");
  WriteText(dir / "samples.csv", ReplaceOnce(csv, "t,tick,", "tick,t,"));
  ExpectReadError(dir, ExitCode::kDataError,
                  {"samples.csv:1: header column 1 is 'tick' but session.yaml lists 't'"});
  fs::remove_all(dir);
}

TEST(Session, DamagedFilesAreRefused) {
  const fs::path dir = MakeClosedSession("damaged", 10);
  const std::string yaml = ReadText(dir / "session.yaml");
  const std::string csv = ReadText(dir / "samples.csv");
  // A complete session whose row count disagrees with session.yaml lost data.
  std::vector<std::string> lines = Lines(csv);
  lines.pop_back();
  WriteText(dir / "samples.csv", JoinLines(lines));
  ExpectReadError(dir, ExitCode::kDataError, {"says 10 samples but", "has 9 complete rows"});
  WriteText(dir / "samples.csv", csv);
  WriteText(dir / "session.yaml", ReplaceOnce(yaml, "status: complete", "status: done"));
  ExpectReadError(dir, ExitCode::kDataError,
                  {"session.yaml:", "status: 'done' is not one of recording|complete"});
  WriteText(dir / "session.yaml", ReplaceOnce(yaml, "fhc_session: 1", "fhc_session: 2"));
  ExpectReadError(dir, ExitCode::kDataError, {"fhc_session: 2 is out of range [1, 1]"});
  WriteText(dir / "session.yaml", yaml + "backend: [\n");
  ExpectReadError(dir, ExitCode::kDataError, {"malformed YAML"});
  WriteText(dir / "session.yaml", yaml);
  fs::remove(dir / "samples.csv");
  ExpectReadError(dir, ExitCode::kDataError, {"samples.csv: cannot open"});
  fs::remove(dir / "session.yaml");
  ExpectReadError(dir, ExitCode::kNoInput, {"session.yaml: missing"});
  fs::remove_all(dir);
  ExpectReadError(dir, ExitCode::kNoInput, {"no such session directory"});
}

TEST(Session, ExistingSessionIsNeverOverwrittenWithoutForce) {
  const fs::path dir = MakeClosedSession("existing", 5);
  const std::string before = ReadText(dir / "session.yaml");
  try {
    SessionWriter::Open(dir, Metadata(false), false);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kCantCreate);
    EXPECT_THAT(e.what(), HasSubstr("a session already exists here (use --force"));
  }
  EXPECT_EQ(ReadText(dir / "session.yaml"), before) << "refusal must not touch the old session";
  EXPECT_EQ(ReadSession(dir).records.size(), 5u);

  auto writer = SessionWriter::Open(dir, Metadata(false), true);
  writer->Close(SessionStatus::kComplete);
  EXPECT_EQ(ReadSession(dir).records.size(), 0u) << "--force replaced it";
  fs::remove_all(dir);
}

TEST(Session, ForceDoesNotDeleteADirectoryThatIsNotASession) {
  const fs::path dir = FreshDir("not_a_session");
  fs::create_directories(dir);
  WriteText(dir / "thesis.tex", "precious");
  try {
    SessionWriter::Open(dir, Metadata(false), true);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kCantCreate);
    EXPECT_THAT(e.what(), HasSubstr("is not a session (no session.yaml)"));
  }
  EXPECT_EQ(ReadText(dir / "thesis.tex"), "precious");
  fs::remove_all(dir);
}

TEST(Session, UnwritableLocationIsCantCreateAndLeavesNothing) {
  const fs::path base = FreshDir("unwritable");
  fs::create_directories(base);
  WriteText(base / "file", "x");
  try {
    SessionWriter::Open(base / "file" / "s1", Metadata(false), false);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kCantCreate);
    EXPECT_THAT(e.what(), HasSubstr("cannot create the session directory"));
  }
  if (::geteuid() != 0) {  // root ignores directory permissions
    fs::create_directories(base / "ro");
    ::chmod((base / "ro").c_str(), 0555);
    try {
      SessionWriter::Open(base / "ro" / "deeper" / "s1", Metadata(false), false);
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kCantCreate);
    }
    EXPECT_FALSE(fs::exists(base / "ro" / "deeper"));
    ::chmod((base / "ro").c_str(), 0755);
  }
  fs::remove_all(base);
}

TEST(Session, RowsReachTheKernelWithinTheFlushInterval) {
  const fs::path dir = FreshDir("flush");
  auto writer = SessionWriter::Open(dir, Metadata(false), false);
  for (int i = 0; i < 200; ++i) {
    TickRecord r{};
    r.tick = i;
    ASSERT_TRUE(writer->Push(r));
  }
  // Flush interval 50 ms + 1 ms polling: 250 ms is a 5x margin on a loaded machine, and well
  // under the 200 ms + scheduling slack a crash may lose.
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  EXPECT_EQ(writer->rows_written(), 200u);
  EXPECT_EQ(Lines(ReadText(dir / "samples.csv")).size(), 201u) << "header + 200 rows on disk";
  writer->Close(SessionStatus::kComplete);
  fs::remove_all(dir);
}

TEST(Session, DropsAreCountedAndReportedAsAnEvent) {
  const fs::path dir = FreshDir("drops");
  auto writer = SessionWriter::Open(dir, Metadata(false), false);
  // Pushing far faster than rows can be formatted overflows the 8192-slot ring: a producer
  // at ~10^8 pushes/s against a writer at ~10^5–10^6 rows/s.
  constexpr int kPushed = 200000;
  int accepted = 0;
  for (int i = 0; i < kPushed; ++i) {
    TickRecord r{};
    r.t = i * 1e-3;
    r.tick = i;
    accepted += writer->Push(r) ? 1 : 0;
  }
  writer->Close(SessionStatus::kComplete);
  EXPECT_GT(writer->dropped(), 0u);
  EXPECT_EQ(writer->dropped() + static_cast<std::uint64_t>(accepted), std::uint64_t{kPushed});
  const Session s = ReadSession(dir);
  EXPECT_EQ(s.records.size(), static_cast<std::size_t>(accepted));
  for (std::size_t i = 1; i < s.records.size(); ++i) {
    ASSERT_LT(s.records[i - 1].tick, s.records[i].tick) << "accepted rows keep their order";
  }
  ASSERT_FALSE(s.metadata.events.empty());
  const SessionEvent& drop = s.metadata.events.back();
  EXPECT_EQ(drop.kind, "dropped_records");
  EXPECT_EQ(drop.detail.at("count"), std::to_string(writer->dropped()));
  EXPECT_EQ(s.metadata.summary.at("dropped_records"), static_cast<double>(writer->dropped()));
  fs::remove_all(dir);
}

TEST(Session, PushDoesNotAllocate) {
  const fs::path dir = FreshDir("noalloc");
  auto writer = SessionWriter::Open(dir, Metadata(true), false);
  TickRecord r = testing_util::DistinctRecord();
  testing_alloc::StartCounting();
  // 20000 pushes: more than the ring holds, so the full-ring (drop) path runs as well.
  for (int i = 0; i < 20000; ++i) {
    r.tick = i;
    writer->Push(r);
  }
  EXPECT_EQ(testing_alloc::StopCounting(), 0u);
  writer->Close(SessionStatus::kComplete);
  fs::remove_all(dir);
}

TEST(Session, ClosingTwiceIsAnError) {
  const fs::path dir = FreshDir("twice");
  auto writer = SessionWriter::Open(dir, Metadata(false), false);
  writer->Close(SessionStatus::kComplete);
  try {
    writer->Close(SessionStatus::kComplete);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kSoftware);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fhc::session
