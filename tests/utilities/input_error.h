#pragma once
// The message of the InputError a call throws, for tests that pin the exact
// text a user reads ("file:line: key: problem"):
//
//   EXPECT_EQ(InputErrorOf([&] { LoadCase(file); }), "case.toml:12: mass.mass_kg: ...");
//   EXPECT_EQ(InvalidArgumentOf([&] { ComputeLoopMargins(m, 0, 0, 1, bad); }), "ComputeLoopMargins: ...");
//
// A call that returns normally gives "no InputError", and any other
// exception propagates, so either way the comparison fails and shows why.

#include <stdexcept>
#include <string>

#include "lib/errors.h"

namespace lvlin::testing {

template <class F>
std::string InputErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

/// The same for a program's misuse (options, sizes): std::invalid_argument.
template <class F>
std::string InvalidArgumentOf(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no std::invalid_argument";
}

/// The message of the PoleError a call throws: a response asked for at a
/// pole of the model (lib/errors.h).
template <class F>
std::string PoleErrorOf(F&& f) {
  try {
    f();
  } catch (const PoleError& e) {
    return e.what();
  }
  return "no PoleError";
}

}  // namespace lvlin::testing
