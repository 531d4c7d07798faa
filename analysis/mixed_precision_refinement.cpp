#include "analysis/mixed_precision_refinement.h"

#include <cmath>
#include <limits>

namespace lvlin {

ExtendedBlock::ExtendedBlock(const Eigen::MatrixXcd& x) : ExtendedBlock(x.rows(), x.cols()) {
  for (Eigen::Index j = 0; j < cols_; ++j) {
    for (Eigen::Index i = 0; i < rows_; ++i) {
      v_[Index(i, j)] = ExtendedComplex(x(i, j).real(), x(i, j).imag());
    }
  }
}

void ExtendedBlock::Add(const Eigen::MatrixXcd& dx) {
  for (Eigen::Index j = 0; j < cols_; ++j) {
    for (Eigen::Index i = 0; i < rows_; ++i) {
      v_[Index(i, j)] += ExtendedComplex(dx(i, j).real(), dx(i, j).imag());
    }
  }
}

Eigen::MatrixXcd ExtendedBlock::Rounded() const {
  Eigen::MatrixXcd x(rows_, cols_);
  for (Eigen::Index j = 0; j < cols_; ++j) {
    for (Eigen::Index i = 0; i < rows_; ++i) {
      const ExtendedComplex& v = v_[Index(i, j)];
      x(i, j) = {static_cast<double>(v.real()), static_cast<double>(v.imag())};
    }
  }
  return x;
}

namespace {

// The real and imaginary parts are accumulated separately: A, C and D are
// real, so each product is two real multiplications.
struct Accumulator {
  std::vector<long double> re, im;
  explicit Accumulator(Eigen::Index n) : re(static_cast<size_t>(n)), im(static_cast<size_t>(n)) {}
  void Add(Eigen::Index i, double a, const ExtendedComplex& x) {
    re[static_cast<size_t>(i)] += a * x.real();
    im[static_cast<size_t>(i)] += a * x.imag();
  }
  void Clear() {
    std::fill(re.begin(), re.end(), 0.0L);
    std::fill(im.begin(), im.end(), 0.0L);
  }
};

// acc += M x_k, M dense (its exact zeros skipped) or sparse.
void AddProduct(const Eigen::MatrixXd& m, const ExtendedBlock& x, Eigen::Index k, Accumulator& acc) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    const ExtendedComplex& xj = x(j, k);
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (m(i, j) != 0.0) acc.Add(i, m(i, j), xj);
    }
  }
}

void AddProduct(const Eigen::SparseMatrix<double>& m, const ExtendedBlock& x, Eigen::Index k, Accumulator& acc) {
  for (Eigen::Index j = 0; j < m.outerSize(); ++j) {
    const ExtendedComplex& xj = x(j, k);
    for (Eigen::SparseMatrix<double>::InnerIterator it(m, j); it; ++it) acc.Add(it.row(), it.value(), xj);
  }
}

// Column k of (s I - A) X is s x_k - A x_k; R = B - that.
template <class Matrix>
Eigen::MatrixXcd Residual(const Matrix& a, std::complex<double> s, const Eigen::MatrixXcd& b,
                          const ExtendedBlock& x) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXcd r(n, x.cols());
  Accumulator acc(n);
  const ExtendedComplex se(s.real(), s.imag());
  for (Eigen::Index k = 0; k < x.cols(); ++k) {
    acc.Clear();
    AddProduct(a, x, k, acc);
    for (Eigen::Index i = 0; i < n; ++i) {
      const ExtendedComplex ri = ExtendedComplex(b(i, k).real(), b(i, k).imag()) - se * x(i, k) +
                                 ExtendedComplex(acc.re[static_cast<size_t>(i)],
                                                 acc.im[static_cast<size_t>(i)]);
      r(i, k) = {static_cast<double>(ri.real()), static_cast<double>(ri.imag())};
    }
  }
  return r;
}

template <class Matrix>
ExtendedBlock Output(const Matrix& c, const Eigen::MatrixXd& d, const ExtendedBlock& x) {
  const Eigen::Index p = c.rows();
  ExtendedBlock y(p, x.cols());
  Accumulator acc(p);
  for (Eigen::Index k = 0; k < x.cols(); ++k) {
    acc.Clear();
    for (Eigen::Index i = 0; i < p; ++i) acc.re[static_cast<size_t>(i)] = d(i, k);
    AddProduct(c, x, k, acc);
    for (Eigen::Index i = 0; i < p; ++i) {
      y(i, k) = ExtendedComplex(acc.re[static_cast<size_t>(i)], acc.im[static_cast<size_t>(i)]);
    }
  }
  return y;
}

}  // namespace

Eigen::MatrixXcd ExtendedResidual(const Eigen::MatrixXd& a, std::complex<double> s,
                                  const Eigen::MatrixXcd& b, const ExtendedBlock& x) {
  return Residual(a, s, b, x);
}

Eigen::MatrixXcd ExtendedResidual(const Eigen::SparseMatrix<double>& a, std::complex<double> s,
                                  const Eigen::MatrixXcd& b, const ExtendedBlock& x) {
  return Residual(a, s, b, x);
}

ExtendedBlock ExtendedOutput(const Eigen::MatrixXd& c, const Eigen::MatrixXd& d,
                             const ExtendedBlock& x) {
  return Output(c, d, x);
}

ExtendedBlock ExtendedOutput(const Eigen::SparseMatrix<double>& c, const Eigen::MatrixXd& d,
                             const ExtendedBlock& x) {
  return Output(c, d, x);
}

std::vector<double> RelativeChanges(const ExtendedBlock& y_old, const ExtendedBlock& y_new) {
  std::vector<double> change(static_cast<size_t>(y_new.rows() * y_new.cols()));
  size_t n = 0;
  for (Eigen::Index k = 0; k < y_new.cols(); ++k) {
    for (Eigen::Index i = 0; i < y_new.rows(); ++i, ++n) {
      const long double diff = std::abs(y_new(i, k) - y_old(i, k));
      const long double size = std::abs(y_new(i, k));
      change[n] = diff == 0.0L ? 0.0
                  : size == 0.0L ? std::numeric_limits<double>::infinity()
                                 : static_cast<double>(diff / size);
    }
  }
  return change;
}

}  // namespace lvlin
