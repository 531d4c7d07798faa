#pragma once
// The message of the InputError a call throws, for tests that pin the exact
// text a user reads ("file:line: key: problem"):
//
//   EXPECT_EQ(InputErrorOf([&] { LoadCase(file); }), "case.toml:12: mass.mass_kg: ...");
//   EXPECT_EQ(InvalidArgumentOf([&] { ComputeLoopMargins(m, 0, 0, 1, bad); }), "ComputeLoopMargins: ...");
//   EXPECT_EQ(RuntimeErrorOf([&] { WriteReportJson(r, "/missing/report.json"); }), "cannot open ...");
//
// A call that returns normally gives "no InputError" (likewise for the
// others), and any other exception propagates, so either way the comparison
// fails and shows why. A message pinned by its beginning only (it ends with
// a library's own words) keeps the whole text for the failure message:
//
//   const std::string what = InputErrorOf([&] { ReadMat(file); });
//   EXPECT_EQ(what.substr(0, prefix.size()), prefix) << what;
//
// When the test also reads the error's location or problem, CaughtInputError
// returns the exception itself:
//
//   const std::optional<InputError> e = CaughtInputError([&] { RequireValid(bad, where); });
//   ASSERT_TRUE(e) << "no InputError";
//   EXPECT_EQ(e->problem(), "sigma must be >= 0, got -1");

#include <optional>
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

/// The same for any std::runtime_error (an InputError is one too): a file
/// that cannot be written, an internal failure.
template <class F>
std::string RuntimeErrorOf(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no std::runtime_error";
}

/// The InputError a call throws (a copy: what(), where(), problem()), or
/// nothing when it returns normally; any other exception propagates.
template <class F>
std::optional<InputError> CaughtInputError(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  return std::nullopt;
}

}  // namespace lvlin::testing
