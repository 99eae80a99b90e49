#include "fhc/session/session.h"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

#include "fhc/core/number_format.h"
#include "fhc/core/paths.h"
#include "fhc/session/compressed_samples.h"
#include "session_file.h"

namespace fhc::session {
namespace fs = std::filesystem;

namespace internal {

std::string SessionYamlText(const SessionMetadata& metadata, std::span<const Column> columns) {
  SessionFile file;
  file.metadata = metadata;
  for (const Column& c : columns) file.columns.push_back({c.name, c.unit});
  YAML::Node node = config::WriteConfig(file);
  // One line per column keeps the file readable; the config stays in block style.
  for (std::size_t i = 0; i < node["columns"].size(); ++i) {
    node["columns"][i].SetStyle(YAML::EmitterStyle::Flow);
  }
  YAML::Emitter out;
  out << YAML::Comment("fhc session: metadata of samples.csv (README, 'Sessions')")
      << YAML::Newline;
  out << node;
  return std::string(out.c_str()) + "\n";
}

}  // namespace internal

std::string UtcNowIso8601() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()) % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  char out[48];
  std::snprintf(out, sizeof out, "%.*s.%03dZ", static_cast<int>(n), text,
                static_cast<int>(ms.count()));
  return out;
}

namespace {

// The column list of session.yaml against fhc's column table: every problem, one per line.
void CheckColumns(const fs::path& yaml_path, const internal::SessionFile& file) {
  std::vector<std::string> problems;
  const bool truth = file.metadata.sim_truth;
  std::vector<std::string_view> known;
  for (const Column& c : Columns(true)) known.push_back(c.name);
  std::vector<std::string> seen;
  for (const internal::ColumnEntry& entry : file.columns) {
    const Column* column = FindColumn(entry.name);
    if (std::find(seen.begin(), seen.end(), entry.name) != seen.end()) {
      problems.push_back("column '" + entry.name + "' is listed twice");
    } else if (column == nullptr) {
      problems.push_back("unknown column '" + entry.name + "'" + SuggestNearest(entry.name, known));
    } else if (column->unit != entry.unit) {
      problems.push_back("column '" + entry.name + "' is in '" + entry.unit +
                         "' but fhc's column table has it in '" + column->unit + "'");
    } else if (column->sim_truth && !truth) {
      problems.push_back("column '" + entry.name + "' is simulated truth but sim_truth is false");
    }
    seen.push_back(entry.name);
  }
  for (const Column& c : Columns(truth)) {
    if (std::find(seen.begin(), seen.end(), c.name) == seen.end()) {
      problems.push_back("missing column '" + c.name + "' (" + c.meaning + ")");
    }
  }
  if (problems.empty()) return;
  std::string message;
  for (const std::string& p : problems)
    message += (message.empty() ? "" : "\n") + yaml_path.string() + ": columns: " + p;
  throw Error(ExitCode::kDataError, message);
}

// session.yaml of `dir`, read and checked against fhc's column table. Problems in the file
// are data errors; only a missing file stays kNoInput.
internal::SessionFile ReadSessionYaml(const fs::path& dir, const fs::path& yaml_path) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw Error(ExitCode::kNoInput, dir.string() + ": no such session directory");
  }
  if (!fs::exists(yaml_path, ec)) {
    throw Error(ExitCode::kNoInput,
                yaml_path.string() + ": missing (is " + dir.string() + " a session?)");
  }
  RequireRegularFile(yaml_path, ExitCode::kDataError, "a session file");
  internal::SessionFile file;
  try {
    config::ConfigDocument doc;
    doc.AddFile(yaml_path);
    config::ReadConfig(doc, file);
  } catch (const Error& e) {
    if (e.code() == ExitCode::kNoInput) throw;
    throw Error(ExitCode::kDataError, e.what());
  }
  CheckColumns(yaml_path, file);
  return file;
}

// Map the header to the column table; it must list session.yaml's columns in order.
std::vector<const Column*> HeaderColumns(const fs::path& csv_path, std::string_view header,
                                         const internal::SessionFile& file) {
  std::vector<const Column*> order;
  std::size_t index = 0;
  while (true) {
    const std::size_t comma = header.find(',');
    const std::string_view name = header.substr(0, comma);
    if (index >= file.columns.size() || name != file.columns[index].name) {
      throw Error(ExitCode::kDataError,
                  csv_path.string() + ":1: header column " + std::to_string(index + 1) + " is '" +
                      std::string(name) + "' but session.yaml lists " +
                      (index < file.columns.size() ? "'" + file.columns[index].name + "'"
                                                   : std::string("no more columns")));
    }
    order.push_back(FindColumn(name));
    ++index;
    if (comma == std::string_view::npos) break;
    header.remove_prefix(comma + 1);
  }
  if (index != file.columns.size()) {
    throw Error(ExitCode::kDataError, csv_path.string() + ":1: header has " +
                                          std::to_string(index) + " columns, session.yaml lists " +
                                          std::to_string(file.columns.size()));
  }
  return order;
}

// The record each row starts from: a session without simulated truth has NaN in those
// columns, which its CSV does not list.
TickRecord RecordPrototype(bool sim_truth) {
  TickRecord proto{};
  if (!sim_truth) {
    for (const Column& c : Columns(true)) {
      if (!c.sim_truth) continue;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      std::memcpy(reinterpret_cast<unsigned char*>(&proto) + c.offset, &nan, sizeof nan);
    }
  }
  return proto;
}

// What is wrong with `line`, whose field `bad` (or field count, when `bad` is past the
// columns) ParseCsvRow rejected.
std::string CorruptRowReason(std::string_view line, const std::vector<const Column*>& order,
                             std::ptrdiff_t bad) {
  std::string what;
  if (static_cast<std::size_t>(bad) >= order.size()) {
    const auto fields = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    what = "has " + std::to_string(fields) + " fields, expected " + std::to_string(order.size());
  } else {
    std::string_view field = line;
    for (std::ptrdiff_t i = 0; i < bad; ++i)
      field.remove_prefix(std::min(field.size(), field.find(',') + 1));
    field = field.substr(0, field.find(','));
    what = "column '" + order[static_cast<std::size_t>(bad)]->name + "': '" + std::string(field) +
           "' is not " +
           (order[static_cast<std::size_t>(bad)]->type == ColumnType::kReal ? "a number"
                                                                            : "an integer");
  }
  return what;
}

// What makes a parsed row unusable though every field is a number: ±Inf anywhere, NaN in a
// column where it is not fhc's "not applicable" (Column::may_be_nan) — from_chars takes
// "nan" and "inf", fhc writes neither there, so the file was damaged or edited — or a time
// that does not advance past the previous row's. Empty when the row is fine.
std::string BadValueReason(const std::vector<const Column*>& order, const TickRecord& record,
                           const double* previous_t) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(&record);
  for (const Column* c : order) {
    if (c->type != ColumnType::kReal) continue;
    double v;
    std::memcpy(&v, bytes + c->offset, sizeof v);
    if (!std::isfinite(v) && !(std::isnan(v) && c->may_be_nan)) {
      return "column '" + c->name + "' is " + FormatYamlNumber(v) +
             ": a session holds finite values only";
    }
  }
  if (previous_t != nullptr && !(record.t > *previous_t)) {
    return "column 't' = " + FormatYamlNumber(record.t) +
           " s does not advance past the previous "
           "row's " +
           FormatYamlNumber(*previous_t) + " s: time must increase row by row";
  }
  return {};
}

}  // namespace

// The bytes of a samples file, a buffer at a time: read(2) of samples.csv, or samples.csv.gz
// inflated as it is read (one gzip member or several, concatenated, each checked to its end:
// the errors of InflateGzip). The buffer holds at least one whole line; it grows only for a
// line longer than itself, which fhc never writes (MaxRowChars).
class SampleReader::Source {
 public:
  explicit Source(const fs::path& path) : path_(path), gzip_(path.filename() == kSamplesCsvGz) {
    RequireRegularFile(path, ExitCode::kDataError, "a session's samples file");
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) {
      throw Error(ExitCode::kDataError,
                  path.string() + ": cannot open (the session is incomplete)");
    }
    if (gzip_) {
      if (inflateInit2(&z_, kGzipWindowBits) != Z_OK) {
        ::close(fd_);
        throw Error(ExitCode::kSoftware, path.string() + ": cannot start zlib");
      }
      input_.reset(new char[kInputBytes]);
    }
    buffer_.reset(new char[capacity_]);
  }
  ~Source() {
    if (gzip_) inflateEnd(&z_);
    ::close(fd_);
  }
  Source(const Source&) = delete;
  Source& operator=(const Source&) = delete;

  // The rest of the data read and dropped, so that a damaged gzip stream is reported as
  // such (its CRC and length are checked at its end) rather than as the garbage rows it
  // inflated to: ReadSession inflated the whole file before it parsed a row. Plain files:
  // nothing to check, nothing read.
  void Drain() {
    while (gzip_) {
      begin_ = end_ = 0;
      if (!Fill()) return;
    }
  }

  std::string_view Pending() const { return {buffer_.get() + begin_, end_ - begin_}; }
  void Consume(std::size_t n) { begin_ += n; }

  // Appends more bytes after Pending(); false at the end of the data.
  bool Fill() {
    if (begin_ > 0) {
      std::memmove(buffer_.get(), buffer_.get() + begin_, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    if (end_ == capacity_) {
      std::unique_ptr<char[]> bigger(new char[2 * capacity_]);
      std::memcpy(bigger.get(), buffer_.get(), end_);
      buffer_ = std::move(bigger);
      capacity_ *= 2;
    }
    const std::size_t before = end_;
    if (gzip_) {
      Inflate();
    } else {
      const std::size_t n = ReadSome(buffer_.get() + end_, capacity_ - end_);
      end_ += n;
    }
    return end_ > before;
  }

 private:
  static constexpr int kGzipWindowBits = 15 + 16;  // a gzip wrapper, as DeflateGzip writes
  static constexpr std::size_t kInputBytes = std::size_t{1} << 16;

  std::size_t ReadSome(char* to, std::size_t size) {
    while (true) {
      const ssize_t n = ::read(fd_, to, size);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        throw Error(ExitCode::kIoError, path_.string() + ": read failed: " + std::strerror(errno));
      }
      return static_cast<std::size_t>(n);
    }
  }

  // More compressed input; false at the end of the file.
  bool ReadInput() {
    if (input_eof_) return false;
    const std::size_t n = ReadSome(input_.get(), kInputBytes);
    if (compressed_ == 0 && !IsGzip(std::string_view(input_.get(), n))) {
      throw Error(ExitCode::kDataError, path_.string() + ": not gzip data (no gzip header)");
    }
    compressed_ += n;
    if (n == 0) {
      input_eof_ = true;
      return false;
    }
    z_.next_in = reinterpret_cast<Bytef*>(input_.get());
    z_.avail_in = static_cast<uInt>(n);
    return true;
  }

  // Inflates into the free part of the buffer until some text came out or the data ended.
  void Inflate() {
    while (!stream_done_) {
      if (z_.avail_in == 0 && !ReadInput()) {
        if (member_ended_) {
          stream_done_ = true;
          return;
        }
        throw Error(ExitCode::kDataError,
                    path_.string() + ": truncated gzip data (the stream ends after " +
                        std::to_string(text_bytes_) + " bytes of text, before its trailer)");
      }
      if (member_ended_) {
        // More bytes after a member's end: the next member (as `cat a.gz b.gz` makes).
        if (inflateReset(&z_) != Z_OK) {
          stream_done_ = true;
          return;
        }
        member_ended_ = false;
      }
      const std::size_t room = capacity_ - end_;
      z_.next_out = reinterpret_cast<Bytef*>(buffer_.get() + end_);
      z_.avail_out = static_cast<uInt>(room);
      const int code = inflate(&z_, Z_NO_FLUSH);
      const std::size_t made = room - z_.avail_out;
      end_ += made;
      text_bytes_ += made;
      if (code == Z_STREAM_END) {
        member_ended_ = true;
      } else if (code != Z_OK && code != Z_BUF_ERROR) {
        throw Error(
            ExitCode::kDataError,
            path_.string() + ": corrupt gzip data (" +
                (z_.msg != nullptr ? std::string(z_.msg) : "zlib error " + std::to_string(code)) +
                ")");
      }
      if (made > 0) return;
    }
  }

  fs::path path_;
  bool gzip_ = false;
  int fd_ = -1;
  std::unique_ptr<char[]> buffer_;
  std::size_t capacity_ = std::size_t{1} << 18;
  std::size_t begin_ = 0, end_ = 0;
  // gzip only
  z_stream z_{};
  std::unique_ptr<char[]> input_;
  std::size_t compressed_ = 0, text_bytes_ = 0;
  bool input_eof_ = false, member_ended_ = false, stream_done_ = false;
};

SampleReader::SampleReader(const fs::path& dir) : dir_(dir), yaml_path_(dir / kSessionYaml) {
  internal::SessionFile file = ReadSessionYaml(dir, yaml_path_);
  metadata_ = std::move(file.metadata);
  csv_path_ = SamplesFile(dir);
  source_ = std::make_unique<Source>(csv_path_);
  std::string_view header;
  if (!NextLine(&header)) {
    throw Error(ExitCode::kDataError, csv_path_.string() + ":1: no complete header row");
  }
  order_ = HeaderColumns(csv_path_, header, file);
  prototype_ = RecordPrototype(metadata_.sim_truth);
  line_no_ = 2;
}

SampleReader::~SampleReader() = default;

std::size_t SampleReader::ExpectedRows() const {
  if (metadata_.status == SessionStatus::kRecording || metadata_.samples <= 0) return 0;
  // Never more than the file could hold: a field is at least one character and its comma
  // (deflate compresses at most 1032:1).
  std::error_code ec;
  const std::uintmax_t bytes = fs::file_size(csv_path_, ec);
  if (ec) return 0;
  const std::uintmax_t factor = csv_path_.filename() == kSamplesCsvGz ? 1032 : 1;
  const std::uintmax_t most = bytes * factor / (2 * std::max<std::size_t>(order_.size(), 1));
  return static_cast<std::size_t>(
      std::min<std::uintmax_t>(static_cast<std::uintmax_t>(metadata_.samples), most));
}

// The next line without its newline (consumed from the source); false at the end of the
// data, where the bytes after the last newline stay pending.
bool SampleReader::NextLine(std::string_view* line) {
  std::size_t scanned = 0;
  while (true) {
    const std::string_view pending = source_->Pending();
    const void* nl = std::memchr(pending.data() + scanned, '\n', pending.size() - scanned);
    if (nl != nullptr) {
      const std::size_t length =
          static_cast<std::size_t>(static_cast<const char*>(nl) - pending.data());
      *line = pending.substr(0, length);
      source_->Consume(length + 1);
      return true;
    }
    scanned = pending.size();
    if (!source_->Fill()) return false;
  }
}

std::size_t SampleReader::Read(std::span<TickRecord> out) {
  std::size_t n = 0;
  while (!finished_ && n < out.size()) {
    std::string_view line;
    if (!NextLine(&line)) {
      const std::size_t rest = source_->Pending().size();
      if (rest > 0) {
        truncated_last_row_ = true;
        warnings_.push_back(csv_path_.string() + ":" + std::to_string(line_no_) +
                            ": incomplete last row dropped (" + std::to_string(rest) +
                            " bytes without a newline: the recorder stopped mid-row)");
      }
      Finish();
      break;
    }
    TickRecord& record = out[n];
    record = prototype_;
    const std::ptrdiff_t bad = ParseCsvRow(line, order_, record);
    std::string reason;
    if (bad >= 0) {
      reason = "corrupt row: " + CorruptRowReason(line, order_, bad);
    } else {
      reason = BadValueReason(order_, record, rows_ == 0 ? nullptr : &last_t_);
    }
    if (!reason.empty()) {
      source_->Drain();  // a damaged gzip stream is that error, not this row's
      throw Error(ExitCode::kDataError,
                  csv_path_.string() + ":" + std::to_string(line_no_) + ": " + reason);
    }
    last_t_ = record.t;
    ++rows_;
    ++n;
    ++line_no_;
  }
  return n;
}

// A closed session must hold the sample count its session.yaml states; an unfinished one
// keeps what was recovered, with a warning.
void SampleReader::Finish() {
  source_.reset();
  finished_ = true;
  if (metadata_.status == SessionStatus::kRecording) {
    warnings_.push_back(dir_.string() +
                        ": unfinished session (status still 'recording': the recorder "
                        "stopped without closing it); " +
                        std::to_string(rows_) + " rows recovered");
  } else if (static_cast<std::size_t>(metadata_.samples) != rows_) {
    throw Error(ExitCode::kDataError, yaml_path_.string() + ": says " +
                                          std::to_string(metadata_.samples) + " samples but " +
                                          csv_path_.string() + " has " + std::to_string(rows_) +
                                          " complete rows");
  }
  if (metadata_.status == SessionStatus::kIoError) {
    std::string why = "an I/O error";
    for (const SessionEvent& e : metadata_.events) {
      const auto message = e.detail.find("message");
      if (e.kind == "io_error" && message != e.detail.end()) why += " (" + message->second + ")";
    }
    warnings_.push_back(dir_.string() + ": the recording was cut short by " + why +
                        ": samples.csv holds " + std::to_string(rows_) +
                        " rows, up to t = " + FormatYamlNumber(rows_ == 0 ? 0.0 : last_t_) +
                        " s; the rest of the run was not recorded");
  }
}

Session ReadSession(const fs::path& dir) {
  SampleReader reader(dir);
  Session session;
  session.dir = dir;
  session.records.reserve(reader.ExpectedRows());
  // A chunk at a time into the vector (no zero-filled slots to overwrite).
  constexpr std::size_t kChunk = 1024;
  std::unique_ptr<TickRecord[]> chunk(new TickRecord[kChunk]);
  while (const std::size_t n = reader.Read({chunk.get(), kChunk})) {
    session.records.insert(session.records.end(), chunk.get(), chunk.get() + n);
  }
  session.truncated_last_row = reader.truncated_last_row();
  session.warnings = reader.warnings();
  session.metadata = reader.TakeMetadata();
  return session;
}

}  // namespace fhc::session
