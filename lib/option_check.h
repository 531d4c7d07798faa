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
// A value that is not finite fails every numeric check; the words of a rule
// are built only when it fails. The caller turns a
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
    return Check(std::isfinite(v) && v >= lo, name, v, [&] { return "must be >= " + FormatNumber(lo); });
  }
  /// name > 0.
  OptionCheck& Positive(const char* name, double v) {
    return Check(std::isfinite(v) && v > 0, name, v, [] { return std::string("must be positive"); });
  }
  /// name > lo.
  OptionCheck& Exceeds(const char* name, double v, double lo) {
    return Check(std::isfinite(v) && v > lo, name, v, [&] { return "must exceed " + FormatNumber(lo); });
  }
  /// lo < name <= hi.
  OptionCheck& InOpenClosed(const char* name, double v, double lo, double hi) {
    return Check(std::isfinite(v) && v > lo && v <= hi, name, v,
                 [&] { return "must be in (" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]"; });
  }
  /// lo <= name <= hi.
  OptionCheck& InClosed(const char* name, double v, double lo, double hi) {
    return Check(std::isfinite(v) && v >= lo && v <= hi, name, v,
                 [&] { return "must be in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]"; });
  }
  /// Any other rule: `problem()` is the whole message when `ok` is false
  /// (called only then).
  template <class Problem>
  OptionCheck& Require(bool ok, Problem problem) {
    if (!ok && message_.empty()) message_ = problem();
    return *this;
  }
  /// A nested struct's Validate() message, its fields under `prefix.`.
  OptionCheck& Nested(const char* prefix, const std::string& nested_message) {
    if (!nested_message.empty() && message_.empty()) message_ = std::string(prefix) + "." + nested_message;
    return *this;
  }

  const std::string& message() const { return message_; }

 private:
  // The rule's words are built only for the first failure: options are
  // checked on every search, and nearly always pass.
  template <class Rule>
  OptionCheck& Check(bool ok, const char* name, double v, Rule rule) {
    if (!ok && message_.empty()) message_ = std::string(name) + " " + rule() + ", got " + FormatNumber(v);
    return *this;
  }

  std::string message_;
};

}  // namespace lvlin
