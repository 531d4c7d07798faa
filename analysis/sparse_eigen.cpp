#include "analysis/sparse_eigen.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

#include "analysis/sparse_shifted_lu.h"
#include "lib/option_check.h"

namespace lvlin {

using cd = std::complex<double>;

std::string BandEigenOptions::Validate() const {
  return OptionCheck()
      .AtLeast("krylov_dimension", krylov_dimension, 2)
      .Positive("tolerance", tolerance)
      .Require(!(tolerance >= 1), [&] { return "tolerance must be below 1, got " + FormatNumber(tolerance); })
      .AtLeast("max_shifts", max_shifts, 1)
      .InClosed("max_damping", max_damping, 0, 1)
      .message();
}

BandEigenResult SparseEigenvaluesInBand(const Eigen::SparseMatrix<double>& a, double fmin_hz,
                                        double fmax_hz, const BandEigenOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("SparseEigenvaluesInBand: " + problem);
  if (!(fmin_hz >= 0.0) || !(fmax_hz > fmin_hz) || !std::isfinite(fmax_hz)) {
    throw std::invalid_argument("SparseEigenvaluesInBand: need 0 <= fmin_hz < fmax_hz");
  }
  if (a.rows() != a.cols()) throw std::invalid_argument("SparseEigenvaluesInBand: A not square");
  BandEigenResult out;
  const int n = static_cast<int>(a.rows());
  if (n == 0) return out;
  const ShiftedSparseLu lu(a);
  const double norm = std::max(lu.norm1(), std::numeric_limits<double>::min());
  const double w_lo = 2 * std::numbers::pi * fmin_hz, w_hi = 2 * std::numbers::pi * fmax_hz;
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> gauss;
  std::vector<cd> found;
  double w = std::max(w_lo, 1e-6 * w_hi);
  while (true) {
    if (out.shifts >= options.max_shifts) {
      throw std::runtime_error("SparseEigenvaluesInBand: " + std::to_string(options.max_shifts) +
                               " shifts did not cover the band (increase krylov_dimension)");
    }
    cd sigma(0.0, w);
    ShiftedSparseLu::Factor f = lu.FactorAt(sigma);
    for (int retry = 0; !f.ok() && retry < 4; ++retry) {
      sigma = cd(0.0, w * (1.0 + 1e-6 * (retry + 1)));
      f = lu.FactorAt(sigma);
    }
    if (!f.ok()) throw std::runtime_error("SparseEigenvaluesInBand: shift on an eigenvalue");
    ++out.shifts;
    // Arnoldi on Op = (sigma I - A)^{-1}.
    const int m_max = std::min(options.krylov_dimension, n);
    Eigen::MatrixXcd v(n, m_max + 1);
    Eigen::MatrixXcd h = Eigen::MatrixXcd::Zero(m_max + 1, m_max);
    for (int i = 0; i < n; ++i) v(i, 0) = cd(gauss(rng), gauss(rng));
    v.col(0).normalize();
    int m = m_max;
    for (int j = 0; j < m_max; ++j) {
      Eigen::MatrixXcd x = v.col(j);
      f.Solve(x);
      ++out.operator_applies;
      for (int pass = 0; pass < 2; ++pass) {
        for (int i = 0; i <= j; ++i) {
          const cd c = v.col(i).dot(x.col(0));
          h(i, j) += c;
          x.col(0) -= c * v.col(i);
        }
      }
      const double beta = x.col(0).norm();
      h(j + 1, j) = beta;
      if (beta <= 1e-14 * h.col(j).norm()) {  // invariant subspace
        m = j + 1;
        break;
      }
      v.col(j + 1) = x.col(0) / beta;
    }
    const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> ces(h.topLeftCorner(m, m));
    double radius = std::numeric_limits<double>::infinity(), reach = 0.0;
    for (int k = 0; k < m; ++k) {
      const cd theta = ces.eigenvalues()[k];
      if (std::abs(theta) == 0.0) continue;
      const cd lambda = sigma - 1.0 / theta;
      const Eigen::MatrixXcd x = v.leftCols(m) * ces.eigenvectors().col(k);
      const double res = lu.Apply(lambda, x).norm() / x.norm();
      const double dist = std::abs(sigma - lambda);
      if (res <= options.tolerance * (norm + std::abs(lambda))) {
        found.push_back(lambda);
        reach = std::max(reach, dist);
      } else {
        radius = std::min(radius, dist);
      }
    }
    if (!std::isfinite(radius)) radius = reach;  // everything converged
    if (w >= w_hi) break;
    // The next disc overlaps this one by half its radius.
    w = std::min(w_hi, w + std::max(0.5 * radius, 1e-9 * w_hi));
  }
  // Upper half plane (conjugates folded), in the band, duplicates merged.
  std::vector<cd> band;
  for (cd l : found) {
    if (l.imag() < 0) l = std::conj(l);
    if (!(l.imag() > 1e-12 * std::abs(l))) continue;
    const double f_hz = std::abs(l) / (2 * std::numbers::pi);
    if (f_hz >= fmin_hz && f_hz <= fmax_hz && -l.real() <= options.max_damping * std::abs(l)) {
      band.push_back(l);
    }
  }
  std::sort(band.begin(), band.end(), [](cd x, cd y) { return std::abs(x) < std::abs(y); });
  for (const cd& l : band) {
    bool dup = false;
    for (auto it = out.eigenvalues.rbegin(); it != out.eigenvalues.rend(); ++it) {
      if (std::abs(*it) < std::abs(l) * (1 - 1e-6)) break;
      if (std::abs(*it - l) <= 1e-8 * std::abs(l)) {
        dup = true;
        break;
      }
    }
    if (!dup) out.eigenvalues.push_back(l);
  }
  return out;
}

}  // namespace lvlin
