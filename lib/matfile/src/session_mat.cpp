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

MatValue Metadata(const session::Session& s) {
  const session::SessionMetadata& m = s.metadata;
  auto out = std::make_shared<MatStruct>();
  out->Add("tool", Chars(m.tool));
  out->Add("tool_version", Chars(m.tool_version));
  out->Add("start_time_utc", Chars(m.start_time_utc));
  out->Add("end_time_utc", Chars(m.end_time_utc));
  out->Add("backend", Chars(m.backend));
  out->Add("rate_hz", Scalar(m.rate_hz));
  out->Add("status", Chars(StatusName(m.status)));
  out->Add("samples", Scalar(static_cast<double>(s.records.size())));
  out->Add("sim_truth", MatLogical{m.sim_truth});
  out->Add("truncated_last_row", MatLogical{s.truncated_last_row});
  auto summary = std::make_shared<MatStruct>();
  for (const auto& [name, value] : m.summary) summary->Add(name, Scalar(value));
  out->Add("summary", summary);
  out->Add("config_yaml", Chars(m.config.IsDefined() ? YAML::Dump(m.config) : ""));
  return out;
}

// The columns in chunks of `chunk` rows: one column's chunk in memory at a time.
void WriteColumns(MatFile& file, const session::Session& s, std::span<const session::Column> cols,
                  std::size_t chunk) {
  const std::size_t n = s.records.size();
  std::vector<double> reals;
  std::vector<std::int64_t> ints;
  for (const session::Column& c : cols) {
    if (n == 0) {
      file.Write(c.name, MatDoubles{0, 1, {}});
      continue;
    }
    for (std::size_t begin = 0; begin < n; begin += chunk) {
      const std::size_t end = std::min(n, begin + chunk);
      if (c.type == session::ColumnType::kInteger) {
        ints.clear();
        for (std::size_t k = begin; k < end; ++k) {
          std::int64_t v = 0;
          std::memcpy(&v, reinterpret_cast<const char*>(&s.records[k]) + c.offset, sizeof v);
          ints.push_back(v);
        }
        file.AppendInt64(c.name, ints);
      } else {
        reals.clear();
        for (std::size_t k = begin; k < end; ++k) {
          reals.push_back(session::ColumnValue(s.records[k], c));
        }
        file.AppendDoubles(c.name, reals);
      }
    }
  }
}

MatExportStats WriteAll(MatFile& file, const session::Session& s, std::size_t chunk) {
  const std::span<const session::Column> cols = session::Columns(s.metadata.sim_truth);
  for (const session::Column& c : cols) {
    if (c.name == "units" || c.name == "meaning" || c.name == "events" || c.name == "config" ||
        c.name == "metadata" || MatlabName(c.name) != c.name) {
      throw Error(ExitCode::kSoftware,
                  "column '" + c.name + "' cannot be a variable of the .mat layout");
    }
  }
  WriteColumns(file, s, cols, chunk);
  auto units = std::make_shared<MatStruct>();
  auto meaning = std::make_shared<MatStruct>();
  for (const session::Column& c : cols) {
    units->Add(c.name, Chars(c.unit));
    meaning->Add(c.name, Chars(c.meaning));
  }
  file.Write("units", units);
  file.Write("meaning", meaning);
  file.Write("events", Events(s.metadata.events));
  file.Write("config", s.metadata.config.IsMap() ? FromYaml(s.metadata.config)
                                                 : MatValue(std::make_shared<MatStruct>()));
  file.Write("metadata", Metadata(s));
  return MatExportStats{s.records.size(), cols.size(), s.metadata.events.size()};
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

MatExportStats WriteSessionMat(const session::Session& session, const fs::path& target,
                               std::size_t chunk_rows) {
  if (chunk_rows == 0) throw Error(ExitCode::kSoftware, "WriteSessionMat: chunk_rows is 0");
  std::error_code ec;
  if (fs::is_directory(target, ec)) {
    throw Error(ExitCode::kCantCreate, target.string() + ": is a directory");
  }
  const fs::path temporary = CreateTemporary(target);
  try {
    MatFile file(temporary);
    const MatExportStats stats = WriteAll(file, session, chunk_rows);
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

}  // namespace fhc::matfile
