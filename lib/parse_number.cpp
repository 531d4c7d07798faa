#include "lib/parse_number.h"

#include <charconv>
#include <cmath>
#include <system_error>

namespace lvlin {

bool ParseDouble(std::string_view text, double& value, NonFinite non_finite) {
  constexpr std::string_view kBlanks = " \t\r\n";
  const auto first = text.find_first_not_of(kBlanks);
  if (first == std::string_view::npos) return false;
  text = text.substr(first, text.find_last_not_of(kBlanks) - first + 1);
  // from_chars takes '-' but not '+'; a second sign is not a number.
  if (text.front() == '+') {
    text.remove_prefix(1);
    if (text.empty() || text.front() == '+' || text.front() == '-') return false;
  }
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return false;
  return non_finite == NonFinite::kAccept || std::isfinite(value);
}

}  // namespace lvlin
