#include "fhc/config/binder.h"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

#include "fhc/core/number_format.h"
#include "fhc/core/quantity.h"
#include "fhc/core/text.h"

namespace fhc::config {
namespace {

// At most this many problems are listed; a file with more is wrong from the start and the
// first screenful is what a user can act on.
constexpr std::size_t kMaxReported = 25;

// What a YAML node holds, for "expected X, got Y" messages.
std::string DescribeNode(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing (the key has no value)";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "'" + node.Scalar() + "'";
}

std::string LineOf(const YAML::Node& node) {
  if (!node.IsDefined()) return {};
  const YAML::Mark mark = node.Mark();
  if (mark.is_null() || mark.line < 0) return {};
  return std::to_string(mark.line + 1);
}

struct PathSegment {
  std::string key;  // empty for an index
  bool is_index = false;
  std::size_t index = 0;
};

std::string AppendSegment(const std::string& path, const PathSegment& s) {
  if (s.is_index) return path + "[" + std::to_string(s.index) + "]";
  return path.empty() ? s.key : path + "." + s.key;
}

bool AllDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// "a.b[2].c" or "a.b.2.c" -> segments; std::nullopt when malformed.
std::optional<std::vector<PathSegment>> ParsePath(std::string_view path) {
  std::vector<PathSegment> segments;
  std::size_t i = 0;
  while (i < path.size()) {
    std::size_t end = path.find_first_of(".[", i);
    if (end == std::string_view::npos) end = path.size();
    const std::string_view key = path.substr(i, end - i);
    if (key.empty()) return std::nullopt;
    if (AllDigits(key) && !segments.empty()) {
      segments.push_back({{}, true, static_cast<std::size_t>(std::stoull(std::string(key)))});
    } else {
      segments.push_back({std::string(key), false, 0});
    }
    i = end;
    while (i < path.size() && path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string_view::npos) return std::nullopt;
      const std::string_view digits = path.substr(i + 1, close - i - 1);
      if (!AllDigits(digits)) return std::nullopt;
      segments.push_back({{}, true, static_cast<std::size_t>(std::stoull(std::string(digits)))});
      i = close + 1;
    }
    if (i < path.size()) {
      if (path[i] != '.') return std::nullopt;
      ++i;
      if (i == path.size()) return std::nullopt;
    }
  }
  if (segments.empty()) return std::nullopt;
  return segments;
}

bool IsPathPrefix(std::string_view prefix, std::string_view path) {
  if (!path.starts_with(prefix)) return false;
  return path.size() == prefix.size() || path[prefix.size()] == '.' || path[prefix.size()] == '[';
}

bool FindKey(const YAML::Node& map, std::string_view key, YAML::Node& out) {
  for (const auto& kv : map) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) {
      out.reset(kv.second);
      return true;
    }
  }
  return false;
}

std::vector<std::string> KeysOf(const YAML::Node& map) {
  std::vector<std::string> keys;
  if (!map.IsMap()) return keys;
  for (const auto& kv : map) keys.push_back(kv.first.Scalar());
  return keys;
}

std::string Suggest(std::string_view wrong, const std::vector<std::string>& candidates) {
  std::vector<std::string_view> views(candidates.begin(), candidates.end());
  return SuggestNearest(wrong, views);
}

// yaml-cpp keeps every duplicate key of a mapping and answers lookups with the first: a
// second "gear_ratio:" further down a file would silently be ignored, so refuse it.
void CheckKeys(const YAML::Node& node, const std::string& source, const std::string& path) {
  if (node.IsMap()) {
    std::vector<std::pair<std::string, std::string>> seen;  // key, line
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) {
        throw Error(ExitCode::kConfig,
                    source + ":" + LineOf(kv.first) + ": " + (path.empty() ? "" : path + ": ") +
                        "keys must be plain names, got " + DescribeNode(kv.first));
      }
      const std::string& key = kv.first.Scalar();
      const std::string child = path.empty() ? key : path + "." + key;
      for (const auto& [k, line] : seen) {
        if (k == key) {
          throw Error(ExitCode::kConfig, source + ":" + LineOf(kv.first) + ": " + child +
                                             ": duplicate key (first given at line " + line + ")");
        }
      }
      seen.emplace_back(key, LineOf(kv.first));
      CheckKeys(kv.second, source, child);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      CheckKeys(node[i], source, path + "[" + std::to_string(i) + "]");
    }
  }
}

// The shape of a YAML text as yaml-cpp's event parser sees it, before any tree is built: the
// parser reports each alias once, so the scan is linear in the text however deeply aliases
// nest, while anything that walks the tree (key checks, the binding, a copy) visits an
// aliased node once per reference — 9 levels of 9 aliases are 9⁹ visits from 500 bytes.
class ShapeScan final : public YAML::EventHandler {
 public:
  explicit ShapeScan(const std::string& source) : source_(source) {}
  std::uint64_t documents = 0;

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents > 1) {
      throw Error(ExitCode::kConfig,
                  source_ + ":" + std::to_string(mark.line + 1) +
                      ": a second YAML document ('---'): fhc reads one document per file");
    }
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { Leaf(mark, anchor, 1); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = sizes_.find(anchor);
    Leaf(mark, 0, it == sizes_.end() ? 1 : it->second);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                const std::string&) override {
    Leaf(mark, anchor, 1);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    Open(mark, anchor);
  }
  void OnSequenceEnd() override { Close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    Open(mark, anchor);
  }
  void OnMapEnd() override { Close(); }

 private:
  struct Frame {
    std::uint64_t size = 1;
    YAML::anchor_t anchor = YAML::NullAnchor;
  };
  void Open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (stack_.size() >= kMaxYamlDepth) {
      throw Error(ExitCode::kConfig, source_ + ":" + std::to_string(mark.line + 1) +
                                         ": YAML nested deeper than " +
                                         std::to_string(kMaxYamlDepth) + " levels");
    }
    mark_ = mark;
    stack_.push_back({1, anchor});
  }
  void Close() {
    const Frame f = stack_.back();
    stack_.pop_back();
    Add(f.size, f.anchor);
  }
  void Leaf(const YAML::Mark& mark, YAML::anchor_t anchor, std::uint64_t size) {
    mark_ = mark;
    Add(size, anchor);
  }
  // Counts `size` nodes into the enclosing collection (or the document's total).
  void Add(std::uint64_t size, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) sizes_[anchor] = size;
    std::uint64_t& into = stack_.empty() ? total_ : stack_.back().size;
    into += size;
    if (into > kMaxYamlNodes) {
      throw Error(ExitCode::kConfig,
                  source_ + ":" + std::to_string(mark_.line + 1) +
                      ": the YAML expands to more than " + std::to_string(kMaxYamlNodes) +
                      " nodes (aliases '*name' repeat what they refer to); refused");
    }
  }
  const std::string& source_;
  std::vector<Frame> stack_;
  std::map<YAML::anchor_t, std::uint64_t> sizes_;
  std::uint64_t total_ = 0;
  YAML::Mark mark_;
};

// Refuses what yaml-cpp would accept but fhc must not read: more than one document, a text
// over kMaxYamlBytes, aliases expanding past kMaxYamlNodes, nesting past kMaxYamlDepth.
void CheckYamlShape(std::string_view text, const std::string& source) {
  if (text.size() > kMaxYamlBytes) {
    throw Error(ExitCode::kConfig, source + ": " + std::to_string(text.size()) +
                                       " bytes of YAML, more than fhc reads (" +
                                       std::to_string(kMaxYamlBytes) + ")");
  }
  std::istringstream in{std::string(text)};
  YAML::Parser parser(in);
  ShapeScan scan(source);
  while (parser.HandleNextDocument(scan)) {
  }
}

YAML::Node ParseYaml(std::string_view text, const std::string& source, bool with_position) {
  try {
    CheckYamlShape(text, source);
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    std::string where = source;
    if (with_position && !e.mark.is_null()) {
      where += ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1);
    }
    throw Error(ExitCode::kConfig, where + ": malformed YAML: " + e.msg);
  }
}

bool BothNumbers(const YAML::Node& a, const YAML::Node& b, double& x, double& y) {
  const std::string_view ta = TrimSpace(a.Scalar());
  const std::string_view tb = TrimSpace(b.Scalar());
  return ParseNumberPrefix(ta, x) == ta.size() && !ta.empty() &&
         ParseNumberPrefix(tb, y) == tb.size() && !tb.empty();
}

std::string FirstDifferenceAt(const YAML::Node& a, const YAML::Node& b, const std::string& path) {
  const std::string here = path.empty() ? "(top level)" : path;
  if (a.Type() != b.Type()) return here;
  switch (a.Type()) {
    case YAML::NodeType::Scalar: {
      double x = 0;
      double y = 0;
      if (BothNumbers(a, b, x, y)) {
        return (x == y || (std::isnan(x) && std::isnan(y))) ? "" : here;
      }
      return a.Scalar() == b.Scalar() ? "" : here;
    }
    case YAML::NodeType::Sequence:
      if (a.size() != b.size()) return here;
      for (std::size_t i = 0; i < a.size(); ++i) {
        std::string d = FirstDifferenceAt(a[i], b[i], path + "[" + std::to_string(i) + "]");
        if (!d.empty()) return d;
      }
      return {};
    case YAML::NodeType::Map: {
      for (const auto& kv : a) {
        const std::string child = path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar();
        YAML::Node other;
        if (!FindKey(b, kv.first.Scalar(), other)) return child;
        std::string d = FirstDifferenceAt(kv.second, other, child);
        if (!d.empty()) return d;
      }
      for (const auto& kv : b) {
        YAML::Node other;
        if (!FindKey(a, kv.first.Scalar(), other)) {
          return path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar();
        }
      }
      return {};
    }
    default:
      return {};
  }
}

std::string FormatBound(double v) { return FormatYamlNumber(v); }

}  // namespace

// ---------------------------------------------------------------------------------------

// ---------------------------------------------------------------------------------------

YAML::Node ParseYamlDocument(std::string_view text, const std::string& source) {
  YAML::Node node = ParseYaml(text, source, true);
  CheckKeys(node, source, "");
  return node;
}

ConfigDocument::ConfigDocument() : root_(YAML::NodeType::Map) {}

void ConfigDocument::AddFile(const std::filesystem::path& file, std::string_view under) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    throw Error(ExitCode::kNoInput, file.string() + ": no such config file");
  }
  if (std::filesystem::is_directory(file, ec)) {
    throw Error(ExitCode::kNoInput, file.string() + ": is a directory, not a config file");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(ExitCode::kNoInput, file.string() + ": cannot open config file");
  std::ostringstream text;
  text << in.rdbuf();
  const YAML::Node node = ParseYaml(text.str(), file.string(), true);
  // An empty file (or one of comments only) is almost always a mistake (a truncated copy, the
  // wrong path); taking it as "all defaults" would run with settings nobody chose.
  if (!node.IsDefined() || node.IsNull()) {
    throw Error(ExitCode::kConfig, file.string() +
                                       ": the config file is empty (no keys); give at least one "
                                       "key, or leave the file out to use the defaults");
  }
  AddNode(node, file.string(), under);
}

void ConfigDocument::AddText(std::string_view yaml, const std::string& source,
                             std::string_view under) {
  AddNode(ParseYaml(yaml, source, true), source, under);
}

void ConfigDocument::AddNode(const YAML::Node& node, const std::string& source,
                             std::string_view under) {
  if (node.IsDefined() && !node.IsNull() && !node.IsMap()) {
    throw Error(ExitCode::kConfig, source + ":" + LineOf(node) +
                                       ": the top level must be a mapping of keys, got " +
                                       DescribeNode(node));
  }
  CheckKeys(node, source, std::string(under));
  MergeTopLevel(node, source, under);
}

void ConfigDocument::MergeTopLevel(const YAML::Node& node, const std::string& source,
                                   std::string_view under) {
  auto claim = [&](const std::string& key, const std::string& line) {
    for (const auto& [k, from] : top_key_sources_) {
      if (k == key) {
        throw Error(ExitCode::kConfig, source + ":" + line + ": top-level key '" + key +
                                           "' is already given by " + from);
      }
    }
    top_key_sources_.emplace_back(key, source);
  };
  const YAML::Node content =
      (node.IsDefined() && node.IsMap()) ? node : YAML::Node(YAML::NodeType::Map);
  if (!under.empty()) {
    claim(std::string(under), "1");
    root_[std::string(under)] = content;
    return;
  }
  for (const auto& kv : content) {
    claim(kv.first.Scalar(), LineOf(kv.first));
    root_[kv.first.Scalar()] = kv.second;
  }
}

void ConfigDocument::ApplyOverride(std::string_view assignment) {
  const std::string shown = "--set " + std::string(assignment);
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    throw Error(ExitCode::kUsage, shown + ": expected key.path=value");
  }
  const std::string_view key_text = TrimSpace(assignment.substr(0, eq));
  const std::optional<std::vector<PathSegment>> segments = ParsePath(key_text);
  if (!segments) {
    throw Error(ExitCode::kUsage,
                shown + ": '" + std::string(key_text) + "' is not a key path like a.b.c or a.b[2]");
  }
  const std::string value_text(TrimSpace(assignment.substr(eq + 1)));
  const YAML::Node value = ParseYaml(value_text, shown, false);
  if (!value.IsDefined() || value.IsNull()) {
    throw Error(ExitCode::kConfig, shown + ": no value after '='");
  }
  if (value.IsMap()) {
    throw Error(ExitCode::kConfig,
                shown + ": the value must be a scalar or a list [a, b], got a mapping");
  }
  if (value.IsSequence()) {
    for (const auto& element : value) {
      if (!element.IsScalar()) {
        throw Error(ExitCode::kConfig, shown + ": list values must be plain scalars");
      }
    }
  }

  YAML::Node cur = root_;
  std::string path;
  for (std::size_t i = 0; i < segments->size(); ++i) {
    const PathSegment& s = (*segments)[i];
    const bool last = i + 1 == segments->size();
    if (s.is_index) {
      if (!cur.IsSequence()) {
        throw Error(ExitCode::kConfig,
                    shown + ": " + path + " is not a list (it holds " + DescribeNode(cur) + ")");
      }
      if (s.index >= cur.size()) {
        throw Error(ExitCode::kConfig, shown + ": " + path + " has " + std::to_string(cur.size()) +
                                           " elements, so [" + std::to_string(s.index) +
                                           "] does not exist");
      }
      if (last) {
        cur[s.index] = value;
      } else {
        YAML::Node next = cur[s.index];
        cur.reset(next);
      }
    } else {
      if (!cur.IsMap()) {
        throw Error(ExitCode::kConfig,
                    shown + ": " + path + " is not a section (it holds " + DescribeNode(cur) + ")");
      }
      YAML::Node existing;
      const bool exists = FindKey(cur, s.key, existing);
      if (!exists && i == 0) {
        throw Error(ExitCode::kConfig, shown + ": unknown top-level key '" + s.key + "'" +
                                           Suggest(s.key, KeysOf(root_)));
      }
      if (last) {
        cur[s.key] = value;
      } else {
        if (!exists) {
          // Created here; the binding accepts it only if the schema has such a section.
          cur[s.key] = YAML::Node(YAML::NodeType::Map);
          FindKey(cur, s.key, existing);
        }
        cur.reset(existing);
      }
    }
    path = AppendSegment(path, s);
  }
  overrides_.push_back({path, std::string(assignment)});
}

void ConfigDocument::ApplyOverrides(std::span<const std::string> assignments) {
  for (const std::string& a : assignments) ApplyOverride(a);
}

std::string ConfigDocument::Locate(const YAML::Node& node, std::string_view key_path) const {
  for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
    if (IsPathPrefix(it->path, key_path)) return "--set " + it->text;
  }
  const std::string_view top = key_path.substr(0, key_path.find_first_of(".["));
  std::string source;
  for (const auto& [k, from] : top_key_sources_) {
    if (k == top) source = from;
  }
  if (source.empty()) {
    for (const auto& [k, from] : top_key_sources_) {
      if (source.empty()) {
        source = from;
      } else if (source != from) {
        source = "config";
        break;
      }
    }
    if (source.empty()) source = "config";
  }
  const std::string line = LineOf(node);
  return line.empty() ? source : source + ":" + line;
}

std::string ConfigDocument::Emit() const {
  YAML::Emitter out;
  out << root_;
  return std::string(out.c_str()) + "\n";
}

// ---------------------------------------------------------------------------------------

std::string ConfigReader::PathOf(std::string_view key) const {
  const std::string& base = frames_.empty() ? std::string() : frames_.back().path;
  if (key.empty()) return base;
  return base.empty() ? std::string(key) : base + "." + std::string(key);
}

void ConfigReader::Report(const YAML::Node& at, std::string_view key, const std::string& message) {
  const std::string path = PathOf(key);
  const std::string where = doc_.Locate(at, path);
  errors_.push_back(where + ": " + (path.empty() ? "" : path + ": ") + message);
}

bool ConfigReader::Find(std::string_view key, const FieldSpec& spec, YAML::Node& out) {
  Frame& frame = frames_.back();
  frame.known.emplace_back(key);
  if (FindKey(frame.node, key, out)) return true;
  if (!spec.optional) {
    Report(frame.node, key,
           "missing required key" + (spec.doc.empty() ? "" : " (" + std::string(spec.doc) + ")"));
  }
  return false;
}

bool ConfigReader::Enter(std::string_view key, const YAML::Node& node) {
  if (!node.IsMap()) {
    Report(node, key, "expected a section (a mapping of keys), got " + DescribeNode(node));
    return false;
  }
  frames_.push_back({node, PathOf(key), {}});
  return true;
}

bool ConfigReader::EnterElement(std::string_view key, std::size_t index, const YAML::Node& node) {
  const std::string element = std::string(key) + "[" + std::to_string(index) + "]";
  return Enter(element, node);
}

bool ConfigReader::EnterPath(std::string_view path) {
  frames_.push_back({doc_.root(), "", {}});
  if (path.empty()) return true;
  const std::optional<std::vector<PathSegment>> segments = ParsePath(path);
  if (!segments)
    throw Error(ExitCode::kSoftware, "bad config section path '" + std::string(path) + "'");
  YAML::Node cur = doc_.root();
  std::string sofar;
  for (const PathSegment& s : *segments) {
    YAML::Node next;
    const bool found = s.is_index ? (cur.IsSequence() && s.index < cur.size())
                                  : (cur.IsMap() && FindKey(cur, s.key, next));
    if (s.is_index && found) next.reset(cur[s.index]);
    if (!found) {
      Report(cur, AppendSegment(sofar, s),
             "missing required section" + (s.is_index ? "" : Suggest(s.key, KeysOf(cur))));
      frames_.pop_back();
      return false;
    }
    sofar = AppendSegment(sofar, s);
    cur.reset(next);
  }
  frames_.pop_back();
  if (!cur.IsMap()) {
    frames_.push_back({doc_.root(), "", {}});
    Report(cur, sofar, "expected a section (a mapping of keys), got " + DescribeNode(cur));
    frames_.pop_back();
    return false;
  }
  frames_.push_back({cur, sofar, {}});
  return true;
}

void ConfigReader::Leave() {
  const Frame& frame = frames_.back();
  for (const auto& kv : frame.node) {
    const std::string& key = kv.first.Scalar();
    if (std::find(frame.known.begin(), frame.known.end(), key) == frame.known.end()) {
      Report(kv.first, key, "unknown key" + Suggest(key, frame.known));
    }
  }
  frames_.pop_back();
}

void ConfigReader::Check(bool condition, std::string_view message) {
  if (!condition) Report(frames_.back().node, "", std::string(message));
}

bool ConfigReader::CheckSequence(const YAML::Node& node, std::string_view key,
                                 const FieldSpec& spec, std::string_view what) {
  if (!node.IsSequence()) {
    Report(node, key, "expected " + std::string(what) + ", got " + DescribeNode(node));
    return false;
  }
  const std::size_t n = node.size();
  if (n < spec.min_size || n > spec.max_size) {
    std::string expected;
    if (spec.min_size == spec.max_size) {
      expected = std::to_string(spec.min_size);
    } else if (spec.max_size == std::numeric_limits<std::size_t>::max()) {
      expected = "at least " + std::to_string(spec.min_size);
    } else {
      expected = std::to_string(spec.min_size) + " to " + std::to_string(spec.max_size);
    }
    Report(node, key,
           "has " + std::to_string(n) + (n == 1 ? " element" : " elements") + ", expected " +
               expected);
    return false;
  }
  return true;
}

bool ConfigReader::ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                             double& v) {
  if (!node.IsScalar()) {
    Report(node, key,
           "expected a number" +
               (Dimensionless(spec.unit) ? "" : " [" + std::string(spec.unit) + "]") + ", got " +
               DescribeNode(node));
    return false;
  }
  double value = 0;
  const std::string error = ParseQuantity(node.Scalar(), spec.unit, value);
  if (!error.empty()) {
    Report(node, key, error);
    return false;
  }
  const std::string unit_note = Dimensionless(spec.unit) ? "" : " " + std::string(spec.unit);
  if (std::isnan(value) && spec.allow_nan) {
    v = value;
    return true;
  }
  if (std::isnan(value)) {
    Report(node, key, "'" + node.Scalar() + "' is not a number a parameter can take");
    return false;
  }
  if (!spec.has_range && !std::isfinite(value)) {
    Report(node, key, "'" + node.Scalar() + "': the value must be finite");
    return false;
  }
  if (spec.has_range && !(value >= spec.lo && value <= spec.hi)) {
    Report(node, key,
           node.Scalar() + " is out of range [" + FormatBound(spec.lo) + ", " +
               FormatBound(spec.hi) + "]" + unit_note);
    return false;
  }
  v = value;
  return true;
}

bool ConfigReader::ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec&,
                             bool& v) {
  if (node.IsScalar()) {
    const std::string text = ToLowerAscii(TrimSpace(node.Scalar()));
    if (text == "true" || text == "yes" || text == "on") {
      v = true;
      return true;
    }
    if (text == "false" || text == "no" || text == "off") {
      v = false;
      return true;
    }
  }
  Report(node, key, "expected true or false, got " + DescribeNode(node));
  return false;
}

bool ConfigReader::ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec&,
                             std::string& v) {
  if (!node.IsScalar()) {
    Report(node, key, "expected a text value, got " + DescribeNode(node));
    return false;
  }
  v = node.Scalar();
  return true;
}

bool ConfigReader::ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                             std::vector<double>& v) {
  if (!CheckSequence(node, key, spec, "a list of numbers [a, b, ...]")) return false;
  std::vector<double> values(node.size());
  bool ok = true;
  for (std::size_t i = 0; i < node.size(); ++i) {
    ok =
        ReadValue(node[i], std::string(key) + "[" + std::to_string(i) + "]", spec, values[i]) && ok;
  }
  if (ok) v = std::move(values);
  return ok;
}

bool ConfigReader::ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                             std::map<std::string, double>& v) {
  if (!node.IsMap()) {
    Report(node, key, "expected a mapping of names to numbers, got " + DescribeNode(node));
    return false;
  }
  std::map<std::string, double> values;
  bool ok = true;
  for (const auto& kv : node) {
    double x = 0;
    ok = ReadValue(kv.second, std::string(key) + "." + kv.first.Scalar(), spec, x) && ok;
    values[kv.first.Scalar()] = x;
  }
  if (ok) v = std::move(values);
  return ok;
}

bool ConfigReader::ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                             std::map<std::string, std::string>& v) {
  if (!node.IsMap()) {
    Report(node, key, "expected a mapping of names to values, got " + DescribeNode(node));
    return false;
  }
  std::map<std::string, std::string> values;
  bool ok = true;
  for (const auto& kv : node) {
    std::string x;
    ok = ReadValue(kv.second, std::string(key) + "." + kv.first.Scalar(), spec, x) && ok;
    values[kv.first.Scalar()] = x;
  }
  if (ok) v = std::move(values);
  return ok;
}

bool ConfigReader::ReadInteger(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                               std::int64_t lo, std::int64_t hi, std::int64_t& v) {
  if (!node.IsScalar()) {
    Report(node, key, "expected an integer, got " + DescribeNode(node));
    return false;
  }
  const std::string_view text = TrimSpace(node.Scalar());
  const std::size_t start = (!text.empty() && text.front() == '+') ? 1 : 0;
  std::int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data() + start, text.data() + text.size(), value);
  if (ec == std::errc::result_out_of_range) {
    Report(node, key, node.Scalar() + " is too large for an integer");
    return false;
  }
  if (ec != std::errc() || ptr != text.data() + text.size() || text.size() == start) {
    Report(node, key, "expected an integer, got " + DescribeNode(node));
    return false;
  }
  const double lo_bound = spec.has_range ? std::max(spec.lo, static_cast<double>(lo)) : lo;
  const double hi_bound = spec.has_range ? std::min(spec.hi, static_cast<double>(hi)) : hi;
  if (value < lo || value > hi || static_cast<double>(value) < lo_bound ||
      static_cast<double>(value) > hi_bound) {
    Report(node, key,
           node.Scalar() + " is out of range [" + FormatBound(lo_bound) + ", " +
               FormatBound(hi_bound) + "]");
    return false;
  }
  v = value;
  return true;
}

bool ConfigReader::ReadName(const YAML::Node& node, std::string_view key,
                            std::span<const std::string_view> names, std::size_t& index) {
  std::string choices;
  for (std::string_view n : names) choices += (choices.empty() ? "" : "|") + std::string(n);
  if (!node.IsScalar()) {
    Report(node, key, "expected one of " + choices + ", got " + DescribeNode(node));
    return false;
  }
  const std::string text(TrimSpace(node.Scalar()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == text) {
      index = i;
      return true;
    }
  }
  std::string message = "'" + text + "' is not one of " + choices;
  const std::string hint = SuggestNearest(text, names);
  if (hint.starts_with(" (did")) message += hint;
  Report(node, key, message);
  return false;
}

void ConfigReader::Finish() const {
  if (errors_.empty()) return;
  std::string message;
  const std::size_t shown = std::min(errors_.size(), kMaxReported);
  for (std::size_t i = 0; i < shown; ++i) message += (i ? "\n" : "") + errors_[i];
  if (errors_.size() > shown) {
    message += "\n(" + std::to_string(errors_.size() - shown) + " more problems not shown)";
  }
  throw Error(ExitCode::kConfig, message);
}

// ---------------------------------------------------------------------------------------

YAML::Node ConfigWriter::Encode(double v) { return YAML::Node(FormatYamlNumber(v)); }

YAML::Node ConfigWriter::Encode(std::span<const double> v) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (double x : v) list.push_back(FormatYamlNumber(x));
  list.SetStyle(YAML::EmitterStyle::Flow);
  return list;
}

YAML::Node ConfigWriter::Encode(const std::map<std::string, double>& v) {
  YAML::Node map(YAML::NodeType::Map);
  for (const auto& [k, x] : v) map[k] = FormatYamlNumber(x);
  return map;
}

YAML::Node ConfigWriter::Encode(const std::map<std::string, std::string>& v) {
  YAML::Node map(YAML::NodeType::Map);
  for (const auto& [k, x] : v) map[k] = x;
  return map;
}

void ConfigAnnotator::EmitValue(double v) { out_ << FormatYamlNumber(v); }

void ConfigAnnotator::EmitValue(const std::map<std::string, double>& v) {
  out_ << YAML::BeginMap;
  for (const auto& [k, x] : v) out_ << YAML::Key << k << YAML::Value << FormatYamlNumber(x);
  out_ << YAML::EndMap;
}

void ConfigAnnotator::EmitValue(const std::map<std::string, std::string>& v) {
  out_ << YAML::BeginMap;
  for (const auto& [k, x] : v) out_ << YAML::Key << k << YAML::Value << x;
  out_ << YAML::EndMap;
}

void ConfigAnnotator::EmitValue(std::span<const double> v) {
  out_ << YAML::Flow << YAML::BeginSeq;
  for (double x : v) out_ << FormatYamlNumber(x);
  out_ << YAML::EndSeq;
}

std::string ConfigAnnotator::Describe(const FieldSpec& spec, const std::string& choices) {
  std::string d;
  if (!spec.unit.empty()) d += "[" + std::string(spec.unit) + "] ";
  if (spec.has_range) d += "range [" + FormatBound(spec.lo) + ", " + FormatBound(spec.hi) + "] ";
  if (spec.min_size > 0 || spec.max_size != std::numeric_limits<std::size_t>::max()) {
    d += spec.min_size == spec.max_size
             ? std::to_string(spec.min_size) + " elements "
             : std::to_string(spec.min_size) + ".." +
                   (spec.max_size == std::numeric_limits<std::size_t>::max()
                        ? std::string("n")
                        : std::to_string(spec.max_size)) +
                   " elements ";
  }
  if (!choices.empty()) d += choices + " ";
  if (spec.optional) d += "(optional) ";
  if (!spec.doc.empty()) d += std::string(spec.doc);
  return std::string(TrimSpace(d));
}

std::string FirstDifference(const YAML::Node& a, const YAML::Node& b) {
  return FirstDifferenceAt(a, b, "");
}

}  // namespace fhc::config
