#include "analysis/mixed_precision_refinement.h"

#include <cmath>
#include <limits>

#include "lib/option_check.h"

namespace lvlin {

std::string MixedPrecisionRefinementOptions::Validate() const {
  return OptionCheck().AtLeast("max_steps", max_steps, 0).InOpenClosed("tolerance", tolerance, 0, 1).message();
}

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

// The sums of products are accumulated in double-double arithmetic (a value
// is hi + lo, |lo| <= ulp(hi) / 2), whose error-free products and sums run
// at double speed where long double runs on the x87 unit: Dekker's exact
// product ("A floating-point technique for extending the available
// precision", Numer. Math. 18, 1971) and Knuth's two-sum (TAOCP vol. 2,
// 4.2.2). A product a x of a double a and an extended x = x_hi + x_lo is
// two_product(a, x_hi) + a x_lo; the sum is read back in extended precision.
// Real and imaginary parts are accumulated separately: A, C and D are real.

// Veltkamp's split: v = big + small, each with at most 26 significant bits.
inline void Split(double v, double& big, double& small) {
  const double c = 134217729.0 * v;  // 2^27 + 1
  big = c - (c - v);
  small = v - big;
}

// An extended-precision factor split once for many products.
struct SplitFactor {
  double hi = 0.0, lo = 0.0, hi_big = 0.0, hi_small = 0.0;
  explicit SplitFactor(long double x) {
    hi = static_cast<double>(x);
    lo = static_cast<double>(x - hi);
    Split(hi, hi_big, hi_small);
  }
};

struct DoubleDouble {
  std::vector<double> hi, lo;
  explicit DoubleDouble(Eigen::Index n) : hi(static_cast<size_t>(n)), lo(static_cast<size_t>(n)) {}
  // this[i] += a x.
  void Add(size_t i, double a, const SplitFactor& x) {
    double a_big = 0.0, a_small = 0.0;
    Split(a, a_big, a_small);
    Add(i, a, a_big, a_small, x);
  }
  // this[i] += a x, a split as a_big + a_small.
  void Add(size_t i, double a, double a_big, double a_small, const SplitFactor& x) {
    const double p = a * x.hi;
    const double e = ((a_big * x.hi_big - p) + a_big * x.hi_small + a_small * x.hi_big) + a_small * x.hi_small +
                     a * x.lo;
    const double s = hi[i] + p;
    const double v = s - hi[i];
    lo[i] += ((hi[i] - (s - v)) + (p - v)) + e;
    hi[i] = s;
  }
  // The same sum with the product's error from one fused multiply-add,
  // fma(a, x_hi, -p) = a x_hi - p exactly, as Dekker's four products give it:
  // the same bits, at a third of the operations (AddProductFused).
  void AddFused(size_t i, double a, const SplitFactor& x) {
    const double p = a * x.hi;
    const double e = std::fma(a, x.hi, -p) + a * x.lo;
    const double s = hi[i] + p;
    const double v = s - hi[i];
    lo[i] += ((hi[i] - (s - v)) + (p - v)) + e;
    hi[i] = s;
  }
  long double Value(size_t i) const { return static_cast<long double>(hi[i]) + static_cast<long double>(lo[i]); }
  void Clear() {
    std::fill(hi.begin(), hi.end(), 0.0);
    std::fill(lo.begin(), lo.end(), 0.0);
  }
};

struct Accumulator {
  DoubleDouble re, im;
  explicit Accumulator(Eigen::Index n) : re(n), im(n) {}
  void Add(Eigen::Index i, double a, const SplitFactor& xr, const SplitFactor& xi) {
    double a_big = 0.0, a_small = 0.0;
    Split(a, a_big, a_small);
    re.Add(static_cast<size_t>(i), a, a_big, a_small, xr);
    im.Add(static_cast<size_t>(i), a, a_big, a_small, xi);
  }
  void Clear() {
    re.Clear();
    im.Clear();
  }
};

// acc += M x_k, M dense (its exact zeros skipped) or sparse: by Dekker's
// products, or (AddProductFused) by fused multiply-adds on a processor that
// has them, compiled for it alone and chosen at run time; the same bits.
void AddProductDekker(const Eigen::MatrixXd& m, const ExtendedBlock& x, Eigen::Index k, Accumulator& acc) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    const SplitFactor xr(x(j, k).real()), xi(x(j, k).imag());
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (m(i, j) != 0.0) acc.Add(i, m(i, j), xr, xi);
    }
  }
}

void AddProductDekker(const Eigen::SparseMatrix<double>& m, const ExtendedBlock& x, Eigen::Index k,
                      Accumulator& acc) {
  for (Eigen::Index j = 0; j < m.outerSize(); ++j) {
    const SplitFactor xr(x(j, k).real()), xi(x(j, k).imag());
    for (Eigen::SparseMatrix<double>::InnerIterator it(m, j); it; ++it) acc.Add(it.row(), it.value(), xr, xi);
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LVLIN_FUSED_RESIDUAL 1
__attribute__((target("fma"))) void AddProductFused(const Eigen::MatrixXd& m, const ExtendedBlock& x,
                                                    Eigen::Index k, Accumulator& acc) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    const SplitFactor xr(x(j, k).real()), xi(x(j, k).imag());
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double a = m(i, j);
      if (a == 0.0) continue;
      acc.re.AddFused(static_cast<size_t>(i), a, xr);
      acc.im.AddFused(static_cast<size_t>(i), a, xi);
    }
  }
}

__attribute__((target("fma"))) void AddProductFused(const Eigen::SparseMatrix<double>& m, const ExtendedBlock& x,
                                                    Eigen::Index k, Accumulator& acc) {
  for (Eigen::Index j = 0; j < m.outerSize(); ++j) {
    const SplitFactor xr(x(j, k).real()), xi(x(j, k).imag());
    for (Eigen::SparseMatrix<double>::InnerIterator it(m, j); it; ++it) {
      acc.re.AddFused(static_cast<size_t>(it.row()), it.value(), xr);
      acc.im.AddFused(static_cast<size_t>(it.row()), it.value(), xi);
    }
  }
}
#endif

template <class Matrix>
void AddProduct(const Matrix& m, const ExtendedBlock& x, Eigen::Index k, Accumulator& acc) {
#ifdef LVLIN_FUSED_RESIDUAL
  static const bool fused = __builtin_cpu_supports("fma");
  if (fused) {
    AddProductFused(m, x, k, acc);
    return;
  }
#endif
  AddProductDekker(m, x, k, acc);
}

// Column k of (s I - A) X is s x_k - A x_k; R = B - that.
template <class Matrix>
Eigen::MatrixXcd Residual(const Matrix& a, std::complex<double> s, const Eigen::MatrixXcd& b,
                          const ExtendedBlock& x) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXcd r(n, x.cols());
  Accumulator acc(n);
  for (Eigen::Index k = 0; k < x.cols(); ++k) {
    acc.Clear();
    AddProduct(a, x, k, acc);
    for (Eigen::Index i = 0; i < n; ++i) {
      // - s x_i = -(s_re x_re - s_im x_im) - j (s_re x_im + s_im x_re), in the same sums.
      const size_t u = static_cast<size_t>(i);
      const SplitFactor xr(x(i, k).real()), xi(x(i, k).imag());
      acc.re.Add(u, -s.real(), xr);
      acc.re.Add(u, s.imag(), xi);
      acc.im.Add(u, -s.real(), xi);
      acc.im.Add(u, -s.imag(), xr);
      r(i, k) = {static_cast<double>(acc.re.Value(u) + b(i, k).real()),
                 static_cast<double>(acc.im.Value(u) + b(i, k).imag())};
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
    for (Eigen::Index i = 0; i < p; ++i) acc.re.hi[static_cast<size_t>(i)] = d(i, k);
    AddProduct(c, x, k, acc);
    for (Eigen::Index i = 0; i < p; ++i) {
      y(i, k) = ExtendedComplex(acc.re.Value(static_cast<size_t>(i)), acc.im.Value(static_cast<size_t>(i)));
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
