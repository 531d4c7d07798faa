#pragma once
// LinearModel <-> JSON (nlohmann-json): metadata, and the whole model.
//
// model.json is complete on its own (it can be re-imported):
//   {
//     "format": "lvlin.linear_model", "format_version": 1,
//     "dims": {"states": n, "inputs": m, "outputs": p},
//     "state_names": [n], "state_units": [n],
//     "input_names": [m], "input_units": [m],
//     "output_names": [p], "output_units": [p],
//     "provenance": {"source": "", "flight_time_s": 12.5 | null,
//                    "trim_residual_norm": 3e-11 | null, "lvlin_version": "", "notes": ""},
//     "operating_point": {"t_s": 12.5 | null, "x0_names": [N], "x0_units": [N],
//                         "x0": [N], "u0": [m], "y0": [p], "residual": [n]},
//                                  (only when the model has one, LinearModel::operating_point)
//     "A": [[row 1], ..., [row n]],  "B": [[n rows of m]],
//     "C": [[p rows of n]],          "D": [[p rows of m]]
//   }
// Matrices are lists of rows (as printed). Doubles are written in the
// shortest form that reads back to the same bits (nlohmann's Grisu2 to_chars,
// "-0.0" kept), so round trips are exact. Units are SI; "" is unknown.
//
// Reading: names and units are optional (defaults x1.., u1.., y1.. and "");
// "dims" is optional when the matrices show the sizes. InputError names the
// file and the key, e.g.
//   "model.json: invalid JSON: parse error at line 3, column 5: ..."
//   "model.json: no key 'B'"
//   "model.json: A: row 2 has 3 entries, expected 4"
//   "model.json: A(2,3) is not a number"
//   "model.json: state_names: must be a list of strings"
//   "model.json: operating_point.u0: has 1 entry, expected 2"
//   "model.json: no key 'operating_point.residual'"
//   "model.json: A(2,1): number overflow parsing '1e400' (beyond the range of a double)"
//   "model.json: dims.inputs: 1000000000000 is more than lvlin's limit of 1000000"
// and every ValidateLinearModel() message.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "lib/linear_model.h"

namespace lvlin {

/// Dims, names, units, provenance and the operating point (no matrices): the "names file" that
/// travels with the Matrix Market and CSV exports.
nlohmann::json LinearModelMetadataToJson(const LinearModel& model);

/// Fills names, units and provenance of `model` from `json` (keys as above,
/// each optional; lists present must have the model's sizes). Throws
/// InputError prefixed with `source`.
void ReadLinearModelMetadata(const nlohmann::json& json, LinearModel& model, const std::string& source);

/// The whole model: metadata plus A, B, C, D.
nlohmann::json LinearModelToJson(const LinearModel& model);
/// Parses what LinearModelToJson() writes (validated; `source` in messages).
LinearModel LinearModelFromJson(const nlohmann::json& json, const std::string& source);

/// Writes model.json (validated first). Throws std::runtime_error if the
/// file cannot be written.
void WriteJson(const LinearModel& model, const std::filesystem::path& file);
/// Reads a model.json. Missing file or bad content: InputError.
LinearModel ReadJson(const std::filesystem::path& file);

/// Reads a JSON file, InputError "<file>: no such file" or
/// "<file>: invalid JSON: ..." on failure (shared by the other readers).
nlohmann::json ReadJsonFile(const std::filesystem::path& file);

}  // namespace lvlin
