#pragma once
// Layout check of a MATLAB level 5 .mat file, before libmatio reads it.
//
// libmatio trusts a variable's header: it allocates dims[0] x dims[1] x ...
// elements (or cell pointers) as the header says and then reads as many
// values as that count, whatever the data element holds: a header claiming
// 100000 x 100000 doubles makes it allocate 80 GB, and data shorter than the
// header reads the next variable's bytes or uninitialised memory as numbers.
// CheckMat5Layout() walks every variable of the file (inflating compressed
// ones, recursing into cells and structs) and throws InputError naming the
// file when
//  - an element or sub-element runs past the end of its variable or file,
//    or a compressed variable's stream ends early or is corrupt:
//      "model.mat: damaged or truncated .mat file: variable 'B' ends inside its name"
//  - a numeric or char array holds fewer bytes than its dimensions need:
//      "model.mat: variable 'A': 100000x100000 double needs 80000000000 bytes of data, the file holds 32"
//  - a cell or struct array cannot hold its elements (8 bytes at least each):
//      "model.mat: variable 'StateName': 1000000000x1 cell needs at least 8000000000 bytes of data, the file holds 40"
// so that what libmatio then allocates is bounded by the file's own size
// (inflated size for compressed variables). Level 7.3 (HDF5) files are not
// checked here (the caller limits their sizes); level 4 files, whose headers
// libmatio trusts as blindly, are refused by ReadMat (lib/mat_io.h).

#include <filesystem>

namespace lvlin {

/// Throws InputError for the first layout problem found (see above).
void CheckMat5Layout(const std::filesystem::path& path);

}  // namespace lvlin
