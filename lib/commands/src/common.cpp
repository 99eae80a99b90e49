#include "common.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <stdexcept>

#include "fhc/cli/short_flags.h"

namespace fhc::commands::detail {
namespace {

// "fhc-plot paper" → "fhc-plot": messages and --version name the program.
std::string ProgramName(const std::string& table_tool) {
  return table_tool.substr(0, table_tool.find(' '));
}

}  // namespace

cli::OptionTable Checked(cli::OptionTable table) {
  const std::vector<std::string> violations = cli::ShortFlagViolations(table.specs());
  if (!violations.empty()) {
    std::string message = table.tool() + ": option table disagrees with the short-flag table:";
    for (const std::string& v : violations) message += " " + v + ";";
    throw std::logic_error(message);
  }
  return table;
}

std::optional<cli::ParsedArgs> ParseOrAnswer(const cli::OptionTable& table, int argc, char** argv,
                                             std::ostream& out) {
  cli::ParsedArgs args = table.Parse(argc, argv);
  if (args.help()) {
    out << table.HelpText();
    return std::nullopt;
  }
  if (args.version()) {
    out << cli::VersionText(ProgramName(table.tool())) << '\n';
    return std::nullopt;
  }
  return args;
}

void RefuseOptions(const cli::ParsedArgs& args, const cli::OptionTable& table,
                   std::initializer_list<std::string_view> allowed, const std::string& mode) {
  for (const cli::OptionSpec& spec : table.specs()) {
    const std::string_view name = spec.long_name;
    if (name == "help" || name == "version" || name == "quiet" || name == "verbose") continue;
    if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
    if (args.Has(name)) {
      throw cli::UsageError("--" + std::string(name) + " does not apply to " + mode);
    }
  }
}

void RejectPositionals(const cli::ParsedArgs& args) {
  if (!args.positionals().empty()) {
    throw cli::UsageError("unexpected argument '" + args.positionals().front() + "'");
  }
}

Verbose::Verbose(const cli::OptionTable& table, const cli::ParsedArgs& args, std::ostream& err)
    : tool_(ProgramName(table.tool())),
      err_(err),
      enabled_(args.verbose()),
      start_(std::chrono::steady_clock::now()) {
  if (!enabled_) return;
  err_ << tool_ << ": command: " << table.tool() << '\n';
  for (const std::string& p : args.positionals()) err_ << tool_ << ": argument: " << p << '\n';
  for (const cli::OptionSpec& s : table.specs()) {
    if (s.long_name == "help" || s.long_name == "version" || s.long_name == "verbose") continue;
    const std::string name(s.long_name);
    if (s.arg == cli::Arg::kNone) {
      if (args.Has(name)) err_ << tool_ << ": --" << name << '\n';
      continue;
    }
    const std::vector<std::string> values = args.GetAll(name);
    if (!values.empty()) {
      std::string joined;
      for (const std::string& v : values) joined += (joined.empty() ? "" : ", ") + v;
      err_ << tool_ << ": --" << name << " = " << joined << '\n';
    } else if (!s.default_text.empty()) {
      err_ << tool_ << ": --" << name << " = " << s.default_text << " (default)\n";
    }
  }
}

Verbose::~Verbose() {
  if (enabled_ && std::uncaught_exceptions() == 0) Timing("total", start_);
}

void Verbose::Input(std::string_view name, std::string_view value) {
  if (enabled_) err_ << tool_ << ": " << name << ": " << value << '\n';
}

void Verbose::Timing(std::string_view name, std::chrono::steady_clock::time_point start) {
  if (!enabled_ || std::uncaught_exceptions() > 0) return;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  char text[32];
  std::snprintf(text, sizeof text, "%.3f s", seconds);
  err_ << tool_ << ": " << (name == "total" ? "" : "step ") << name << ": " << text << '\n';
}

}  // namespace fhc::commands::detail
