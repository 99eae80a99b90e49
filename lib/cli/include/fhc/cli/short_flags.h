// One short-flag table across the fhc tools (DESIGN §10): a letter means the same long
// option in every tool that has it; a tool may lack it. lib/commands checks every option
// table against this one when it builds it, and README.md "Command-line conventions"
// prints it. Options without a letter here (e.g. --format, --size, --threads, --method)
// are long-only.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fhc/cli/options.h"

namespace fhc::cli {

struct ShortFlag {
  char letter;
  std::string_view long_name;  ///< without "--"
  std::string_view meaning;    ///< one line, for the README and docs
};

inline constexpr ShortFlag kShortFlags[] = {
    {'c', "coordinator", "coordinator type(s): none, crisp, fuzzy, predictive"},
    {'d', "duration", "length of the run or trajectory, s"},
    {'E', "epsilon", "coordination tolerance ε, mm"},
    {'e', "exercise", "exercise: a shipped name, an exercise .yaml or a taught .csv"},
    {'f', "force", "replace (or write into) existing output"},
    {'h', "help", "show the help and exit"},
    {'j', "jobs", "parallel runs"},
    {'m', "mode", "replay mode: signal or closed"},
    {'o', "out", "output directory or file"},
    {'p', "plant", "the plant: a plant.yaml from fhc-fit"},
    {'q', "quiet", "print only errors"},
    {'r', "robot", "which robot(s): 1, 2 or both"},
    {'s', "set", "override a config value, KEY=VALUE (repeatable)"},
    {'v', "verbose", "resolved inputs and step timings on stderr"},
};

/// The entry for `letter`, or nullptr.
const ShortFlag* FindShortFlag(char letter);

/// Every way `specs` disagrees with kShortFlags: a letter the table does not have, or one
/// that names another long option there ("-e is --epsilon, but the short-flag table says
/// -e is --exercise"). Empty when they agree.
std::vector<std::string> ShortFlagViolations(std::span<const OptionSpec> specs);

}  // namespace fhc::cli
