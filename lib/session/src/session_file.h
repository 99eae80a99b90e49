// session.yaml as one visitable struct, so the writer and the reader share one description
// of the file (and the reader validates it like any config, but with kDataError).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "fhc/config/binder.h"
#include "fhc/session/record.h"
#include "fhc/session/session.h"

namespace fhc::session::internal {

inline constexpr std::int64_t kSessionFormat = 1;

struct ColumnEntry {
  std::string name;
  std::string unit;
};
template <class V>
void Visit(V& v, ColumnEntry& c) {
  using config::kAllowNan;
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("name", c.name, "column name in samples.csv");
  v.Field("unit", c.unit, "its unit");
}

struct SessionFile {
  std::int64_t format = kSessionFormat;
  SessionMetadata metadata;
  std::vector<ColumnEntry> columns;
};
template <class V>
void Visit(V& v, SessionFile& f) {
  using config::kAllowNan;
  using config::kOptional;
  using config::Range;
  using config::Unit;
  v.Field("fhc_session", f.format, Range(1, 1), "session file format version");
  Visit(v, f.metadata);
  v.List("columns", f.columns, "samples.csv columns, in file order");
}

/// session.yaml text for this metadata and these columns.
std::string SessionYamlText(const SessionMetadata& metadata, std::span<const Column> columns);

}  // namespace fhc::session::internal
