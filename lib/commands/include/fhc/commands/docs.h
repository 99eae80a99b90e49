// Documentation generated from the option tables, so it cannot drift from the parsing:
// a man page (roff, section 1) and a bash completion script per tool. fhc-docgen writes
// them at build time; cmake --install puts them under share/man/man1 and
// share/bash-completion/completions.
#pragma once

#include <string>

#include "fhc/commands/commands.h"

namespace fhc::commands {

/// NAME, SYNOPSIS, DESCRIPTION, OPTIONS (the tool's table, then one subsection per
/// subcommand), EXIT STATUS (the epilog's "Exit …" paragraph), SEE ALSO.
std::string ManPage(const ToolInfo& tool);

/// A bash completion script: long and short options of the tool (of the subcommand once
/// one is given), the subcommands as the first word, file names after options that take
/// a value and for positionals.
std::string BashCompletion(const ToolInfo& tool);

}  // namespace fhc::commands
