#pragma once
// Export and import of LinearModels in every format lvlin speaks.
//
//   ExportLinearModel(model, dir) writes
//     dir/model.mat     MATLAB level 5 (lib/mat_io.h)
//     dir/model.json    complete JSON: metadata and matrices (lib/json_io.h)
//     dir/mtx/          A.mtx .. D.mtx + names.json, Matrix Market via CHOLMOD
//                       (lib/matrix_market_io.h)
//     dir/csv/          A.csv .. D.csv + names.json (lib/csv_io.h)
//   Every format reads back to the same doubles bit for bit (Matrix Market:
//   for |x| < 1e308, see matrix_market_io.h).
//
//   ImportLinearModel(path) picks the reader from the path:
//     *.mat                         ReadMat
//     *.json                        ReadJson
//     *.mtx                         ReadMatrixMarket(folder of the file)
//     a folder with A.mtx           ReadMatrixMarket
//     a folder with A.csv           ReadCsvModel
//     a folder with model.json / model.mat (an export)   that file
//   and throws InputError otherwise:
//     "x.txt: unknown model format (expected a .mat or .json file, or a folder
//      with A.mtx or A.csv)", "model.mat: no such file".
//
// For A, B, C, D dimensions, names and units see lib/linear_model.h; every
// model read is checked by ValidateLinearModel (lib/linear_model_ops.h).

#include <filesystem>

#include "lib/csv_io.h"
#include "lib/json_io.h"
#include "lib/linear_model.h"
#include "lib/mat_io.h"
#include "lib/matrix_market_io.h"

namespace lvlin {

/// Writes every format into `dir` (created if missing; existing files of
/// the same names are replaced). Use it on an AtomicOutputDir's staging()
/// folder so a failure leaves nothing behind. Throws InputError for a
/// malformed model (before anything is written), std::runtime_error when a
/// file cannot be written.
void ExportLinearModel(const LinearModel& model, const std::filesystem::path& dir);

/// Reads a model from a file or folder (see above).
LinearModel ImportLinearModel(const std::filesystem::path& path);

}  // namespace lvlin
