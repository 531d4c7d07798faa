#pragma once
// LinearModel <-> CSV files, one per matrix, for spreadsheets and scripts.
//
// | file  | header row               | one row per | first column |
// |-------|--------------------------|-------------|--------------|
// | A.csv | state,<state names...>   | state       | state name   |
// | B.csv | state,<input names...>   | state       | state name   |
// | C.csv | output,<state names...>  | output      | output name  |
// | D.csv | output,<input names...>  | output      | output name  |
// plus names.json (units, provenance; lib/json_io.h), as for Matrix Market.
//
// Fields follow RFC 4180: a name holding a comma, a quote or a line break is
// quoted ("wind, gust ""1"""). Numbers are written with std::to_chars in the
// shortest form that reads back to the same double (C++17 guarantees the
// round trip; at most 17 significant digits, as %.17g) and read with
// std::from_chars, so round trips are bit for bit exact, -0.0 included.
//
// A leading UTF-8 byte-order mark (Excel's "CSV UTF-8") is skipped.
// Reading checks that the four files agree (the row names of A, B and the
// header of A and C name the same states, ...) and that names.json, when
// present, names the same signals; InputError names the file and line:
//   "csv/B.csv:3: row name 'x2' differs from A.csv's 'body.rate.q'"
//   "csv/A.csv:2: column 3: 'abc' is not a number"
//   "csv/A.csv:4: has 3 fields, expected 5"

#include <filesystem>

#include "lib/linear_model.h"

namespace lvlin {

/// Writes A.csv .. D.csv and names.json into `dir` (created if missing).
void WriteCsv(const LinearModel& model, const std::filesystem::path& dir);

/// Reads a folder written by WriteCsv (names.json optional).
LinearModel ReadCsvModel(const std::filesystem::path& dir);

}  // namespace lvlin
