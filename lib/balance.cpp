#include "lib/balance.h"

#include <cmath>

namespace lvlin {

Eigen::VectorXd BalanceInPlace(Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  constexpr double kRadix = 2.0;
  constexpr double kRadix2 = kRadix * kRadix;
  // Keep the scaling far from overflow: |log2 d| <= 400.
  const double d_max = std::ldexp(1.0, 400), d_min = std::ldexp(1.0, -400);
  bool converged = false;
  for (int sweep = 0; !converged && sweep < 100; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      double c = a.col(i).cwiseAbs().sum() - std::abs(a(i, i));
      double r = a.row(i).cwiseAbs().sum() - std::abs(a(i, i));
      if (c == 0.0 || r == 0.0) continue;
      const double s = c + r;
      double f = 1.0;
      double g = r / kRadix;
      while (c < g && d(i) * f < d_max) {
        f *= kRadix;
        c *= kRadix2;
      }
      g = r * kRadix;
      while (c >= g && d(i) * f > d_min) {
        f /= kRadix;
        c /= kRadix2;
      }
      if ((c + r) / f < 0.95 * s) {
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
  constexpr double kRadix = 2.0;
  constexpr double kRadix2 = kRadix * kRadix;
  const double d_max = std::ldexp(1.0, 400), d_min = std::ldexp(1.0, -400);
  bool converged = false;
  for (int sweep = 0; !converged && sweep < 100; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      double c = 0.0, r = 0.0;
      for (Eigen::SparseMatrix<double>::InnerIterator it(a, i); it; ++it)
        if (it.row() != i) c += std::abs(it.value()) * d(i) / d(it.row());
      for (Eigen::SparseMatrix<double>::InnerIterator it(at, i); it; ++it)
        if (it.row() != i) r += std::abs(it.value()) * d(it.row()) / d(i);
      if (c == 0.0 || r == 0.0) continue;
      const double s = c + r;
      double f = 1.0;
      double g = r / kRadix;
      while (c < g && d(i) * f < d_max) {
        f *= kRadix;
        c *= kRadix2;
      }
      g = r * kRadix;
      while (c >= g && d(i) * f > d_min) {
        f /= kRadix;
        c /= kRadix2;
      }
      if ((c + r) / f < 0.95 * s) {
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
