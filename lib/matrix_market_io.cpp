#include "lib/matrix_market_io.h"

#include <cholmod.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <vector>

#include "lib/errors.h"
#include "lib/json_io.h"
#include "lib/linear_model_ops.h"

namespace lvlin {
namespace fs = std::filesystem;
namespace {

// Largest magnitude CHOLMOD writes as a number (HUGE_DOUBLE in cholmod_write.c).
constexpr double kCholmodHuge = 1e308;

thread_local std::string cholmod_message;

void CaptureCholmodError(int status, const char* /*file*/, int /*line*/, const char* message) {
  if (status < 0 || cholmod_message.empty()) cholmod_message = message ? message : "";
}

// What CHOLMOD allocates while a thread reads one file. cholmod_read_matrix
// leaks the matrix it has allocated when it refuses a file part-way (a bad
// entry, an unknown symmetry word, ...); the scan below catches the common
// cases with a line number, and this catches every other one. SuiteSparse
// allocates through the function pointers of SuiteSparse_config; they are
// set once, before main and so before any thread (KLU's included) uses
// them, to the C library's functions that, on a thread inside a
// CholmodAllocations scope, also record each pointer until it is freed. What
// is still recorded when the scope ends (after cholmod_finish) was leaked,
// and is freed then.
class CholmodAllocations {
 public:
  CholmodAllocations() { active_ = &live_; }
  ~CholmodAllocations() {
    active_ = nullptr;
    for (void* p : live_) std::free(p);
  }
  CholmodAllocations(const CholmodAllocations&) = delete;
  CholmodAllocations& operator=(const CholmodAllocations&) = delete;

  /// Points SuiteSparse_config at the recording functions (at static
  /// initialisation, below).
  static bool Install() {
    SuiteSparse_config.malloc_func = &Malloc;
    SuiteSparse_config.calloc_func = &Calloc;
    SuiteSparse_config.realloc_func = &Realloc;
    SuiteSparse_config.free_func = &Free;
    return true;
  }

 private:
  static void Record(void* p) {
    if (p && active_) active_->insert(p);
  }
  static void* Malloc(size_t n) {
    void* p = std::malloc(n);
    Record(p);
    return p;
  }
  static void* Calloc(size_t n, size_t size) {
    void* p = std::calloc(n, size);
    Record(p);
    return p;
  }
  static void* Realloc(void* p, size_t n) {
    void* q = std::realloc(p, n);
    if (active_ && (q || n == 0)) active_->erase(p);  // realloc(p, 0) may free p
    Record(q);
    return q;
  }
  static void Free(void* p) {
    if (active_) active_->erase(p);
    std::free(p);
  }

  static thread_local std::unordered_set<void*>* active_;
  std::unordered_set<void*> live_;
};
thread_local std::unordered_set<void*>* CholmodAllocations::active_ = nullptr;
[[maybe_unused]] const bool cholmod_allocations_installed = CholmodAllocations::Install();

// One CHOLMOD workspace per call: cholmod_start ... cholmod_finish.
class Cholmod {
 public:
  Cholmod() {
    cholmod_start(&common_);
    common_.print = 0;  // no printing to stdout/stderr: errors go into messages
    common_.error_handler = &CaptureCholmodError;
    cholmod_message.clear();
  }
  ~Cholmod() { cholmod_finish(&common_); }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
  cholmod_common* get() { return &common_; }

 private:
  cholmod_common common_{};
};

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};

std::string Round17(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

void CheckRange(const Eigen::MatrixXd& m, const char* name, const std::string& source) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (std::abs(m(i, j)) >= kCholmodHuge)
        ThrowFileError(source, std::string(name) + "(" + std::to_string(i + 1) + "," + std::to_string(j + 1) + ") = " +
                                   Round17(m(i, j)) + ": Matrix Market (CHOLMOD) stores only |x| < 1e308");
}

void WriteDense(const Eigen::MatrixXd& m, const fs::path& file) {
  Cholmod cm;
  // A view of Eigen's column-major buffer; CHOLMOD only reads it.
  cholmod_dense view{};
  view.nrow = static_cast<size_t>(m.rows());
  view.ncol = static_cast<size_t>(m.cols());
  view.nzmax = static_cast<size_t>(m.size());
  view.d = static_cast<size_t>(m.rows());
  // CHOLMOD rejects a null value array even for an empty matrix (a model
  // without states or inputs has some): point it at a dummy then.
  static double empty_dummy = 0.0;
  view.x = m.size() > 0 ? const_cast<double*>(m.data()) : &empty_dummy;
  view.xtype = CHOLMOD_REAL;
  view.dtype = CHOLMOD_DOUBLE;
  std::unique_ptr<FILE, FileCloser> f(std::fopen(file.c_str(), "w"));
  if (!f) throw std::runtime_error(file.string() + ": cannot create file");
  const int ok = cholmod_write_dense(f.get(), &view, nullptr, cm.get());
  if (ok < 0) throw std::runtime_error(file.string() + ": cholmod_write_dense failed: " + cholmod_message);
  if (std::fclose(f.release()) != 0) throw std::runtime_error(file.string() + ": write failed");
}

// ---- pre-scan: the file's structure, with line numbers, before CHOLMOD ----
//
// cholmod_read_matrix allocates what the size line declares, reports a bad
// entry without its line, and leaks its matrix when it refuses a file that
// ends early. The scan below reads the text once (storing nothing), so every
// structural problem is an InputError naming the line, and CHOLMOD only ever
// parses a file whose entries match its header.

[[noreturn]] void FailAt(const fs::path& file, int line, const std::string& message) {
  throw InputError(InputLocation{file.string(), line, {}}, message);
}

struct MtxHeader {
  bool banner = false;     // "%%MatrixMarket ..." on line 1
  bool coordinate = true;  // without a banner, as the size line says (ReadSizeLine)
  int values_per_entry = 1;  // 0 for pattern, 2 for complex
  std::string symmetry = "general";
  long long rows = 0, cols = 0, declared = 0;  // declared entries
  int size_line = 0;
};

std::vector<std::string> Words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) {
    for (char& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    words.push_back(w);
  }
  return words;
}

// A line as quoted in a message: control bytes (a NUL would end the
// message) written as \xNN.
std::string Printable(const std::string& line) {
  std::string out;
  for (const char c : line) {
    const auto u = static_cast<unsigned char>(c);
    if ((u >= 0x20 && u != 0x7f) || c == '\t') {
      out += c;
      continue;
    }
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\x%02x", u);
    out += buf;
  }
  return out;
}

bool ParseCount(const std::string& text, long long& value) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && ptr == text.data() + text.size() && value >= 0;
}

// Data or size line: neither blank nor a '%' comment.
bool IsDataLine(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first != std::string::npos && line[first] != '%';
}

// The banner "%%MatrixMarket matrix <format> <field> <symmetry>"; each word
// is checked, as CHOLMOD refuses other words only after allocating.
void ReadBanner(const std::string& line, const fs::path& file, MtxHeader& h) {
  const std::vector<std::string> w = Words(line);
  if (w.empty() || w[0] != "%%matrixmarket") return;
  h.banner = true;
  const auto check = [&](size_t k, const char* what, std::initializer_list<const char*> known, const char* list) {
    if (w.size() <= k) FailAt(file, 1, std::string("the banner has no ") + what + " (" + list + ")");
    for (const char* word : known)
      if (w[k] == word) return;
    FailAt(file, 1, std::string("unknown ") + what + " '" + w[k] + "' in the banner (" + list + ")");
  };
  check(1, "object", {"matrix"}, "matrix");
  check(2, "format", {"coordinate", "array"}, "coordinate or array");
  check(3, "field", {"real", "integer", "pattern", "complex"}, "real, integer, pattern or complex");
  check(4, "symmetry", {"general", "symmetric", "skew-symmetric", "hermitian"},
        "general, symmetric, skew-symmetric or hermitian");
  h.coordinate = w[2] == "coordinate";
  h.values_per_entry = w[3] == "pattern" ? 0 : w[3] == "complex" ? 2 : 1;
  h.symmetry = w[4];
}

// Entries an array file holds for its size and symmetry.
long long ArrayEntries(const MtxHeader& h) {
  if (h.symmetry == "symmetric" || h.symmetry == "hermitian") return h.rows * (h.rows + 1) / 2;
  if (h.symmetry == "skew-symmetric") return h.rows * (h.rows - 1) / 2;
  return h.rows * h.cols;
}

// The size line "rows cols [entries]", the first data line. CHOLMOD reads
// it with sscanf("%lg %lg %lg %lg") and skips lines it takes for blank (a
// NUL byte first, say), allocates what its size line says and parses the
// entries after it: the first data line must be exactly a size line here, so
// the entries CHOLMOD reads are the ones checked. Without a banner, CHOLMOD
// takes "rows cols" for a dense column-major array, one value a line, and
// "rows cols entries [stype]" for coordinates.
void ReadSizeLine(const std::string& line, int line_no, const fs::path& file, MtxHeader& h) {
  const std::vector<std::string> w = Words(line);
  if (!h.banner) {
    h.coordinate = w.size() >= 3;
    h.values_per_entry = 1;
  }
  const size_t needed = h.coordinate ? 3 : 2;
  const std::string form = h.coordinate ? "'rows columns entries'" : "'rows columns'";
  if (w.size() < needed || !ParseCount(w[0], h.rows) || !ParseCount(w[1], h.cols) ||
      (h.coordinate && !ParseCount(w[2], h.declared)))
    FailAt(file, line_no, "expected the size line " + form + ", got '" + Printable(line) + "'");
  h.size_line = line_no;
  CheckReaderSize(h.rows, h.cols, !h.coordinate, "the matrix", InputLocation{file.string(), line_no, {}});
  if (!h.coordinate) h.declared = ArrayEntries(h);
}

std::string EntriesText(long long n) { return std::to_string(n) + (n == 1 ? " entry" : " entries"); }

// Values of an entry (words from `first` on) are numbers.
void CheckValues(const std::vector<std::string>& w, size_t first, int line_no, const fs::path& file) {
  for (size_t k = first; k < w.size(); ++k) {
    const char* b = w[k].data() + (w[k].front() == '+' ? 1 : 0);
    const char* e = w[k].data() + w[k].size();
    double x = 0;
    const auto [ptr, ec] = std::from_chars(b, e, x);
    if (ptr != e || (ec != std::errc() && ec != std::errc::result_out_of_range))
      FailAt(file, line_no, "'" + w[k] + "' is not a number");
    // A model's entries are finite doubles: say so at the line (the model
    // check would name only the entry).
    // (from_chars leaves x alone when out of range; strtod tells overflow,
    // HUGE_VAL, from underflow, a zero to keep.)
    if (ec == std::errc::result_out_of_range && std::isinf(std::strtod(w[k].c_str(), nullptr)))
      FailAt(file, line_no, "'" + w[k] + "' is beyond the range of a double");
    if (!std::isfinite(x)) FailAt(file, line_no, "'" + w[k] + "' is not a finite number");
  }
}

void CheckArrayEntry(const std::string& line, int line_no, const fs::path& file, const MtxHeader& h) {
  const std::vector<std::string> w = Words(line);
  if (w.size() != static_cast<size_t>(h.values_per_entry))
    FailAt(file, line_no, "expected " + std::string(h.values_per_entry == 2 ? "'value imaginary'" : "one value") +
                              " per line, got '" + Printable(line) + "'");
  CheckValues(w, 0, line_no, file);
}

// One coordinate entry "i j [value...]": indices within the declared size.
void CheckCoordinateEntry(const std::string& line, int line_no, const fs::path& file, const MtxHeader& h) {
  const std::vector<std::string> w = Words(line);
  long long i = 0, j = 0;
  if (w.size() != 2 + static_cast<size_t>(h.values_per_entry) || !ParseCount(w[0], i) || !ParseCount(w[1], j))
    FailAt(file, line_no, "expected 'row column" + std::string(h.values_per_entry ? " value" : "") +
                              (h.values_per_entry == 2 ? " imaginary" : "") + "', got '" + Printable(line) + "'");
  if (i < 1 || i > h.rows)
    FailAt(file, line_no, "row index " + std::to_string(i) + " out of range 1.." + std::to_string(h.rows) +
                              " (size on line " + std::to_string(h.size_line) + ")");
  if (j < 1 || j > h.cols)
    FailAt(file, line_no, "column index " + std::to_string(j) + " out of range 1.." + std::to_string(h.cols) +
                              " (size on line " + std::to_string(h.size_line) + ")");
  CheckValues(w, 2, line_no, file);
}

void ScanMatrixMarket(const fs::path& file) {
  std::ifstream in(file);
  MtxHeader h;
  long long entries = 0;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line_no == 1) ReadBanner(line, file, h);
    if (!IsDataLine(line)) continue;
    if (h.size_line == 0) {
      ReadSizeLine(line, line_no, file, h);
      continue;
    }
    if (++entries > h.declared)
      FailAt(file, line_no, "entry " + std::to_string(entries) + " is one more than the " +
                                EntriesText(h.declared) + " the size line (line " + std::to_string(h.size_line) +
                                ") declares");
    if (h.coordinate) CheckCoordinateEntry(line, line_no, file, h);
    if (!h.coordinate) CheckArrayEntry(line, line_no, file, h);
  }
  if (h.size_line != 0 && entries < h.declared)
    FailAt(file, line_no, "the file ends after " + EntriesText(entries) + ", the size line (line " +
                              std::to_string(h.size_line) + ") declares " + std::to_string(h.declared));
}

// ---- reading through CHOLMOD ------------------------------------------------

// Frees what cholmod_read_matrix returns, whatever happens next.
struct CholmodFree {
  cholmod_common* common;
  void operator()(cholmod_dense* d) const { cholmod_free_dense(&d, common); }
  void operator()(cholmod_sparse* s) const { cholmod_free_sparse(&s, common); }
  void operator()(cholmod_triplet* t) const { cholmod_free_triplet(&t, common); }
};
template <class T>
using CholmodPtr = std::unique_ptr<T, CholmodFree>;

Eigen::MatrixXd DenseToEigen(const cholmod_dense& d, const fs::path& file) {
  if (d.xtype != CHOLMOD_REAL) ThrowFileError(file, "complex matrix, must be real");
  Eigen::MatrixXd m(static_cast<Eigen::Index>(d.nrow), static_cast<Eigen::Index>(d.ncol));
  const auto* x = static_cast<const double*>(d.x);
  for (size_t j = 0; j < d.ncol; ++j)
    for (size_t i = 0; i < d.nrow; ++i) m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = x[i + j * d.d];
  return m;
}

Eigen::MatrixXd SparseToEigen(const cholmod_sparse& s, const fs::path& file) {
  if (s.xtype != CHOLMOD_REAL && s.xtype != CHOLMOD_PATTERN) ThrowFileError(file, "complex matrix, must be real");
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(s.nrow), static_cast<Eigen::Index>(s.ncol));
  const int* p = static_cast<const int*>(s.p);
  const int* i = static_cast<const int*>(s.i);
  const int* nz = static_cast<const int*>(s.nz);
  const double* x = static_cast<const double*>(s.x);
  for (size_t j = 0; j < s.ncol; ++j) {
    const int end = s.packed ? p[j + 1] : p[j] + nz[j];
    for (int k = p[j]; k < end; ++k)
      m(i[k], static_cast<Eigen::Index>(j)) += s.xtype == CHOLMOD_PATTERN ? 1.0 : x[k];
  }
  return m;
}

Eigen::MatrixXd ReadMatrix(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) ThrowFileError(file, "no such file");
  std::unique_ptr<FILE, FileCloser> f(std::fopen(file.c_str(), "r"));
  if (!f) ThrowFileError(file, "cannot open file");
  ScanMatrixMarket(file);
  const CholmodAllocations allocations;  // destroyed last: after cholmod_finish
  Cholmod cm;
  int mtype = 0;
  // prefer = 1: a symmetric sparse file comes back with both triangles.
  void* raw = cholmod_read_matrix(f.get(), 1, &mtype, cm.get());
  if (!raw) ThrowFileError(file, "not a Matrix Market file (CHOLMOD: " + cholmod_message + ")");
  const CholmodFree free{cm.get()};
  if (mtype == CHOLMOD_DENSE) return DenseToEigen(*CholmodPtr<cholmod_dense>(static_cast<cholmod_dense*>(raw), free), file);
  if (mtype == CHOLMOD_SPARSE)
    return SparseToEigen(*CholmodPtr<cholmod_sparse>(static_cast<cholmod_sparse*>(raw), free), file);
  // Triplet form is only returned for prefer = 0; free it and complain.
  CholmodPtr<cholmod_triplet> t(static_cast<cholmod_triplet*>(raw), free);
  ThrowFileError(file, "unexpected Matrix Market form");
}

}  // namespace

void CheckMatrixMarketRange(const LinearModel& model, const std::string& source) {
  CheckRange(model.A, "A", source);
  CheckRange(model.B, "B", source);
  CheckRange(model.C, "C", source);
  CheckRange(model.D, "D", source);
}

void WriteMatrixMarket(const LinearModel& model, const fs::path& dir) {
  ValidateLinearModel(model, dir.string());
  CheckMatrixMarketRange(model, dir.string());
  fs::create_directories(dir);
  WriteDense(model.A, dir / "A.mtx");
  WriteDense(model.B, dir / "B.mtx");
  WriteDense(model.C, dir / "C.mtx");
  WriteDense(model.D, dir / "D.mtx");
  std::ofstream names(dir / "names.json");
  names << LinearModelMetadataToJson(model).dump(2) << '\n';
  if (!names) throw std::runtime_error((dir / "names.json").string() + ": write failed");
}

LinearModel ReadMatrixMarket(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) ThrowFileError(dir, fs::exists(dir, ec) ? "is not a folder" : "no such folder");
  LinearModel model;
  model.A = ReadMatrix(dir / "A.mtx");
  model.B = ReadMatrix(dir / "B.mtx");
  model.C = ReadMatrix(dir / "C.mtx");
  model.D = ReadMatrix(dir / "D.mtx");
  ZeroFeedthroughIfEmpty(model, "D (empty: zeros of C's rows by B's columns)",
                         InputLocation{(dir / "D.mtx").string(), std::nullopt, {}});
  {
    LinearModel matrices_only = model;
    FillDefaultNames(matrices_only);
    ValidateLinearModel(matrices_only, dir.string());
  }
  if (fs::exists(dir / "names.json", ec)) {
    ReadLinearModelMetadata(ReadJsonFile(dir / "names.json"), model, (dir / "names.json").string());
  } else {
    FillDefaultNames(model);
    model.provenance.lvlin_version.clear();
  }
  if (model.provenance.source.empty() || model.provenance.source == (dir / "names.json").string())
    model.provenance.source = dir.string();
  ValidateLinearModel(model, dir.string());
  return model;
}

}  // namespace lvlin
