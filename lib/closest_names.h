#pragma once
// "Did you mean" suggestions for unknown names (signals, variables, keys).
//
// Distance is Levenshtein's edit distance (insertions, deletions and
// substitutions each cost 1), computed with the two-row Wagner-Fischer
// dynamic programme in O(|a| |b|) time.

#include <string>
#include <string_view>
#include <vector>

namespace lvlin {

/// Levenshtein edit distance between `a` and `b`.
int EditDistance(std::string_view a, std::string_view b);

/// Up to `count` of `candidates` closest to `name` by edit distance, nearest
/// first, ties in alphabetical order.
std::vector<std::string> ClosestNames(std::string_view name, const std::vector<std::string>& candidates,
                                      int count = 3);

/// The suggestion every "unknown name" message ends with: "; closest known:"
/// and the three ClosestNames, space-separated; "" when there are no candidates.
std::string ClosestKnownHint(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace lvlin
