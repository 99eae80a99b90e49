// The nearest of a few valid words to a mistyped one, for messages such as "unknown key
// 'epsilno' (did you mean 'epsilon'?)" in config validation and on the command line.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace fhc {

/// Optimal-string-alignment distance: insertions, deletions, substitutions and adjacent
/// transpositions each count one edit ("epsilno" is one edit from "epsilon").
std::size_t EditDistance(std::string_view a, std::string_view b);

/// The candidate nearest `wrong` when it is close enough to be a typo (at most
/// max(2, |wrong|/3) edits; the first of equally near ones), else an empty view.
std::string_view Nearest(std::string_view wrong, std::span<const std::string_view> candidates);

/// " (did you mean 'X'?)" for the nearest candidate when it is a typo away, else
/// " (valid: a, b, c)"; "" when there are no candidates.
std::string SuggestNearest(std::string_view wrong, std::span<const std::string_view> candidates);

}  // namespace fhc
