#include "lib/mat_io.h"

#include <matio.h>

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "lib/errors.h"
#include "lib/format_number.h"
#include "lib/linear_model_ops.h"
#include "lib/mat5_layout.h"
#include "lib/version.h"

namespace lvlin {
namespace fs = std::filesystem;
namespace {

// ---- libmatio plumbing -----------------------------------------------------

// libmatio reports problems through a log function (by default to stderr).
// lvlin keeps the last message and puts it into its own error instead.
// A complete file logs nothing while it is read; a truncated or damaged one
// logs "Unexpected end-of-file" or an error, which ReadMat turns into an
// InputError instead of a misleading "no variable" message.
thread_local std::string matio_last_message;
thread_local std::string matio_damage;

void QuietMatioLog(int log_level, char* message) {
  matio_last_message = message ? message : "";
  const bool damage = (log_level & (MATIO_LOG_LEVEL_ERROR | MATIO_LOG_LEVEL_CRITICAL)) != 0 ||
                      matio_last_message.find("end-of-file") != std::string::npos;
  if (damage && matio_damage.empty()) matio_damage = matio_last_message;
}

// Throws when libmatio reported damage since the file was opened.
void CheckNotDamaged(const fs::path& path) {
  if (!matio_damage.empty()) ThrowFileError(path, "damaged or truncated .mat file: " + matio_damage);
}

void InstallMatioLog() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("lvlin", &QuietMatioLog); });
}

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatFile = std::unique_ptr<mat_t, MatCloser>;
using MatVar = std::unique_ptr<matvar_t, VarFreer>;

// ---- UTF-8 <-> UTF-16 ------------------------------------------------------

std::vector<mat_uint16_t> Utf8ToUtf16(const std::string& s) {
  std::vector<mat_uint16_t> out;
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    char32_t cp = 0;
    int extra = 0;
    if (c < 0x80) {
      cp = c;
    } else if ((c >> 5) == 0x6) {
      cp = c & 0x1F, extra = 1;
    } else if ((c >> 4) == 0xE) {
      cp = c & 0x0F, extra = 2;
    } else if ((c >> 3) == 0x1E) {
      cp = c & 0x07, extra = 3;
    } else {
      cp = 0xFFFD;  // stray byte: replacement character
    }
    ++i;
    for (int k = 0; k < extra && i < s.size(); ++k, ++i) cp = (cp << 6) | (static_cast<unsigned char>(s[i]) & 0x3F);
    if (cp >= 0x10000) {
      cp -= 0x10000;
      out.push_back(static_cast<mat_uint16_t>(0xD800 + (cp >> 10)));
      out.push_back(static_cast<mat_uint16_t>(0xDC00 + (cp & 0x3FF)));
    } else {
      out.push_back(static_cast<mat_uint16_t>(cp));
    }
  }
  return out;
}

void AppendUtf8(std::string& out, char32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// ---- writing ---------------------------------------------------------------

matvar_t* CharVar(const char* name, const std::string& text) {
  std::vector<mat_uint16_t> u16 = Utf8ToUtf16(text);
  size_t dims[2] = {u16.empty() ? 0u : 1u, u16.size()};
  return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT16, 2, dims, u16.data(), 0);
}

matvar_t* ScalarVar(const char* name, double value) {
  size_t dims[2] = {1, 1};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &value, 0);
}

matvar_t* CellOfChar(const char* name, const std::vector<std::string>& list) {
  std::vector<matvar_t*> cells;
  for (const auto& s : list) cells.push_back(CharVar(nullptr, s));
  size_t dims[2] = {list.size(), 1};
  // The pointer array is copied; the cell then owns its elements.
  return Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, cells.data(), 0);
}

matvar_t* ProvenanceVar(const Provenance& p) {
  const char* fields[] = {"source", "flight_time_s", "trim_residual_norm", "lvlin_version", "notes", nullptr};
  size_t dims[2] = {1, 1};
  matvar_t* s = Mat_VarCreateStruct2("Provenance", 2, dims, fields);
  Mat_VarSetStructFieldByName(s, "source", 0, CharVar(nullptr, p.source));
  Mat_VarSetStructFieldByName(s, "flight_time_s", 0, ScalarVar(nullptr, p.flight_time_s));
  Mat_VarSetStructFieldByName(s, "trim_residual_norm", 0, ScalarVar(nullptr, p.trim_residual_norm));
  Mat_VarSetStructFieldByName(s, "lvlin_version", 0, CharVar(nullptr, p.lvlin_version));
  Mat_VarSetStructFieldByName(s, "notes", 0, CharVar(nullptr, p.notes));
  return s;
}

matvar_t* ColumnVar(const Eigen::VectorXd& v) {
  size_t dims[2] = {static_cast<size_t>(v.size()), 1};
  // Copied by libmatio (no MAT_F_DONT_COPY_DATA): the struct owns its fields.
  return Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(v.data()), 0);
}

matvar_t* OperatingPointVar(const ModelOperatingPoint& op) {
  const char* fields[] = {"t_s", "x0", "x0_names", "x0_units", "u0", "y0", "residual", nullptr};
  size_t dims[2] = {1, 1};
  matvar_t* s = Mat_VarCreateStruct2("OperatingPoint", 2, dims, fields);
  Mat_VarSetStructFieldByName(s, "t_s", 0, ScalarVar(nullptr, op.t_s));
  Mat_VarSetStructFieldByName(s, "x0", 0, ColumnVar(op.x0));
  Mat_VarSetStructFieldByName(s, "x0_names", 0, CellOfChar(nullptr, op.x0_names));
  Mat_VarSetStructFieldByName(s, "x0_units", 0, CellOfChar(nullptr, op.x0_units));
  Mat_VarSetStructFieldByName(s, "u0", 0, ColumnVar(op.u0));
  Mat_VarSetStructFieldByName(s, "y0", 0, ColumnVar(op.y0));
  Mat_VarSetStructFieldByName(s, "residual", 0, ColumnVar(op.residual));
  return s;
}

void WriteVar(mat_t* mat, matvar_t* var, const fs::path& path, const char* name) {
  MatVar owned(var);
  if (!var || Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE) != 0)
    throw std::runtime_error(path.string() + ": cannot write variable '" + name + "': " + matio_last_message);
}

void WriteDouble(mat_t* mat, const char* name, const Eigen::MatrixXd& m, const fs::path& path) {
  size_t dims[2] = {static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())};
  // Eigen stores column-major, as MATLAB does; libmatio reads the buffer in place.
  WriteVar(mat, Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(m.data()),
                              MAT_F_DONT_COPY_DATA),
           path, name);
}

// ---- reading ---------------------------------------------------------------

std::string ClassName(const matvar_t* v) {
  if (v->isLogical) return "logical";
  switch (v->class_type) {
    case MAT_C_EMPTY: return "empty";
    case MAT_C_CELL: return "cell";
    case MAT_C_STRUCT: return "struct";
    case MAT_C_OBJECT: return "object";
    case MAT_C_CHAR: return "char";
    case MAT_C_SPARSE: return "sparse";
    case MAT_C_DOUBLE: return "double";
    case MAT_C_SINGLE: return "single";
    case MAT_C_INT8: return "int8";
    case MAT_C_UINT8: return "uint8";
    case MAT_C_INT16: return "int16";
    case MAT_C_UINT16: return "uint16";
    case MAT_C_INT32: return "int32";
    case MAT_C_UINT32: return "uint32";
    case MAT_C_INT64: return "int64";
    case MAT_C_UINT64: return "uint64";
    case MAT_C_FUNCTION: return "function handle";
    case MAT_C_OPAQUE: return "opaque object (e.g. a MATLAB string array)";
  }
  return "of unknown class";
}

size_t NumElements(const matvar_t* v) {
  size_t n = 1;
  for (int k = 0; k < v->rank; ++k) n *= v->dims[k];
  return n;
}

std::string VarText(const char* name) { return std::string("variable '") + name + "'"; }

bool IsIntegerClass(matio_classes c) {
  return c == MAT_C_INT8 || c == MAT_C_UINT8 || c == MAT_C_INT16 || c == MAT_C_UINT16 || c == MAT_C_INT32 ||
         c == MAT_C_UINT32 || c == MAT_C_INT64 || c == MAT_C_UINT64;
}

// A matrix of real numbers: 2-D, not complex, double, integer, logical or sparse.
void CheckMatrixVar(const matvar_t* v, const char* name, const fs::path& path) {
  if (v->rank != 2)
    ThrowFileError(path, VarText(name) + " has " + std::to_string(v->rank) + " dimensions, must be a matrix");
  if (v->isComplex) ThrowFileError(path, VarText(name) + " is complex, must be real double");
  if (v->class_type != MAT_C_DOUBLE && v->class_type != MAT_C_SPARSE && !IsIntegerClass(v->class_type))
    ThrowFileError(path, VarText(name) + " is " + ClassName(v) + ", must be real double, integer or logical");
}

// Header of variable `name` only: nothing of its data is allocated yet.
MatVar ReadVarInfo(mat_t* mat, const char* name, const fs::path& path) {
  MatVar info(Mat_VarReadInfo(mat, name));
  CheckNotDamaged(path);
  if (!info) ThrowFileError(path, std::string("no variable '") + name + "'");
  CheckMatrixVar(info.get(), name, path);
  return info;
}

// ---- numbers of any integer class as doubles (as MATLAB's double(x)) --------

struct Conversion {
  size_t bad = SIZE_MAX;  // index of the first value without an exact double
  std::string bad_text;
};

template <class T>
bool RoundTrips(T x, double d) {
  if constexpr (sizeof(T) < 8 || std::is_floating_point_v<T>) {
    return true;
  } else {
    const double limit = std::is_signed_v<T> ? 0x1p63 : 0x1p64;
    return d < limit && static_cast<T>(d) == x;
  }
}

template <class T>
Conversion ConvertAll(const void* data, size_t count, double* out) {
  const T* in = static_cast<const T*>(data);
  for (size_t k = 0; k < count; ++k) {
    out[k] = static_cast<double>(in[k]);
    if (!RoundTrips(in[k], out[k])) return {k, std::to_string(in[k])};
  }
  return {};
}

// Values of matio type `type` into `out`; false for a type that is not a
// real double or integer.
bool ConvertValues(const void* data, matio_types type, size_t count, double* out, Conversion& result) {
  switch (type) {
    case MAT_T_DOUBLE: result = ConvertAll<double>(data, count, out); return true;
    case MAT_T_INT8: result = ConvertAll<mat_int8_t>(data, count, out); return true;
    case MAT_T_UINT8: result = ConvertAll<mat_uint8_t>(data, count, out); return true;
    case MAT_T_INT16: result = ConvertAll<mat_int16_t>(data, count, out); return true;
    case MAT_T_UINT16: result = ConvertAll<mat_uint16_t>(data, count, out); return true;
    case MAT_T_INT32: result = ConvertAll<mat_int32_t>(data, count, out); return true;
    case MAT_T_UINT32: result = ConvertAll<mat_uint32_t>(data, count, out); return true;
    case MAT_T_INT64: result = ConvertAll<mat_int64_t>(data, count, out); return true;
    case MAT_T_UINT64: result = ConvertAll<mat_uint64_t>(data, count, out); return true;
    default: return false;
  }
}

[[noreturn]] void FailInexact(const fs::path& path, const char* name, const std::string& entry, const std::string& value,
                              const matvar_t* v) {
  ThrowFileError(path, VarText(name) + ": " + name + entry + " = " + value + " (" + ClassName(v) +
                           ") is not exactly representable as a double");
}

std::string EntryText(Eigen::Index i, Eigen::Index j) {
  return "(" + std::to_string(i + 1) + "," + std::to_string(j + 1) + ")";
}

Eigen::MatrixXd DenseToDouble(const matvar_t* v, const char* name, const fs::path& path) {
  const auto rows = static_cast<Eigen::Index>(v->dims[0]), cols = static_cast<Eigen::Index>(v->dims[1]);
  Eigen::MatrixXd m(rows, cols);
  Conversion c;
  if (!ConvertValues(v->data, v->data_type, static_cast<size_t>(m.size()), m.data(), c))
    ThrowFileError(path, VarText(name) + " is " + ClassName(v) + ", must be real double, integer or logical");
  if (c.bad != SIZE_MAX)
    FailInexact(path, name, EntryText(static_cast<Eigen::Index>(c.bad) % rows, static_cast<Eigen::Index>(c.bad) / rows),
                c.bad_text, v);
  return m;
}

// ---- sparse (compressed columns) ---------------------------------------------

// Column pointers: cols + 1 of them, from 0, never decreasing, within the
// row indices and values the file holds.
void CheckColumnPointers(const mat_sparse_t& sp, Eigen::Index cols, const char* name, const fs::path& path) {
  const auto needed = static_cast<size_t>(cols) + 1;
  if (sp.njc < needed || !sp.jc)
    ThrowFileError(path, VarText(name) + ": sparse matrix has " + Counted(sp.njc, "column pointer") + " for " +
                             Counted(cols, "column") + " (needs " + std::to_string(needed) + ")");
  if (sp.jc[0] != 0) ThrowFileError(path, VarText(name) + ": sparse column pointers start at " + std::to_string(sp.jc[0]) + ", must start at 0");
  for (size_t j = 0; j + 1 < needed; ++j)
    if (sp.jc[j + 1] < sp.jc[j])
      ThrowFileError(path, VarText(name) + ": sparse column pointers decrease at column " + std::to_string(j + 1) + " (" +
                               std::to_string(sp.jc[j]) + ", then " + std::to_string(sp.jc[j + 1]) + ")");
  const size_t entries = sp.jc[needed - 1];
  if (entries > sp.nir || entries > sp.ndata)
    ThrowFileError(path, VarText(name) + ": sparse column pointers claim " + Counted(static_cast<long long>(entries), "entry", "entries") +
                             ", the file holds " + Counted(sp.nir, "row index", "row indices") + " and " + Counted(sp.ndata, "value"));
}

void CheckRowIndices(const mat_sparse_t& sp, Eigen::Index rows, Eigen::Index cols, const char* name,
                     const fs::path& path) {
  for (Eigen::Index j = 0; j < cols; ++j)
    for (mat_uint32_t k = sp.jc[j]; k < sp.jc[j + 1]; ++k)
      if (static_cast<Eigen::Index>(sp.ir[k]) >= rows)
        ThrowFileError(path, VarText(name) + ": sparse row index " + std::to_string(sp.ir[k] + 1ull) + " (column " +
                                 std::to_string(j + 1) + ") is out of range 1.." + std::to_string(rows));
}

Eigen::MatrixXd SparseToDouble(const matvar_t* v, const char* name, const fs::path& path) {
  const auto rows = static_cast<Eigen::Index>(v->dims[0]), cols = static_cast<Eigen::Index>(v->dims[1]);
  const auto& sp = *static_cast<const mat_sparse_t*>(v->data);
  CheckColumnPointers(sp, cols, name, path);
  CheckRowIndices(sp, rows, cols, name, path);
  const size_t entries = sp.jc[cols];
  std::vector<double> x(entries);
  Conversion c;
  if (entries > 0 && (!sp.data || !ConvertValues(sp.data, v->data_type, entries, x.data(), c)))
    ThrowFileError(path, VarText(name) + " is a sparse matrix of an unsupported type, must be real double or logical");
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (mat_uint32_t k = sp.jc[j]; k < sp.jc[j + 1]; ++k) {
      if (k == c.bad) FailInexact(path, name, EntryText(sp.ir[k], j), c.bad_text, v);
      m(static_cast<Eigen::Index>(sp.ir[k]), j) = x[k];
    }
  return m;
}

// A dimension as a signed count (level 7.3 dimensions are 64-bit).
long long Signed(size_t d) {
  return d > static_cast<size_t>(std::numeric_limits<long long>::max()) ? std::numeric_limits<long long>::max()
                                                                        : static_cast<long long>(d);
}

// A real matrix, converted to double. The header is checked before libmatio
// allocates anything; `layout_checked`: CheckMat5Layout vouched that every
// dense entry is in the file.
Eigen::MatrixXd ReadDouble(mat_t* mat, const char* name, const fs::path& path, bool layout_checked) {
  const MatVar info = ReadVarInfo(mat, name, path);
  const bool sparse = info->class_type == MAT_C_SPARSE;
  CheckReaderSize(Signed(info->dims[0]), Signed(info->dims[1]), layout_checked && !sparse, name,
                  InputLocation{path.string(), std::nullopt, {}});
  MatVar v(Mat_VarRead(mat, name));
  CheckNotDamaged(path);
  if (!v) ThrowFileError(path, std::string("no variable '") + name + "'");
  CheckMatrixVar(v.get(), name, path);
  const auto rows = static_cast<Eigen::Index>(v->dims[0]), cols = static_cast<Eigen::Index>(v->dims[1]);
  if (rows * cols == 0) return Eigen::MatrixXd::Zero(rows, cols);
  if (!v->data) ThrowFileError(path, VarText(name) + " has no data");
  return sparse ? SparseToDouble(v.get(), name, path) : DenseToDouble(v.get(), name, path);
}

// Text of a char array (a row), or of row `row` of a char matrix.
std::string CharRow(const matvar_t* v, size_t row) {
  const size_t rows = v->dims[0], cols = v->rank >= 2 ? v->dims[1] : 1;
  std::string out;
  if (!v->data) return out;
  for (size_t j = 0; j < cols; ++j) {
    const size_t k = row + rows * j;
    char32_t cp = 0;
    if (v->data_size == 1) {
      out += static_cast<const char*>(v->data)[k];  // UTF-8 (or ASCII) bytes
      continue;
    } else if (v->data_size == 2) {
      cp = static_cast<const mat_uint16_t*>(v->data)[k];
      if (cp >= 0xD800 && cp < 0xDC00 && j + 1 < cols) {  // surrogate pair
        const char32_t lo = static_cast<const mat_uint16_t*>(v->data)[k + rows];
        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
        ++j;
      }
    } else {
      cp = static_cast<const mat_uint32_t*>(v->data)[k];
    }
    AppendUtf8(out, cp);
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();  // char-matrix padding
  return out;
}

// A list of strings: cell array (row or column) of char, or a char matrix.
std::vector<std::string> ReadStringList(const matvar_t* v, const char* name, const fs::path& path) {
  std::vector<std::string> out;
  const std::string bad = std::string("variable '") + name + "' is ";
  if (v->rank != 2) ThrowFileError(path, bad + "not a list (" + std::to_string(v->rank) + " dimensions)");
  if (v->class_type == MAT_C_CHAR) {
    for (size_t i = 0; i < v->dims[0]; ++i) out.push_back(CharRow(v, i));
    return out;
  }
  if (v->class_type != MAT_C_CELL) ThrowFileError(path, bad + ClassName(v) + ", must be a cell array of char");
  if (v->dims[0] > 1 && v->dims[1] > 1)
    ThrowFileError(path, bad + "a " + std::to_string(v->dims[0]) + "x" + std::to_string(v->dims[1]) +
                             " cell array, must be a column or a row");
  const size_t count = NumElements(v);
  for (size_t i = 0; i < count; ++i) {
    const matvar_t* e = Mat_VarGetCell(const_cast<matvar_t*>(v), static_cast<int>(i));
    if (!e || NumElements(e) == 0) {
      out.emplace_back();  // '' or [] : empty text
    } else if (e->class_type == MAT_C_CHAR && e->rank == 2 && e->dims[0] == 1) {
      out.push_back(CharRow(e, 0));
    } else {
      ThrowFileError(path, std::string(name) + "{" + std::to_string(i + 1) + "} is " + ClassName(e) +
                               ", must be a char row");
    }
  }
  return out;
}

void ReadNames(mat_t* mat, const char* name, Eigen::Index expected, const char* kind,
               std::vector<std::string>& out, const fs::path& path) {
  MatVar v(Mat_VarRead(mat, name));
  CheckNotDamaged(path);
  if (!v) return;  // optional
  out = ReadStringList(v.get(), name, path);
  if (static_cast<Eigen::Index>(out.size()) != expected)
    ThrowFileError(path, std::string(name) + " has " + Counted(static_cast<long long>(out.size()), "entry", "entries") +
                             " for " + Counted(expected, kind));
}

std::string FieldText(matvar_t* s, const char* field) {
  const matvar_t* f = Mat_VarGetStructFieldByName(s, field, 0);
  if (!f || f->class_type != MAT_C_CHAR || f->rank != 2 || NumElements(f) == 0 || f->dims[0] != 1) return {};
  return CharRow(f, 0);
}

double FieldNumber(matvar_t* s, const char* field) {
  const matvar_t* f = Mat_VarGetStructFieldByName(s, field, 0);
  if (!f || f->class_type != MAT_C_DOUBLE || f->isComplex || f->rank != 2 || NumElements(f) != 1 || !f->data)
    return std::numeric_limits<double>::quiet_NaN();
  return *static_cast<const double*>(f->data);
}

// OperatingPoint.<field>: a column or row of real numbers, `expected`
// entries when `expected` >= 0.
Eigen::VectorXd FieldVector(matvar_t* s, const char* field, long long expected, const fs::path& path) {
  const std::string label = std::string("OperatingPoint.") + field;
  const matvar_t* f = Mat_VarGetStructFieldByName(s, field, 0);
  if (!f) ThrowFileError(path, "OperatingPoint has no field '" + std::string(field) + "'");
  CheckMatrixVar(f, label.c_str(), path);
  if (f->class_type == MAT_C_SPARSE) ThrowFileError(path, VarText(label.c_str()) + " is sparse, must be a full column");
  const Eigen::MatrixXd m = NumElements(f) == 0 ? Eigen::MatrixXd(0, 1) : DenseToDouble(f, label.c_str(), path);
  if (m.rows() > 1 && m.cols() > 1)
    ThrowFileError(path, VarText(label.c_str()) + " is " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()) +
                             ", must be a column");
  if (expected >= 0 && m.size() != expected)
    ThrowFileError(path, label + " has " + Counted(m.size(), "entry", "entries") + ", expected " + std::to_string(expected));
  return m.reshaped();
}

std::vector<std::string> FieldStrings(matvar_t* s, const char* field, size_t expected, const fs::path& path) {
  const std::string label = std::string("OperatingPoint.") + field;
  const matvar_t* f = Mat_VarGetStructFieldByName(s, field, 0);
  if (!f) ThrowFileError(path, "OperatingPoint has no field '" + std::string(field) + "'");
  std::vector<std::string> list = NumElements(f) == 0 ? std::vector<std::string>{} : ReadStringList(f, label.c_str(), path);
  if (list.size() != expected)
    ThrowFileError(path, label + " has " + Counted(static_cast<long long>(list.size()), "entry", "entries") + ", expected " +
                             std::to_string(expected));
  return list;
}

std::optional<ModelOperatingPoint> ReadOperatingPoint(mat_t* mat, const LinearModel& model, const fs::path& path) {
  MatVar s(Mat_VarRead(mat, "OperatingPoint"));
  CheckNotDamaged(path);
  if (!s) return std::nullopt;
  if (s->class_type != MAT_C_STRUCT || NumElements(s.get()) != 1)
    ThrowFileError(path, "variable 'OperatingPoint' is " + ClassName(s.get()) + ", must be a 1x1 struct");
  ModelOperatingPoint op;
  const Eigen::VectorXd t = FieldVector(s.get(), "t_s", 1, path);
  op.t_s = t(0);
  op.x0 = FieldVector(s.get(), "x0", -1, path);
  op.x0_names = FieldStrings(s.get(), "x0_names", static_cast<size_t>(op.x0.size()), path);
  op.x0_units = FieldStrings(s.get(), "x0_units", static_cast<size_t>(op.x0.size()), path);
  op.u0 = FieldVector(s.get(), "u0", model.num_inputs(), path);
  op.y0 = FieldVector(s.get(), "y0", model.num_outputs(), path);
  op.residual = FieldVector(s.get(), "residual", model.num_states(), path);
  return op;
}

// Whether the file starts with the 128-byte header of levels 5 and 7.3 (the
// endian indicator "IM" or "MI" in bytes 127-128). libmatio takes any other
// file for level 4 and trusts its headers: a name length of 2 GB is
// allocated as such. lvlin reads levels 5 and 7.3 only.
bool HasMat5Header(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 128> header{};
  if (!in.read(header.data(), header.size())) return false;
  return (header[126] == 'I' && header[127] == 'M') || (header[126] == 'M' && header[127] == 'I');
}

}  // namespace

void WriteMat(const LinearModel& model, const fs::path& path) {
  ValidateLinearModel(model, path.string());
  InstallMatioLog();
  const std::string header = "MATLAB 5.0 MAT-file, lvlin " LVLIN_VERSION " linear model (libmatio)";
  MatFile mat(Mat_CreateVer(path.c_str(), header.c_str(), MAT_FT_MAT5));
  if (!mat) throw std::runtime_error(path.string() + ": cannot create file: " + matio_last_message);
  WriteDouble(mat.get(), "A", model.A, path);
  WriteDouble(mat.get(), "B", model.B, path);
  WriteDouble(mat.get(), "C", model.C, path);
  WriteDouble(mat.get(), "D", model.D, path);
  WriteVar(mat.get(), CellOfChar("StateName", model.state_names), path, "StateName");
  WriteVar(mat.get(), CellOfChar("InputName", model.input_names), path, "InputName");
  WriteVar(mat.get(), CellOfChar("OutputName", model.output_names), path, "OutputName");
  WriteVar(mat.get(), CellOfChar("StateUnit", model.state_units), path, "StateUnit");
  WriteVar(mat.get(), CellOfChar("InputUnit", model.input_units), path, "InputUnit");
  WriteVar(mat.get(), CellOfChar("OutputUnit", model.output_units), path, "OutputUnit");
  WriteVar(mat.get(), ProvenanceVar(model.provenance), path, "Provenance");
  if (model.operating_point)
    WriteVar(mat.get(), OperatingPointVar(*model.operating_point), path, "OperatingPoint");
}

LinearModel ReadMat(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) ThrowFileError(path, "no such file");
  if (fs::is_directory(path, ec)) ThrowFileError(path, "is a folder, not a .mat file");
  InstallMatioLog();
  if (fs::file_size(path, ec) == 0) ThrowFileError(path, "is empty, not a .mat file");
  if (!HasMat5Header(path))
    ThrowFileError(path, "not a MATLAB .mat file (or unreadable): no level 5 or 7.3 MAT-file header (level 4 files are "
                         "not read)");
  matio_last_message.clear();
  matio_damage.clear();
  MatFile mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) {
    std::string why = matio_last_message.empty() ? std::string() : ": " + matio_last_message;
    ThrowFileError(path, "not a MATLAB .mat file (or unreadable)" + why);
  }
  // Layout first: libmatio allocates whatever a header claims.
  const bool layout_checked = Mat_GetVersion(mat.get()) == MAT_FT_MAT5;
  if (layout_checked) CheckMat5Layout(path);
  // A scan over every variable header finds a truncated last variable, which
  // reading it by name would not (libmatio then reads short data silently).
  while (MatVar info{Mat_VarReadNextInfo(mat.get())}) {
  }
  CheckNotDamaged(path);
  Mat_Rewind(mat.get());
  LinearModel model;
  model.A = ReadDouble(mat.get(), "A", path, layout_checked);
  model.B = ReadDouble(mat.get(), "B", path, layout_checked);
  model.C = ReadDouble(mat.get(), "C", path, layout_checked);
  model.D = ReadDouble(mat.get(), "D", path, layout_checked);
  ZeroFeedthroughIfEmpty(model, "D = [] (zeros of C's rows by B's columns)",
                         InputLocation{path.string(), std::nullopt, {}});
  {
    // Dimensions and entries first, so a name-count message refers to sane sizes.
    LinearModel matrices_only = model;
    FillDefaultNames(matrices_only);
    ValidateLinearModel(matrices_only, path.string());
  }
  ReadNames(mat.get(), "StateName", model.A.rows(), "state", model.state_names, path);
  ReadNames(mat.get(), "InputName", model.B.cols(), "input", model.input_names, path);
  ReadNames(mat.get(), "OutputName", model.C.rows(), "output", model.output_names, path);
  ReadNames(mat.get(), "StateUnit", model.A.rows(), "state", model.state_units, path);
  ReadNames(mat.get(), "InputUnit", model.B.cols(), "input", model.input_units, path);
  ReadNames(mat.get(), "OutputUnit", model.C.rows(), "output", model.output_units, path);
  FillDefaultNames(model);
  MatVar p(Mat_VarRead(mat.get(), "Provenance"));
  CheckNotDamaged(path);
  if (p && p->class_type == MAT_C_STRUCT) {
    model.provenance.source = FieldText(p.get(), "source");
    model.provenance.flight_time_s = FieldNumber(p.get(), "flight_time_s");
    model.provenance.trim_residual_norm = FieldNumber(p.get(), "trim_residual_norm");
    model.provenance.lvlin_version = FieldText(p.get(), "lvlin_version");
    model.provenance.notes = FieldText(p.get(), "notes");
  } else {
    model.provenance.lvlin_version.clear();  // not written by lvlin
  }
  if (model.provenance.source.empty()) model.provenance.source = path.string();
  model.operating_point = ReadOperatingPoint(mat.get(), model, path);
  ValidateLinearModel(model, path.string());
  return model;
}

}  // namespace lvlin
