// Config binding (lib/config): every parameter struct lists its fields exactly once, in a
// Visit function that serves every direction (DESIGN §8). The Visit functions live next to
// the structs, in each library's schema.h, and need only the attributes of field.h:
//
//   struct DriveParams { double gear_ratio = 224; FrictionParams friction; };
//   template <class V> void Visit(V& v, DriveParams& p) {
//     v.Field("gear_ratio", p.gear_ratio, Unit("1"), Range(1, 1000), "planetary gear ratio N");
//     v.Section("friction", p.friction, "joint friction seen at the output shaft");
//   }
//
//   ConfigDocument doc;                      // what was read, and where from
//   doc.AddFile("configs/rig/sim.yaml", "rig");
//   doc.ApplyOverride("rig.robot1.drive.gear_ratio=111");          // --set
//   RigParams rig = ReadConfig<RigParams>(doc, "rig");              // validates, or throws
//   YAML::Node resolved = WriteConfig(rig);                         // into session.yaml
//   std::string shipped = WriteAnnotatedYaml(RigParams{});          // defaults, with units
//
// ConfigReader checks types, ranges, units, sizes, required and unknown keys (suggesting the
// nearest valid key) and collects every problem before throwing one fhc::Error(kConfig) whose
// lines read "configs/rig/sim.yaml:14: rig.robot1.drive.gear_ratio: 0 is out of range
// [1, 1000]" (or "--set rig.robot1...=0: ..." when the value came from the command line).
// Numbers are SI; a number may carry a unit that converts to the field's SI unit ("5 mm" for
// a field in m, "30 deg" for rad), so shipped files can be written as the paper states values.
// Lengths in mm convert exactly as fhc::MmToM (core/units.h) does.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "fhc/config/field.h"
#include "fhc/core/status.h"
#include "fhc/core/suggest.h"

namespace fhc::config {

namespace detail {
template <class T>
struct IsStdOptional : std::false_type {};
template <class T>
struct IsStdOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsStdArrayOfDouble : std::false_type {};
template <std::size_t N>
struct IsStdArrayOfDouble<std::array<double, N>> : std::true_type {};
template <class T>
struct IsEigenVector : std::false_type {};
template <int N, int Options, int MaxRows, int MaxCols>
struct IsEigenVector<Eigen::Matrix<double, N, 1, Options, MaxRows, MaxCols>>
    : std::bool_constant<(N > 0)> {};
}  // namespace detail

// Unknown keys and names are answered with fhc::SuggestNearest (core/suggest.h).

// ---------------------------------------------------------------------------------------
// The document: YAML trees from files, text, nodes and --set overrides, remembering where
// every value came from.

/// Bounds on every YAML text fhc reads (configs, exercises, session.yaml, plant.yaml): larger,
/// more deeply nested, or alias-expanding-past-the-bound texts are refused (kConfig) before a
/// tree is built, as is a second document in one file.
inline constexpr std::size_t kMaxYamlBytes = 64u << 20;
inline constexpr std::uint64_t kMaxYamlNodes = 1'000'000;
inline constexpr std::size_t kMaxYamlDepth = 64;

/// Parses one YAML document from `text` as ConfigDocument does (the bounds above, duplicate
/// keys refused, malformed YAML with its line); `source` names it in messages. kConfig.
YAML::Node ParseYamlDocument(std::string_view text, const std::string& source);

class ConfigDocument {
 public:
  ConfigDocument();

  /// Merge a YAML file: its top-level mapping goes under `under` (a new top-level key) or,
  /// when `under` is empty, its top-level keys join the document's (a key already present
  /// is an error naming both files). Missing/unreadable file: kNoInput; malformed YAML,
  /// duplicate keys, non-mapping top level, an empty file (no keys, comments only): kConfig.
  void AddFile(const std::filesystem::path& file, std::string_view under = {});
  /// Same for YAML text; `source` names it in messages.
  void AddText(std::string_view yaml, const std::string& source, std::string_view under = {});
  /// Same for a parsed node (e.g. the config stored in a session.yaml).
  void AddNode(const YAML::Node& node, const std::string& source, std::string_view under = {});

  /// Apply one `--set key.path=value` (list elements as key.2 or key[2]). The value is a YAML
  /// scalar or flow sequence ("[0.1, 0.2]"). Missing '=' or a malformed path: kUsage. An
  /// unknown top-level key is refused here with a suggestion; deeper keys that do not exist
  /// are created and then refused by the binding, which knows the valid keys.
  void ApplyOverride(std::string_view assignment);
  void ApplyOverrides(std::span<const std::string> assignments);

  const YAML::Node& root() const { return root_; }
  /// "file:line" of `node` at `key_path`, or "--set key=value" when an override set it.
  std::string Locate(const YAML::Node& node, std::string_view key_path) const;
  /// Block-style YAML text of the whole document.
  std::string Emit() const;

 private:
  void MergeTopLevel(const YAML::Node& node, const std::string& source, std::string_view under);

  struct Override {
    std::string path;  // canonical: a.b[2].c
    std::string text;  // as given, for messages
  };
  YAML::Node root_;
  std::vector<std::pair<std::string, std::string>> top_key_sources_;
  std::vector<Override> overrides_;
};

// ---------------------------------------------------------------------------------------
// The visitors. A parameter struct S provides `template <class V> void Visit(V&, S&)`
// found by ADL, calling on v:
//   Field(key, value, attrs...)   double, integers, bool, std::string, NamedEnum,
//                                 std::vector<double>, std::array<double, N>,
//                                 Eigen fixed-size vectors, std::optional of a scalar
//                                 (absent key -> nullopt), std::map<std::string, double or
//                                 std::string> (free keys), YAML::Node (any subtree, kept
//                                 as is: e.g. the resolved config inside session.yaml)
//   Section(key, sub, attrs...)   nested struct; std::optional<Sub> is an optional section
//   List(key, items, attrs...)    std::vector<Sub>: a YAML sequence of mappings
//   Check(condition, message)     cross-field rule, reported at the enclosing section

class ConfigReader;
class ConfigWriter;

template <class S, class V>
concept VisitableBy = std::is_class_v<S> && requires(V& v, S& s) {
  Visit(v, s);
};

/// Reads a YAML tree into structs, collecting every problem; Finish() throws them.
class ConfigReader {
 public:
  static constexpr bool kReads = true;

  explicit ConfigReader(const ConfigDocument& doc) : doc_(doc) {}

  template <class T, class... A>
  void Field(std::string_view key, T& value, const A&... attrs) {
    FieldSpec spec = detail::MakeSpec(attrs...);
    if constexpr (detail::IsStdOptional<T>::value) {
      spec.optional = true;
      YAML::Node node;
      if (!Find(key, spec, node)) {
        value.reset();
        return;
      }
      typename T::value_type v{};
      if (ReadValue(node, key, spec, v)) value = std::move(v);
    } else if constexpr (std::is_same_v<T, YAML::Node>) {
      // Rebind, never assign: assigning a yaml-cpp node overwrites whatever it refers to.
      YAML::Node node;
      if (Find(key, spec, node)) value.reset(node);
    } else {
      YAML::Node node;
      if (!Find(key, spec, node)) return;
      T v = value;
      if (ReadValue(node, key, spec, v)) value = std::move(v);
    }
  }

  template <class S, class... A>
  void Section(std::string_view key, S& section, const A&... attrs) {
    FieldSpec spec = detail::MakeSpec(attrs...);
    if constexpr (detail::IsStdOptional<S>::value) {
      spec.optional = true;
      YAML::Node node;
      if (!Find(key, spec, node)) {
        section.reset();
        return;
      }
      typename S::value_type sub{};
      if (Enter(key, node)) {
        Visit(*this, sub);
        Leave();
      }
      section = std::move(sub);
    } else {
      static_assert(VisitableBy<S, ConfigReader>, "Section needs a Visit(V&, S&) for S");
      YAML::Node node;
      if (!Find(key, spec, node)) return;
      if (Enter(key, node)) {
        Visit(*this, section);
        Leave();
      }
    }
  }

  template <class S, class... A>
  void List(std::string_view key, std::vector<S>& items, const A&... attrs) {
    static_assert(VisitableBy<S, ConfigReader>, "List needs a Visit(V&, S&) for its element");
    const FieldSpec spec = detail::MakeSpec(attrs...);
    YAML::Node node;
    if (!Find(key, spec, node)) return;
    if (!CheckSequence(node, key, spec, "a list of mappings")) return;
    std::vector<S> read;
    for (std::size_t i = 0; i < node.size(); ++i) {
      S item{};
      if (EnterElement(key, i, node[i])) {
        Visit(*this, item);
        Leave();
      }
      read.push_back(std::move(item));
    }
    items = std::move(read);
  }

  void Check(bool condition, std::string_view message);

  /// Bind `out` to the document's root, or to the section at a dotted path.
  template <class S>
  void ReadRoot(S& out, std::string_view path = {}) {
    if (EnterPath(path)) {
      Visit(*this, out);
      Leave();
    }
  }
  /// Throws fhc::Error(kConfig) listing every problem found, if any.
  void Finish() const;
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    std::vector<std::string> known;
  };

  bool Find(std::string_view key, const FieldSpec& spec, YAML::Node& out);
  bool Enter(std::string_view key, const YAML::Node& node);
  bool EnterElement(std::string_view key, std::size_t index, const YAML::Node& node);
  bool EnterPath(std::string_view path);
  void Leave();
  bool CheckSequence(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                     std::string_view what);

  bool ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec& spec, double& v);
  bool ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec& spec, bool& v);
  bool ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                 std::string& v);
  bool ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                 std::vector<double>& v);
  bool ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                 std::map<std::string, double>& v);
  bool ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                 std::map<std::string, std::string>& v);
  bool ReadInteger(const YAML::Node& node, std::string_view key, const FieldSpec& spec,
                   std::int64_t lo, std::int64_t hi, std::int64_t& v);
  bool ReadName(const YAML::Node& node, std::string_view key,
                std::span<const std::string_view> names, std::size_t& index);

  template <std::integral I>
  requires(!std::same_as<I, bool>) bool ReadValue(const YAML::Node& node, std::string_view key,
                                                  const FieldSpec& spec, I& v) {
    std::int64_t wide = 0;
    const auto lo = static_cast<std::int64_t>(std::numeric_limits<I>::min());
    const auto hi = static_cast<std::int64_t>(std::min<std::uint64_t>(
        std::numeric_limits<I>::max(), std::numeric_limits<std::int64_t>::max()));
    if (!ReadInteger(node, key, spec, lo, hi, wide)) return false;
    v = static_cast<I>(wide);
    return true;
  }
  template <NamedEnum E>
  bool ReadValue(const YAML::Node& node, std::string_view key, const FieldSpec&, E& v) {
    const std::vector<std::string_view> names = EnumNameList<E>();
    std::size_t index = 0;
    if (!ReadName(node, key, names, index)) return false;
    v = *ParseEnum<E>(names[index]);
    return true;
  }
  template <class Fixed>
  requires(detail::IsStdArrayOfDouble<Fixed>::value ||
           detail::IsEigenVector<Fixed>::value) bool ReadValue(const YAML::Node& node,
                                                               std::string_view key,
                                                               const FieldSpec& spec, Fixed& v) {
    FieldSpec sized = spec;
    sized.min_size = sized.max_size = static_cast<std::size_t>(v.size());
    std::vector<double> values;
    if (!ReadValue(node, key, sized, values)) return false;
    for (std::size_t i = 0; i < values.size(); ++i)
      v[static_cast<decltype(v.size())>(i)] = values[i];
    return true;
  }

  void Report(const YAML::Node& at, std::string_view key, const std::string& message);
  std::string PathOf(std::string_view key) const;

  const ConfigDocument& doc_;
  std::vector<Frame> frames_;
  std::vector<std::string> errors_;
};

/// Writes structs into a YAML tree (SI numbers in shortest round-trip form).
class ConfigWriter {
 public:
  static constexpr bool kReads = false;

  ConfigWriter() { nodes_.emplace_back(YAML::NodeType::Map); }

  template <class T, class... A>
  void Field(std::string_view key, T& value, const A&...) {
    if constexpr (detail::IsStdOptional<T>::value) {
      if (value.has_value()) nodes_.back()[std::string(key)] = Encode(*value);
    } else {
      nodes_.back()[std::string(key)] = Encode(value);
    }
  }
  template <class S, class... A>
  void Section(std::string_view key, S& section, const A&...) {
    if constexpr (detail::IsStdOptional<S>::value) {
      if (section.has_value()) nodes_.back()[std::string(key)] = Nested(*section);
    } else {
      nodes_.back()[std::string(key)] = Nested(section);
    }
  }
  template <class S, class... A>
  void List(std::string_view key, std::vector<S>& items, const A&...) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (S& item : items) list.push_back(Nested(item));
    nodes_.back()[std::string(key)] = list;
  }
  void Check(bool, std::string_view) {}

  YAML::Node result() const { return nodes_.front(); }

 private:
  template <class S>
  YAML::Node Nested(S& section) {
    nodes_.emplace_back(YAML::NodeType::Map);
    Visit(*this, section);
    YAML::Node node = nodes_.back();
    nodes_.pop_back();
    return node;
  }
  static YAML::Node Encode(double v);
  static YAML::Node Encode(bool v) { return YAML::Node(v ? "true" : "false"); }
  static YAML::Node Encode(const std::string& v) { return YAML::Node(v); }
  static YAML::Node Encode(std::span<const double> v);
  template <std::integral I>
  requires(!std::same_as<I, bool>) static YAML::Node Encode(I v) {
    return YAML::Node(std::to_string(v));
  }
  template <NamedEnum E>
  static YAML::Node Encode(E v) {
    return YAML::Node(std::string(EnumName(v)));
  }
  template <class Fixed>
  requires(detail::IsStdArrayOfDouble<Fixed>::value ||
           detail::IsEigenVector<Fixed>::value) static YAML::Node Encode(const Fixed& v) {
    return Encode(std::span<const double>(v.data(), static_cast<std::size_t>(v.size())));
  }
  static YAML::Node Encode(const std::vector<double>& v) {
    return Encode(std::span<const double>(v));
  }
  static YAML::Node Encode(const YAML::Node& v) { return v; }
  static YAML::Node Encode(const std::map<std::string, double>& v);
  static YAML::Node Encode(const std::map<std::string, std::string>& v);

  std::vector<YAML::Node> nodes_;
};

/// Writes structs as commented YAML text: each value followed by "# [unit] range; doc",
/// absent optional values as commented-out lines. The generator of shipped config files.
class ConfigAnnotator {
 public:
  static constexpr bool kReads = false;

  ConfigAnnotator() { out_ << YAML::BeginMap; }

  template <class T, class... A>
  void Field(std::string_view key, T& value, const A&... attrs) {
    const FieldSpec spec = detail::MakeSpec(attrs...);
    if constexpr (detail::IsStdOptional<T>::value) {
      if (value.has_value()) {
        out_ << YAML::Key << std::string(key) << YAML::Value;
        EmitValue(*value);
        out_ << YAML::Comment(Describe(spec, Choices<typename T::value_type>()));
      } else {
        out_ << YAML::Comment(std::string(key) + ": (optional, unset) " +
                              Describe(spec, Choices<typename T::value_type>()));
      }
    } else {
      out_ << YAML::Key << std::string(key) << YAML::Value;
      EmitValue(value);
      out_ << YAML::Comment(Describe(spec, Choices<T>()));
    }
  }
  template <class S, class... A>
  void Section(std::string_view key, S& section, const A&... attrs) {
    const FieldSpec spec = detail::MakeSpec(attrs...);
    if constexpr (detail::IsStdOptional<S>::value) {
      if (!section.has_value()) {
        out_ << YAML::Comment(std::string(key) + ": (optional section, absent) " +
                              std::string(spec.doc));
        return;
      }
      Nested(key, *section, spec);
    } else {
      Nested(key, section, spec);
    }
  }
  template <class S, class... A>
  void List(std::string_view key, std::vector<S>& items, const A&... attrs) {
    const FieldSpec spec = detail::MakeSpec(attrs...);
    out_ << YAML::Key << std::string(key) << YAML::Value;
    if (!spec.doc.empty()) out_ << YAML::Comment(std::string(spec.doc));
    out_ << YAML::BeginSeq;
    for (S& item : items) {
      out_ << YAML::BeginMap;
      Visit(*this, item);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndSeq;
  }
  void Check(bool, std::string_view) {}

  std::string text() {
    out_ << YAML::EndMap;
    return std::string(out_.c_str()) + "\n";
  }

 private:
  template <class S>
  void Nested(std::string_view key, S& section, const FieldSpec& spec) {
    out_ << YAML::Key << std::string(key) << YAML::Value;
    if (!spec.doc.empty()) out_ << YAML::Comment(std::string(spec.doc));
    out_ << YAML::BeginMap;
    Visit(*this, section);
    out_ << YAML::EndMap;
  }
  void EmitValue(double v);
  void EmitValue(bool v) { out_ << (v ? "true" : "false"); }
  void EmitValue(const std::string& v) { out_ << v; }
  void EmitValue(std::span<const double> v);
  void EmitValue(const std::vector<double>& v) { EmitValue(std::span<const double>(v)); }
  void EmitValue(const YAML::Node& v) { out_ << v; }
  void EmitValue(const std::map<std::string, double>& v);
  void EmitValue(const std::map<std::string, std::string>& v);
  template <std::integral I>
  requires(!std::same_as<I, bool>) void EmitValue(I v) { out_ << std::to_string(v); }
  template <NamedEnum E>
  void EmitValue(E v) {
    out_ << std::string(EnumName(v));
  }
  template <class Fixed>
  requires(detail::IsStdArrayOfDouble<Fixed>::value ||
           detail::IsEigenVector<Fixed>::value) void EmitValue(const Fixed& v) {
    EmitValue(std::span<const double>(v.data(), static_cast<std::size_t>(v.size())));
  }
  // "one of a|b|c" for enums, so the file lists every accepted name.
  template <class T>
  static std::string Choices() {
    if constexpr (NamedEnum<T>) {
      std::string choices = "one of ";
      for (std::string_view n : EnumNameList<T>()) choices += std::string(n) + "|";
      choices.pop_back();
      return choices;
    } else {
      return {};
    }
  }
  static std::string Describe(const FieldSpec& spec, const std::string& choices);

  YAML::Emitter out_;
};

// ---------------------------------------------------------------------------------------
// Entry points.

/// Bind the whole document (path empty) or the section at a dotted path into `out`, whose
/// current values are the defaults of optional keys. Throws fhc::Error(kConfig).
template <class S>
void ReadConfig(const ConfigDocument& doc, S& out, std::string_view path = {}) {
  ConfigReader reader(doc);
  reader.ReadRoot(out, path);
  reader.Finish();
}
template <class S>
S ReadConfig(const ConfigDocument& doc, std::string_view path = {}) {
  S out{};
  ReadConfig(doc, out, path);
  return out;
}

/// The struct as a YAML tree (the resolved config stored in session.yaml).
template <class S>
YAML::Node WriteConfig(const S& params) {
  ConfigWriter writer;
  Visit(writer, const_cast<S&>(params));  // the writer only reads through the reference
  return writer.result();
}

/// The struct as commented YAML text (units, ranges and docs beside every value).
template <class S>
std::string WriteAnnotatedYaml(const S& params) {
  ConfigAnnotator annotator;
  Visit(annotator, const_cast<S&>(params));  // the annotator only reads
  return annotator.text();
}

/// Path of the first difference between two YAML trees ("" when equal). Scalars compare
/// as numbers when both parse as numbers (so "0.10" equals "0.1"), else as text.
std::string FirstDifference(const YAML::Node& a, const YAML::Node& b);

}  // namespace fhc::config
