// SampleReader: the rows of a session a chunk at a time, equal to what was written (plain
// and gzip, one member or several, in chunks of any size), memory that does not grow with
// the session, and the errors of ReadSession where the reader reaches them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "alloc_counter.h"
#include "fhc/core/status.h"
#include "fhc/session/compressed_samples.h"
#include "fhc/session/session.h"
#include "fhc/session/writer.h"
#include "session_test_util.h"

namespace fhc::session {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("fhc_sample_reader_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

// Record i: every field distinct, and distinct from record to record.
TickRecord RecordAt(int i) {
  TickRecord r = testing_util::DistinctRecord();
  int k = 0;
  testing_util::ForEachField(
      r, [&](double& v) { v += 1e-3 * i + 1e-9 * k++; }, [&](std::int64_t& v) { v += i; });
  r.t = i * 1e-3;
  r.tick = i;
  return r;
}

std::vector<TickRecord> Written(int n) {
  std::vector<TickRecord> out;
  for (int i = 0; i < n; ++i) out.push_back(RecordAt(i));
  return out;
}

fs::path MakeSession(const std::string& name, int n, bool sim_truth = true) {
  const fs::path dir = FreshDir(name);
  SessionMetadata m;
  m.tool = "fhc-sample-reader-test";
  m.sim_truth = sim_truth;
  m.config = YAML::Load("control: {coordinator: fuzzy}");
  auto writer = SessionWriter::Open(dir, m, false);
  for (const TickRecord& r : Written(n)) writer->PushWait(r);
  writer->Close(SessionStatus::kComplete);
  return dir;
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

// Everything the reader returns, `chunk` records per Read.
std::vector<TickRecord> ReadAll(SampleReader& reader, std::size_t chunk) {
  std::vector<TickRecord> out;
  std::vector<TickRecord> buffer(chunk);
  while (const std::size_t n = reader.Read(buffer))
    out.insert(out.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n));
  return out;
}

void ExpectSameRecords(const std::vector<TickRecord>& got, const std::vector<TickRecord>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(std::memcmp(&got[i], &want[i], sizeof(TickRecord)), 0) << "record " << i;
  }
}

// 3000 rows (~1.6 MB of CSV) cross the reader's 256 KiB buffer several times.
TEST(SampleReader, ChunksOfAnySizeGiveTheRecordsAsWrittenBitForBit) {
  const fs::path dir = MakeSession("chunks", 3000);
  const std::vector<TickRecord> want = Written(3000);
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}}) {
    SampleReader reader(dir);
    ExpectSameRecords(ReadAll(reader, chunk), want);
    EXPECT_TRUE(reader.finished());
    EXPECT_EQ(reader.rows(), 3000u);
    EXPECT_EQ(reader.Read(std::span<TickRecord>()), 0u);
  }
  ExpectSameRecords(ReadSession(dir).records, want);
  fs::remove_all(dir);
}

TEST(SampleReader, GzipStreamsOfOneOrSeveralMembersReadTheSame) {
  const fs::path dir = MakeSession("gzip", 3000);
  const std::vector<TickRecord> want = Written(3000);
  const std::string text = ReadText(dir / kSamplesCsv);
  CompressSamples(dir);
  ASSERT_TRUE(fs::exists(dir / kSamplesCsvGz));
  {
    SampleReader reader(dir);
    ExpectSameRecords(ReadAll(reader, 100), want);
  }
  // Three members cut mid-row (as `cat a.gz b.gz c.gz` makes): one text.
  const std::size_t a = text.size() / 3 + 17, b = 2 * text.size() / 3 + 5;
  WriteText(dir / kSamplesCsvGz, DeflateGzip(text.substr(0, a)) +
                                     DeflateGzip(text.substr(a, b - a)) +
                                     DeflateGzip(text.substr(b)));
  {
    SampleReader reader(dir);
    ExpectSameRecords(ReadAll(reader, 333), want);
  }
  // Cut short: the rows before the cut come out, then the truncation is an error.
  const std::string gz = DeflateGzip(text);
  WriteText(dir / kSamplesCsvGz, gz.substr(0, gz.size() * 3 / 4));
  SampleReader reader(dir);
  std::vector<TickRecord> buffer(64);
  std::size_t rows = 0;
  try {
    while (const std::size_t n = reader.Read(buffer)) rows += n;
    FAIL() << "a truncated gzip stream was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_THAT(e.what(), HasSubstr("truncated gzip data"));
  }
  EXPECT_GT(rows, 1000u);
  EXPECT_LT(rows, 3000u);
  fs::remove_all(dir);
}

// Damaged compressed data is reported as such, also when it first inflates to rows that do
// not parse (the gzip check comes at the stream's end: the reader reads on to it).
TEST(SampleReader, DamagedGzipDataIsTheGzipErrorNotARowError) {
  const fs::path dir = MakeSession("damaged_gzip", 3000);
  CompressSamples(dir);
  std::string gz = ReadText(dir / kSamplesCsvGz);
  for (std::size_t i = gz.size() / 2; i < gz.size() / 2 + 64; ++i) gz[i] ^= 0x5a;
  WriteText(dir / kSamplesCsvGz, gz);
  try {
    ReadSession(dir);
    FAIL() << "damaged gzip data was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_THAT(e.what(), HasSubstr("corrupt gzip data")) << e.what();
  }
  fs::remove_all(dir);
}

// The rows before a corrupt one are returned; the corrupt one is ReadSession's error.
TEST(SampleReader, ACorruptRowIsAnErrorWhereTheReaderReachesIt) {
  const fs::path dir = MakeSession("corrupt", 3000, false);
  std::string text = ReadText(dir / kSamplesCsv);
  std::size_t at = 0;
  for (int line = 1; line < 2500; ++line) at = text.find('\n', at) + 1;  // start of line 2500
  text.insert(at, "x");
  WriteText(dir / kSamplesCsv, text);
  SampleReader reader(dir);
  std::vector<TickRecord> buffer(100);
  std::size_t rows = 0;
  std::string message;
  try {
    while (const std::size_t n = reader.Read(buffer)) rows += n;
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_THAT(message, HasSubstr("samples.csv:2500: corrupt row: column 't'"));
  EXPECT_EQ(rows, 2400u);  // the 24 whole chunks before the one holding line 2500
  try {
    ReadSession(dir);
    ADD_FAILURE() << "ReadSession accepted the corrupt row";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
  fs::remove_all(dir);
}

// The count in session.yaml is checked when the reader reaches the end.
TEST(SampleReader, ARowCountThatDoesNotMatchIsAnErrorAtTheEnd) {
  const fs::path dir = MakeSession("count", 500);
  std::string text = ReadText(dir / kSamplesCsv);
  text.resize(text.rfind('\n', text.size() - 2) + 1);  // the last row removed whole
  WriteText(dir / kSamplesCsv, text);
  SampleReader reader(dir);
  std::vector<TickRecord> buffer(1000);
  try {
    reader.Read(buffer);
    FAIL() << "a missing row was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataError);
    EXPECT_THAT(e.what(), HasSubstr("says 500 samples but"));
    EXPECT_THAT(e.what(), HasSubstr("has 499 complete rows"));
  }
  fs::remove_all(dir);
}

// What the reader allocates while it reads does not depend on how long the session is:
// no buffer sized by the file (ReadSession used to read the whole file into one).
TEST(SampleReader, ReadingAllocatesTheSameForAShortAndALongSession) {
  auto allocations = [](const fs::path& dir) {
    SampleReader reader(dir);
    std::vector<TickRecord> buffer(512);
    const std::size_t before = fhc::testing::AllocationCount();
    std::size_t rows = 0;
    while (const std::size_t n = reader.Read(buffer)) rows += n;
    EXPECT_GT(rows, 0u);
    return fhc::testing::AllocationCount() - before;
  };
  const fs::path short_dir = MakeSession("short", 1000);
  const fs::path long_dir = MakeSession("long", 30000);  // ~16 MB of CSV
  const std::size_t short_count = allocations(short_dir);
  const std::size_t long_count = allocations(long_dir);
  EXPECT_EQ(long_count, short_count);
  EXPECT_LE(long_count, 4u);  // freeing the source; nothing per row or per buffer refill
  CompressSamples(long_dir);
  CompressSamples(short_dir);
  EXPECT_EQ(allocations(long_dir), allocations(short_dir));
  fs::remove_all(short_dir);
  fs::remove_all(long_dir);
}

}  // namespace
}  // namespace fhc::session
