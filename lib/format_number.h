#pragma once
// Number text for user-facing messages: 10 significant digits, shortest form.
#include <sstream>
#include <string>

namespace lvlin {

inline std::string FormatNumber(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace lvlin
