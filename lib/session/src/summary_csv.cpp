#include "fhc/session/summary_csv.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "fhc/core/number_format.h"
#include "fhc/core/status.h"

namespace fhc::session {
namespace {

constexpr const char* kAxis[2] = {"x", "y"};

bool IsBlank(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

std::string Trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && IsBlank(s[b])) ++b;
  while (e > b && IsBlank(s[e - 1])) --e;
  return std::string(s.substr(b, e - b));
}

std::string Mm(double m) { return FormatShortest(m * 1e3); }

// ε in mm rounded to 1 pm, so 2.5e-3 m prints as 2.5 (fhc-replay names its runs the same).
std::string EpsilonMm(double m) { return FormatShortest(std::round(m * 1e12) / 1e9); }

std::string Where(const std::string& source, int line) {
  return source + ":" + std::to_string(line) + ": ";
}

// The field starting at text[i] (after any blanks): quoted or not; i ends on the delimiter.
std::string ParseField(std::string_view text, std::size_t& i, int& line, std::size_t index,
                       const std::string& source, bool& content) {
  const std::size_t n = text.size();
  const std::size_t start = i;
  while (i < n && (text[i] == ' ' || text[i] == '\t')) ++i;
  const std::string field_no = "field " + std::to_string(index + 1) + ": ";
  if (i < n && text[i] == '"') {
    content = true;
    const int first_line = line;
    std::string field;
    for (++i;; ++i) {
      if (i >= n) {
        throw Error(ExitCode::kDataError,
                    Where(source, first_line) + field_no + "unterminated quoted field");
      }
      if (text[i] == '"') {
        if (i + 1 < n && text[i + 1] == '"') {
          field += '"';
          ++i;
          continue;
        }
        ++i;
        break;
      }
      if (text[i] == '\n') ++line;
      field += text[i];
    }
    while (i < n && (text[i] == ' ' || text[i] == '\t')) ++i;
    if (i < n && text[i] != ',' && text[i] != '\n' && text[i] != '\r') {
      throw Error(ExitCode::kDataError,
                  Where(source, line) + field_no + "text after the closing quote");
    }
    return field;
  }
  while (i < n && text[i] != ',' && text[i] != '\n' && text[i] != '\r') {
    if (text[i] == '"') {
      throw Error(ExitCode::kDataError, Where(source, line) + field_no +
                                            "a quote inside an unquoted field (quote the "
                                            "whole field and double the quote)");
    }
    ++i;
  }
  std::string field = Trim(text.substr(start, i - start));
  content = content || !field.empty();
  return field;
}

// A length column is in m under its bare name, in mm with the "_mm" suffix.
struct Binding {
  std::size_t column = 0;
  double scale = 1.0;
  bool present = false;
};

struct SummaryColumns {
  Binding session, mode, coordinator, eps, samples, run_dir, note;
  Binding status, cause, source, source_status, subject_id, subject_group;
  Binding rms[2][2], max[2][2];
  Binding max_ea, rms_r, outside, engaged, switches;
};

SummaryColumns BindColumns(const std::vector<std::string>& header, const std::string& source) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < header.size(); ++i) index.emplace(header[i], i);
  std::vector<std::string> missing;
  auto length = [&](const std::string& name) {
    if (auto it = index.find(name + "_mm"); it != index.end())
      return Binding{it->second, 1e-3, true};
    if (auto it = index.find(name); it != index.end()) return Binding{it->second, 1.0, true};
    missing.push_back(name + "_mm");
    return Binding{};
  };
  auto plain = [&](const std::string& name, bool required) {
    if (auto it = index.find(name); it != index.end()) return Binding{it->second, 1.0, true};
    if (required) missing.push_back(name);
    return Binding{};
  };
  SummaryColumns c;
  c.eps = length("epsilon");
  c.coordinator = plain("coordinator", true);
  for (int r = 0; r < 2; ++r) {
    for (int a = 0; a < 2; ++a) {
      const std::string suffix = "e" + std::to_string(r + 1) + "_" + kAxis[a];
      c.rms[r][a] = length("rms_" + suffix);
      c.max[r][a] = length("max_" + suffix);
    }
  }
  c.max_ea = length("max_eA");
  c.rms_r = length("rms_R");
  c.outside = plain("frac_outside", true);
  c.engaged = plain("engaged_frac", true);
  c.switches = plain("switches", true);
  c.session = plain("session", false);
  c.mode = plain("mode", false);
  c.samples = plain("samples", false);
  c.run_dir = plain("run_dir", false);
  c.note = plain("note", false);
  c.status = plain("status", false);
  c.cause = plain("cause", false);
  c.source = plain("source", false);
  c.source_status = plain("source_status", false);
  c.subject_id = plain("subject_id", false);
  c.subject_group = plain("subject_group", false);
  if (!missing.empty()) {
    std::string list;
    for (const std::string& m : missing) list += (list.empty() ? "" : ", ") + m;
    throw Error(ExitCode::kDataError,
                source + ": the header lacks column(s) " + list +
                    " (a length column may also be given in m under its name without _mm)");
  }
  return c;
}

SummaryRow ParseRow(const CsvRecord& record, const SummaryColumns& c,
                    const std::vector<std::string>& header, const std::string& source) {
  const std::vector<std::string>& cells = record.fields;
  auto number = [&](const Binding& b) {
    if (!b.present) return std::numeric_limits<double>::quiet_NaN();
    const std::string& cell = cells[b.column];
    if (cell.empty() || cell == "nan" || cell == "NaN")
      return std::numeric_limits<double>::quiet_NaN();
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    const std::string at =
        Where(source, record.line) + "column " + header[b.column] + ": '" + cell + "'";
    if (end == cell.c_str() || *end != '\0') {
      throw Error(ExitCode::kDataError, at + " is not a number");
    }
    if (std::isinf(v)) throw Error(ExitCode::kDataError, at + " is not a finite number");
    return v * b.scale;
  };
  auto text = [&](const Binding& b) { return b.present ? cells[b.column] : std::string(); };
  SummaryRow row;
  row.epsilon_m = number(c.eps);
  if (!std::isfinite(row.epsilon_m)) {
    throw Error(ExitCode::kDataError, Where(source, record.line) + "column " +
                                          header[c.eps.column] + " must be a finite ε");
  }
  row.session = text(c.session);
  row.mode = text(c.mode);
  row.coordinator = text(c.coordinator);
  for (int r = 0; r < 2; ++r) {
    for (int a = 0; a < 2; ++a) {
      row.rms_e[r][a] = number(c.rms[r][a]);
      row.max_e[r][a] = number(c.max[r][a]);
    }
  }
  row.max_e_a = number(c.max_ea);
  row.rms_r = number(c.rms_r);
  row.frac_outside = number(c.outside);
  row.engaged_frac = number(c.engaged);
  row.switches = number(c.switches);
  row.samples = number(c.samples);
  row.run_dir = text(c.run_dir);
  row.note = text(c.note);
  row.status = text(c.status);
  row.cause = text(c.cause);
  row.source = text(c.source);
  row.source_status = text(c.source_status);
  row.subject_id = text(c.subject_id);
  row.subject_group = text(c.subject_group);
  return row;
}

}  // namespace

SummaryRow SummaryRowOf(const RunMetrics& m) {
  SummaryRow row;
  for (int r = 0; r < 2; ++r) {
    for (int a = 0; a < 2; ++a) {
      row.rms_e[r][a] = m.rms_e[r][a];
      row.max_e[r][a] = m.max_e[r][a];
    }
  }
  row.max_e_a = m.max_e_a;
  row.frac_outside = m.frac_outside;
  row.engaged_frac = m.engaged_frac;
  row.switches = static_cast<double>(m.switches);
  row.rms_r = m.rms_r;
  row.samples = static_cast<double>(m.samples);
  return row;
}

std::vector<std::string> SummaryCsvColumns() {
  return {"session",      "mode",        "coordinator", "epsilon_mm",    "rms_e1_x_mm",
          "rms_e1_y_mm",  "rms_e2_x_mm", "rms_e2_y_mm", "max_e1_x_mm",   "max_e1_y_mm",
          "max_e2_x_mm",  "max_e2_y_mm", "max_eA_mm",   "frac_outside",  "engaged_frac",
          "switches",     "rms_R_mm",    "samples",     "run_dir",       "note",
          "status",       "cause",       "source",      "source_status", "subject_id",
          "subject_group"};
}

std::string CsvField(std::string_view value) {
  const bool edge = !value.empty() && (IsBlank(value.front()) || IsBlank(value.back()));
  if (value.find_first_of(",\"\r\n") == std::string_view::npos && !edge) {
    return std::string(value);
  }
  std::string out = "\"";
  for (char c : value) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

std::string FormatSummaryCsv(std::span<const SummaryRow> rows) {
  std::string out;
  const std::vector<std::string> columns = SummaryCsvColumns();
  for (std::size_t i = 0; i < columns.size(); ++i) out += (i ? "," : "") + columns[i];
  out += '\n';
  for (const SummaryRow& r : rows) {
    out += CsvField(r.session) + ',' + CsvField(r.mode) + ',' + CsvField(r.coordinator) + ',' +
           EpsilonMm(r.epsilon_m);
    for (int i = 0; i < 2; ++i) {
      for (int a = 0; a < 2; ++a) out += ',' + Mm(r.rms_e[i][a]);
    }
    for (int i = 0; i < 2; ++i) {
      for (int a = 0; a < 2; ++a) out += ',' + Mm(r.max_e[i][a]);
    }
    out += ',' + Mm(r.max_e_a) + ',' + FormatShortest(r.frac_outside) + ',' +
           FormatShortest(r.engaged_frac) + ',' + FormatShortest(r.switches) + ',' + Mm(r.rms_r) +
           ',' + FormatShortest(r.samples) + ',' + CsvField(r.run_dir) + ',' + CsvField(r.note) +
           ',' + CsvField(r.status) + ',' + CsvField(r.cause) + ',' + CsvField(r.source) + ',' +
           CsvField(r.source_status) + ',' + CsvField(r.subject_id) + ',' +
           CsvField(r.subject_group) + '\n';
  }
  return out;
}

std::vector<CsvRecord> ParseCsv(std::string_view text, const std::string& source) {
  std::vector<CsvRecord> records;
  std::size_t i = 0;
  int line = 1;
  while (i < text.size()) {
    CsvRecord record;
    record.line = line;
    bool content = false;
    for (;;) {
      record.fields.push_back(ParseField(text, i, line, record.fields.size(), source, content));
      if (i < text.size() && text[i] == ',') {
        ++i;
        content = true;
        continue;
      }
      break;
    }
    // The record ends at LF, CRLF or a lone CR (or the end of the text).
    if (i < text.size() && text[i] == '\r') ++i;
    if (i < text.size() && text[i] == '\n') ++i;
    ++line;
    if (content) records.push_back(std::move(record));
  }
  return records;
}

std::vector<SummaryRow> ReadSummaryCsv(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(ExitCode::kNoInput, file.string() + ": cannot open the sweep summary");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(ExitCode::kIoError, file.string() + ": read error");
  const std::string source = file.string();
  const std::vector<CsvRecord> records = ParseCsv(ss.str(), source);
  if (records.empty()) throw Error(ExitCode::kDataError, source + ": empty file");
  const std::vector<std::string>& header = records.front().fields;
  const SummaryColumns columns = BindColumns(header, source);
  std::vector<SummaryRow> rows;
  for (std::size_t k = 1; k < records.size(); ++k) {
    const CsvRecord& r = records[k];
    if (r.fields.size() != header.size()) {
      throw Error(ExitCode::kDataError, Where(source, r.line) + std::to_string(r.fields.size()) +
                                            " fields, header has " + std::to_string(header.size()));
    }
    rows.push_back(ParseRow(r, columns, header, source));
  }
  return rows;
}

}  // namespace fhc::session
