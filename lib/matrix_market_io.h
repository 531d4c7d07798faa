#pragma once
// LinearModel <-> Matrix Market files through SuiteSparse CHOLMOD.
//
// A folder holds
//   A.mtx  B.mtx  C.mtx  D.mtx   dense "array real general" (column-major),
//                                written by cholmod_write_dense
//   names.json                   dims, names, units, provenance (lib/json_io.h)
// and is read with cholmod_read_matrix, so other tools' files are accepted
// too: "array" or "coordinate" (sparse) form, general or symmetric, real or
// integer or pattern; names.json is optional (default names x1.., u1.., y1..).
//
// Exactness. CHOLMOD prints each value with the fewest %g digits (6 to 19)
// that read back to the same double (Check/cholmod_write.c, print_value), and
// reads with %lg (correctly rounded by glibc), so every finite double with
// |x| < 1e308 round-trips bit for bit, -0.0 and subnormals included.
// Limitation (CHOLMOD's convention): |x| >= 1e308 is written as +-1e308 and
// read as +-Inf. WriteMatrixMarket() therefore refuses such entries with
// InputError "mtx: A(4,4) = 1.7976931348623157e+308: Matrix Market
// (CHOLMOD) stores only |x| < 1e308" rather than write a file that reads back as Inf.
//
// Errors (InputError naming the file): "mtx/B.mtx: no such file",
// "mtx/A.mtx: not a Matrix Market file (CHOLMOD: ...)",
// "mtx/A.mtx: complex matrix, must be real", plus ValidateLinearModel's.
// Before CHOLMOD reads a file, a scan checks it line by line, so a problem
// names its line and CHOLMOD never allocates more than the file holds:
//   "mtx/B.mtx:4: column index 3 out of range 1..2 (size on line 2)"
//   "mtx/B.mtx:3: the file ends after 1 entry, the size line (line 2) declares 3"
//   "mtx/B.mtx:8: entry 5 is one more than the 4 entries the size line (line 3) declares"
//   "mtx/B.mtx:4: 'abc' is not a number"
//   "mtx/B.mtx:1: unknown symmetry 'symetric' in the banner (general, symmetric, skew-symmetric or hermitian)"
//   "mtx/B.mtx:2: expected the size line 'rows columns entries', got '4 2 x'"
// (without a banner, "rows cols" is a dense column-major array, as CHOLMOD
// reads it). Whatever CHOLMOD allocates while reading and leaks when it
// refuses a file is freed.
// and sizes are limited as CheckReaderSize() says (lib/linear_model_ops.h).

#include <filesystem>
#include <string>

#include "lib/linear_model.h"

namespace lvlin {

/// Throws the InputError above for the first entry with |x| >= 1e308
/// (`source` prefixes the message); nothing else.
void CheckMatrixMarketRange(const LinearModel& model, const std::string& source);

/// Writes A.mtx .. D.mtx and names.json into `dir` (created if missing).
/// Throws InputError for a malformed model or an entry |x| >= 1e308, and
/// std::runtime_error if a file cannot be written.
void WriteMatrixMarket(const LinearModel& model, const std::filesystem::path& dir);

/// Reads a folder written by WriteMatrixMarket or by another tool.
LinearModel ReadMatrixMarket(const std::filesystem::path& dir);

}  // namespace lvlin
