// Comma-separated lists on the command line ("--epsilon 1,2,3", "--free r_max,zero_band").
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace fhc {

/// Split "a,b,c" into trimmed non-empty pieces; throws fhc::Error(kUsage) naming `option`
/// on an empty piece.
std::vector<std::string> SplitList(std::string_view text, std::string_view option);

}  // namespace fhc
