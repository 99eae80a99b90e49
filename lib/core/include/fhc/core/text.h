// Small text helpers shared by the config binder and the quantity parser.
#pragma once

#include <string>
#include <string_view>

namespace fhc {

/// `s` without leading and trailing white space.
std::string_view TrimSpace(std::string_view s);
/// `s` in ASCII lower case.
std::string ToLowerAscii(std::string_view s);

}  // namespace fhc
