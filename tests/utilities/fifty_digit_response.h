#pragma once
// A 50-digit reference for frequency responses: G(j omega) = C (j omega I -
// A)^{-1} B + D of a LinearModel's very matrices (taken as exact binary
// numbers), by Gaussian elimination with partial pivoting in 50-digit complex
// arithmetic (Boost.Multiprecision cpp_complex_50), rounded to double at the
// end. Its own error is about 1e-50 times the growth of the elimination:
// an exact answer at the 1e-9 level the tests ask of lvlin's paths.

#include <algorithm>
#include <complex>
#include <limits>
#include <numeric>
#include <vector>

#include <Eigen/Dense>
#include <boost/multiprecision/cpp_complex.hpp>

#include "lib/linear_model.h"

namespace lvlin::testing {

/// G(j omega) (p x m) and, per entry, the size of the terms that cancel in
/// it: with M = j omega I - A, X = M^{-1} B, W = C M^{-1} and elementwise
/// absolute values, T = |W| (|M| |X| + |B|) + |D|. T / |G| is the entry's
/// condition number for componentwise relative perturbations of A, B and D
/// (Skeel): a solver with a componentwise backward error u gives G to about
/// u T, whatever the cancellation.
struct FiftyDigitResponse {
  Eigen::MatrixXcd g;
  Eigen::MatrixXd terms;
};

// Gaussian elimination with partial pivoting, in 50 digits, skipping exact
// zeros; the states ordered by their number of couplings (fewest first) so
// that the modal blocks are eliminated before the dense rigid-body and
// actuator rows and the fill stays in those. P M = L U; G = D + W B with
// W = C M^{-1} from the transposed solves M^T w = c.
inline FiftyDigitResponse FiftyDigitResponseAt(const LinearModel& model, double omega) {
  using Complex50 = boost::multiprecision::cpp_complex_50;
  using Real50 = boost::multiprecision::cpp_bin_float_50;
  const int n = model.num_states(), m = model.num_inputs(), p = model.num_outputs();
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  const auto degree = [&](int i) { return (model.A.row(i).array() != 0).count() + (model.A.col(i).array() != 0).count(); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return degree(a) < degree(b); });
  std::vector<std::vector<Complex50>> a(static_cast<size_t>(n), std::vector<Complex50>(static_cast<size_t>(n)));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) a[i][j] = Complex50(-model.A(order[i], order[j]));
    a[i][i] += Complex50(0.0, omega);
  }
  const Complex50 zero(0);
  std::vector<int> pivot(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    int piv = k;
    for (int i = k + 1; i < n; ++i)
      if (a[i][k] != zero && abs(a[i][k]) > abs(a[piv][k])) piv = i;
    pivot[k] = piv;
    std::swap(a[k], a[piv]);
    std::vector<int> cols;
    for (int j = k + 1; j < n; ++j)
      if (a[k][j] != zero) cols.push_back(j);
    for (int i = k + 1; i < n; ++i) {
      if (a[i][k] == zero) continue;
      const Complex50 f = a[i][k] / a[k][k];
      a[i][k] = f;
      for (int j : cols) a[i][j] -= f * a[k][j];
    }
  }
  // X = M^{-1} B and |M| |X| + |B|, per input.
  std::vector<std::vector<Real50>> mx(static_cast<size_t>(m), std::vector<Real50>(static_cast<size_t>(n)));
  for (int j = 0; j < m; ++j) {
    std::vector<Complex50> x(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) x[i] = Complex50(model.B(order[i], j));
    for (int k = 0; k < n; ++k) {
      std::swap(x[k], x[pivot[k]]);
      for (int i = k + 1; i < n; ++i)
        if (a[i][k] != zero) x[i] -= a[i][k] * x[k];
    }
    for (int k = n - 1; k >= 0; --k) {
      for (int i = k + 1; i < n; ++i)
        if (a[k][i] != zero) x[k] -= a[k][i] * x[i];
      x[k] /= a[k][k];
    }
    for (int i = 0; i < n; ++i) {
      Real50 sum = abs(Real50(model.B(order[i], j))) + abs(Real50(omega)) * abs(x[i]);
      for (int l = 0; l < n; ++l) {
        const double v = model.A(order[i], order[l]);
        if (v != 0) sum += abs(Real50(v)) * abs(x[l]);
      }
      mx[j][i] = sum;
    }
  }
  FiftyDigitResponse ref{Eigen::MatrixXcd(p, m), Eigen::MatrixXd(p, m)};
  std::vector<Complex50> w(static_cast<size_t>(n));
  for (int r = 0; r < p; ++r) {
    // M^T = U^T L^T P: U^T v = c, L^T u = v, w = P^T u.
    for (int k = 0; k < n; ++k) {
      Complex50 s(model.C(r, order[k]));
      for (int i = 0; i < k; ++i)
        if (a[i][k] != zero) s -= a[i][k] * w[i];
      w[k] = s / a[k][k];
    }
    for (int k = n - 1; k >= 0; --k)
      for (int i = k + 1; i < n; ++i)
        if (a[i][k] != zero) w[k] -= a[i][k] * w[i];
    for (int k = n - 1; k >= 0; --k) std::swap(w[k], w[pivot[k]]);
    for (int j = 0; j < m; ++j) {
      Complex50 y(model.D(r, j));
      Real50 terms = abs(Real50(model.D(r, j)));
      for (int i = 0; i < n; ++i) {
        const double b = model.B(order[i], j);
        if (b != 0) y += w[i] * Complex50(b);
        terms += abs(w[i]) * mx[j][i];
      }
      ref.g(r, j) = {static_cast<double>(y.real()), static_cast<double>(y.imag())};
      ref.terms(r, j) = static_cast<double>(terms);
    }
  }
  return ref;
}

}  // namespace lvlin::testing
