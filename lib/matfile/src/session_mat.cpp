#include "fhc/matfile/session_mat.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <memory>
#include <optional>
#include <span>

#include "fhc/core/status.h"
#include "mat_writer.h"

namespace fhc::matfile {
namespace {

namespace fs = std::filesystem;
using internal::Chars;
using internal::MatChars;
using internal::MatDoubles;
using internal::MatFile;
using internal::MatLogical;
using internal::MatStruct;
using internal::MatValue;
using internal::Scalar;

std::optional<double> AsNumber(const YAML::Node& n) {
  double v = 0.0;
  if (YAML::convert<double>::decode(n, v)) return v;
  return std::nullopt;
}

std::optional<bool> AsBool(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

// A YAML value as MATLAB sees it (the mapping is in session_mat.h).
MatValue FromYaml(const YAML::Node& n) {
  if (n.IsMap()) {
    auto s = std::make_shared<MatStruct>();
    for (const auto& kv : n) s->Add(kv.first.Scalar(), FromYaml(kv.second));
    return s;
  }
  if (n.IsSequence()) {
    MatDoubles row{1, n.size(), {}};
    for (const YAML::Node& item : n) {
      const std::optional<double> v = item.IsScalar() ? AsNumber(item) : std::nullopt;
      if (!v) break;
      row.values.push_back(*v);
    }
    if (row.values.size() == n.size() && n.size() > 0) return row;
    auto s = std::make_shared<MatStruct>();
    std::size_t k = 0;
    for (const YAML::Node& item : n) s->Add("item" + std::to_string(++k), FromYaml(item));
    return s;
  }
  if (n.IsScalar()) {
    if (const auto v = AsNumber(n)) return Scalar(*v);
    if (const auto b = AsBool(n)) return MatLogical{*b};
    return Chars(n.Scalar());
  }
  return Chars("");  // null
}

// A detail value: a number when it reads as one (details are written by FormatYamlNumber).
MatValue DetailValue(const std::string& text) {
  YAML::Node n(text);
  if (const auto v = AsNumber(n)) return Scalar(*v);
  return Chars(text);
}

MatValue Events(const std::vector<session::SessionEvent>& events) {
  auto s = std::make_shared<MatStruct>();
  s->Add("count", Scalar(static_cast<double>(events.size())));
  if (events.empty()) return s;  // empty arrays are left out: Octave misreads them
  MatDoubles t{events.size(), 1, {}};
  MatChars kind;
  auto detail = std::make_shared<MatStruct>();
  for (std::size_t i = 0; i < events.size(); ++i) {
    t.values.push_back(events[i].t);
    kind.rows.push_back(events[i].kind);
    auto d = std::make_shared<MatStruct>();
    for (const auto& [key, value] : events[i].detail) d->Add(key, DetailValue(value));
    detail->Add("e" + std::to_string(i + 1), d);
  }
  s->Add("t", t);
  s->Add("kind", kind);
  s->Add("detail", detail);
  return s;
}

std::string StatusName(session::SessionStatus status) {
  for (const auto& [name, value] : session::EnumNames(status)) {
    if (value == status) return std::string(name);
  }
  return "unknown";
}

// What metadata.samples and .truncated_last_row say are the rows the file holds.
MatValue Metadata(const session::SessionMetadata& m, std::size_t rows, bool truncated_last_row) {
  auto out = std::make_shared<MatStruct>();
  out->Add("tool", Chars(m.tool));
  out->Add("tool_version", Chars(m.tool_version));
  out->Add("start_time_utc", Chars(m.start_time_utc));
  out->Add("end_time_utc", Chars(m.end_time_utc));
  out->Add("backend", Chars(m.backend));
  out->Add("rate_hz", Scalar(m.rate_hz));
  out->Add("status", Chars(StatusName(m.status)));
  out->Add("samples", Scalar(static_cast<double>(rows)));
  out->Add("sim_truth", MatLogical{m.sim_truth});
  out->Add("truncated_last_row", MatLogical{truncated_last_row});
  auto summary = std::make_shared<MatStruct>();
  for (const auto& [name, value] : m.summary) summary->Add(name, Scalar(value));
  out->Add("summary", summary);
  out->Add("config_yaml", Chars(m.config.IsDefined() ? YAML::Dump(m.config) : ""));
  return out;
}

std::span<const session::Column> CheckedColumns(bool sim_truth) {
  const std::span<const session::Column> cols = session::Columns(sim_truth);
  for (const session::Column& c : cols) {
    if (c.name == "units" || c.name == "meaning" || c.name == "events" || c.name == "config" ||
        c.name == "metadata" || MatlabName(c.name) != c.name) {
      throw Error(ExitCode::kSoftware,
                  "column '" + c.name + "' cannot be a variable of the .mat layout");
    }
  }
  return cols;
}

// The column variables, filled as records arrive: every column's rows are buffered up to
// `chunk` and then appended to its variable, all columns side by side (matio appends to an
// existing v7.3 variable by extending its HDF5 dataset). Memory: one chunk per column,
// whatever the number of rows.
class ColumnStreams {
 public:
  ColumnStreams(MatFile& file, std::span<const session::Column> cols, std::size_t chunk)
      : file_(file), cols_(cols), chunk_(chunk), buffers_(cols.size()) {
    for (std::size_t i = 0; i < cols_.size(); ++i) {
      if (Integer(i)) {
        buffers_[i].ints.reserve(chunk_);
      } else {
        buffers_[i].reals.reserve(chunk_);
      }
    }
  }

  void Add(std::span<const session::TickRecord> records) {
    while (!records.empty()) {
      const std::size_t take = std::min(records.size(), chunk_ - pending_);
      for (std::size_t i = 0; i < cols_.size(); ++i) {
        const session::Column& c = cols_[i];
        Buffer& b = buffers_[i];
        for (std::size_t k = 0; k < take; ++k) {
          if (Integer(i)) {
            std::int64_t v = 0;
            std::memcpy(&v, reinterpret_cast<const char*>(&records[k]) + c.offset, sizeof v);
            b.ints.push_back(v);
          } else {
            b.reals.push_back(session::ColumnValue(records[k], c));
          }
        }
      }
      pending_ += take;
      rows_ += take;
      records = records.subspan(take);
      if (pending_ == chunk_) Flush();
    }
  }

  /// The last, partial chunk; a session without rows gets N×1 empty (0×1) variables.
  void Finish() {
    if (pending_ > 0) Flush();
    if (rows_ > 0) return;
    for (const session::Column& c : cols_) file_.Write(c.name, MatDoubles{0, 1, {}});
  }

  std::size_t rows() const { return rows_; }

 private:
  struct Buffer {
    std::vector<double> reals;
    std::vector<std::int64_t> ints;
  };
  bool Integer(std::size_t i) const { return cols_[i].type == session::ColumnType::kInteger; }

  void Flush() {
    for (std::size_t i = 0; i < cols_.size(); ++i) {
      Buffer& b = buffers_[i];
      if (Integer(i)) {
        file_.AppendInt64(cols_[i].name, b.ints);
        b.ints.clear();
      } else {
        file_.AppendDoubles(cols_[i].name, b.reals);
        b.reals.clear();
      }
    }
    pending_ = 0;
  }

  MatFile& file_;
  std::span<const session::Column> cols_;
  std::size_t chunk_;
  std::vector<Buffer> buffers_;
  std::size_t pending_ = 0;  ///< rows buffered in every column
  std::size_t rows_ = 0;     ///< rows added in all
};

// Everything after the columns: units, meaning, events, config, metadata.
void WriteDescription(MatFile& file, std::span<const session::Column> cols,
                      const session::SessionMetadata& m, std::size_t rows,
                      bool truncated_last_row) {
  auto units = std::make_shared<MatStruct>();
  auto meaning = std::make_shared<MatStruct>();
  for (const session::Column& c : cols) {
    units->Add(c.name, Chars(c.unit));
    meaning->Add(c.name, Chars(c.meaning));
  }
  file.Write("units", units);
  file.Write("meaning", meaning);
  file.Write("events", Events(m.events));
  file.Write("config",
             m.config.IsMap() ? FromYaml(m.config) : MatValue(std::make_shared<MatStruct>()));
  file.Write("metadata", Metadata(m, rows, truncated_last_row));
}

// A new, empty file beside `target` (created with O_EXCL, so nothing there is reused).
fs::path CreateTemporary(const fs::path& target) {
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string pattern = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) {
    throw Error(ExitCode::kCantCreate, target.string() + ": cannot create a temporary in " +
                                           dir.string() + ": " + std::strerror(errno));
  }
  // mkstemp's 0600 would make the export private: give it the mode a new file gets.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);
  return pattern;
}

}  // namespace

std::string MatlabName(std::string_view key) {
  std::string out;
  for (char c : key) {
    const auto u = static_cast<unsigned char>(c);
    out += (std::isalnum(u) != 0 && u < 0x80) || c == '_' ? c : '_';
  }
  if (out.empty() || std::isalpha(static_cast<unsigned char>(out[0])) == 0) out = "x" + out;
  if (out.size() > 63) out.resize(63);
  return out;
}

namespace {

// `write(file)` into a temporary beside `target`, renamed into place when it returns.
template <class Write>
MatExportStats WriteAtomically(const fs::path& target, Write write) {
  std::error_code ec;
  if (fs::is_directory(target, ec)) {
    throw Error(ExitCode::kCantCreate, target.string() + ": is a directory");
  }
  const fs::path temporary = CreateTemporary(target);
  try {
    MatFile file(temporary);
    const MatExportStats stats = write(file);
    file.Close();
    if (::rename(temporary.c_str(), target.c_str()) != 0) {
      throw Error(ExitCode::kIoError, target.string() + ": cannot rename " + temporary.string() +
                                          " into place: " + std::strerror(errno));
    }
    return stats;
  } catch (...) {
    fs::remove(temporary, ec);
    throw;
  }
}

}  // namespace

MatExportStats WriteSessionMat(const session::Session& session, const fs::path& target,
                               std::size_t chunk_rows) {
  if (chunk_rows == 0) throw Error(ExitCode::kSoftware, "WriteSessionMat: chunk_rows is 0");
  return WriteAtomically(target, [&](MatFile& file) {
    const session::SessionMetadata& m = session.metadata;
    const std::span<const session::Column> cols = CheckedColumns(m.sim_truth);
    ColumnStreams columns(file, cols, chunk_rows);
    columns.Add(session.records);
    columns.Finish();
    WriteDescription(file, cols, m, columns.rows(), session.truncated_last_row);
    return MatExportStats{columns.rows(), cols.size(), m.events.size(), session.truncated_last_row,
                          session.warnings};
  });
}

MatExportStats ExportSessionMat(const fs::path& session_dir, const fs::path& target,
                                const MatExportOptions& options) {
  if (options.read_chunk_rows == 0 || options.write_chunk_rows == 0) {
    throw Error(ExitCode::kSoftware, "ExportSessionMat: a chunk size is 0");
  }
  // The session is opened (session.yaml read and checked) before anything is created.
  session::SampleReader reader(session_dir);
  return WriteAtomically(target, [&](MatFile& file) {
    const session::SessionMetadata& m = reader.metadata();
    const std::span<const session::Column> cols = CheckedColumns(m.sim_truth);
    ColumnStreams columns(file, cols, options.write_chunk_rows);
    std::unique_ptr<session::TickRecord[]> records(
        new session::TickRecord[options.read_chunk_rows]);
    while (const std::size_t n = reader.Read({records.get(), options.read_chunk_rows})) {
      columns.Add({records.get(), n});
    }
    records.reset();
    columns.Finish();
    // reader.rows() is what the file holds: a dropped incomplete last row is not counted.
    if (columns.rows() != reader.rows()) {
      throw Error(ExitCode::kSoftware, "ExportSessionMat: " + std::to_string(columns.rows()) +
                                           " rows written of " + std::to_string(reader.rows()));
    }
    WriteDescription(file, cols, m, reader.rows(), reader.truncated_last_row());
    return MatExportStats{reader.rows(), cols.size(), m.events.size(), reader.truncated_last_row(),
                          reader.warnings()};
  });
}

}  // namespace fhc::matfile
