#include "fhc/core/suggest.h"

#include <algorithm>
#include <limits>
#include <vector>

namespace fhc {

std::size_t EditDistance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size();
  const std::size_t m = b.size();
  std::vector<std::size_t> d((n + 1) * (m + 1));
  auto at = [m, &d](std::size_t i, std::size_t j) -> std::size_t& { return d[i * (m + 1) + j]; };
  for (std::size_t i = 0; i <= n; ++i) at(i, 0) = i;
  for (std::size_t j = 0; j <= m; ++j) at(0, j) = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      at(i, j) = std::min({at(i - 1, j) + 1, at(i, j - 1) + 1, at(i - 1, j - 1) + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        at(i, j) = std::min(at(i, j), at(i - 2, j - 2) + 1);
      }
    }
  }
  return at(n, m);
}

std::string_view Nearest(std::string_view wrong, std::span<const std::string_view> candidates) {
  std::string_view best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (std::string_view c : candidates) {
    const std::size_t dist = EditDistance(wrong, c);
    if (dist < best_distance) {
      best_distance = dist;
      best = c;
    }
  }
  // A typo is a couple of edits; beyond a third of the word it is a different word and
  // the full list helps more than a guess.
  const std::size_t close = std::max<std::size_t>(2, wrong.size() / 3);
  return best_distance <= close ? best : std::string_view();
}

std::string SuggestNearest(std::string_view wrong, std::span<const std::string_view> candidates) {
  if (candidates.empty()) return {};
  const std::string_view best = Nearest(wrong, candidates);
  if (!best.empty()) return " (did you mean '" + std::string(best) + "'?)";
  std::string list;
  for (std::string_view c : candidates) list += (list.empty() ? "" : ", ") + std::string(c);
  return " (valid: " + list + ")";
}

}  // namespace fhc
