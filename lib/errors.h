#pragma once
// Error kinds of lvlin and the exit status each maps to.
//
//   InputError     bad user input: file, case key, signal name, option.  exit 2
//   PoleError      a response asked for at a pole of the model.          exit 2
//   (anything else) an internal error: a bug or an unexpected failure.   exit 1
//   (no exception) a failed verdict under --strict (run, sweep, ...)     exit 3
//
// An InputError names where the problem is: the file, the line (when known)
// and the key or signal, in the form
//     cases/liftoff.toml:42: vehicle.mass_kg: must be positive, got -3
// so an editor can jump to it and a user can fix it without reading code.
//
// Numerical outcomes are not input errors. The searches that may meet a pole
// of the model (margins, Nyquist contours, disk margins) ask the Try forms of
// the evaluators, which return no value there, and go on; a failed trim is a
// TrimResult whose status says so (linearize/trim.h), with its last iterate.
// Only the caller that knows what the user asked for turns an outcome into an
// error: a Bode grid frequency on an undamped mode is a PoleError, a trim the
// case asked for that does not converge an InputError at the case's [trim].

#include <complex>
#include <optional>
#include <stdexcept>
#include <string>

namespace lvlin {

/// Exit status of the `lvlin` command for bad input.
inline constexpr int kExitBadInput = 2;
/// Exit status of the `lvlin` command for an internal error.
inline constexpr int kExitInternalError = 1;
/// Exit status of `run`, `sweep` and `montecarlo` with --strict when a
/// verdict failed (the computation itself succeeded).
inline constexpr int kExitVerdictFailed = 3;

/// Where in a user's input a problem sits. Every field is optional.
struct InputLocation {
  std::string file;          ///< path as the user gave it
  std::optional<int> line;   ///< 1-based line in `file`
  std::string key;           ///< dotted TOML key, option or signal name
};

/// Bad user input; the `lvlin` command reports what() and exits with 2.
class InputError : public std::runtime_error {
 public:
  /// A message without location (e.g. a malformed command-line option, where
  /// the message itself names the option).
  explicit InputError(const std::string& message);
  /// A message at a location: "file:line: key: message" (absent parts omitted).
  InputError(const InputLocation& where, const std::string& message);

  const InputLocation& where() const { return where_; }
  /// The message without the location prefix.
  const std::string& problem() const { return problem_; }

 private:
  InputLocation where_;
  std::string problem_;
};

/// A transfer function evaluated at one of its poles: s is numerically an
/// eigenvalue of A, the response is infinite there. The `lvlin` command
/// reports it with exit 2 like bad input, since the user's model or
/// frequency grid has to change; searches avoid it through the Try forms.
class PoleError : public std::runtime_error {
 public:
  PoleError(std::complex<double> s, const std::string& message);
  /// The point asked for [rad/s].
  std::complex<double> s() const { return s_; }

 private:
  std::complex<double> s_;
};

/// Formats "file:line: key: message", leaving out what is empty.
std::string FormatInputLocation(const InputLocation& where, const std::string& message);

/// Throws the InputError of a whole file or model source (no line, no key):
/// "file: message". The readers' and writers' common failure.
[[noreturn]] void ThrowFileError(const std::string& file, const std::string& message);

}  // namespace lvlin
