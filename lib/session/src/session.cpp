#include "fhc/session/session.h"

#include <fcntl.h>
#include <unistd.h>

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

// The whole file in one uninitialised buffer (a std::string would zero a 20 MB
// samples.csv before reading it).
struct FileBytes {
  std::unique_ptr<char[]> data;
  std::size_t size = 0;
  std::string_view view() const { return {data.get(), size}; }
};

FileBytes ReadWholeFile(const fs::path& path) {
  RequireRegularFile(path, ExitCode::kDataError, "a session's samples file");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw Error(ExitCode::kDataError, path.string() + ": cannot open (the session is incomplete)");
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  const off_t end = ::lseek(fd, 0, SEEK_END);
  if (end < 0 || ::lseek(fd, 0, SEEK_SET) != 0) {
    throw Error(ExitCode::kIoError, path.string() + ": cannot seek: " + std::strerror(errno));
  }
  FileBytes bytes;
  bytes.data.reset(new char[static_cast<std::size_t>(end) + 1]);
  while (bytes.size < static_cast<std::size_t>(end)) {
    const ssize_t n =
        ::read(fd, bytes.data.get() + bytes.size, static_cast<std::size_t>(end) - bytes.size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw Error(ExitCode::kIoError, path.string() + ": read failed: " + std::strerror(errno));
    if (n == 0) break;  // the file shrank meanwhile: parse what is there
    bytes.size += static_cast<std::size_t>(n);
  }
  return bytes;
}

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

// The rows after the header into session->records. A last row without its newline is
// dropped with a warning (the recorder stopped mid-row); any other bad row is an error.
void ParseRows(const fs::path& csv_path, std::string_view csv, std::size_t header_end,
               const std::vector<const Column*>& order, Session* session) {
  const TickRecord proto = RecordPrototype(session->metadata.sim_truth);
  session->records.reserve(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')));
  std::size_t pos = header_end + 1;
  std::size_t line_no = 2;
  while (pos < csv.size()) {
    const char* start = csv.data() + pos;
    const void* nl = std::memchr(start, '\n', csv.size() - pos);
    if (nl == nullptr) {
      session->truncated_last_row = true;
      session->warnings.push_back(csv_path.string() + ":" + std::to_string(line_no) +
                                  ": incomplete last row dropped (" +
                                  std::to_string(csv.size() - pos) +
                                  " bytes without a newline: the recorder stopped mid-row)");
      break;
    }
    const std::string_view line(start, static_cast<const char*>(nl) - start);
    TickRecord record = proto;
    const std::ptrdiff_t bad = ParseCsvRow(line, order, record);
    if (bad >= 0) {
      throw Error(ExitCode::kDataError, csv_path.string() + ":" + std::to_string(line_no) +
                                            ": corrupt row: " + CorruptRowReason(line, order, bad));
    }
    const std::string reason = BadValueReason(
        order, record, session->records.empty() ? nullptr : &session->records.back().t);
    if (!reason.empty()) {
      throw Error(ExitCode::kDataError,
                  csv_path.string() + ":" + std::to_string(line_no) + ": " + reason);
    }
    session->records.push_back(record);
    pos = static_cast<std::size_t>(static_cast<const char*>(nl) - csv.data()) + 1;
    ++line_no;
  }
}

// A closed session must hold the sample count its session.yaml states; an unfinished one
// keeps what was recovered, with a warning.
void CheckRowCount(const fs::path& dir, const fs::path& yaml_path, const fs::path& csv_path,
                   Session* session) {
  if (session->unfinished()) {
    session->warnings.push_back(dir.string() +
                                ": unfinished session (status still 'recording': the recorder "
                                "stopped without closing it); " +
                                std::to_string(session->records.size()) + " rows recovered");
  } else if (static_cast<std::size_t>(session->metadata.samples) != session->records.size()) {
    throw Error(ExitCode::kDataError,
                yaml_path.string() + ": says " + std::to_string(session->metadata.samples) +
                    " samples but " + csv_path.string() + " has " +
                    std::to_string(session->records.size()) + " complete rows");
  }
  if (session->cut_by_io_error()) {
    std::string why = "an I/O error";
    for (const SessionEvent& e : session->metadata.events) {
      const auto message = e.detail.find("message");
      if (e.kind == "io_error" && message != e.detail.end()) why += " (" + message->second + ")";
    }
    session->warnings.push_back(
        dir.string() + ": the recording was cut short by " + why + ": samples.csv holds " +
        std::to_string(session->records.size()) + " rows, up to t = " +
        FormatYamlNumber(session->records.empty() ? 0.0 : session->records.back().t) +
        " s; the rest of the run was not recorded");
  }
}

}  // namespace

Session ReadSession(const fs::path& dir) {
  const fs::path yaml_path = dir / kSessionYaml;
  internal::SessionFile file = ReadSessionYaml(dir, yaml_path);

  Session session;
  session.dir = dir;
  session.metadata = std::move(file.metadata);

  const fs::path csv_path = SamplesFile(dir);
  const FileBytes csv_bytes = ReadWholeFile(csv_path);
  std::string inflated;
  std::string_view csv = csv_bytes.view();
  if (csv_path.filename() == kSamplesCsvGz) {
    inflated = InflateGzip(csv, csv_path);
    csv = inflated;
  }
  const std::size_t header_end = csv.find('\n');
  if (header_end == std::string_view::npos) {
    throw Error(ExitCode::kDataError, csv_path.string() + ":1: no complete header row");
  }
  const std::vector<const Column*> order =
      HeaderColumns(csv_path, std::string_view(csv.data(), header_end), file);
  ParseRows(csv_path, csv, header_end, order, &session);
  CheckRowCount(dir, yaml_path, csv_path, &session);
  return session;
}

}  // namespace fhc::session
