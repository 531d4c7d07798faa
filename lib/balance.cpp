#include "lib/balance.h"

#include <cmath>

namespace lvlin {

namespace {

constexpr double kRadix = 2.0;
constexpr double kRadix2 = kRadix * kRadix;
// Keep the scaling far from overflow: |log2 d| <= 400.
const double kScaleMax = std::ldexp(1.0, 400), kScaleMin = std::ldexp(1.0, -400);

// The power of two that balances index i, whose off-diagonal column and
// row 1-norms are c and r and whose scaling so far is d_i; 1 when it would
// not shrink c + r by 5 % (Parlett and Reinsch's test), or c or r is 0.
double BalancingFactor(double c, double r, double d_i) {
  if (c == 0.0 || r == 0.0) return 1.0;
  const double s = c + r;
  double f = 1.0;
  double g = r / kRadix;
  while (c < g && d_i * f < kScaleMax) {
    f *= kRadix;
    c *= kRadix2;
  }
  g = r * kRadix;
  while (c >= g && d_i * f > kScaleMin) {
    f /= kRadix;
    c /= kRadix2;
  }
  return (c + r) / f < 0.95 * s ? f : 1.0;
}

}  // namespace

Eigen::VectorXd BalanceInPlace(Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  bool converged = false;
  for (int sweep = 0; !converged && sweep < 100; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = a.col(i).cwiseAbs().sum() - std::abs(a(i, i));
      const double r = a.row(i).cwiseAbs().sum() - std::abs(a(i, i));
      if (const double f = BalancingFactor(c, r, d(i)); f != 1.0) {
        converged = false;
        d(i) *= f;
        a.row(i) /= f;
        a.col(i) *= f;
      }
    }
  }
  return d;
}

Eigen::VectorXd BalanceInPlace(Eigen::SparseMatrix<double>& a) {
  a.makeCompressed();
  const Eigen::Index n = a.rows();
  // Rows of a are the columns of its transpose; the scaled entries are
  // a(r, c) d(c) / d(r), formed on the fly from the unscaled ones.
  const Eigen::SparseMatrix<double> at = a.transpose();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  bool converged = false;
  for (int sweep = 0; !converged && sweep < 100; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      double c = 0.0, r = 0.0;
      for (Eigen::SparseMatrix<double>::InnerIterator it(a, i); it; ++it)
        if (it.row() != i) c += std::abs(it.value()) * d(i) / d(it.row());
      for (Eigen::SparseMatrix<double>::InnerIterator it(at, i); it; ++it)
        if (it.row() != i) r += std::abs(it.value()) * d(it.row()) / d(i);
      if (const double f = BalancingFactor(c, r, d(i)); f != 1.0) {
        converged = false;
        d(i) *= f;
      }
    }
  }
  for (Eigen::Index j = 0; j < a.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it) it.valueRef() *= d(j) / d(it.row());
  return d;
}

}  // namespace lvlin
