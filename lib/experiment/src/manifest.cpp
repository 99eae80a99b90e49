#include "fhc/experiment/manifest.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <set>
#include <string_view>

#include "fhc/core/status.h"
#include "fhc/core/suggest.h"
#include "fhc/experiment/capture_config.h"

namespace fhc::experiment {
namespace fs = std::filesystem;

namespace {

constexpr std::array<std::string_view, 4> kColumns = {"session", "subject", "plant", "tags"};

[[noreturn]] void Fail(ExitCode code, const fs::path& file, std::size_t line,
                       const std::string& what) {
  throw Error(code, file.string() + ":" + std::to_string(line) + ": " + what);
}

// One RFC 4180 record of one line: fields split at commas outside quotes, "" inside quotes
// a quote.
std::vector<std::string> Fields(const std::string& line, const fs::path& file, std::size_t no) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  if (quoted) Fail(ExitCode::kDataError, file, no, "unterminated quoted field");
  return fields;
}

// Column name → index, from the header row.
std::map<std::string, std::size_t> HeaderColumns(const std::vector<std::string>& header,
                                                 const fs::path& file, std::size_t no) {
  std::map<std::string, std::size_t> at;
  for (std::size_t i = 0; i < header.size(); ++i) {
    const std::string& name = header[i];
    if (std::find(kColumns.begin(), kColumns.end(), name) == kColumns.end()) {
      Fail(ExitCode::kDataError, file, no,
           "unknown column '" + name + "'" + SuggestNearest(name, kColumns) +
               " (columns: session, subject, plant, tags)");
    }
    if (!at.emplace(name, i).second) {
      Fail(ExitCode::kDataError, file, no, "column '" + name + "' appears twice");
    }
  }
  if (!at.count("session")) {
    Fail(ExitCode::kDataError, file, no, "no 'session' column (the header row names the columns)");
  }
  return at;
}

fs::path Resolve(const fs::path& base, const std::string& text) {
  const fs::path p(text);
  return p.is_absolute() ? p : (base / p).lexically_normal();
}

ManifestEntry EntryOf(const std::vector<std::string>& fields,
                      const std::map<std::string, std::size_t>& at, const fs::path& file,
                      std::size_t no, ManifestPlants plants) {
  auto get = [&](const char* column) {
    const auto it = at.find(column);
    return it == at.end() ? std::string() : fields[it->second];
  };
  const fs::path base = fs::absolute(file).parent_path();
  ManifestEntry e;
  e.line = no;
  if (get("session").empty()) Fail(ExitCode::kDataError, file, no, "empty session");
  e.session = Resolve(base, get("session"));
  if (!fs::is_directory(e.session)) {
    Fail(ExitCode::kNoInput, file, no, "session " + e.session.string() + ": no such directory");
  }
  e.subject = get("subject");
  if (!IsSubjectToken(e.subject)) {
    Fail(ExitCode::kDataError, file, no,
         "subject '" + e.subject + "': at most 64 letters, digits, '_', '-' or '.'");
  }
  if (!get("plant").empty()) {
    e.plant = Resolve(base, get("plant"));
    if (plants == ManifestPlants::kInputs && !fs::exists(e.plant)) {
      Fail(ExitCode::kNoInput, file, no, "plant " + e.plant.string() + ": no such file");
    }
  }
  std::string tags = get("tags");
  for (std::size_t pos = 0; !tags.empty() && pos <= tags.size();) {
    const std::size_t semi = std::min(tags.find(';', pos), tags.size());
    if (semi > pos) e.tags.push_back(tags.substr(pos, semi - pos));
    pos = semi + 1;
  }
  return e;
}

}  // namespace

std::vector<ManifestEntry> ReadManifest(const fs::path& file, ManifestPlants plants) {
  std::ifstream in(file);
  if (!fs::is_regular_file(file) || !in) {
    throw Error(ExitCode::kNoInput, file.string() + ": no such manifest file");
  }
  std::vector<ManifestEntry> entries;
  std::map<std::string, std::size_t> at;
  std::set<fs::path> seen;
  std::string line;
  std::size_t header_fields = 0;
  for (std::size_t no = 1; std::getline(in, line); ++no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> fields = Fields(line, file, no);
    if (at.empty()) {
      at = HeaderColumns(fields, file, no);
      header_fields = fields.size();
      continue;
    }
    if (fields.size() != header_fields) {
      Fail(ExitCode::kDataError, file, no,
           std::to_string(fields.size()) + " fields, the header has " +
               std::to_string(header_fields));
    }
    entries.push_back(EntryOf(fields, at, file, no, plants));
    if (!seen.insert(fs::weakly_canonical(entries.back().session)).second) {
      Fail(ExitCode::kDataError, file, no,
           "session " + entries.back().session.string() + " is listed twice");
    }
  }
  if (at.empty()) Fail(ExitCode::kDataError, file, 1, "no header row (session,subject,plant,tags)");
  if (entries.empty()) Fail(ExitCode::kDataError, file, 2, "no sessions listed");
  return entries;
}

void ApplyListedSubject(const std::string& listed, const std::filesystem::path& session,
                        std::string& recorded_id) {
  if (listed.empty()) return;
  if (!recorded_id.empty() && recorded_id != listed) {
    throw Error(ExitCode::kDataError, session.string() + ": recorded with subject '" + recorded_id +
                                          "' but the manifest says '" + listed + "'");
  }
  recorded_id = listed;
}

}  // namespace fhc::experiment
