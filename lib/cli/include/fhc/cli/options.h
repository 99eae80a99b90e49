// One option table per tool: it generates getopt_long's `struct option` array and short
// option string, and the `--help` text, so the two can never disagree (DESIGN §10).
//
//   static const fhc::cli::OptionSpec kOptions[] = {
//     {"epsilon", 'e', fhc::cli::Arg::kRequired, "MM", "tolerance ε in mm", "3"},
//     {"force", 0, fhc::cli::Arg::kNone, "", "overwrite an existing session"},
//   };
//   fhc::cli::OptionTable table("fhc-capture", "--exercise NAME --out DIR", "Capture ...",
//                               kOptions);
//   fhc::cli::ParsedArgs args = table.Parse(argc, argv);   // throws UsageError
//
// Every table gets --help, --version, -q/--quiet and -v/--verbose for free.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/core/quantity.h"
#include "fhc/core/status.h"

namespace fhc::cli {

enum class Arg { kNone, kRequired, kOptional };

struct OptionSpec {
  std::string_view long_name;  ///< without the leading "--"
  char short_name = 0;         ///< 0 for none
  Arg arg = Arg::kNone;
  std::string_view arg_name;           ///< shown in help, e.g. "MM"
  std::string_view help;               ///< one sentence; may contain '\n' for extra lines
  std::string_view default_text = {};  ///< shown as "(default: …)" when non-empty
  bool repeatable = false;             ///< may be given more than once (e.g. --set)
};

/// Error in the command line: the message is printed as "tool: error: message" followed by
/// a hint to run --help; the exit code is EX_USAGE.
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& message) : Error(ExitCode::kUsage, message) {}
};

/// What Parse() found. Values are kept as given; typed getters validate and throw
/// UsageError naming the option.
class ParsedArgs {
 public:
  bool Has(std::string_view name) const;
  /// The last value given for `name` (flags: empty string), or nullopt.
  std::optional<std::string> Get(std::string_view name) const;
  /// Every value given for a repeatable option, in order.
  std::vector<std::string> GetAll(std::string_view name) const;
  std::string GetOr(std::string_view name, std::string_view fallback) const;
  /// Typed accessors: the whole value must parse; otherwise UsageError("--name: ...").
  std::optional<double> GetDouble(std::string_view name) const;
  std::optional<long> GetInt(std::string_view name) const;
  /// A length/time option: "3", "3mm", "0.003 m", "250 ms" → SI; a bare number is in
  /// spec.bare. Outside spec's plausible range: UsageError with the range and, for a bare
  /// number in the wrong unit, "did you mean …?" (fhc::ParseQuantityOption).
  std::optional<double> GetQuantity(std::string_view name, const QuantitySpec& spec) const;

  const std::vector<std::string>& positionals() const { return positionals_; }
  bool help() const { return Has("help"); }
  bool version() const { return Has("version"); }
  bool quiet() const { return Has("quiet"); }
  bool verbose() const { return Has("verbose"); }

  // Filled by OptionTable::Parse.
  void Add(std::string name, std::string value) {
    values_.emplace_back(std::move(name), std::move(value));
  }
  void AddPositional(std::string value) { positionals_.push_back(std::move(value)); }

 private:
  std::vector<std::pair<std::string, std::string>> values_;
  std::vector<std::string> positionals_;
};

class OptionTable {
 public:
  /// `tool` is the program name used in messages, `usage` the synopsis after it,
  /// `description` a paragraph for --help, `options` the tool's own options.
  OptionTable(std::string tool, std::string usage, std::string description,
              std::span<const OptionSpec> options, std::string epilog = {});

  /// Parse argv with getopt_long (permuting, so options and positionals mix). Throws
  /// UsageError for unknown options (naming the nearest long option when the unknown one
  /// is a typo away from it), missing arguments and repeated non-repeatable options.
  ParsedArgs Parse(int argc, char** argv) const;
  /// Convenience for tests and subcommands.
  ParsedArgs Parse(const std::vector<std::string>& argv) const;

  /// The --help text, wrapped to `width` columns.
  std::string HelpText(int width = 80) const;
  const std::string& tool() const { return tool_; }
  const std::string& usage() const { return usage_; }
  const std::string& description() const { return description_; }
  const std::string& epilog() const { return epilog_; }
  const std::vector<OptionSpec>& specs() const { return specs_; }

 private:
  std::string LongOptionHint(std::string_view given) const;
  std::string tool_, usage_, description_, epilog_;
  std::vector<OptionSpec> specs_;
};

/// "fhc 0.1.0" style version line for --version.
std::string VersionText(std::string_view tool);

/// Print "tool: error: message" on stderr, and for any Error whose code is kUsage (a
/// UsageError or a domain library's Error(kUsage, ...)) the --help hint.
void PrintError(std::string_view tool, const Error& error);
void PrintWarning(std::string_view tool, std::string_view message);

/// fhc::SplitList (core/split.h), with its kUsage errors as UsageError.
std::vector<std::string> SplitList(std::string_view text, std::string_view option);

}  // namespace fhc::cli
