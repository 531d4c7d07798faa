#include "lib/matrix_market_io.h"

#include <cholmod.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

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

[[noreturn]] void Fail(const fs::path& file, const std::string& message) {
  throw InputError(InputLocation{file.string(), std::nullopt, {}}, message);
}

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
        Fail(source, std::string(name) + "(" + std::to_string(i + 1) + "," + std::to_string(j + 1) + ") = " +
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

Eigen::MatrixXd ReadMatrix(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) Fail(file, "no such file");
  std::unique_ptr<FILE, FileCloser> f(std::fopen(file.c_str(), "r"));
  if (!f) Fail(file, "cannot open file");
  Cholmod cm;
  int mtype = 0;
  // prefer = 1: a symmetric sparse file comes back with both triangles.
  void* raw = cholmod_read_matrix(f.get(), 1, &mtype, cm.get());
  if (!raw) Fail(file, "not a Matrix Market file (CHOLMOD: " + cholmod_message + ")");
  if (mtype == CHOLMOD_DENSE) {
    cholmod_dense* d = static_cast<cholmod_dense*>(raw);
    const bool real = d->xtype == CHOLMOD_REAL;
    Eigen::MatrixXd m(static_cast<Eigen::Index>(d->nrow), static_cast<Eigen::Index>(d->ncol));
    if (real)
      for (size_t j = 0; j < d->ncol; ++j)
        for (size_t i = 0; i < d->nrow; ++i)
          m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = static_cast<const double*>(d->x)[i + j * d->d];
    cholmod_free_dense(&d, cm.get());
    if (!real) Fail(file, "complex matrix, must be real");
    return m;
  }
  if (mtype == CHOLMOD_SPARSE) {
    cholmod_sparse* s = static_cast<cholmod_sparse*>(raw);
    const bool ok = s->xtype == CHOLMOD_REAL || s->xtype == CHOLMOD_PATTERN;
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(s->nrow), static_cast<Eigen::Index>(s->ncol));
    if (ok) {
      const int* p = static_cast<const int*>(s->p);
      const int* i = static_cast<const int*>(s->i);
      const int* nz = static_cast<const int*>(s->nz);
      const double* x = static_cast<const double*>(s->x);
      for (size_t j = 0; j < s->ncol; ++j) {
        const int end = s->packed ? p[j + 1] : p[j] + nz[j];
        for (int k = p[j]; k < end; ++k)
          m(i[k], static_cast<Eigen::Index>(j)) += s->xtype == CHOLMOD_PATTERN ? 1.0 : x[k];
      }
    }
    cholmod_free_sparse(&s, cm.get());
    if (!ok) Fail(file, "complex matrix, must be real");
    return m;
  }
  // Triplet form is only returned for prefer = 0; free it and complain.
  cholmod_triplet* t = static_cast<cholmod_triplet*>(raw);
  cholmod_free_triplet(&t, cm.get());
  Fail(file, "unexpected Matrix Market form");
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
  if (!fs::is_directory(dir, ec)) Fail(dir, fs::exists(dir, ec) ? "is not a folder" : "no such folder");
  LinearModel model;
  model.A = ReadMatrix(dir / "A.mtx");
  model.B = ReadMatrix(dir / "B.mtx");
  model.C = ReadMatrix(dir / "C.mtx");
  model.D = ReadMatrix(dir / "D.mtx");
  // As for .mat files: an empty D means no feed-through.
  if (model.D.size() == 0)
    model.D = Eigen::MatrixXd::Zero(model.C.rows(), model.B.cols());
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
