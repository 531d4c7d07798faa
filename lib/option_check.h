#pragma once
// The checks of an options struct's Validate(), with one wording for all:
//
//   std::string MarginOptions::Validate() const {
//     return OptionCheck()
//         .AtLeast("points_per_decade", points_per_decade, 1)
//         .Positive("mode_halfwidths", mode_halfwidths)
//         .InOpenClosed("rel_tol_freq", rel_tol_freq, 0, 1e-2)
//         .message();
//   }
//
// message() is "" when every check passed, else the first failure:
//   "points_per_decade must be >= 1, got 0"
//   "mode_halfwidths must be positive, got nan"
//   "rel_tol_freq must be in (0, 0.01], got 0.5"
// A value that is not finite fails every numeric check. The caller turns a
// message into its error: std::invalid_argument("ComputeLoopMargins: " + m)
// for a program's options, an InputError at the key for a case file's.

#include <cmath>
#include <string>

#include "lib/format_number.h"

namespace lvlin {

class OptionCheck {
 public:
  /// name >= lo.
  OptionCheck& AtLeast(const char* name, double v, double lo) {
    return Check(std::isfinite(v) && v >= lo, name, "must be >= " + FormatNumber(lo), v);
  }
  /// name > 0.
  OptionCheck& Positive(const char* name, double v) {
    return Check(std::isfinite(v) && v > 0, name, "must be positive", v);
  }
  /// name > lo.
  OptionCheck& Exceeds(const char* name, double v, double lo) {
    return Check(std::isfinite(v) && v > lo, name, "must exceed " + FormatNumber(lo), v);
  }
  /// lo < name <= hi.
  OptionCheck& InOpenClosed(const char* name, double v, double lo, double hi) {
    return Check(std::isfinite(v) && v > lo && v <= hi, name,
                 "must be in (" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]", v);
  }
  /// lo <= name <= hi.
  OptionCheck& InClosed(const char* name, double v, double lo, double hi) {
    return Check(std::isfinite(v) && v >= lo && v <= hi, name,
                 "must be in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]", v);
  }
  /// Any other rule: `problem` is the whole message when `ok` is false.
  OptionCheck& Require(bool ok, const std::string& problem) {
    if (!ok && message_.empty()) message_ = problem;
    return *this;
  }
  /// A nested struct's Validate() message, its fields under `prefix.`.
  OptionCheck& Nested(const char* prefix, const std::string& nested_message) {
    return Require(nested_message.empty(), std::string(prefix) + "." + nested_message);
  }

  const std::string& message() const { return message_; }

 private:
  OptionCheck& Check(bool ok, const char* name, const std::string& rule, double v) {
    if (!ok && message_.empty()) message_ = std::string(name) + " " + rule + ", got " + FormatNumber(v);
    return *this;
  }

  std::string message_;
};

}  // namespace lvlin
