#include "lib/closest_names.h"

#include <algorithm>
#include <utility>

namespace lvlin {

int EditDistance(std::string_view a, std::string_view b) {
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diag = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::vector<std::string> ClosestNames(std::string_view name, const std::vector<std::string>& candidates,
                                      int count) {
  std::vector<std::pair<int, std::string>> near;
  near.reserve(candidates.size());
  for (const auto& c : candidates) near.emplace_back(EditDistance(name, c), c);
  std::sort(near.begin(), near.end());
  near.erase(std::unique(near.begin(), near.end()), near.end());
  std::vector<std::string> out;
  for (size_t i = 0; i < near.size() && static_cast<int>(i) < count; ++i) out.push_back(near[i].second);
  return out;
}

std::string ClosestKnownHint(std::string_view name, const std::vector<std::string>& candidates) {
  std::string hint;
  for (const std::string& n : ClosestNames(name, candidates)) hint += " " + n;
  return hint.empty() ? hint : "; closest known:" + hint;
}

}  // namespace lvlin
