#include "fhc/core/split.h"

#include "fhc/core/status.h"

namespace fhc {

std::vector<std::string> SplitList(std::string_view text, std::string_view option) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    std::string_view piece =
        text.substr(pos, comma == std::string_view::npos ? text.npos : comma - pos);
    while (!piece.empty() && piece.front() == ' ') piece.remove_prefix(1);
    while (!piece.empty() && piece.back() == ' ') piece.remove_suffix(1);
    if (piece.empty())
      throw Error(ExitCode::kUsage,
                  "--" + std::string(option) + ": empty item in list '" + std::string(text) + "'");
    out.emplace_back(piece);
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  return out;
}

}  // namespace fhc
