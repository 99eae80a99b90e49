#include "fhc/cli/short_flags.h"

namespace fhc::cli {

const ShortFlag* FindShortFlag(char letter) {
  for (const ShortFlag& f : kShortFlags) {
    if (f.letter == letter) return &f;
  }
  return nullptr;
}

std::vector<std::string> ShortFlagViolations(std::span<const OptionSpec> specs) {
  std::vector<std::string> out;
  for (const OptionSpec& s : specs) {
    if (s.short_name == 0) continue;
    const std::string flag = std::string("-") + s.short_name;
    const ShortFlag* entry = FindShortFlag(s.short_name);
    if (entry == nullptr) {
      out.push_back(flag + " (--" + std::string(s.long_name) + ") is not in the short-flag table");
    } else if (entry->long_name != s.long_name) {
      out.push_back(flag + " is --" + std::string(s.long_name) +
                    ", but the short-flag table says " + flag + " is --" +
                    std::string(entry->long_name));
    }
  }
  return out;
}

}  // namespace fhc::cli
