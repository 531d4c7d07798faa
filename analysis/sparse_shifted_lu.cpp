#include "analysis/sparse_shifted_lu.h"

#include <stdexcept>
#include <utility>
#include <string>

#include <klu.h>

namespace lvlin {

namespace {

klu_common DefaultCommon() {
  klu_common c;
  klu_defaults(&c);
  c.halt_if_singular = 1;
  return c;
}

}  // namespace

ShiftedSparseLu::ShiftedSparseLu(const Eigen::SparseMatrix<double>& a) : n_(static_cast<int>(a.rows())) {
  if (a.rows() != a.cols()) {
    throw std::invalid_argument("ShiftedSparseLu: A is " + std::to_string(a.rows()) + " x " +
                                std::to_string(a.cols()) + ", not square");
  }
  a_ = a;
  a_.makeCompressed();
  col_start_.assign(n_ + 1, 0);
  diag_pos_.assign(n_, -1);
  row_index_.reserve(a_.nonZeros() + n_);
  minus_a_.reserve(a_.nonZeros() + n_);
  Eigen::VectorXd col_sum = Eigen::VectorXd::Zero(n_);
  for (int j = 0; j < n_; ++j) {
    col_start_[j] = static_cast<int>(row_index_.size());
    bool have_diag = false;
    for (Eigen::SparseMatrix<double>::InnerIterator it(a_, j); it; ++it) {
      const int i = static_cast<int>(it.row());
      if (!have_diag && i > j) {  // insert the missing diagonal entry in order
        diag_pos_[j] = static_cast<int>(row_index_.size());
        row_index_.push_back(j);
        minus_a_.push_back(0.0);
        have_diag = true;
      }
      if (i == j) {
        diag_pos_[j] = static_cast<int>(row_index_.size());
        have_diag = true;
      }
      row_index_.push_back(i);
      minus_a_.push_back(-it.value());
      col_sum(j) += std::abs(it.value());
    }
    if (!have_diag) {
      diag_pos_[j] = static_cast<int>(row_index_.size());
      row_index_.push_back(j);
      minus_a_.push_back(0.0);
    }
  }
  col_start_[n_] = static_cast<int>(row_index_.size());
  norm1_ = n_ ? col_sum.maxCoeff() : 0.0;
  if (n_ == 0) return;
  klu_common common = DefaultCommon();
  symbolic_ = klu_analyze(n_, col_start_.data(), row_index_.data(), &common);
  if (symbolic_ == nullptr) {
    throw std::runtime_error("ShiftedSparseLu: KLU analysis failed (status " +
                             std::to_string(common.status) + ")");
  }
}

ShiftedSparseLu::~ShiftedSparseLu() {
  if (symbolic_ != nullptr) {
    klu_common common = DefaultCommon();
    klu_symbolic* s = static_cast<klu_symbolic*>(symbolic_);
    klu_free_symbolic(&s, &common);
  }
}

double ShiftedSparseLu::estimated_lu_nonzeros() const {
  if (symbolic_ == nullptr) return 0.0;
  const klu_symbolic* s = static_cast<const klu_symbolic*>(symbolic_);
  return s->lnz + s->unz;
}

size_t ShiftedSparseLu::memory_bytes() const {
  size_t bytes = sizeof(*this) + (col_start_.size() + row_index_.size() + diag_pos_.size()) * sizeof(int) +
                 minus_a_.size() * sizeof(double) +
                 static_cast<size_t>(a_.nonZeros()) * (sizeof(double) + sizeof(int)) +
                 (n_ + 1) * sizeof(int);
  if (symbolic_ != nullptr) bytes += sizeof(klu_symbolic) + 4 * (n_ + 1) * sizeof(int);
  return bytes;
}

ShiftedSparseLu::Factor ShiftedSparseLu::FactorAt(std::complex<double> s) const {
  if (n_ == 0) return Factor(this, nullptr, 1.0);
  std::vector<double> values(2 * minus_a_.size());
  for (size_t k = 0; k < minus_a_.size(); ++k) {
    values[2 * k] = minus_a_[k];
    values[2 * k + 1] = 0.0;
  }
  for (int j = 0; j < n_; ++j) {
    values[2 * diag_pos_[j]] += s.real();
    values[2 * diag_pos_[j] + 1] += s.imag();
  }
  klu_common common = DefaultCommon();
  // KLU's interface takes non-const pointers; it modifies neither the
  // pattern nor the symbolic object.
  klu_numeric* numeric =
      klu_z_factor(const_cast<int*>(col_start_.data()), const_cast<int*>(row_index_.data()),
                   values.data(), static_cast<klu_symbolic*>(symbolic_), &common);
  if (numeric == nullptr) {
    if (common.status == KLU_SINGULAR) return Factor(this, nullptr, 0.0);
    throw std::runtime_error("ShiftedSparseLu: KLU factorisation failed (status " +
                             std::to_string(common.status) + ")");
  }
  klu_z_rcond(static_cast<klu_symbolic*>(symbolic_), numeric, &common);
  return Factor(this, numeric, common.rcond);
}

ShiftedSparseLu::Factor::~Factor() {
  if (numeric_ != nullptr) {
    klu_common common = DefaultCommon();
    klu_numeric* num = static_cast<klu_numeric*>(numeric_);
    klu_z_free_numeric(&num, &common);
  }
}

ShiftedSparseLu::Factor::Factor(Factor&& other) noexcept
    : owner_(other.owner_), numeric_(other.numeric_), rcond_(other.rcond_) {
  other.numeric_ = nullptr;
}

ShiftedSparseLu::Factor& ShiftedSparseLu::Factor::operator=(Factor&& other) noexcept {
  if (this != &other) {
    std::swap(owner_, other.owner_);
    std::swap(numeric_, other.numeric_);
    std::swap(rcond_, other.rcond_);
  }
  return *this;
}

long ShiftedSparseLu::Factor::lu_nonzeros() const {
  if (numeric_ == nullptr) return 0;
  const klu_numeric* num = static_cast<const klu_numeric*>(numeric_);
  return static_cast<long>(num->lnz) + num->unz + num->nzoff;
}

void ShiftedSparseLu::Factor::Solve(Eigen::MatrixXcd& x) const {
  if (x.rows() != owner_->n_) {
    throw std::invalid_argument("ShiftedSparseLu::Factor::Solve: " + std::to_string(x.rows()) +
                                " rows, expected " + std::to_string(owner_->n_));
  }
  if (owner_->n_ == 0 || x.cols() == 0) return;
  if (numeric_ == nullptr) {
    throw std::logic_error("ShiftedSparseLu::Factor::Solve: the matrix is singular");
  }
  klu_common common = DefaultCommon();
  // std::complex<double> is layout-compatible with double[2] (real, imag).
  klu_z_solve(static_cast<klu_symbolic*>(owner_->symbolic_), static_cast<klu_numeric*>(numeric_),
              owner_->n_, static_cast<int>(x.cols()), reinterpret_cast<double*>(x.data()), &common);
  if (common.status != KLU_OK) {
    throw std::runtime_error("ShiftedSparseLu: KLU solve failed (status " +
                             std::to_string(common.status) + ")");
  }
}

Eigen::MatrixXcd ShiftedSparseLu::Apply(std::complex<double> s, const Eigen::MatrixXcd& x) const {
  Eigen::MatrixXcd y = s * x;
  for (Eigen::Index r = 0; r < x.cols(); ++r) {
    for (int j = 0; j < n_; ++j) {
      const std::complex<double> xj = x(j, r);
      for (Eigen::SparseMatrix<double>::InnerIterator it(a_, j); it; ++it) {
        y(it.row(), r) -= it.value() * xj;
      }
    }
  }
  return y;
}

}  // namespace lvlin
