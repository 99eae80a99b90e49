#include "fhc/cli/options.h"

#include <getopt.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "fhc/core/split.h"
#include "fhc/core/suggest.h"
#include "fhc/core/version.h"

namespace fhc::cli {
namespace {

constexpr OptionSpec kCommon[] = {
    {"help", 'h', Arg::kNone, "", "show this help and exit"},
    {"version", 0, Arg::kNone, "", "show the version and exit"},
    {"quiet", 'q', Arg::kNone, "", "print only errors"},
    {"verbose", 'v', Arg::kNone, "", "print more detail"},
};

// Greedy word wrap of `text` into lines of at most `width` columns, every line after the
// first indented by `indent` spaces. Explicit '\n' starts a new line.
std::string Wrap(std::string_view text, std::size_t indent, std::size_t first_column,
                 std::size_t width) {
  std::string out;
  std::size_t column = first_column;
  std::size_t pos = 0;
  while (pos < text.size()) {
    if (text[pos] == '\n') {
      out += '\n' + std::string(indent, ' ');
      column = indent;
      ++pos;
      continue;
    }
    if (text[pos] == ' ') {
      ++pos;
      continue;
    }
    std::size_t end = text.find_first_of(" \n", pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view word = text.substr(pos, end - pos);
    // Count code points, not bytes, so "ε" takes one column.
    std::size_t word_width = 0;
    for (unsigned char c : word) word_width += (c & 0xC0) != 0x80;
    const bool line_empty = column == indent || column == first_column;
    if (!line_empty && column + 1 + word_width > width) {
      out += '\n' + std::string(indent, ' ');
      column = indent;
    } else if (!line_empty) {
      out += ' ';
      ++column;
    }
    out += word;
    column += word_width;
    pos = end;
  }
  return out;
}

}  // namespace

bool ParsedArgs::Has(std::string_view name) const {
  return std::any_of(values_.begin(), values_.end(),
                     [&](const auto& v) { return v.first == name; });
}

std::optional<std::string> ParsedArgs::Get(std::string_view name) const {
  for (auto it = values_.rbegin(); it != values_.rend(); ++it) {
    if (it->first == name) return it->second;
  }
  return std::nullopt;
}

std::vector<std::string> ParsedArgs::GetAll(std::string_view name) const {
  std::vector<std::string> out;
  for (const auto& v : values_) {
    if (v.first == name) out.push_back(v.second);
  }
  return out;
}

std::string ParsedArgs::GetOr(std::string_view name, std::string_view fallback) const {
  const auto v = Get(name);
  return v ? *v : std::string(fallback);
}

std::optional<double> ParsedArgs::GetDouble(std::string_view name) const {
  const auto v = Get(name);
  if (!v) return std::nullopt;
  const char* begin = v->c_str();
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(begin, &end);
  if (v->empty() || end != begin + v->size() || errno == ERANGE || !std::isfinite(d)) {
    throw UsageError("--" + std::string(name) + ": '" + *v + "' is not a number");
  }
  return d;
}

std::optional<double> ParsedArgs::GetQuantity(std::string_view name,
                                              const QuantitySpec& spec) const {
  const auto v = Get(name);
  if (!v) return std::nullopt;
  return ParseQuantityOption(*v, "--" + std::string(name), spec);
}

std::optional<long> ParsedArgs::GetInt(std::string_view name) const {
  const auto v = Get(name);
  if (!v) return std::nullopt;
  long value = 0;
  const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), value);
  if (v->empty() || ec != std::errc() || ptr != v->data() + v->size()) {
    throw UsageError("--" + std::string(name) + ": '" + *v + "' is not an integer");
  }
  return value;
}

OptionTable::OptionTable(std::string tool, std::string usage, std::string description,
                         std::span<const OptionSpec> options, std::string epilog)
    : tool_(std::move(tool)),
      usage_(std::move(usage)),
      description_(std::move(description)),
      epilog_(std::move(epilog)) {
  specs_.assign(options.begin(), options.end());
  for (const OptionSpec& common : kCommon) {
    const bool taken = std::any_of(specs_.begin(), specs_.end(), [&](const OptionSpec& s) {
      return s.long_name == common.long_name ||
             (common.short_name != 0 && s.short_name == common.short_name);
    });
    if (!taken) specs_.push_back(common);
  }
}

ParsedArgs OptionTable::Parse(const std::vector<std::string>& argv) const {
  std::vector<std::string> storage = argv;
  std::vector<char*> pointers;
  for (std::string& s : storage) pointers.push_back(s.data());
  pointers.push_back(nullptr);
  return Parse(static_cast<int>(storage.size()), pointers.data());
}

// " (did you mean '--epsilon'?)" for "--epsiln" or "--epsiln=3", else "".
std::string OptionTable::LongOptionHint(std::string_view given) const {
  if (given.size() < 3 || given.substr(0, 2) != "--") return {};
  given.remove_prefix(2);
  given = given.substr(0, given.find('='));
  std::vector<std::string_view> names;
  for (const OptionSpec& s : specs_) names.push_back(s.long_name);
  const std::string_view nearest = Nearest(given, names);
  if (nearest.empty()) return {};
  return " (did you mean '--" + std::string(nearest) + "'?)";
}

ParsedArgs OptionTable::Parse(int argc, char** argv) const {
  // getopt_long keeps global state; reset it so Parse can run more than once per process.
  optind = 0;
  opterr = 0;
  std::vector<option> long_options;
  std::string short_options = "-:";  // '-' : positionals in order; ':' : report missing args
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const OptionSpec& s = specs_[i];
    const int has_arg = s.arg == Arg::kNone       ? no_argument
                        : s.arg == Arg::kRequired ? required_argument
                                                  : optional_argument;
    long_options.push_back({s.long_name.data(), has_arg, nullptr, static_cast<int>(1000 + i)});
    if (s.short_name != 0) {
      short_options += s.short_name;
      if (s.arg == Arg::kRequired) short_options += ':';
      if (s.arg == Arg::kOptional) short_options += "::";
    }
  }
  long_options.push_back({nullptr, 0, nullptr, 0});

  auto spec_index_for_short = [&](int c) -> int {
    for (std::size_t i = 0; i < specs_.size(); ++i) {
      if (specs_[i].short_name == c) return static_cast<int>(i);
    }
    return -1;
  };
  auto offending = [&]() -> std::string {
    const int idx = optind - 1;
    return (idx >= 0 && idx < argc && argv[idx] != nullptr) ? std::string(argv[idx])
                                                            : std::string();
  };

  ParsedArgs parsed;
  int c = 0;
  while ((c = getopt_long(argc, argv, short_options.c_str(), long_options.data(), nullptr)) != -1) {
    if (c == 1) {  // positional (because of the leading '-')
      parsed.AddPositional(optarg);
      continue;
    }
    if (c == '?') {
      if (optopt != 0 && optopt < 1000) {
        throw UsageError("unknown option '-" + std::string(1, static_cast<char>(optopt)) + "'");
      }
      throw UsageError("unknown option '" + offending() + "'" + LongOptionHint(offending()));
    }
    if (c == ':') {
      std::string name = offending();
      if (optopt >= 1000) name = "--" + std::string(specs_[optopt - 1000].long_name);
      throw UsageError("option " + name + " needs a value");
    }
    const int index = c >= 1000 ? c - 1000 : spec_index_for_short(c);
    if (index < 0) throw UsageError("unknown option '" + offending() + "'");
    const OptionSpec& spec = specs_[index];
    const std::string name(spec.long_name);
    if (!spec.repeatable && parsed.Has(name) && spec.arg != Arg::kNone) {
      throw UsageError("option --" + name + " given more than once");
    }
    parsed.Add(name, optarg != nullptr ? std::string(optarg) : std::string());
  }
  for (int i = optind; i < argc; ++i) parsed.AddPositional(argv[i]);  // after "--"
  optind = 0;
  return parsed;
}

std::string OptionTable::HelpText(int width) const {
  const std::size_t w = static_cast<std::size_t>(std::max(width, 40));
  std::ostringstream out;
  out << "Usage: " << tool_ << ' ' << usage_ << "\n\n";
  if (!description_.empty()) out << Wrap(description_, 0, 0, w) << "\n\n";
  out << "Options:\n";
  constexpr std::size_t kHelpColumn = 30;
  for (const OptionSpec& s : specs_) {
    std::string left = "  ";
    left += s.short_name != 0 ? std::string("-") + s.short_name + ", " : std::string("    ");
    left += "--" + std::string(s.long_name);
    if (s.arg == Arg::kRequired)
      left += " " + std::string(s.arg_name.empty() ? "VALUE" : s.arg_name);
    if (s.arg == Arg::kOptional)
      left += "[=" + std::string(s.arg_name.empty() ? "VALUE" : s.arg_name) + "]";
    std::string help(s.help);
    if (!s.default_text.empty()) help += " (default: " + std::string(s.default_text) + ")";
    if (s.repeatable) help += " [repeatable]";
    std::size_t column = left.size();
    if (column + 2 > kHelpColumn) {
      out << left << '\n';
      left = std::string(kHelpColumn, ' ');
    } else {
      left += std::string(kHelpColumn - column, ' ');
    }
    out << left << Wrap(help, kHelpColumn, kHelpColumn, w) << '\n';
  }
  if (!epilog_.empty()) out << '\n' << Wrap(epilog_, 0, 0, w) << '\n';
  return out.str();
}

std::string VersionText(std::string_view tool) { return std::string(tool) + " (fhc) " + kVersion; }

void PrintError(std::string_view tool, const Error& error) {
  std::cerr << tool << ": error: " << error.what() << '\n';
  if (error.code() == ExitCode::kUsage)
    std::cerr << "Try '" << tool << " --help' for more information.\n";
}

void PrintWarning(std::string_view tool, std::string_view message) {
  std::cerr << tool << ": warning: " << message << '\n';
}

std::vector<std::string> SplitList(std::string_view text, std::string_view option) {
  try {
    return fhc::SplitList(text, option);
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
}

}  // namespace fhc::cli
