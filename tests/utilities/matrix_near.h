#pragma once
// GoogleTest comparisons of two Eigen dense matrices, vectors or arrays,
// real or complex, entry by entry:
//
//   EXPECT_MATRIX_NEAR(m.A, A, 1e-9);               // max |a_ij - b_ij| <= 1e-9
//   EXPECT_MATRIX_RELATIVE_NEAR(g, ref, 1e-12);     // max |a_ij - b_ij| <= 1e-12 * max |b_ij|
//   ASSERT_MATRIX_NEAR(x, y, 0.0);                  // the same values (0.0 == -0.0), or stop
//
// The tolerance is on the largest entry difference (the max norm of a - b),
// never on a Frobenius or 2-norm:
//   - EXPECT_MATRIX_NEAR: ABSOLUTE, in the units of the entries;
//   - EXPECT_MATRIX_RELATIVE_NEAR: RELATIVE to the largest |entry| of the
//     SECOND (expected, reference) matrix, so a reference of zeros asks for
//     exact zeros.
// Like EXPECT_NEAR the bound is inclusive (<=); a NaN difference always
// fails. The sizes must agree (a 3x1 is not a 1x3); two empty matrices of
// the same size are equal.
//
// To replace a norm check: max |d_ij| <= ||d||_F <= sqrt(rows cols) max
// |d_ij|, so `(a - b).norm() < tol` is implied by EXPECT_MATRIX_NEAR(a, b,
// tol / sqrt(rows cols)); `a.isApprox(b, p)` (||a - b||_F <= p min(||a||_F,
// ||b||_F)) by EXPECT_MATRIX_RELATIVE_NEAR(a, b, t) with 2 t sqrt(rows cols)
// <= p (1 - t sqrt(rows cols)).
//
// On failure the message names both expressions and their sizes, the worst
// entry (0-based row and column, both values, |difference|), the bound and,
// when both are at most 12 x 12, both matrices in full. Numbers are printed
// in their shortest exact form (std::to_chars), so what is printed is the
// double itself. A braced matrix argument needs parentheses:
// EXPECT_MATRIX_NEAR(m, (Eigen::MatrixXd{{1, 2}}), 0.0).

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <complex>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>

namespace lvlin::testing {

namespace matrix_near_detail {

/// Matrices up to this many rows and columns are printed in full on failure.
inline constexpr Eigen::Index kPrintLimit = 12;

inline std::string Shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
inline std::string Shortest(const std::complex<double>& v) {
  return "(" + Shortest(v.real()) + "," + Shortest(v.imag()) + ")";
}
inline std::string Shortest(float v) { return Shortest(static_cast<double>(v)); }
inline std::string Shortest(const std::complex<float>& v) { return Shortest(std::complex<double>(v)); }

template <class M>
std::string SizeOf(const M& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

/// The matrix, one row per line, columns right-aligned, each line indented.
template <class M>
std::string Printed(const M& m) {
  std::vector<std::string> cells(static_cast<size_t>(m.size()));
  std::vector<size_t> width(static_cast<size_t>(m.cols()), 0);
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      std::string& c = cells[static_cast<size_t>(i * m.cols() + j)];
      c = Shortest(m(i, j));
      width[static_cast<size_t>(j)] = std::max(width[static_cast<size_t>(j)], c.size());
    }
  std::string out;
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out += "   ";
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      const std::string& c = cells[static_cast<size_t>(i * m.cols() + j)];
      out += std::string(width[static_cast<size_t>(j)] + 1 - c.size(), ' ') + c;
    }
    out += "\n";
  }
  return out;
}

/// The comparison both macros share: `bound` is the already-scaled
/// tolerance, `bound_text` how the message states it.
template <class EA, class EB>
::testing::AssertionResult Compare(const char* a_expr, const char* b_expr, const EA& a, const EB& b,
                                   double bound, const std::string& bound_text) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "Sizes differ: " << a_expr << " is " << SizeOf(a) << ", " << b_expr
                                         << " is " << SizeOf(b);
  // |a_ij - b_ij| in the common scalar type (complex when either is), so a
  // real entry compares with std::abs(a - b) exactly as (a - b).cwiseAbs().
  using Common = decltype(typename EA::Scalar() - typename EB::Scalar());
  Eigen::Index wi = -1, wj = -1;
  double worst = 0;
  bool failed = false;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const double d = static_cast<double>(std::abs(Common(a(i, j)) - Common(b(i, j))));
      const bool nan = std::isnan(d);
      if (!(d <= bound)) failed = true;
      // The worst entry: the first NaN, else the first largest difference.
      if (wi < 0 || (nan && !std::isnan(worst)) || (!std::isnan(worst) && d > worst)) {
        wi = i;
        wj = j;
        worst = d;
      }
    }
  if (!failed) return ::testing::AssertionSuccess();
  std::ostringstream msg;
  msg << "Matrices differ: " << a_expr << " (" << SizeOf(a) << ") vs " << b_expr << " (" << SizeOf(b) << ")\n"
      << "  worst entry (" << wi << ", " << wj << "): " << Shortest(a(wi, wj)) << " vs " << Shortest(b(wi, wj))
      << ", |difference| " << Shortest(worst) << "\n"
      << "  tolerance: " << bound_text << "\n";
  if (a.rows() <= kPrintLimit && a.cols() <= kPrintLimit)
    msg << "  " << a_expr << " =\n" << Printed(a) << "  " << b_expr << " =\n" << Printed(b);
  else
    msg << "  (" << SizeOf(a) << ": larger than " << kPrintLimit << "x" << kPrintLimit << ", not printed)\n";
  return ::testing::AssertionFailure() << msg.str();
}

}  // namespace matrix_near_detail

/// Predicate-formatter of EXPECT_MATRIX_NEAR: max |a_ij - b_ij| <= tol (absolute).
template <class A, class B>
::testing::AssertionResult MatrixNear(const char* a_expr, const char* b_expr, const char* tol_expr,
                                      const Eigen::DenseBase<A>& a, const Eigen::DenseBase<B>& b, double tol) {
  const auto ea = a.derived().eval();
  const auto eb = b.derived().eval();
  return matrix_near_detail::Compare(a_expr, b_expr, ea, eb, tol,
                                     std::string(tol_expr) + " = " + matrix_near_detail::Shortest(tol) + ", absolute");
}

/// Predicate-formatter of EXPECT_MATRIX_RELATIVE_NEAR: max |a_ij - b_ij| <=
/// tol * max |b_ij| (relative to the second matrix's largest entry).
template <class A, class B>
::testing::AssertionResult MatrixRelativeNear(const char* a_expr, const char* b_expr, const char* tol_expr,
                                              const Eigen::DenseBase<A>& a, const Eigen::DenseBase<B>& b,
                                              double tol) {
  const auto ea = a.derived().eval();
  const auto eb = b.derived().eval();
  double scale = 0;
  for (Eigen::Index j = 0; j < eb.cols(); ++j)
    for (Eigen::Index i = 0; i < eb.rows(); ++i) scale = std::max(scale, static_cast<double>(std::abs(eb(i, j))));
  using matrix_near_detail::Shortest;
  return matrix_near_detail::Compare(a_expr, b_expr, ea, eb, tol * scale,
                                     std::string(tol_expr) + " = " + Shortest(tol) + ", relative to max |" + b_expr +
                                         "| = " + Shortest(scale) + ": |difference| <= " + Shortest(tol * scale));
}

}  // namespace lvlin::testing

#define EXPECT_MATRIX_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::lvlin::testing::MatrixNear, a, b, tol)
#define ASSERT_MATRIX_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::lvlin::testing::MatrixNear, a, b, tol)
#define EXPECT_MATRIX_RELATIVE_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::lvlin::testing::MatrixRelativeNear, a, b, tol)
#define ASSERT_MATRIX_RELATIVE_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::lvlin::testing::MatrixRelativeNear, a, b, tol)
