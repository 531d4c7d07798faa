#pragma once
// LinearModel <-> MATLAB .mat (level 5) through libmatio.
//
// Variables written (every one a column where a list, readable by MATLAB and
// Octave `load` and scipy.io.loadmat; the names mirror MATLAB's ss()
// properties, so `sys = ss(A,B,C,D,'StateName',StateName,...)` works):
//
// | variable   | class               | size  | content                         |
// |------------|---------------------|-------|---------------------------------|
// | A, B, C, D | double (real, full) | nxn, nxm, pxn, pxm | the matrices (SI)  |
// | StateName  | cell of char        | n x 1 | state names                     |
// | InputName  | cell of char        | m x 1 | input names                     |
// | OutputName | cell of char        | p x 1 | output names                    |
// | StateUnit, InputUnit, OutputUnit | cell of char | n/m/p x 1 | SI units ("" unknown) |
// | Provenance | struct 1x1          |       | source, lvlin_version, notes (char); |
// |            |                     |       | flight_time_s, trim_residual_norm (double, NaN unknown) |
// | OperatingPoint | struct 1x1 (only when the model has one) | | t_s (double, NaN unknown); x0 (N x 1), |
// |            |                     |       | x0_names, x0_units (N x 1 cells of char); u0 (m x 1), y0 (p x 1), |
// |            |                     |       | residual (n x 1) doubles (lib/linear_model.h ModelOperatingPoint) |
//
// Characters are stored as UTF-16 (miUINT16), the form MATLAB writes; names
// are UTF-8 inside lvlin. Doubles are stored bit for bit (round trips are
// exact, including -0.0 and subnormals). Checked with Octave 7.3 `load` and
// scipy 1.10 `loadmat` (tests/lib/test_mat_io.cpp, where installed). Signal
// names are ASCII; for other text (notes) scipy needs
// `scipy.io.loadmat(f, uint16_codec='utf-16')`, its default codec being UTF-8.
//
// Reading accepts what other tools write:
//  - only A, B, C, D present: names default to x1..xn, u1..um, y1..yp and
//    units to "" (see FillDefaultNames);
//  - D empty (e.g. D = [], 0x0): D = zeros(p, m);
//  - sparse double matrices (converted to dense);
//  - integer classes (int8..uint64) and logical, dense or sparse, converted
//    exactly to double as MATLAB's ss() does (scipy writes numpy int64
//    arrays as int64); a value without an exact double (|x| > 2^53, odd) is
//    refused;
//  - name lists as cell arrays of char (column or row) or as a char matrix
//    (one name per row, trailing blanks removed);
//  - level 7.3 (HDF5) files when libmatio was built with HDF5.
// and throws InputError naming the file for anything else, e.g.
//     "model.mat: no such file"
//     "model.mat: not a MATLAB .mat file (or unreadable): <libmatio's reason>"
//     "model.mat: not a MATLAB .mat file (or unreadable): no level 5 or 7.3 MAT-file header (level 4 files are not read)"
//     "model.mat: no variable 'B'"
//     "model.mat: variable 'A' is single, must be real double, integer or logical"
//     "model.mat: variable 'A' is complex, must be real double"
//     "model.mat: variable 'A' has 3 dimensions, must be a matrix"
//     "model.mat: variable 'StateName' is double, must be a cell array of char"
//     "model.mat: StateName has 3 entries for 4 states"
//     "model.mat: variable 'A': sparse row index 6 (column 2) is out of range 1..2"
//     "model.mat: variable 'A': sparse column pointers decrease at column 2 (3, then 1)"
//     "model.mat: variable 'B': B(2,1) = 9007199254740993 (int64) is not exactly representable as a double"
//     "model.mat: OperatingPoint.u0 has 1 entry, expected 2"
//     "model.mat: OperatingPoint has no field 'residual'"
// Before libmatio reads anything, the layout of a level 5 file is checked
// (lib/mat5_layout.h: data shorter than a header says, huge dimensions) and
// sizes are limited as CheckReaderSize() says (lib/linear_model_ops.h).
// and every ValidateLinearModel() message (non-square A, NaN entries, ...).
// Provenance.source of the result is the stored source, or `path` when the
// file has none.

#include <filesystem>

#include "lib/linear_model.h"

namespace lvlin {

/// Writes `model` (validated first: InputError if malformed) to `path`,
/// replacing an existing file. Throws std::runtime_error if the file cannot
/// be written.
void WriteMat(const LinearModel& model, const std::filesystem::path& path);

/// Reads a model written by WriteMat or by another tool (see above).
LinearModel ReadMat(const std::filesystem::path& path);

}  // namespace lvlin
