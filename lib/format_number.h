#pragma once
// Number text for everything lvlin prints for people (messages, reports,
// command summaries): one formatter, so a figure reads the same everywhere.
//
//   FormatNumber(v)            10 significant digits, shortest form: input
//                              values echoed in messages ("2.5", "1e-12")
//   FormatNumber(v, 4)         4 significant digits: results ("2.547", "0.01",
//                              "1.297e+06"); trailing zeros never printed
//   FormatNumber(v, 4, scale)  the same, but 0 for |v| <= kRoundoff * |scale|:
//                              a value at the round-off level of the terms it
//                              came from (a residual of 1.3e-33 beside terms of
//                              order 1) is printed as the zero it is
//   Counted(1, "input")        "1 input"; Counted(3, "input") "3 inputs";
//                              Counted(2, "entry", "entries") "2 entries"
// Not finite: "nan", "inf", "-inf".

#include <cmath>
#include <sstream>
#include <string>

namespace lvlin {

/// Relative size below which a value is round-off of terms of a given scale:
/// about 4500 units in the last place of double precision, what a sum of a
/// few thousand rounded terms (a matrix-vector product, an integration
/// step) can leave behind.
inline constexpr double kRoundoff = 1e-12;

inline std::string FormatNumber(double v, int significant_digits = 10) {
  std::ostringstream s;
  s.precision(significant_digits);
  s << v;
  return s.str();
}

/// `v` to `significant_digits` digits, or "0" when |v| <= kRoundoff * |scale|.
inline std::string FormatNumber(double v, int significant_digits, double scale) {
  if (std::isfinite(v) && std::isfinite(scale) && std::abs(v) <= kRoundoff * std::abs(scale)) return "0";
  return FormatNumber(v, significant_digits);
}

/// "1 input", "2 inputs"; `plural` for nouns not made by adding "s".
inline std::string Counted(long long n, const std::string& singular, const std::string& plural = {}) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural.empty() ? singular + "s" : plural);
}

}  // namespace lvlin
